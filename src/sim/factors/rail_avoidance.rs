//! v6, rail avoidance: the push away from the inside rail and the outside
//! fence (paper eq. 15).
//!
//! The rails are sampled as evenly spaced points with a grid index
//! (`track::Rails`); the points within [`ModelSpec::rail_radius`] of the
//! runner are found without scanning the rest. Eq. 15's vector from the
//! runner to each point `q` is turned around and weighted by the squared
//! closeness `w = (1 − |p − q|/R)²`; the push points along the weighted mean
//! direction with magnitude `rail_gain·max w` (m/s²), so it does not depend
//! on the sampling density:
//!
//! `v6 = rail_gain · max(w) · unit(Σ w·(p − q)/|p − q|) · dt` (m/s).
//!
//! A runner also sees the rail and the fence coming, as it sees the others
//! (`sim::factors::avoidance`): moving across the track toward one at
//! `u` m/s (the part of its velocity along the track's normal) with `g` m
//! left between its body (and the avoidance margin) and it, it needs
//! `u²/(2g)` m/s² to stop closing before it gets there, and v6 adds that,
//! up to its grip `μ·g` (`ModelSpec::grip`):
//!
//! `v6 += −û·min(u²/(2·max(g, G_MIN)), μ·g)·dt`, `û` the unit normal toward
//! the boundary.
//!
//! So a runner drifting out across a bend at 3 m/s with its lean not yet
//! built (the gait's jerk limit) is turned off the fence by its legs before
//! it runs into it, as a real one is: stewards name every runner that meets
//! the fence. A runner alongside a rail (`u` ≈ 0) feels nothing of it.
//!
//! A runner next to the rail looks up its points every tick, so each keeps
//! a [`RailNeighbourhood`]: the points within `R + CACHE_MARGIN` of where it
//! was looked up, reused until the runner has moved more than the margin
//! (every ~5 ticks at full speed). Every point within `R` of the runner is
//! in it then (triangle inequality) and in the grid's visiting order, so the
//! result is exactly that of a fresh lookup.
//!
//! [`ModelSpec::rail_radius`]: crate::scenario::ModelSpec::rail_radius

use super::G;
use crate::sim::components::{
    Character, Kinematics, RaceClock, RaceParams, RaceProgress, Running, TrackEntity, TrackGeometry,
};
use crate::sim::factor::velocity_factor;
use crate::sim::tolerance::RAIL_DISTANCE2_MIN;
use bevy_ecs::prelude::*;
use bevy_ecs::query::QueryData;
use glam::DVec2;

velocity_factor!(
    /// v6: push away from the rail and fence, m/s.
    RailAvoidanceFactor,
    "rail_avoidance",
    Reflex
);

/// How far a runner may move before its [`RailNeighbourhood`] is looked
/// up again, m.
pub const CACHE_MARGIN: f64 = 1.0;

/// The rail points near a runner, cached by [`rail_avoidance`].
#[derive(Component, Debug, Clone, Default)]
pub struct RailNeighbourhood {
    /// Where the points were looked up, m (`None`: not yet).
    centre: Option<DVec2>,
    /// Positions of the points within `R + CACHE_MARGIN` of the centre, m.
    points: Vec<DVec2>,
}

/// A runner as v6 reads it, its cached rail points and its factor.
#[derive(QueryData)]
#[query_data(mutable)]
pub struct RailAvoidingRunner {
    character: &'static Character,
    kinematics: &'static Kinematics,
    race_progress: &'static RaceProgress,
    neighbourhood: &'static mut RailNeighbourhood,
    factor: &'static mut RailAvoidanceFactor,
}

/// Writes [`RailAvoidanceFactor`] for every runner.
pub fn rail_avoidance(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    mut runners: Query<RailAvoidingRunner, With<Running>>,
) {
    let m = &params.model;
    let rails = track.track.rails();
    let width = track.track.width();
    let r2 = m.rail_radius * m.rail_radius;
    for RailAvoidingRunnerItem {
        character: Character(c),
        kinematics: k,
        race_progress: progress,
        neighbourhood: mut near,
        factor: mut f,
    } in &mut runners
    {
        // The rail and fence are the curves n = 0 and n = width, so a runner
        // farther than the radius from both has no rail point in range
        // (a small allowance covers the sampling between points).
        let clear = progress.rail_offset > m.rail_radius + 0.01 && width - progress.rail_offset > m.rail_radius + 0.01;
        let stop = boundary_stop(k.velocity, progress, c.body_radius, width, m) * clock.dt;
        if clear {
            f.0 = stop;
            continue;
        }
        let near = &mut *near;
        if near
            .centre
            .is_none_or(|c| c.distance_squared(k.position) > CACHE_MARGIN * CACHE_MARGIN)
        {
            rails.positions_within(k.position, m.rail_radius + CACHE_MARGIN, &mut near.points);
            near.centre = Some(k.position);
        }
        let mut dir = DVec2::ZERO;
        let mut strongest = 0.0_f64;
        for &q in &near.points {
            let away = k.position - q;
            let d2 = away.length_squared();
            if d2 <= r2 && d2 > RAIL_DISTANCE2_MIN {
                let d = d2.sqrt();
                let w = (1.0 - d / m.rail_radius).powi(2);
                dir += away / d * w;
                strongest = strongest.max(w);
            }
        }
        f.0 = dir.normalize_or_zero() * (m.rail_gain * strongest * clock.dt) + stop;
    }
}

/// The least gap (m) [`boundary_stop`] divides by: a runner already at the
/// margin stops its approach at its grip.
pub const STOP_GAP_MIN: f64 = 0.05;

/// The acceleration (m/s², a vector) that stops a runner's approach across
/// the track toward the rail or the fence before its body and the
/// avoidance margin reach it (module docs): `u²/(2g)` against the approach,
/// at most the grip's `μ·g`; zero when it moves along the track or away.
pub fn boundary_stop(
    velocity: DVec2,
    progress: &RaceProgress,
    body_radius: f64,
    width: f64,
    m: &crate::scenario::ModelSpec,
) -> DVec2 {
    let outward = -progress.track_direction.perp();
    let u = velocity.dot(outward);
    let gap = if u > 0.0 {
        width - progress.rail_offset - body_radius
    } else {
        progress.rail_offset - body_radius
    } - m.avoidance_margin;
    let a = (u * u / (2.0 * gap.max(STOP_GAP_MIN))).min(m.grip * G);
    -outward * (u.signum() * a)
}
