//! The inside rail and the outside fence as evenly spaced points, with a grid
//! index so a runner finds the points near it without scanning all of them
//! (paper eq. 15 needs the nearest boundary points).
//!
//! Each rail is the parallel curve of the running line at its lateral offset;
//! points are spaced evenly along the rail's own arc length, at the largest
//! spacing not above the requested one that divides the rail's length.

use super::grid::UniformGrid;
use super::line::{RunningLine, TrackCoord};
use glam::DVec2;
use serde::Serialize;

/// Grid cell side for the rail index, m.
const CELL: f64 = 2.0;

/// Which boundary a point is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RailKind {
    /// The inside rail (the lure side).
    Inside,
    /// The outside fence.
    Fence,
}

impl RailKind {
    /// Name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Inside => "inside",
            Self::Fence => "fence",
        }
    }
}

/// One sampled boundary point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RailPoint {
    /// Which boundary.
    pub rail: RailKind,
    /// Running-line arc length of the point, m.
    pub s: f64,
    /// Arc length along the rail itself from `s = 0`, m.
    pub along: f64,
    /// World position, m.
    pub position: DVec2,
}

/// Both boundaries, sampled and indexed.
#[derive(Debug, Clone)]
pub struct Rails {
    points: Vec<RailPoint>,
    spacing: [f64; 2],
    index: UniformGrid,
}

impl Rails {
    /// Samples the rail (`n = 0`) and fence (`n = width`) of `line` every
    /// `spacing` m or slightly less.
    pub fn new(line: &RunningLine, width: f64, spacing: f64) -> Self {
        let mut points = Vec::new();
        let mut actual = [0.0; 2];
        for (k, (rail, n)) in [(RailKind::Inside, 0.0), (RailKind::Fence, width)]
            .into_iter()
            .enumerate()
        {
            let len = line.lap_at(n);
            let count = (len / spacing).ceil() as usize;
            actual[k] = len / count as f64;
            for i in 0..count {
                let along = i as f64 * actual[k];
                let s = line.s_at_arc_length(along, n);
                let position = line.to_world(TrackCoord { s, n });
                points.push(RailPoint {
                    rail,
                    s,
                    along,
                    position,
                });
            }
        }
        let entries: Vec<(u32, DVec2, f64)> = points
            .iter()
            .enumerate()
            .map(|(i, p)| (i as u32, p.position, 0.0))
            .collect();
        let (min, max) = points
            .iter()
            .fold((DVec2::splat(f64::MAX), DVec2::splat(f64::MIN)), |(lo, hi), p| {
                (lo.min(p.position), hi.max(p.position))
            });
        let index = UniformGrid::build(min - CELL, max + CELL, CELL, &entries);
        Self {
            points,
            spacing: actual,
            index,
        }
    }

    /// Every sampled point: the inside rail first, then the fence, each in
    /// race order from `s = 0`.
    pub fn points(&self) -> &[RailPoint] {
        &self.points
    }

    /// Smallest and largest corner of the box around every point, m.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        self.points
            .iter()
            .fold((DVec2::splat(f64::MAX), DVec2::splat(f64::MIN)), |(lo, hi), p| {
                (lo.min(p.position), hi.max(p.position))
            })
    }

    /// Actual spacing of `rail`'s points along the rail, m.
    pub fn spacing(&self, rail: RailKind) -> f64 {
        self.spacing[rail as usize]
    }

    /// Calls `f` with every rail point within `radius` (m) of `p`.
    pub fn within(&self, p: DVec2, radius: f64, mut f: impl FnMut(&RailPoint)) {
        let r2 = radius * radius;
        self.index.visit(p, radius, |i| {
            let point = &self.points[i as usize];
            if point.position.distance_squared(p) <= r2 {
                f(point);
            }
        });
    }

    /// Replaces `out` with the positions of every point within `radius`
    /// (m) of `p`, in the order [`Self::within`] visits them.
    pub fn positions_within(&self, p: DVec2, radius: f64, out: &mut Vec<DVec2>) {
        out.clear();
        self.within(p, radius, |q| out.push(q.position));
    }

    /// The nearest point of `rail` within `radius` of `p`, if any.
    pub fn nearest(&self, p: DVec2, rail: RailKind, radius: f64) -> Option<RailPoint> {
        let mut best: Option<(f64, RailPoint)> = None;
        self.within(p, radius, |q| {
            let d = q.position.distance_squared(p);
            if q.rail == rail && best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, *q));
            }
        });
        best.map(|(_, q)| q)
    }
}
