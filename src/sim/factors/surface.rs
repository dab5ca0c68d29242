//! v7, surface and stride variation: the random part of the gallop and the
//! effect of the surface zone under the runner.
//!
//! Each stride (at [`ModelSpec::stride_frequency`], ~3.5 Hz) the runner
//! draws a relative thrust variation `ε ~ N(0, σ)` from its own random
//! stream (seeded from the scenario seed and its box number, so a race is
//! reproducible bit for bit); a zone of hardness `h` adds
//! `hardness_gain·(h − 1)`. The stride phase starts from a per-runner random
//! value so the field does not stride in step.
//!
//! `v7 = a_s·(ε + k_h·(h − 1))·ĥ·dt` (m/s).
//!
//! [`ModelSpec::stride_frequency`]: crate::scenario::ModelSpec::stride_frequency

use crate::sim::components::{Character, Kinematics, RaceClock, RaceParams, Running, Senses, StrideRng};
use crate::sim::factor::velocity_factor;
use bevy_ecs::prelude::*;
use rand_distr::{Distribution, StandardNormal};

velocity_factor!(
    /// v7: stride and surface variation, m/s.
    SurfaceFactor,
    "surface",
    Reflex
);

/// Writes [`SurfaceFactor`] for every runner, advancing its stride.
pub fn surface(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    mut runners: Query<(&Kinematics, &Character, &Senses, &mut StrideRng, &mut SurfaceFactor), With<Running>>,
) {
    let m = &params.model;
    for (k, Character(c), senses, mut stride, mut f) in &mut runners {
        stride.phase += m.stride_frequency * clock.dt;
        if stride.phase >= 1.0 {
            stride.phase -= 1.0;
            let z: f64 = StandardNormal.sample(&mut stride.rng);
            stride.current = m.stride_variation * z;
        }
        let relative = stride.current + m.hardness_gain * (senses.hardness - 1.0);
        f.0 = k.direction * (c.stride_acceleration * relative * clock.dt);
    }
}
