//! The frame options shared by `race` and `render`: what to write (the
//! PNG frames, the video or both), and how.

use greyhound_sim::error::{InputError, SimError};
use greyhound_sim::render::{CameraKind, FFMPEG_PACKAGE, PngCompression, RenderOptions, have_ffmpeg};

/// `--frames`, `--video`, `--fps`, `--size`, `--camera`, `--png-compression`.
#[derive(clap::Args, Debug, Clone)]
pub struct FrameArgs {
    /// Write the PNG frames, DIR/frames/frame_NNNNNN.png (`render` writes them without it too, unless --video).
    #[arg(long)]
    pub frames: bool,
    /// Write DIR/race.mp4 (H.264, yuv420p) by piping frames to ffmpeg; without --frames, no PNG is written.
    #[arg(long)]
    pub video: bool,
    /// Frames per second of race time, 1..=1000.
    #[arg(long, value_name = "N", default_value_t = 50, value_parser = super::whole_in::<u32>(1, 1000))]
    pub fps: u32,
    /// Frame size in pixels, WIDTHxHEIGHT (each 16..=8192).
    #[arg(long, value_name = "WxH", default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Camera: `overview` (the whole track), `follow` (the field's centroid, 60 m across) or `pack` (the field's bounding box with an 8 m margin, 36-160 m across).
    #[arg(long, value_enum, default_value_t = CameraArg::Overview)]
    pub camera: CameraArg,
    /// PNG compression: `fast` (a few ms a frame) or `best` (smaller files, several times slower).
    #[arg(long, value_enum, value_name = "LEVEL", default_value_t = CompressionArg::Fast)]
    pub png_compression: CompressionArg,
}

/// Camera choice on the command line.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraArg {
    /// The whole track.
    Overview,
    /// Follow the field's centroid, 60 m across.
    Follow,
    /// Zoom to the field's bounding box.
    Pack,
}

/// PNG compression on the command line.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompressionArg {
    /// Fast deflate.
    Fast,
    /// Best deflate.
    Best,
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

/// What a command renders, and the error to report once it is done.
pub struct FramePlan {
    /// The render, `None` when there is nothing left to render (a video
    /// alone without ffmpeg).
    pub options: Option<RenderOptions>,
    /// A missing ffmpeg: the message says what was and was not written.
    pub error: Option<SimError>,
}

impl FrameArgs {
    /// Whether any output is asked for by flags (`race` renders only then).
    pub fn asked(&self) -> bool {
        self.frames || self.video
    }

    /// The render: PNGs with `--frames` (or by default, `pngs_by_default`,
    /// unless `--video`), the video with `--video` unless ffmpeg is missing
    /// (then the error says so, and what was written).
    pub fn plan(&self, pngs_by_default: bool) -> FramePlan {
        let pngs = self.frames || (pngs_by_default && !self.video);
        let missing = self.video && !have_ffmpeg();
        let video = self.video && !missing;
        let options = (pngs || video).then_some(RenderOptions {
            fps: self.fps,
            size: self.size,
            camera: match self.camera {
                CameraArg::Overview => CameraKind::Overview,
                CameraArg::Follow => CameraKind::Follow,
                CameraArg::Pack => CameraKind::Pack,
            },
            pngs,
            video,
            png_compression: match self.png_compression {
                CompressionArg::Fast => PngCompression::Fast,
                CompressionArg::Best => PngCompression::Best,
            },
        });
        let error = missing.then(|| {
            let written = if pngs {
                "the PNG frames were"
            } else {
                "no frames were either (--video alone writes no PNG; add --frames for them)"
            };
            SimError::Input(InputError::file(
                "--video",
                format!(
                    "ffmpeg is not on the PATH, so race.mp4 was not written; {written}; \
                     install the Debian package `{FFMPEG_PACKAGE}`"
                ),
            ))
        });
        FramePlan { options, error }
    }
}
