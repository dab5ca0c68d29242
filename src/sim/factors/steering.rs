//! v3, steering: the physical limit on how fast a runner turns by choice.
//!
//! v2 turns the heading toward the sight direction at the lagged rate
//! `ψ̇ = (ψ_d − ψ)/τ`. A greyhound cannot turn as fast as it likes: outside
//! bumps real dogs stay at or under ~0.4 rad/s (Eager et al., Animals 2021),
//! so the voluntary turn rate is clamped to `±ω_max`
//! ([`ModelSpec::steering_max_yaw_rate`]). This factor is what the clamp
//! takes off v2's turn, zero whenever the wanted rate is within the limit:
//!
//! `Δv3 = v·(R(clamp(ψ̇, ±ω_max)·dt)·ĥ − R(ψ̇·dt)·ĥ)` (m/s), so `v2 + v3`
//! turns the velocity by exactly the limited rate.
//!
//! [`ModelSpec::steering_max_yaw_rate`]: crate::scenario::ModelSpec::steering_max_yaw_rate

use super::wanted_turn_rate;
use crate::angle::turn;
use crate::sim::components::{Kinematics, RaceClock, RaceParams, Running, Senses};
use crate::sim::factor::velocity_factor;
use bevy_ecs::prelude::*;
use glam::DVec2;

velocity_factor!(
    /// v3: what the voluntary turn-rate limit takes off the sight turn, m/s.
    SteeringFactor,
    "steering"
);

/// Writes [`SteeringFactor`] for every running runner.
pub fn steering(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    mut runners: Query<(&Kinematics, &Senses, &mut SteeringFactor), With<Running>>,
) {
    let m = &params.model;
    for (k, senses, mut f) in &mut runners {
        let rate = wanted_turn_rate(k, senses, m);
        let limit = m.steering_max_yaw_rate;
        f.0 = if rate.abs() <= limit {
            DVec2::ZERO
        } else {
            let h = k.direction;
            k.speed * (turn(h, limit.copysign(rate) * clock.dt) - turn(h, rate * clock.dt))
        };
    }
}
