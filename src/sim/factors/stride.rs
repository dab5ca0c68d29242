//! v1, stride: the forward push of the gallop, with fatigue.
//!
//! Paper eqs. 2-4: `ΣF = m·a_s`, `v = v0 + a_s·dt`. The stride thrust is
//! `a_s·v_eq(t)/v_top` along the heading, where the sustainable speed
//! `v_eq(t) = v_top − f·max(0, t − t_leave − t_onset)` falls at the
//! calibrated fatigue rate `f` ([`ModelSpec::fatigue_rate`]). Against the v2
//! drag `C·v` (with `C = a_s/v_top`, see [`super::drag_constant`]) the
//! speed settles on `v_eq`, so after top speed it falls at `f` (paper 4.1.2:
//! ~0.13 m/s²). Like every factor it is a change of velocity: the reducer
//! starts from the current velocity.
//!
//! `Δv1 = ĥ·a_s·(v_eq/v_top)·dt` (m/s).
//!
//! [`ModelSpec::fatigue_rate`]: crate::scenario::ModelSpec::fatigue_rate

use crate::sim::components::{Character, Kinematics, RaceClock, RaceParams, Running};
use crate::sim::factor::velocity_factor;
use bevy_ecs::prelude::*;

velocity_factor!(
    /// v1: the stride thrust's change of velocity, m/s.
    StrideFactor,
    "stride"
);

/// Writes [`StrideFactor`] for every runner.
pub fn stride(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    mut runners: Query<(&Kinematics, &Character, &mut StrideFactor), With<Running>>,
) {
    let m = &params.model;
    for (k, Character(c), mut f) in &mut runners {
        let running = (clock.time - k.start_time - m.fatigue_onset).max(0.0);
        let v_eq = (c.top_speed - m.fatigue_rate * running).max(0.0);
        let thrust = c.stride_acceleration * v_eq / c.top_speed;
        f.0 = k.direction * (thrust * clock.dt);
    }
}
