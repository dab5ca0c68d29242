//! Graded fields (`[runners.grading]`): a race's field is drawn from one
//! grade of the population, as real races are, not from the whole of it.
//!
//! Real races are made up of dogs of one rating band: GRNSW's time-based
//! grading rates a dog by its finishing times over its last six starts with
//! the two slowest dropped, against a national time-bands table; GRV ranks
//! dogs on their last eight starts less the two worst (GRNSW "Time Based
//! Grading"; GRV grading guidelines 2017, 2022). Here:
//!
//! - The runner-field distributions (`runners.top_speed` …) are the
//!   **population**: a candidate dog is drawn from them as an ungraded
//!   runner is.
//! - Each dog has a **run-to-run variation** (its form on the day): in any
//!   one run its top speed is its own times `1 + form_sd·z`, `z` standard
//!   normal (kept within the field's `top_speed` bounds).
//! - Its **rating** is the mean of its `counted` fastest times of `starts`
//!   past runs over the race distance (GRNSW: 4 of 6), each run's time
//!   [`expected_time`] at that run's form, over the ground its own line
//!   runs ([`style_ground`]): a wide runner's times carry its extra metres,
//!   so in one grade it is a faster dog than the railers beside it.
//! - A race's **grade** is the band `⌊rating / band_width⌋` of its first
//!   candidate; candidates are drawn until `count` are in that band (at
//!   most [`MAX_CANDIDATES_PER_RUNNER`] per place; places still empty then
//!   take the closest-rated of the rest), and they fill boxes 1, 2, … in
//!   the order drawn (the draw for boxes). Then each runs with its form on
//!   the day.
//!
//! The band widths of the time-bands table were not found published.
//! `band_width` = 0.25 s is reasoned: about twice the spread a rating
//! itself has from the form (0.5 % of top speed ≈ 0.13 s over 525 m, less
//! by averaging four runs), so that a band sorts dogs by ability rather
//! than by luck, and about four lengths (0.06 s a length), so a graded
//! field is rated within four lengths of itself. `form_sd` = 0.005 is
//! reasoned too: a dog's times over one trip vary by a tenth or two of a
//! second in 30 s, part of which is the interference of the race itself,
//! which the simulation makes on its own.
//!
//! With `enabled = false` (the default for now) a race's field is the
//! ungraded draw (every box its own stream), so studies made before grading
//! re-run unchanged. It is off by default because on The Meadows as
//! modelled, fields close in ability make the inside boxes' geometric
//! advantage decide more races still (1,000 races: box 1 wins 38.6 % and
//! box 8 1.4 % graded, against 22.6 % and 4.4 % ungraded), though graded
//! fields give each style about its share of wins (railers 42 %, middle
//! 35 %, wide 23 % of wins from 41, 34 and 26 % of runners; ungraded 56,
//! 32 and 12 % from 40, 36 and 25): real tracks'
//! fairness has to come from how the field meets at the start and the
//! first bend, which the model does not yet reproduce (issue #33).

use serde::{Deserialize, Serialize};

/// Candidates drawn per place of the field before the rest are filled by
/// the closest rating.
pub const MAX_CANDIDATES_PER_RUNNER: usize = 64;

/// Standard gravity, m/s² (as `sim::factors::G`).
const STANDARD_GRAVITY: f64 = 9.806_65;

/// Stream id of the graded draw (the ungraded draw uses stream 1).
pub const GRADING_STREAM: u64 = 4;

/// How a race's field is drawn (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Grading {
    /// Whether the field is drawn from one grade (false: today's ungraded
    /// draw).
    pub enabled: bool,
    /// Width of a grade's band of rated times, s.
    pub band_width: f64,
    /// Relative standard deviation of a dog's top speed from run to run (its
    /// form on the day), dimensionless.
    pub form_sd: f64,
    /// Past starts a rating looks at.
    pub starts: usize,
    /// How many of the fastest of them it averages.
    pub counted: usize,
}

impl Default for Grading {
    fn default() -> Self {
        Self {
            enabled: false,
            band_width: 0.25,
            form_sd: 0.005,
            starts: 6,
            counted: 4,
        }
    }
}

/// The model constants a rating's expected time needs.
#[derive(Debug, Clone, Copy)]
pub struct RatingModel {
    /// Race distance, m.
    pub distance: f64,
    /// The grip coefficient (`model.grip`).
    pub grip: f64,
    /// The push's pitch limit in g (`model.drive`): with the grip, what
    /// caps the start.
    pub drive: f64,
    /// Loss of sustainable speed, m/s² (`model.fatigue_rate`).
    pub fatigue_rate: f64,
    /// Its onset after leaving the box, s (`model.fatigue_onset`).
    pub fatigue_onset: f64,
}

/// What a rating reads of a dog: its reaction time (s), stride
/// acceleration (m/s²), top speed (m/s) and the ground its running line
/// costs it (m).
#[derive(Debug, Clone, Copy)]
pub struct Dog {
    /// Delay leaving the box, s.
    pub reaction_time: f64,
    /// Stride acceleration, m/s².
    pub stride_acceleration: f64,
    /// Its own top speed, m/s.
    pub top_speed: f64,
    /// The ground its style runs beyond a railer's over the race, m
    /// ([`style_ground`]): a dog's times, which grade it, include it.
    pub extra_ground: f64,
    /// Its stamina: how fast it tires, as a multiple of the fatigue rate.
    pub stamina: f64,
}

/// The turning of a two-turn race of about one lap, rad: one full turn
/// (the 525 m at The Meadows runs the lap of 450 m and 75 m more, most of
/// it on the straight and the exit arc behind the boxes).
pub const RACE_TURNING: f64 = std::f64::consts::TAU;

/// The ground a runner whose line is `offset` m outside a railer's runs
/// beyond it over a race, m: `offset·(1 − draw)·Θ`, each metre off the
/// rail costing a metre per radian of bend (2π m per full turn), with the
/// line drawn in on the bends by `draw` (`model.style_bend_draw`, the
/// sharp bend's share) and `Θ` = [`RACE_TURNING`]. For the default middle
/// (1.2 m) and wide (2.4 m) lines: 4.9 and 9.8 m (simulated over 1,000
/// races: 4.3 and 9.2 m; the form guides: about 4 and 8).
pub fn style_ground(offset: f64, draw: f64) -> f64 {
    offset * (1.0 - draw) * RACE_TURNING
}

/// A dog's expected time over the distance at top speed `top` (m/s), s: a
/// closed-form estimate for ranking, not a simulation. Its reaction, the
/// distance and its style's extra ground at top speed, the time a start at
/// `min(stride_acceleration, max(drive, grip)·g)` loses reaching it
/// (`v/2a`), and what fatigue loses over the rest (`f·s·T²/(2v)`, `T` the
/// time past its onset, `s` its stamina).
pub fn expected_time(dog: &Dog, top: f64, m: &RatingModel) -> f64 {
    let a = dog.stride_acceleration.min(m.drive.max(m.grip) * STANDARD_GRAVITY);
    let cruise = (m.distance + dog.extra_ground) / top;
    let tired = (cruise - m.fatigue_onset).max(0.0);
    dog.reaction_time + cruise + top / (2.0 * a) + m.fatigue_rate * dog.stamina * tired * tired / (2.0 * top)
}

/// A dog's top speed in one run: its own times `1 + form_sd·z`, within the
/// field's `top_speed` bounds `(min, max)`, m/s.
pub fn on_the_day(top: f64, z: f64, form_sd: f64, bounds: (f64, f64)) -> f64 {
    (top * (1.0 + form_sd * z)).clamp(bounds.0, bounds.1)
}

/// The rating of a dog from its past runs' form draws `z` (one per start):
/// the mean of its `counted` fastest expected times, s.
pub fn rating(dog: &Dog, z: &[f64], g: &Grading, bounds: (f64, f64), m: &RatingModel) -> f64 {
    let mut times: Vec<f64> = z
        .iter()
        .map(|&z| expected_time(dog, on_the_day(dog.top_speed, z, g.form_sd, bounds), m))
        .collect();
    times.sort_by(f64::total_cmp);
    let n = g.counted.clamp(1, times.len().max(1));
    times.iter().take(n).sum::<f64>() / n as f64
}

/// The grade (band index) of a rating, s.
pub fn band(rating: f64, width: f64) -> i64 {
    (rating / width).floor() as i64
}
