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
//! [`ModelSpec::rail_radius`]: crate::scenario::ModelSpec::rail_radius

use crate::sim::components::{Kinematics, RaceClock, RaceParams, RaceProgress, Runner, TrackEntity, TrackGeometry};
use crate::sim::factor::velocity_factor;
use bevy_ecs::prelude::*;
use glam::DVec2;

velocity_factor!(
    /// v6: push away from the rail and fence, m/s.
    RailAvoidanceFactor,
    "rail_avoidance"
);

/// Writes [`RailAvoidanceFactor`] for every runner.
pub fn rail_avoidance(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    mut runners: Query<(&Kinematics, &RaceProgress, &mut RailAvoidanceFactor), With<Runner>>,
) {
    let m = &params.model;
    let rails = track.track.rails();
    let width = track.track.width();
    for (k, progress, mut f) in &mut runners {
        // The rail and fence are the curves n = 0 and n = width, so a runner
        // farther than the radius from both has no rail point in range
        // (a small allowance covers the sampling between points).
        let clear = progress.rail_offset > m.rail_radius + 0.01 && width - progress.rail_offset > m.rail_radius + 0.01;
        if !k.started || clear {
            f.0 = DVec2::ZERO;
            continue;
        }
        let mut dir = DVec2::ZERO;
        let mut strongest = 0.0_f64;
        rails.within(k.position, m.rail_radius, |q| {
            let away = k.position - q.position;
            let d = away.length();
            if d > 1e-9 {
                let w = (1.0 - d / m.rail_radius).powi(2);
                dir += away / d * w;
                strongest = strongest.max(w);
            }
        });
        f.0 = dir.normalize_or_zero() * (m.rail_gain * strongest * clock.dt);
    }
}
