//! v5, camber: the down-slope push of the track's cross-fall.
//!
//! Paper eqs. 11-14: the surface triangle under the runner gives the normal
//! `N = U × V` (found by `track::Surface`), the banking angle `θ` its tilt,
//! and the normal force per unit mass `g·cos θ + C·v`. The horizontal part
//! of the unit normal (magnitude `sin θ`) points down the slope, toward the
//! inside rail on a cambered track; the push is linear in it with the
//! calibrated gain [`ModelSpec::camber_gain`]:
//!
//! `v5 = k_cam·N_h·(g·cos θ + C·v)·dt` (m/s), `C` from [`super::drag_constant`].
//!
//! [`ModelSpec::camber_gain`]: crate::scenario::ModelSpec::camber_gain

use super::{G, drag_constant};
use crate::sim::components::{Character, Kinematics, RaceClock, RaceParams, Running, Senses};
use crate::sim::factor::velocity_factor;
use bevy_ecs::prelude::*;
use glam::DVec2;

velocity_factor!(
    /// v5: camber down-slope push, m/s.
    CamberFactor,
    "camber",
    Reflex
);

/// Writes [`CamberFactor`] for every runner.
pub fn camber(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    mut runners: Query<(&Kinematics, &Character, &Senses, &mut CamberFactor), With<Running>>,
) {
    let m = &params.model;
    let gain = m.camber_gain;
    for (k, Character(c), senses, mut f) in &mut runners {
        if senses.surface_triangle.is_none() {
            f.0 = DVec2::ZERO;
            continue;
        }
        let n = senses.surface_normal;
        // cos θ is the unit normal's vertical part.
        let normal_force = G * n.z + drag_constant(c, m) * k.speed;
        f.0 = DVec2::new(n.x, n.y) * (gain * normal_force * clock.dt);
    }
}
