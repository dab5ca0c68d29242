//! What a frame is drawn from: the race at one instant ([`FrameState`],
//! extracted from the simulation or a race folder) and the rugs' colours
//! ([`Rugs`]), shared by the scene and the broadcast panels.

use super::marks::EventMark;
use super::mesh::{Rgba, rgb};
use super::pose::RunnerPose;
use super::standings::Board;
use crate::scenario::{RenderSpec, RugPattern, parse_colour};
use glam::DVec2;

/// An immutable picture of the race at one instant: everything the
/// renderer reads. Extracted from the simulation (or a race folder), so
/// rendering cannot change the race.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FrameState {
    /// Race time, s.
    pub time: f64,
    /// Runners in box order.
    pub runners: Vec<RunnerPose>,
    /// Lure position, m.
    pub lure: DVec2,
    /// Recent positions of each runner, oldest first (box order), m.
    pub trails: Vec<Vec<DVec2>>,
    /// Whether each runner has fallen, box order (drawn greyed from its
    /// fall on; missing entries: not fallen).
    pub fallen: Vec<bool>,
    /// Congestion events to mark (every kind), oldest first.
    pub marks: Vec<EventMark>,
    /// The running order, splits and distance to go.
    pub board: Board,
}

/// Rug colours by box, parsed once.
#[derive(Debug, Clone)]
pub struct Rugs {
    rugs: Vec<(Rgba, Rgba, RugPattern, Rgba)>,
    /// Trail length, s.
    pub trail_seconds: f64,
}

impl Rugs {
    /// From a validated `[render]` section.
    pub fn new(spec: &RenderSpec) -> Self {
        let c = |s: &str| rgb(parse_colour(s).unwrap_or([255, 0, 255]), 1.0);
        Self {
            rugs: spec
                .rugs
                .iter()
                .map(|r| (c(&r.colour), c(&r.second), r.pattern, c(&r.number)))
                .collect(),
            trail_seconds: spec.trail_seconds,
        }
    }

    /// Rug colour, second colour, pattern and number colour of a box.
    pub fn of(&self, box_number: usize) -> (Rgba, Rgba, RugPattern, Rgba) {
        self.rugs[(box_number.max(1) - 1) % self.rugs.len()]
    }
}
