//! v2, lure line of sight: the pull toward where the runner sees the lure,
//! with the centrifugal and paw-friction terms (paper eqs. 5-7).
//!
//! - Sight: the runner would turn its velocity onto the sight direction `d̂`
//!   at once: `v·(d̂ − ĥ)`. The sight point is found by the sense set along
//!   the lure path, not on the straight line to the lure, which crosses the
//!   infield on a bend (see `sim::sense`). v3 (steering) turns this ideal
//!   snap into a lagged, rate-limited turn.
//! - Centrifugal (eq. 6): `m·v²/R` with `R = v/|ω|` the runner's own path
//!   radius; per unit mass `v·|ω|`, outward, scaled by
//!   [`ModelSpec::centrifugal_gain`].
//! - Paw friction (eq. 7): `m·g·sin θ + C·v`; per unit mass the drag
//!   `C·v` (C from [`super::drag_constant`], times the zone's friction
//!   multiplier) plus [`ModelSpec::bank_friction_gain`]`·g·sin θ`, against
//!   the heading.
//!
//! `v2 = v·(d̂ − ĥ) − k_c·v·|ω|·dt·n̂_turn − (μ·C·v + k_b·g·sin θ)·dt·ĥ` (m/s).
//!
//! [`ModelSpec::centrifugal_gain`]: crate::scenario::ModelSpec::centrifugal_gain
//! [`ModelSpec::bank_friction_gain`]: crate::scenario::ModelSpec::bank_friction_gain

use super::{G, drag_constant};
use crate::sim::components::{Character, Kinematics, RaceParams, Runner, Senses};
use crate::sim::factor::velocity_factor;
use bevy_ecs::prelude::*;
use glam::DVec2;

velocity_factor!(
    /// v2: lure sight, centrifugal and friction terms, m/s.
    LureSightFactor,
    "lure_sight"
);

/// Writes [`LureSightFactor`] for every runner.
pub fn lure_sight(
    params: Res<RaceParams>,
    mut runners: Query<(&Kinematics, &Character, &Senses, &mut LureSightFactor), With<Runner>>,
) {
    let m = &params.model;
    let dt = params.dt;
    for (k, Character(c), senses, mut f) in &mut runners {
        if !k.started {
            f.0 = DVec2::ZERO;
            continue;
        }
        let h = k.direction;
        let sight = k.speed * (senses.sight_direction - h);
        // The turn centre is on the left for ω > 0: outward is to the right.
        let outward = -k.yaw_rate.signum() * h.perp();
        let centrifugal = outward * (m.centrifugal_gain * k.speed * k.yaw_rate.abs() * dt);
        // sin θ is the length of the unit normal's horizontal part.
        let sin_bank = senses.surface_normal.truncate().length();
        let drag = senses.friction * drag_constant(c) * k.speed + m.bank_friction_gain * G * sin_bank;
        f.0 = sight + centrifugal - h * (drag * dt);
    }
}
