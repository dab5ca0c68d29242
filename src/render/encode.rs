//! The replay's encoder thread: each frame read back is written as a PNG
//! (when asked for) and piped to `ffmpeg` (when a video is asked for),
//! on a thread of its own so the render and the encoding keep both cores
//! busy. Pixel buffers go back to the renderer once written, so a long
//! race allocates no frame buffer per frame.
//!
//! A video that fails (ffmpeg exits or stops reading) does not stop the
//! PNGs; the error then says what was and was not written.

use crate::error::SimError;
use crate::output::OutputDir;
use std::io::Write;
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, SyncSender};

/// How hard the PNG frames are compressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PngCompression {
    /// Fast deflate, Up filter: a few ms a 1280×720 frame.
    #[default]
    Fast,
    /// Best deflate, adaptive filter: smaller files, several times slower.
    Best,
}

/// The Debian package that provides `ffmpeg`.
pub const FFMPEG_PACKAGE: &str = "ffmpeg";

/// x264's preset. `ultrafast` keeps `--video` above twice real time at
/// 1280×720 on 2 busy cores (115-126 frames/s, 2.2 MB for the default
/// race); `veryfast` made a 4× smaller file at 67-92 frames/s there.
pub const X264_PRESET: &str = "ultrafast";

/// Whether `ffmpeg` is on the PATH.
pub fn have_ffmpeg() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Starts `ffmpeg` reading raw RGBA frames of `size` at `fps` on its
/// standard input and writing an H.264 (yuv420p, `+faststart`) MP4 to
/// `path`.
pub(super) fn spawn_ffmpeg(path: &Path, size: (u32, u32), fps: u32) -> Result<(Child, ChildStdin), SimError> {
    let (w, h) = size;
    let mut cmd = Command::new("ffmpeg");
    cmd.args(["-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgba", "-s"])
        .arg(format!("{w}x{h}"))
        .arg("-r")
        .arg(fps.to_string())
        .args(["-i", "-"]);
    // yuv420p needs even sizes: an odd one is padded by a pixel.
    if w % 2 == 1 || h % 2 == 1 {
        cmd.args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"]);
    }
    let mut child = cmd
        .args(["-c:v", "libx264", "-preset", X264_PRESET, "-pix_fmt", "yuv420p"])
        .args(["-movflags", "+faststart", "-r"])
        .arg(fps.to_string())
        .args(["-f", "mp4"])
        .arg(path)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .map_err(|e| SimError::Runtime(format!("cannot start ffmpeg: {e}")))?;
    let stdin = child.stdin.take().expect("piped stdin");
    Ok((child, stdin))
}

/// What the encoder thread writes.
pub(super) struct EncodeJob {
    /// The folder the PNGs are staged in, when PNGs are written.
    pub frames_dir: Option<OutputDir>,
    /// Frame size, px.
    pub size: (u32, u32),
    /// PNG compression.
    pub compression: PngCompression,
    /// The running ffmpeg, when a video is written.
    pub ffmpeg: Option<(Child, ChildStdin)>,
}

/// What the encoder thread did: the PNGs written, and whether the video
/// was (an error saying why not, and what was written, otherwise).
pub(super) struct Encoded {
    /// Frames encoded (PNG or video).
    pub frames: u64,
    /// The video's failure, if any.
    pub video_error: Option<SimError>,
}

fn write_png(
    dir: &OutputDir,
    name: &str,
    pixels: &[u8],
    size: (u32, u32),
    compression: PngCompression,
) -> Result<(), SimError> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let (c, f) = match compression {
        PngCompression::Fast => (CompressionType::Fast, FilterType::Up),
        PngCompression::Best => (CompressionType::Best, FilterType::Adaptive),
    };
    let mut file = dir.create(name)?;
    let encoder = PngEncoder::new_with_quality(file.writer(), c, f);
    image::ImageEncoder::write_image(encoder, pixels, size.0, size.1, image::ExtendedColorType::Rgba8)
        .map_err(|e| SimError::Runtime(format!("{}: PNG encoding failed: {e}", file.path().display())))?;
    // Frames are derived files, written by the thousand: renamed into
    // place (never a partial frame) but not synced one by one.
    file.commit_unsynced()
}

/// Waits for ffmpeg; `Err` says why the video was not made.
fn close_ffmpeg(mut child: Child, stdin: ChildStdin) -> Result<(), String> {
    drop(stdin);
    let status = child.wait().map_err(|e| format!("ffmpeg did not finish: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("ffmpeg failed ({status})"))
    }
}

/// The encoder thread's loop: frames in, buffers back out through
/// `recycle`. A PNG that cannot be written stops it (its error returned);
/// a failed video stops only the video, unless it is all there is.
pub(super) fn encode_loop(
    rx: Receiver<(u64, Vec<u8>)>,
    recycle: SyncSender<Vec<u8>>,
    job: EncodeJob,
) -> Result<Encoded, SimError> {
    let EncodeJob {
        frames_dir,
        size,
        compression,
        mut ffmpeg,
    } = job;
    let mut frames = 0;
    let mut video_failure: Option<String> = None;
    for (index, pixels) in rx {
        if let Some(dir) = &frames_dir {
            write_png(
                dir,
                &super::frames_folder::frame_name(index),
                &pixels,
                size,
                compression,
            )?;
        }
        if let Some((_, stdin)) = ffmpeg.as_mut()
            && let Err(e) = stdin.write_all(&pixels)
        {
            let (child, stdin) = ffmpeg.take().expect("checked above");
            let why = close_ffmpeg(child, stdin).err();
            video_failure = Some(why.unwrap_or_else(|| format!("ffmpeg stopped taking frames: {e}")));
            if frames_dir.is_none() {
                break;
            }
        }
        frames += 1;
        // The renderer keeps a few; a full pool drops this one.
        let _ = recycle.try_send(pixels);
    }
    if let Some((child, stdin)) = ffmpeg.take()
        && let Err(why) = close_ffmpeg(child, stdin)
    {
        video_failure = Some(why);
    }
    let video_error = video_failure.map(|why| {
        let written = match &frames_dir {
            Some(_) => format!("the {frames} PNG frames were, in frames/"),
            None => "no frames were either (--video alone writes no PNG; add --frames for them)".into(),
        };
        SimError::Runtime(format!("{why}, so race.mp4 was not written; {written}"))
    });
    Ok(Encoded { frames, video_error })
}
