//! v1, stride: the forward push of the gallop, with fatigue.
//!
//! Paper eqs. 2-4: `ΣF = m·a_s`, `v = v0 + a_s·dt`. The sustainable speed
//! `v_eq(t) = v_top − f·s·max(0, t − t_leave − t_onset)` falls at the
//! calibrated fatigue rate `f` ([`ModelSpec::fatigue_rate`]) times the
//! runner's own stamina `s` (`runners.stamina`: dogs differ in how long
//! they hold their speed). The thrust
//! stays near the stride acceleration `a_s` until the speed nears `v_eq`,
//! then falls to what holds `v_eq` against v2's paw friction `C·v` (`C`
//! from [`super::drag_constant`]):
//!
//! `T(v) = a_s − (a_s − C·v_eq)·(v/v_eq)^n`, `n` = [`ModelSpec::thrust_falloff`],
//!
//! so the speed settles on `v_eq` exactly and after top speed falls at `f`
//! (paper 4.1.2: ~0.13 m/s²). Why not the paper's first-order approach
//! (thrust `a_s·v_eq/v_top` against a drag that balances it at `v_top`): it
//! gives only ~3.7 m/s² over the first 5 s, below the paper's stated
//! minimum of 3.9 m/s² (MODEL.md says so); a thrust that stays high until
//! close to top speed reaches it. At the start the grip limit (`sim::integrate`)
//! caps what the legs can do. Like every factor this is a change of velocity:
//! the reducer starts from the current velocity.
//!
//! `Δv1 = ĥ·T(v)·dt` (m/s).
//!
//! [`ModelSpec::fatigue_rate`]: crate::scenario::ModelSpec::fatigue_rate
//! [`ModelSpec::thrust_falloff`]: crate::scenario::ModelSpec::thrust_falloff

use super::drag_constant;
use crate::sim::components::{Character, Kinematics, RaceClock, RaceParams, Running, Senses};
use crate::sim::factor::velocity_factor;
use bevy_ecs::prelude::*;

velocity_factor!(
    /// v1: the stride thrust's change of velocity, m/s.
    StrideFactor,
    "stride"
);

/// Writes [`StrideFactor`] for every running runner.
pub fn stride(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    mut runners: Query<(&Kinematics, &Character, &Senses, &mut StrideFactor), With<Running>>,
) {
    let m = &params.model;
    for (k, Character(c), senses, mut f) in &mut runners {
        let running = (clock.time - k.start_time - m.fatigue_onset).max(0.0);
        // Kept above zero: a runner worn down to nothing still has a scale.
        let v_eq = (c.top_speed - m.fatigue_rate * c.stamina * running)
            .min(senses.bend_speed.unwrap_or(f64::INFINITY))
            .max(1.0);
        let hold = drag_constant(c, m) * v_eq;
        let u = k.speed / v_eq;
        // The default exponent 3 without a powf on every runner's tick.
        let falloff = if m.thrust_falloff == 3.0 {
            u * u * u
        } else {
            u.powf(m.thrust_falloff)
        };
        // The stride drives, it does not brake: above its chosen speed (a
        // bend ahead) a runner eases off and its paw friction slows it.
        let thrust = (c.stride_acceleration - (c.stride_acceleration - hold) * falloff).max(0.0);
        f.0 = k.direction * (thrust * clock.dt);
    }
}
