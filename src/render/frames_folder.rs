//! The frames folder of a render made empty before the render writes into
//! it: the frames (and temporary frames) and the video of an earlier
//! render removed, so a folder never mixes two renders (`--fps 5` then
//! `--fps 1` once left 161 frames beside the new 33).

use crate::error::{InputError, SimError};
use std::path::Path;

/// Makes `frames` an empty folder of frames: the frames and `video` of an
/// earlier render removed, so a folder never mixes two renders. A `frames`
/// that is not a folder is refused (exit 2); only the files greyhound-sim
/// writes there are removed. Without `pngs` (a video alone) no folder is
/// created, and one left empty is removed.
pub(super) fn clear_frames(frames: &Path, video: &Path, pngs: bool) -> Result<(), SimError> {
    let label = frames.display().to_string();
    if frames.exists() && !frames.is_dir() {
        return Err(InputError::file(label, "exists and is not a folder: cannot write the frames there").into());
    }
    if video.is_dir() {
        return Err(InputError::file(video.display().to_string(), "is a folder: cannot write the video there").into());
    }
    if pngs {
        std::fs::create_dir_all(frames)
            .map_err(|e| InputError::file(&label, format!("cannot create the frames folder: {e}")))?;
    } else if !frames.exists() {
        return remove_video(video);
    }
    let ours = |name: &str| {
        let name = name
            .strip_prefix('.')
            .map_or(name, |n| n.strip_suffix(".tmp").unwrap_or(n));
        name.starts_with("frame_") && name.ends_with(".png")
    };
    for entry in std::fs::read_dir(frames).map_err(|e| SimError::io(frames, e))? {
        let path = entry.map_err(|e| SimError::io(frames, e))?.path();
        if path.is_file() && path.file_name().is_some_and(|n| ours(&n.to_string_lossy())) {
            std::fs::remove_file(&path).map_err(|e| SimError::io(&path, e))?;
        }
    }
    if !pngs {
        // Only if empty: a folder holding other files stays.
        let _ = std::fs::remove_dir(frames);
    }
    remove_video(video)
}

fn remove_video(video: &Path) -> Result<(), SimError> {
    match std::fs::remove_file(video) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(SimError::io(video, e)),
        _ => Ok(()),
    }
}
