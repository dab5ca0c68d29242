//! The `[model]` section: the calibrated constants of the velocity factors.
//!
//! The paper names its factors but publishes few of their constants; these
//! are the values this simulator was calibrated with so that the default race
//! reproduces the published figures (MODEL.md, "Published figures to
//! reproduce"). Each field says what it scales, its unit, and why it has its
//! default. The section may be left out: every field then takes its default.

use super::range::{Interval, Problem, in_range, problem};
use serde::{Deserialize, Serialize};

/// Calibrated constants of the runner model (v1-v8) and the congestion
/// detectors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelSpec {
    /// Fatigue: rate at which a runner's sustainable speed falls once the
    /// fatigue onset has passed, m/s². Paper 4.1.2 reports a loss of
    /// ~0.13 m/s² after top speed; the equilibrium of the v1 stride against
    /// the v2 friction drag falls at exactly this rate.
    pub fatigue_rate: f64,
    /// Time after a runner leaves its box at which fatigue starts, s. Set so
    /// the fatigue ramp meets the first-order acceleration near the paper's
    /// ~5 s end of the acceleration phase.
    pub fatigue_onset: f64,
    /// Sight look-ahead time, s: the runner looks `speed · sight_time` along
    /// the lure path (clamped to `[sight_min, sight_max]` and to the lure
    /// itself). About twice the steering lag, which makes a pursuit of a
    /// point on a circle neither cut the bend nor run wide.
    pub sight_time: f64,
    /// Shortest look-ahead, m (at low speed out of the boxes).
    pub sight_min: f64,
    /// Longest look-ahead, m.
    pub sight_max: f64,
    /// Largest lateral change of aim per metre of look-ahead,
    /// dimensionless (m/m): a runner drifts toward the rail line at an angle
    /// of at most `atan(lane_change)` instead of diving straight at it from
    /// a wide box.
    pub lane_change: f64,
    /// Closest line to the inside rail a runner aims for, as clearance
    /// between its body and the rail, m. The sight point lies on the lure
    /// path ahead, but no closer to the rail than this: dogs follow the
    /// lure along the rail without running into it.
    pub rail_line_clearance: f64,
    /// First-order steering lag (v3), s: the heading closes the gap to the
    /// sight direction with this time constant.
    pub steering_lag: f64,
    /// Turn-rate limit of voluntary steering (v3), rad/s. Real dogs stay at
    /// or under ~0.4 rad/s outside bumps (Eager et al., Animals 2021).
    pub steering_max_yaw_rate: f64,
    /// Hard turn-rate limit applied by the reducer to the summed velocity,
    /// rad/s (only bumps and avoidance swerves reach it).
    pub max_yaw_rate: f64,
    /// Speed below which the hard turn-rate limit shrinks in proportion,
    /// m/s: a greyhound driving out of the box in its first strides cannot
    /// pivot, so it leaves along its box heading.
    pub turn_speed: f64,
    /// Centrifugal term of v2 (paper eq. 6): the outward push is
    /// `centrifugal_gain · v²/R` (m/s², R the runner's own path radius);
    /// dimensionless. Below 1 because the dog leans into the bend: only the
    /// part its grip does not hold shows as outward drift.
    pub centrifugal_gain: f64,
    /// Weight of the `m·g·sin θ` term of the paw friction (paper eq. 7):
    /// deceleration `bank_friction_gain · g · sin θ`, dimensionless.
    pub bank_friction_gain: f64,
    /// Down-slope push of v5 (paper eq. 14): `camber_gain · (g·cos θ + C·v)`
    /// along the horizontal part of the surface normal (m/s²), dimensionless.
    pub camber_gain: f64,
    /// Radius within which other runners are avoided (v4), m.
    pub avoidance_radius: f64,
    /// Prediction horizon of the avoidance test, s.
    pub avoidance_horizon: f64,
    /// Clearance kept beyond the two body radii, m.
    pub avoidance_margin: f64,
    /// Iteration cap of the clearance vector (paper eq. 10).
    pub avoidance_iterations: u32,
    /// Convergence tolerance of the clearance vector, m/s.
    pub avoidance_tolerance: f64,
    /// Strength of the avoidance correction, 1/s: a predicted intrusion of
    /// `δ` m asks for `avoidance_gain · δ` m/s of clearance.
    pub avoidance_gain: f64,
    /// How strongly a runner blocked ahead swerves to pass on the outside
    /// rather than brake, dimensionless (0 = brake only).
    pub avoidance_pass_bias: f64,
    /// Largest change of velocity the avoidance factor can make per second,
    /// m/s² (how hard a greyhound can brake or swerve).
    pub avoidance_max_accel: f64,
    /// Radius within which rail points push a runner away (v6), m.
    pub rail_radius: f64,
    /// Strength of the rail push at contact, m/s² (eq. 15, scaled by the
    /// squared closeness).
    pub rail_gain: f64,
    /// Stride frequency (v7), Hz. Greyhounds gallop at ~3.5 strides/s.
    pub stride_frequency: f64,
    /// Stride-to-stride variation of the stride thrust (v7), as a standard
    /// deviation relative to the runner's stride acceleration.
    pub stride_variation: f64,
    /// Effect of surface hardness on stride thrust (v7): a zone of hardness
    /// `h` changes thrust by `hardness_gain · (h − 1)`, dimensionless.
    pub hardness_gain: f64,
    /// Paper eq. 16: minimum offset from the boundary, m (paper 0.5).
    pub rail_offset_min: f64,
    /// Paper eq. 16: distance to the lure per unit of offset, m (paper 5).
    pub rail_offset_scale: f64,
    /// How fast a runner closes on its rail-offset line (v8), 1/s².
    pub rail_offset_gain: f64,
    /// A check: a speed drop larger than this within the check window, m/s.
    pub check_speed_drop: f64,
    /// A check: the window the speed drop is measured over, s.
    pub check_window: f64,
}

impl Default for ModelSpec {
    fn default() -> Self {
        Self {
            fatigue_rate: 0.12,
            fatigue_onset: 4.0,
            sight_time: 0.7,
            sight_min: 4.0,
            sight_max: 16.0,
            lane_change: 0.3,
            rail_line_clearance: 0.5,
            steering_lag: 0.3,
            steering_max_yaw_rate: 0.5,
            max_yaw_rate: 2.0,
            turn_speed: 5.0,
            centrifugal_gain: 0.2,
            bank_friction_gain: 0.05,
            camber_gain: 0.3,
            avoidance_radius: 4.0,
            avoidance_horizon: 0.4,
            avoidance_margin: 0.15,
            avoidance_iterations: 8,
            avoidance_tolerance: 1e-3,
            avoidance_gain: 4.0,
            avoidance_pass_bias: 1.0,
            avoidance_max_accel: 8.0,
            rail_radius: 1.2,
            rail_gain: 6.0,
            stride_frequency: 3.5,
            stride_variation: 0.02,
            hardness_gain: 0.5,
            rail_offset_min: 0.5,
            rail_offset_scale: 5.0,
            rail_offset_gain: 1.0,
            check_speed_drop: 1.0,
            check_window: 0.5,
        }
    }
}

/// Range checks of every `[model]` field.
pub(crate) fn validate_model(m: &ModelSpec) -> Result<(), Problem> {
    let checks: [(&str, f64, Interval); 30] = [
        (
            "model.fatigue_rate",
            m.fatigue_rate,
            Interval::closed(0.0, 2.0, "m/s^2"),
        ),
        ("model.fatigue_onset", m.fatigue_onset, Interval::closed(0.0, 60.0, "s")),
        ("model.sight_time", m.sight_time, Interval::open_closed(0.0, 5.0, "s")),
        ("model.sight_min", m.sight_min, Interval::open_closed(0.0, 50.0, "m")),
        ("model.sight_max", m.sight_max, Interval::open_closed(0.0, 100.0, "m")),
        (
            "model.lane_change",
            m.lane_change,
            Interval::open_closed(0.0, 1.0, "m/m"),
        ),
        (
            "model.rail_line_clearance",
            m.rail_line_clearance,
            Interval::closed(0.0, 5.0, "m"),
        ),
        (
            "model.steering_lag",
            m.steering_lag,
            Interval::open_closed(0.0, 5.0, "s"),
        ),
        (
            "model.steering_max_yaw_rate",
            m.steering_max_yaw_rate,
            Interval::open_closed(0.0, 5.0, "rad/s"),
        ),
        (
            "model.max_yaw_rate",
            m.max_yaw_rate,
            Interval::open_closed(0.0, 10.0, "rad/s"),
        ),
        (
            "model.turn_speed",
            m.turn_speed,
            Interval::open_closed(0.0, 20.0, "m/s"),
        ),
        (
            "model.centrifugal_gain",
            m.centrifugal_gain,
            Interval::closed(0.0, 2.0, ""),
        ),
        (
            "model.bank_friction_gain",
            m.bank_friction_gain,
            Interval::closed(0.0, 2.0, ""),
        ),
        ("model.camber_gain", m.camber_gain, Interval::closed(0.0, 5.0, "")),
        (
            "model.avoidance_radius",
            m.avoidance_radius,
            Interval::open_closed(0.0, 20.0, "m"),
        ),
        (
            "model.avoidance_horizon",
            m.avoidance_horizon,
            Interval::open_closed(0.0, 5.0, "s"),
        ),
        (
            "model.avoidance_margin",
            m.avoidance_margin,
            Interval::closed(0.0, 2.0, "m"),
        ),
        (
            "model.avoidance_iterations",
            f64::from(m.avoidance_iterations),
            Interval::closed(1.0, 100.0, "iterations"),
        ),
        (
            "model.avoidance_tolerance",
            m.avoidance_tolerance,
            Interval::open_closed(0.0, 1.0, "m/s"),
        ),
        (
            "model.avoidance_gain",
            m.avoidance_gain,
            Interval::closed(0.0, 100.0, "1/s"),
        ),
        (
            "model.avoidance_pass_bias",
            m.avoidance_pass_bias,
            Interval::closed(0.0, 10.0, ""),
        ),
        ("model.rail_radius", m.rail_radius, Interval::open_closed(0.0, 5.0, "m")),
        ("model.rail_gain", m.rail_gain, Interval::closed(0.0, 100.0, "m/s^2")),
        (
            "model.stride_frequency",
            m.stride_frequency,
            Interval::open_closed(0.0, 10.0, "Hz"),
        ),
        (
            "model.stride_variation",
            m.stride_variation,
            Interval::closed(0.0, 0.5, ""),
        ),
        ("model.hardness_gain", m.hardness_gain, Interval::closed(0.0, 5.0, "")),
        (
            "model.rail_offset_min",
            m.rail_offset_min,
            Interval::closed(0.0, 5.0, "m"),
        ),
        (
            "model.rail_offset_scale",
            m.rail_offset_scale,
            Interval::open_closed(0.0, 100.0, "m"),
        ),
        (
            "model.rail_offset_gain",
            m.rail_offset_gain,
            Interval::closed(0.0, 100.0, "1/s^2"),
        ),
        (
            "model.check_speed_drop",
            m.check_speed_drop,
            Interval::open_closed(0.0, 20.0, "m/s"),
        ),
    ];
    for (field, v, range) in checks {
        in_range(field, v, range)?;
    }
    in_range(
        "model.avoidance_max_accel",
        m.avoidance_max_accel,
        Interval::open_closed(0.0, 50.0, "m/s^2"),
    )?;
    in_range(
        "model.check_window",
        m.check_window,
        Interval::open_closed(0.0, 5.0, "s"),
    )?;
    if m.sight_max < m.sight_min {
        return Err(problem(
            "model.sight_max",
            format!("{} m is below model.sight_min ({} m)", m.sight_max, m.sight_min),
            format!("[{}, 100] m", m.sight_min),
        ));
    }
    Ok(())
}
