//! v3, steering: the physical limit on how fast a runner turns by choice.
//!
//! A greyhound cannot turn as fast as it likes: outside bumps real dogs
//! stay at or under ~0.4 rad/s (Eager et al., Animals 2021), so the
//! voluntary turn rate is limited to `±ω_max`
//! ([`ModelSpec::steering_max_yaw_rate`]). The voluntary turn is the one
//! the runner's factors ask for as a turn this tick, [`AskedTurn`]: the
//! sight turn `ψ̇` that v2 writes there (the other factors push; they do not
//! turn the heading by choice). This factor is what the limit takes off
//! that turn, zero whenever it is within the limit:
//!
//! `Δv3 = v·(R(clamp(ψ̇, ±ω_max)·dt)·ĥ − R(ψ̇·dt)·ĥ)` (m/s), so `v2 + v3`
//! turns the velocity by exactly the limited rate.
//!
//! It reads the turn asked for, not a copy of v2's formula: with v2 left
//! out of a race (`simulation.factors_off`) nothing asks for a turn and
//! v3 is zero, so nothing turns the runner back.
//!
//! [`ModelSpec::steering_max_yaw_rate`]: crate::scenario::ModelSpec::steering_max_yaw_rate

use crate::angle::turn;
use crate::sim::components::{AskedTurn, Kinematics, RaceClock, RaceParams, Running};
use crate::sim::factor::velocity_factor;
use bevy_ecs::prelude::*;
use glam::DVec2;

velocity_factor!(
    /// v3: what the voluntary turn-rate limit takes off the asked-for turn, m/s.
    SteeringFactor,
    "steering"
);

/// What the limit of `limit` rad/s takes off a turn of `rate` rad/s over
/// `dt` s of a runner at `speed` m/s heading along the unit vector
/// `heading`, m/s.
pub fn limit_turn(rate: f64, limit: f64, speed: f64, heading: DVec2, dt: f64) -> DVec2 {
    if rate.abs() <= limit {
        DVec2::ZERO
    } else {
        speed * (turn(heading, limit.copysign(rate) * dt) - turn(heading, rate * dt))
    }
}

/// Writes [`SteeringFactor`] for every running runner, from the turn its
/// factors asked for this tick (so it runs after them, `built_in_factors!`).
pub fn steering(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    mut runners: Query<(&Kinematics, &AskedTurn, &mut SteeringFactor), With<Running>>,
) {
    let limit = params.model.steering_max_yaw_rate;
    for (k, asked, mut f) in &mut runners {
        f.0 = limit_turn(asked.0, limit, k.speed, k.direction, clock.dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limit_takes_off_what_a_turn_asks_past_it_and_nothing_within_it() {
        let (h, dt, limit) = (DVec2::X, 0.01, 0.5);
        assert_eq!(limit_turn(0.4, limit, 18.0, h, dt), DVec2::ZERO);
        assert_eq!(limit_turn(0.0, limit, 18.0, h, dt), DVec2::ZERO);
        // Asking 2 rad/s: the velocity turned by the sight turn plus this
        // is turned by 0.5 rad/s, its length kept.
        for rate in [2.0, -2.0] {
            let asked = 18.0 * turn(h, rate * dt);
            let limited = asked + limit_turn(rate, limit, 18.0, h, dt);
            assert!((limited.length() - 18.0).abs() < 1e-12);
            assert!((limited.y.atan2(limited.x) - limit.copysign(rate) * dt).abs() < 1e-12);
        }
    }
}
