//! The runner velocity factors v1-v8 of the paper (section 2.3), one file
//! and one system each, listed once in `built_in_factors!`'s invocation
//! below: that list drives their registration, their sum, the recorded
//! columns and the inspector. Every system writes only its own factor
//! component, the change of velocity it makes this tick; the reducer sums
//! them onto the current velocity (paper eq. 1). Factor systems run only for
//! [`Running`] runners, so a runner in its box keeps zero contributions.
//!
//! Conventions: `ĥ` is the unit heading, `v` the speed (m/s), `dt` the time
//! step (s); a contribution is a change of velocity (m/s), so an
//! acceleration `a` appears as `a·dt`.

mod avoidance;
mod camber;
mod lure_sight;
mod rail_avoidance;
mod rail_offset_habit;
mod steering;
mod stride;
mod surface;

pub use avoidance::{AvoidanceFactor, avoidance};
pub use camber::{CamberFactor, camber};
pub use lure_sight::{LureSightFactor, lure_sight};
pub use rail_avoidance::{RailAvoidanceFactor, RailNeighbourhood, rail_avoidance};
pub use rail_offset_habit::{RailOffsetHabitFactor, rail_offset_habit};
pub use steering::{SteeringFactor, steering};
pub use stride::{StrideFactor, stride};
pub use surface::{SurfaceFactor, surface};

use super::components::{Kinematics, ReflexSum, Running, Senses, VelocitySum};
use super::factor::{FactorKind, RegisterFactor, VelocityFactor};
use crate::error::SimError;
use crate::scenario::{ModelSpec, RunnerCharacter};
use bevy_ecs::prelude::*;

/// Declares the built-in factors once, in summation order: generates
/// [`register_built_ins`] and [`sum_built_ins`] from the list. A factor
/// that reads others' components this tick names them after `after`, and
/// its system runs after theirs. Bevy's tuples of query data take up to 15
/// factors.
macro_rules! built_in_factors {
    (
        $($ty:ident => $system:ident $(after [$($before:ident),+])?),+ $(,)?;
        reflexes in order [$first_reflex:ident $(, $reflex:ident)*]
    ) => {
        /// Registers the built-in factors with `race`, in summation order;
        /// a factor named in `off` (`simulation.factors_off`) gets its
        /// component and column but not its system, so it stays zero.
        pub(crate) fn register_built_ins(race: &mut impl RegisterFactor, off: &[String]) -> Result<(), SimError> {
            $(
                if off.iter().any(|name| name == <$ty as VelocityFactor>::NAME) {
                    race.register_idle_factor::<$ty>()?;
                } else {
                    race.register_factor::<$ty, _>($system $($(.after($before))+)?)?;
                }
            )+
            Ok(())
        }

        /// The built-in factors' names, in summation order.
        pub const BUILT_IN_NAMES: &[&str] = &[$(<$ty as VelocityFactor>::NAME),+];

        /// Sets each running runner's [`VelocitySum`] to its velocity plus
        /// every built-in factor, in list order: one system instead of one
        /// [`accumulate`](crate::sim::factor::accumulate) per factor (a system
        /// costs ~70 ns per tick to dispatch), the same sum in the same order.
        ///
        /// Sets its [`ReflexSum`] to the built-in reflexes' sum, in the order
        /// `reflexes in order` names them (the order the integrator has
        /// always added them in, so results stay bit for bit; a test holds
        /// that list to the factors declared `Reflex`).
        pub fn sum_built_ins(
            mut runners: Query<(&Kinematics, &mut VelocitySum, &mut ReflexSum, ($(&$ty,)+)), With<Running>>,
        ) {
            for (k, mut sum, mut reflex, ($($system,)+)) in &mut runners {
                sum.0 = k.velocity $(+ $system.velocity())+;
                reflex.0 = $first_reflex.velocity() $(+ $reflex.velocity())*;
            }
        }

        /// The built-in factors [`sum_built_ins`] adds to the reflex sum, by
        /// their systems' names (each its factor's name), in that order.
        pub const BUILT_IN_REFLEXES: &[&str] = &[stringify!($first_reflex) $(, stringify!($reflex))*];

        /// The built-in factors' kinds, in summation order.
        pub const BUILT_IN_KINDS: &[(&str, FactorKind)] =
            &[$((<$ty as VelocityFactor>::NAME, <$ty as VelocityFactor>::KIND)),+];
    };
}

built_in_factors! {
    StrideFactor => stride,
    LureSightFactor => lure_sight,
    // The limit acts on the turn asked for this tick (v2 writes it).
    SteeringFactor => steering after [lure_sight],
    AvoidanceFactor => avoidance,
    CamberFactor => camber,
    RailAvoidanceFactor => rail_avoidance,
    SurfaceFactor => surface,
    RailOffsetHabitFactor => rail_offset_habit;
    // By their systems' names (their bindings in the sum), in the order the
    // integrator has always added them.
    reflexes in order [avoidance, rail_avoidance, camber, surface]
}

/// The turn rate a runner wants toward its sight direction, rad/s: the gap
/// closed with the first-order steering lag, `(ψ_d − ψ)/τ` (v2 turns at it
/// and asks for it, [`AskedTurn`](super::components::AskedTurn); v3 limits
/// that).
pub fn wanted_turn_rate(k: &Kinematics, senses: &Senses, m: &ModelSpec) -> f64 {
    (senses.sight_heading - k.heading) / m.steering_lag
}

/// Standard gravity, m/s².
pub const G: f64 = 9.806_65;

/// The speed-proportional paw-friction constant of paper eq. 7 per unit
/// mass, 1/s: `C/m = drag_share · a_s / v_top`, so that the friction drag
/// at top speed is `drag_share` of the stride acceleration (the thrust that
/// holds top speed; see `stride`).
pub fn drag_constant(c: &RunnerCharacter, m: &ModelSpec) -> f64 {
    m.drag_share * c.stride_acceleration / c.top_speed
}

#[cfg(test)]
mod kind_tests {
    use super::*;

    #[test]
    fn the_reflex_sum_adds_exactly_the_factors_declared_reflex() {
        let mut reflexes: Vec<&str> = BUILT_IN_KINDS
            .iter()
            .filter(|(_, k)| *k == FactorKind::Reflex)
            .map(|(n, _)| *n)
            .collect();
        let mut summed = BUILT_IN_REFLEXES.to_vec();
        reflexes.sort_unstable();
        summed.sort_unstable();
        assert_eq!(reflexes, summed);
        assert_eq!(summed, ["avoidance", "camber", "rail_avoidance", "surface"]);
    }
}
