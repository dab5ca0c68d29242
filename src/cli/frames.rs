//! The frame options shared by `race --frames` and `render`.

use greyhound_sim::error::{InputError, SimError};
use greyhound_sim::render::{CameraKind, FFMPEG_PACKAGE, RenderOptions, have_ffmpeg};

/// `--fps`, `--size`, `--camera`, `--video`.
#[derive(clap::Args, Debug, Clone)]
pub struct FrameArgs {
    /// Frames per second of race time, 1..=1000.
    #[arg(long, value_name = "N", default_value_t = 50, value_parser = super::whole_in::<u32>(1, 1000))]
    pub fps: u32,
    /// Frame size in pixels, WIDTHxHEIGHT (each 16..=8192).
    #[arg(long, value_name = "WxH", default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Camera: `overview` (the whole track) or `follow` (the pack, ~60 m across).
    #[arg(long, value_enum, default_value_t = CameraArg::Overview)]
    pub camera: CameraArg,
    /// Also write race.mp4 (H.264, yuv420p) by piping frames to ffmpeg.
    #[arg(long)]
    pub video: bool,
}

/// Camera choice on the command line.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraArg {
    /// The whole track.
    Overview,
    /// Follow the pack.
    Follow,
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{text}` is not WIDTHxHEIGHT (e.g. 1280x720)"))?;
    let parse = |v: &str| -> Result<u32, String> {
        let n: u32 = v
            .trim()
            .parse()
            .map_err(|_| format!("`{v}` is not a whole number of pixels"))?;
        if (16..=8192).contains(&n) {
            Ok(n)
        } else {
            Err(format!("{n} pixels is out of range (allowed: 16..=8192)"))
        }
    };
    Ok((parse(w)?, parse(h)?))
}

impl FrameArgs {
    /// The render options, with the video dropped when ffmpeg is missing;
    /// the second value is the error to report once the frames are written.
    pub fn options(&self) -> (RenderOptions, Option<SimError>) {
        let missing = self.video && !have_ffmpeg();
        let options = RenderOptions {
            fps: self.fps,
            size: self.size,
            camera: match self.camera {
                CameraArg::Overview => CameraKind::Overview,
                CameraArg::Follow => CameraKind::Follow,
            },
            video: self.video && !missing,
        };
        let error = missing.then(|| {
            SimError::Input(InputError::file(
                "--video",
                format!(
                    "ffmpeg is not on the PATH, so race.mp4 was not written (the frames were); \
                     install the Debian package `{FFMPEG_PACKAGE}`"
                ),
            ))
        });
        (options, error)
    }
}
