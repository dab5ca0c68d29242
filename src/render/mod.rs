//! Headless replay rendering: top-down frames of a race drawn with an
//! offscreen `wgpu` render pass (WGSL in `shaders/`), read back and written
//! as a PNG sequence, an H.264 MP4 through `ffmpeg`, or both.
//!
//! The renderer only ever sees a [`FrameState`]: an immutable picture
//! extracted from the simulation's per-tick snapshot (by [`FrameRecorder`])
//! or read from a race folder's files ([`replay_folder`]), so rendering
//! cannot change a race's results.

mod atlas_layout;
mod backdrop;
mod camera;
mod encode;
mod frame_state;
mod frames;
mod frames_folder;
mod golden;
mod gpu;
mod labels;
mod marks;
mod mesh;
mod overlay;
mod pipeline;
mod pose;
mod renderer;
mod replay_files;
mod scene;
mod standings;
mod text;
mod view;

pub use atlas_layout::ATLAS_SIDE;
pub use backdrop::{Backdrop, PICTURE_MAX_SIDE};
pub use camera::{Camera, CameraKind, FOLLOW_WIDTH, PACK_MARGIN, PACK_MAX_WIDTH, PACK_MIN_WIDTH};
pub use encode::{FFMPEG_PACKAGE, PngCompression, X264_PRESET, have_ffmpeg};
pub use frame_state::{FrameState, Rugs};
pub use frames::{RenderOptions, Replay};
pub use golden::{GOLDEN_SIZE, golden_frame};
pub use gpu::{ADAPTER_PACKAGES, Gpu, gpu};
pub use marks::{EventMark, MARK_SECONDS, event_colour};
pub use mesh::{Mesh, Vertex};
pub use overlay::clock_pen;
pub use pose::RunnerPose;
pub use renderer::{FrameRenderer, padded_row_bytes, unpad_rows};
pub use replay_files::{replay_folder, replay_folder_until};
pub use scene::{Scene, frame_mesh, track_mesh};
pub use standings::{Board, BoardRow, RowStatus, Split, Standings};
pub use text::{Atlas, GlyphBox, TextSize};
pub use view::View;

use crate::error::SimError;
use crate::sim::{Recorder, TickSnapshot};

/// A recorder that renders the race while it is simulated.
pub struct FrameRecorder {
    replay: Replay,
    frames: u64,
}

impl FrameRecorder {
    /// Wraps a prepared [`Replay`].
    pub fn new(replay: Replay) -> Self {
        Self { replay, frames: 0 }
    }

    /// Frames written (after the race).
    pub fn frames(&self) -> u64 {
        self.frames
    }
}

/// The renderer's picture of a snapshot.
pub fn poses_of(snapshot: &TickSnapshot) -> Vec<RunnerPose> {
    snapshot
        .runners
        .iter()
        .map(|r| RunnerPose {
            box_number: r.box_number,
            position: r.position,
            heading: r.heading,
            speed: r.speed,
            distance: r.distance,
        })
        .collect()
}

impl Recorder for FrameRecorder {
    fn begin(&mut self, _factor_names: &[&'static str]) -> Result<(), SimError> {
        Ok(())
    }

    fn record(&mut self, s: &TickSnapshot) -> Result<(), SimError> {
        self.replay.push_tick(s.time, poses_of(s), s.lure.position, &s.events)
    }

    fn finish(&mut self) -> Result<(), SimError> {
        self.frames = self.replay.finish()?;
        Ok(())
    }
}
