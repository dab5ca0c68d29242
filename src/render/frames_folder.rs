//! Where a render's frames and video go, so that a render replaces only what
//! it writes this time and a stopped render leaves the old replay whole.
//!
//! The PNG frames are written into a hidden staging folder
//! (`.frames.new/`) and the video under `.race.mp4.tmp`; only when the
//! render is complete are the old frames (those the program wrote, by the
//! manifest of `frames/`) removed and the new ones moved into `frames/`,
//! and the video renamed over the old one. A render of frames alone leaves
//! `race.mp4` as it is, and a video alone leaves `frames/` as it is. A file
//! the program did not write, standing where a frame or the video would
//! go, is refused before anything is drawn (exit 2).

use crate::error::{InputError, SimError};
use crate::output::{OutputDir, ScratchDir};
use std::path::Path;

/// The frames folder's name in a race folder.
pub(super) const FRAMES_DIR: &str = "frames";
/// The video's name in a race folder.
pub(super) const VIDEO_FILE: &str = "race.mp4";
/// The hidden folder the frames are drawn into before they are put in place.
const STAGING_DIR: &str = ".frames.new";

/// The name of frame `index`.
pub(super) fn frame_name(index: u64) -> String {
    format!("frame_{index:06}.png")
}

/// Checks, before anything is drawn, that the render can put its outputs
/// in place, and returns the staging folder for the PNGs (when `pngs`).
pub(super) fn prepare_outputs(out: &OutputDir, pngs: bool, video: bool) -> Result<Option<ScratchDir>, SimError> {
    let frames = out.path().join(FRAMES_DIR);
    if pngs {
        // A frames/ that is a link is refused, never followed.
        crate::output::inside(out.path(), &[FRAMES_DIR])?;
    }
    if pngs && frames.exists() && !frames.is_dir() {
        let label = frames.display().to_string();
        return Err(InputError::file(label, "exists and is not a folder: cannot write the frames there").into());
    }
    if video {
        out.check_replaceable(VIDEO_FILE)?;
        // A killed render's temporary video (its ffmpeg may finish it
        // after its parent died) is this command's to clear.
        out.remove_stale_temporaries()?;
    }
    if !pngs {
        return Ok(None);
    }
    if frames.is_dir() {
        // A frame name the program did not write would block the move.
        let folder = out.subdir(FRAMES_DIR)?;
        for entry in std::fs::read_dir(&frames).map_err(|e| SimError::io(&frames, e))? {
            let name = entry.map_err(|e| SimError::io(&frames, e))?.file_name();
            let name = name.to_string_lossy();
            if is_frame_name(&name) && !folder.is_own_file(&name) && !legacy_frame(&folder, &name) {
                folder.check_replaceable(&name)?;
            }
        }
    }
    ScratchDir::create(&out.path().join(STAGING_DIR)).map(Some)
}

fn is_frame_name(name: &str) -> bool {
    name.strip_prefix("frame_")
        .and_then(|n| n.strip_suffix(".png"))
        .is_some_and(|digits| digits.len() >= 6 && digits.bytes().all(|b| b.is_ascii_digit()))
}

/// In a frames folder written before manifests, a file under a frame
/// name is taken for an earlier render's frame.
fn legacy_frame(folder: &OutputDir, name: &str) -> bool {
    folder.is_legacy() && is_frame_name(name)
}

/// Puts the `count` staged frames in place: the old frames the program
/// wrote removed (in a legacy folder, every file under a frame name), the
/// new ones moved in and recorded.
pub(super) fn place_frames(out: &OutputDir, staging: &ScratchDir, count: u64) -> Result<(), SimError> {
    let folder = out.subdir(FRAMES_DIR)?;
    folder.remove_own(&|_| true, "")?;
    if folder.is_legacy() {
        let path = folder.path();
        for entry in std::fs::read_dir(path).map_err(|e| SimError::io(path, e))? {
            let entry = entry.map_err(|e| SimError::io(path, e))?;
            if is_frame_name(&entry.file_name().to_string_lossy()) && entry.file_type().is_ok_and(|t| t.is_file()) {
                std::fs::remove_file(entry.path()).map_err(|e| SimError::io(&entry.path(), e))?;
            }
        }
    }
    for index in 0..count {
        let name = frame_name(index);
        let from = staging.out().path().join(&name);
        folder.place(&name, &from, staging.out().written(&name))?;
    }
    Ok(())
}

/// Renames the finished video `tmp` over `race.mp4` and records it.
pub(super) fn place_video(out: &OutputDir, tmp: &Path) -> Result<(), SimError> {
    out.place(VIDEO_FILE, tmp, None)
}
