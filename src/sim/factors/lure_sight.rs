//! v2, lure line of sight: the turn toward where the runner sees the lure,
//! with the centrifugal and paw-friction terms (paper eqs. 5-7).
//!
//! - Sight: the heading closes on the sight direction `ψ_d` with the
//!   first-order steering lag `τ` (a greyhound does not snap onto its
//!   line but closes on it in many small moves, paper 2.3): the wanted turn
//!   rate is `ψ̇ = (ψ_d − ψ)/τ`, and the velocity turned by `ψ̇·dt` changes by
//!   `v·(R(ψ̇·dt)·ĥ − ĥ)`. The sight point is found by the sense set along
//!   the lure path, not on the straight line to the lure, which crosses the
//!   infield on a bend (see `sim::sense`). The rate is written as the
//!   turn the runner asks for ([`AskedTurn`]); v3 (steering) takes
//!   off what the voluntary turn-rate limit does not allow.
//! - Centrifugal (eq. 6): `m·v²/R` with `R = v/|ω|` the runner's own path
//!   radius; per unit mass `v·|ω|`, outward, scaled by
//!   [`ModelSpec::centrifugal_gain`].
//! - Paw friction (eq. 7): `m·g·sin θ + C·v`; per unit mass the drag
//!   `C·v` (C from [`super::drag_constant`], times the zone's friction
//!   multiplier) plus [`ModelSpec::bank_friction_gain`]`·g·sin θ`, against
//!   the heading.
//!
//! `Δv2 = v·(R(ψ̇·dt)·ĥ − ĥ) − k_c·v·|ω|·dt·n̂_turn − (μ·C·v + k_b·g·sin θ)·dt·ĥ` (m/s).
//!
//! [`ModelSpec::centrifugal_gain`]: crate::scenario::ModelSpec::centrifugal_gain
//! [`ModelSpec::bank_friction_gain`]: crate::scenario::ModelSpec::bank_friction_gain

use super::{G, drag_constant, wanted_turn_rate};
use crate::angle::turn;
use crate::sim::components::{AskedTurn, Character, Kinematics, RaceClock, RaceParams, Running, Senses};
use crate::sim::factor::velocity_factor;
use bevy_ecs::prelude::*;

velocity_factor!(
    /// v2: turn toward the sight line, centrifugal and friction terms, m/s.
    LureSightFactor,
    "lure_sight"
);

/// Writes [`LureSightFactor`] for every running runner.
pub fn lure_sight(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    mut runners: Query<(&Kinematics, &Character, &Senses, &mut LureSightFactor, &mut AskedTurn), With<Running>>,
) {
    let m = &params.model;
    let dt = clock.dt;
    for (k, Character(c), senses, mut f, mut asked) in &mut runners {
        let h = k.direction;
        let rate = wanted_turn_rate(k, senses, m);
        asked.0 = rate;
        let sight = k.speed * (turn(h, rate * dt) - h);
        // The turn centre is on the left for ω > 0: outward is to the right.
        let outward = -k.yaw_rate.signum() * h.perp();
        let centrifugal = outward * (m.centrifugal_gain * k.speed * k.yaw_rate.abs() * dt);
        // sin θ is the length of the unit normal's horizontal part.
        let sin_bank = senses.surface_normal.truncate().length();
        let drag = senses.friction * drag_constant(c, m) * k.speed + m.bank_friction_gain * G * sin_bank;
        f.0 = sight + centrifugal - h * (drag * dt);
    }
}
