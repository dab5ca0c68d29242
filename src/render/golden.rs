//! A fixed race state for the golden-image test: the default track, eight
//! runners at fixed places on the first bend with trails (box 6 fallen),
//! the lure, one mark of each congestion kind with its label, the board
//! with a split and the heads-up line, seen by the overview camera. Used by `tests/render.rs` and
//! regenerated only by `cargo xtask golden`.

use super::camera::{Camera, CameraKind};
use super::frame_state::FrameState;
use super::marks::EventMark;
use super::mesh::Mesh;
use super::pose::RunnerPose;
use super::renderer::FrameRenderer;
use super::scene::{Scene, frame_mesh, track_mesh};
use super::standings::{Split, Standings};
use crate::error::SimError;
use crate::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, parse_str};
use crate::sim::components::EventKind;
use crate::track::{RaceLayout, Track, TrackCoord};
use glam::DVec2;

/// Size of the golden frame, px (width not a multiple of 64 on purpose).
pub const GOLDEN_SIZE: (u32, u32) = (648, 366);

/// The golden frame's eight runners in a staggered field 100 m into the
/// race, and their trails.
fn golden_field(track: &Track) -> (Vec<RunnerPose>, Vec<Vec<DVec2>>) {
    let line = track.line();
    let runners: Vec<RunnerPose> = (1..=8)
        .map(|b| {
            let s = 120.0 - 2.5 * b as f64;
            let c = TrackCoord {
                s,
                n: 0.8 + 0.7 * (b % 4) as f64,
            };
            RunnerPose {
                box_number: b,
                position: line.to_world(c),
                heading: line.pose(s).heading,
                speed: 18.0,
                distance: 100.0 - 2.5 * b as f64,
            }
        })
        .collect();
    let trails = runners
        .iter()
        .map(|r| {
            (0..10)
                .map(|i| r.position - DVec2::from_angle(r.heading) * (i as f64 * 1.8))
                .rev()
                .collect()
        })
        .collect();
    (runners, trails)
}

/// Renders the golden frame: tight RGBA8 rows, top first.
pub fn golden_frame() -> Result<Vec<u8>, SimError> {
    let scenario = parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME)?;
    let track = Track::new(&scenario.track);
    let layout = RaceLayout::new(&track, scenario.race.distance, &scenario.boxes, &scenario.lure);
    let line = track.line();
    let (runners, trails) = golden_field(&track);
    let mut state = FrameState {
        time: 6.5,
        lure: line.to_world(TrackCoord { s: 132.0, n: -0.3 }),
        fallen: (1..=8).map(|b| b == 6).collect(),
        // Each kind at its runner, of different ages (the newest, the
        // check, is named in the heads-up text).
        marks: [
            (EventKind::Bump, 2, 0.2),
            (EventKind::Check, 3, 0.1),
            (EventKind::Crowd, 7, 0.6),
            (EventKind::Fall, 5, 0.9),
        ]
        .into_iter()
        .map(|(kind, i, age)| EventMark {
            kind,
            position: runners[i].position,
            age,
            boxes: (i + 1, (kind == EventKind::Bump).then_some(i + 2)),
        })
        .collect(),
        board: Default::default(),
        runners,
        trails,
    };
    // The board as it stands, with the first split (box 1, the leader).
    let mut standings = Standings::new(&track, &layout, scenario.model.body_length);
    let mut board = standings.update(state.time, &state.runners, &state.fallen).clone();
    board.splits.push(Split {
        name: "First bend",
        time: 5.41,
        box_number: 1,
    });
    state.board = board;
    let (lo, hi) = track.rails().bounds();
    let mut camera = Camera::new(CameraKind::Overview, GOLDEN_SIZE, (lo, hi));
    let view = camera.view(&[], 0.02);
    let scene = Scene::new(&track, layout, &scenario.render, GOLDEN_SIZE.1, CameraKind::Overview);
    let mut renderer = FrameRenderer::new(
        GOLDEN_SIZE.0,
        GOLDEN_SIZE.1,
        &track_mesh(&track, &scene.layout),
        &camera.backdrop(),
        &scene.atlas,
    )?;
    let mut mesh = Mesh::default();
    frame_mesh(&mut mesh, &state, &scene, &view);
    renderer.submit(&view, &mesh)?;
    renderer
        .flush()?
        .ok_or_else(|| SimError::Runtime("the golden frame was not read back".into()))
}
