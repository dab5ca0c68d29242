//! The runner velocity factors v1-v8 of the paper (section 2.3), one file
//! and one system each. Every system writes only its own factor component;
//! the reducer sums them (paper eq. 1). A runner that has not left its box
//! gets zero from every factor.
//!
//! Conventions: `ĥ` is the unit heading, `v` the speed (m/s), `dt` the time
//! step (s); a contribution is a velocity (m/s) added to the next tick's
//! velocity, so an acceleration `a` appears as `a·dt`.

mod avoidance;
mod camber;
mod lure_sight;
mod rail_avoidance;
mod rail_offset_habit;
mod steering;
mod stride;
mod surface;

pub use avoidance::{AvoidanceFactor, avoidance, bodies_overlap};
pub use camber::{CamberFactor, camber};
pub use lure_sight::{LureSightFactor, lure_sight};
pub use rail_avoidance::{RailAvoidanceFactor, RailNeighbourhood, rail_avoidance};
pub use rail_offset_habit::{RailOffsetHabitFactor, rail_offset_habit};
pub use steering::{SteeringFactor, steering};
pub use stride::{StrideFactor, stride};
pub use surface::{SurfaceFactor, surface};

use crate::scenario::RunnerCharacter;

/// Standard gravity, m/s².
pub const G: f64 = 9.806_65;

/// The speed-proportional paw-friction constant of paper eq. 7 per unit
/// mass, 1/s: `C/m = a_s / v_top`, chosen so the stride acceleration `a_s`
/// (v1) and the friction drag `C·v` (v2) balance exactly at the runner's
/// top speed. This makes the approach to top speed first-order with time
/// constant `v_top / a_s` ≈ 1.55 s (19.4 / 12.5), which reproduces the
/// paper's ~5 s acceleration phase and ≥ 3.9 m/s² average over it.
pub fn drag_constant(c: &RunnerCharacter) -> f64 {
    c.stride_acceleration / c.top_speed
}
