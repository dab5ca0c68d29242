//! v3, steering: the lag and the turn-rate limit between seeing the lure and
//! running toward it.
//!
//! Paper 2.3: a greyhound's heading does not step onto the lure-following
//! path but closes on it in many small moves, and it has a physical turning
//! limit. v2 asks for the full turn onto the sight direction `d̂`; v3 takes
//! back what the runner cannot do this tick. The heading turns at
//! `ψ̇ = clamp((ψ_d − ψ)/τ, ±ω_max)` with `τ` the steering lag and `ω_max`
//! the voluntary turn-rate limit (~0.4 rad/s in real dogs outside bumps,
//! Eager et al. 2021):
//!
//! `v3 = v·(R(ψ̇·dt)·ĥ − d̂)` (m/s), so `v2 + v3` rotates the velocity by
//! exactly `ψ̇·dt`.

use crate::angle::turn;
use crate::sim::components::{Kinematics, RaceParams, Runner, Senses};
use crate::sim::factor::velocity_factor;
use bevy_ecs::prelude::*;
use glam::DVec2;

velocity_factor!(
    /// v3: steering lag and turn-rate limit, m/s.
    SteeringFactor,
    "steering"
);

/// Writes [`SteeringFactor`] for every runner.
pub fn steering(
    params: Res<RaceParams>,
    mut runners: Query<(&Kinematics, &Senses, &mut SteeringFactor), With<Runner>>,
) {
    let m = &params.model;
    for (k, senses, mut f) in &mut runners {
        if !k.started {
            f.0 = DVec2::ZERO;
            continue;
        }
        let rate = ((senses.sight_heading - k.heading) / m.steering_lag)
            .clamp(-m.steering_max_yaw_rate, m.steering_max_yaw_rate);
        let turned = turn(k.direction, rate * params.dt);
        f.0 = k.speed * (turned - senses.sight_direction);
    }
}
