//! Named tolerances of the simulation's floating-point tests, with units.
//!
//! Each guards a comparison that exact arithmetic would decide but
//! rounding can flip, or a division that a zero would break; none is a
//! model constant (those are `[model]` fields), and none changes a result
//! away from the edge case it guards.

/// Slack on race-time comparisons, s: a time reached as `tick · dt` counts
/// as reached although the product may fall an ulp short (a runner's
/// reaction time, the end of the run-out, the time limit).
pub const TIME_EPSILON: f64 = 1e-9;

/// Speed below which a velocity has no usable direction, m/s: the heading
/// is kept instead of turning toward a vector of rounding noise.
pub const DIRECTION_MIN_SPEED: f64 = 1e-9;

/// Squared relative speed below which two runners are treated as not
/// moving relative to each other, m²/s² (no time of closest approach).
pub const RELATIVE_SPEED2_MIN: f64 = 1e-12;

/// Squared distance below which an offset has no usable direction, m².
pub const OFFSET2_MIN: f64 = 1e-12;

/// Squared distance below which a rail point is on the runner's centre and
/// gives no direction to push along, m².
pub const RAIL_DISTANCE2_MIN: f64 = 1e-18;

/// Allowance on the avoidance screen's reach for the rounding of the
/// clearance's drift, m.
pub const SCREEN_SLACK: f64 = 1e-9;

/// Distance below which two bodies' spines cross (computed in f32 by
/// parry) and their closest points give no usable contact normal, m.
pub const SPINES_CROSS: f64 = 1e-6;
