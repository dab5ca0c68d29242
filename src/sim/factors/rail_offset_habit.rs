//! v8, rail offset when lagging: a runner well behind the lure keeps off
//! the rail to see it better (paper eq. 16).
//!
//! Eq. 16: offset = `minimum offset · (distance to lure / C)` with the
//! minimum offset 0.5 m and C = 5 m ([`ModelSpec::rail_offset_min`],
//! [`ModelSpec::rail_offset_scale`]), times the runner's own habit (the
//! behaviour varies from dog to dog). The runner's wanted line is that far
//! off the rail beyond its body radius; while it is inside that line it is
//! pushed outward in proportion to the shortfall:
//!
//! `v8 = k_o·max(0, r + h·0.5·d/5 − n)·n̂_out·dt` (m/s), `n` the runner's
//! rail offset, `d` its distance to the lure.
//!
//! A middle or wide runner (its running style) also keeps out to its
//! preferred line (`Senses::preferred_line`), so it does not dive to the
//! rail: inside that line it is pushed out by its shortfall, but by no more
//! than the sight point's lateral reach this tick (`Senses::line_reach`,
//! `lane_change·L`), so one drawn inside drifts out to its line as the
//! sight point leads it, at the lane change's pace, instead of being thrown
//! across the boxes beside it at the start. A railer's wanted offset is
//! eq. 16's alone.
//!
//! [`ModelSpec::rail_offset_min`]: crate::scenario::ModelSpec::rail_offset_min
//! [`ModelSpec::rail_offset_scale`]: crate::scenario::ModelSpec::rail_offset_scale

use crate::scenario::RunningStyle;
use crate::sim::components::{Character, RaceClock, RaceParams, RaceProgress, Running, Senses};
use crate::sim::factor::velocity_factor;
use bevy_ecs::prelude::*;

velocity_factor!(
    /// v8: rail offset when lagging, m/s.
    RailOffsetHabitFactor,
    "rail_offset_habit"
);

/// The rail offset (m) a runner of `body_radius` (m) and `habit` wants at
/// distance `lure_distance` (m) from the lure.
pub fn wanted_offset(body_radius: f64, habit: f64, lure_distance: f64, min: f64, scale: f64) -> f64 {
    body_radius + habit * min * (lure_distance / scale)
}

/// Writes [`RailOffsetHabitFactor`] for every runner.
pub fn rail_offset_habit(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    mut runners: Query<(&Character, &RaceProgress, &Senses, &mut RailOffsetHabitFactor), With<Running>>,
) {
    let m = &params.model;
    for (Character(c), progress, senses, mut f) in &mut runners {
        let wanted = wanted_offset(
            c.body_radius,
            c.rail_offset_habit,
            senses.lure_distance,
            m.rail_offset_min,
            m.rail_offset_scale,
        );
        let n = progress.rail_offset;
        // A runner's style holds it on its line; it does not throw it
        // across the field from an inside box: toward a line farther out
        // than the sight point reaches, the push is that reach's worth.
        let style_short = match c.style {
            RunningStyle::Railer => 0.0,
            RunningStyle::Middle | RunningStyle::Wide => (senses.preferred_line - n).min(senses.line_reach),
        };
        let short = (wanted - n).max(style_short).max(0.0);
        f.0 = senses.outward * (m.rail_offset_gain * short * clock.dt);
    }
}
