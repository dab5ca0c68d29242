//! Scenario files: everything a race needs, as one TOML document.
//!
//! A scenario has one section per concern: `[race]`, `[track]`, `[boxes]`,
//! `[runners]`, `[lure]`, `[simulation]` and `[outputs]`. Every field is
//! named, carries its unit in its doc comment, and is required unless its doc
//! says what the default is; unknown fields are rejected
//! (`deny_unknown_fields`), so a typo never silently falls back to a default.
//!
//! The paper's "global variables" (section 3) map to fields as follows:
//! lure initial speed → [`LureSpec::initial_speed`]; lure maintaining and
//! starting acceleration → [`LureSpec::maintaining_acceleration`],
//! [`LureSpec::starting_acceleration`]; greyhound maximum average acceleration
//! → [`RunnersSpec::stride_acceleration`]; greyhound maximum and minimum speed →
//! [`RunnersSpec::top_speed`], [`RunnersSpec::min_speed`]; lure-greyhound
//! separation → [`LureSpec::target_separation`]; starting box locations and
//! orientations → [`BoxesSpec`]; lure offset before racing →
//! [`LureSpec::offset_before_start`].

mod field_tables;
mod fields;
pub mod grading;
mod load;
mod model;
mod overrides;
mod range;
mod render;
mod runner_fields;
mod runners;
mod survey;
mod survey_check;
mod survey_csv;
mod uncertainty;
mod validate;
mod validate_track;

pub use field_tables::{Allowed, DT_RANGE, FieldInfo, FieldType};
pub use fields::{fields, generic_path, lookup, markdown as fields_markdown, suggest, with_suggestion};
pub use load::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, crowded_start, load_file, parse_str};
pub use model::ModelSpec;
pub use overrides::{Override, load_file_with, parse_with_overrides};
pub use range::{Interval, TEXT_LIMIT};
pub use render::{RenderSpec, Rug, RugPattern, parse_colour};
pub use runner_fields::{RunnerCharacter, RunnerOverride, RunnersSpec};
pub use runners::resolve_runners;
pub use survey::{LoadedSurvey, SurveySpec, unused_track_fields};
pub use uncertainty::{Basis, Uncertainty};
pub use validate::TICK_LIMIT;

use serde::{Deserialize, Serialize};

/// A complete, validated scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Human-readable name, used in titles and summaries.
    pub name: String,
    /// The race run on the track.
    pub race: RaceSpec,
    /// Track geometry, camber and surface.
    pub track: TrackSpec,
    /// The starting boxes.
    pub boxes: BoxesSpec,
    /// The field of greyhounds.
    pub runners: RunnersSpec,
    /// The lure and how it is driven.
    pub lure: LureSpec,
    /// Time stepping and randomness.
    pub simulation: SimulationSpec,
    /// What is written where.
    pub outputs: OutputsSpec,
    /// Calibrated model constants (every field defaults to the calibrated
    /// value when left out).
    #[serde(default)]
    pub model: ModelSpec,
    /// How replays look (rug colours, trails); defaults to Australian rugs.
    #[serde(default)]
    pub render: RenderSpec,
}

/// The race itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RaceSpec {
    /// Race distance along the running line from the start line to the finish
    /// post, m. Must reach at least the first bend and be at most 3 laps.
    pub distance: f64,
}

/// Plan view, camber and surface of the track: an oval (two bends joined by
/// two straights of `straight_length`), or a surveyed inside rail.
///
/// The plan view is built as a chain of segments along the running line
/// (`running_line_offset` off the inside rail, where published bend radii are
/// measured): home straight, first bend, back straight, second bend. Each bend
/// may start and end with a clothoid easement whose curvature rises linearly
/// from 0 to `1 / bend_radius` over `easement_length`. With `second_bend`
/// the second bend has its own radius, easement and camber (an egg-shaped
/// track: the straights are the bends' common tangents, equal in length and
/// no longer parallel). With `survey` the plan view (and, with a camber
/// file, the camber) comes from the survey files and the plan-view fields
/// are not used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// Track name.
    pub name: String,
    /// Plan-view length of each straight at the running line, m. Camber
    /// transitions lie inside it. May be left out with a `survey` ([`UNSET`]).
    #[serde(default = "unset", deserialize_with = "finite", skip_serializing_if = "is_unset")]
    pub straight_length: f64,
    /// Radius of the circular part of each bend at the running line, m.
    /// May be left out with a `survey` ([`UNSET`]).
    #[serde(default = "unset", deserialize_with = "finite", skip_serializing_if = "is_unset")]
    pub bend_radius: f64,
    /// Length of the clothoid easement at each end of each bend, m
    /// (0 = the straight meets the arc directly). Must be below π·bend_radius.
    /// Left out: 0, or [`UNSET`] with a `survey`.
    #[serde(default = "unset", deserialize_with = "finite", skip_serializing_if = "is_unset")]
    pub easement_length: f64,
    /// Lateral distance from the inside rail to the running line, m.
    pub running_line_offset: f64,
    /// Racing-surface width from the inside rail to the outside fence, m.
    pub width: f64,
    /// Cross-fall on the bends, % (rise per 100 m across the track, outside
    /// higher than the rail). This and the other two camber fields may be
    /// left out with a survey's camber file ([`UNSET`]).
    #[serde(default = "unset", deserialize_with = "finite", skip_serializing_if = "is_unset")]
    pub camber_bend: f64,
    /// Cross-fall in the middle of the straights, %.
    #[serde(default = "unset", deserialize_with = "finite", skip_serializing_if = "is_unset")]
    pub camber_straight: f64,
    /// Length of the linear camber blend at each end of each straight, m.
    #[serde(default = "unset", deserialize_with = "finite", skip_serializing_if = "is_unset")]
    pub camber_transition_length: f64,
    /// Position of the finish post along the home straight, measured along
    /// the running line from the end of the second bend, m.
    pub finish_post: f64,
    /// Spacing of the sampled points of the inside rail and outside fence,
    /// m (default 0.5).
    #[serde(default = "default_rail_spacing")]
    pub rail_spacing: f64,
    /// Longest edge of a racing-surface triangle, m (default 1.0).
    #[serde(default = "default_surface_max_edge")]
    pub surface_max_edge: f64,
    /// Surface-condition zones; outside them the surface is uniform
    /// (hardness and friction multipliers 1).
    #[serde(default)]
    pub surface_zones: Vec<SurfaceZoneSpec>,
    /// The second bend's own radius, easement and camber (default: the
    /// first bend's `bend_radius`, `easement_length` and `camber_bend`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub second_bend: Option<BendSpec>,
    /// A surveyed inside rail (and camber) instead of the oval's plan view.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub survey: Option<SurveySpec>,
}

impl TrackSpec {
    /// The second bend as built: its own fields where given, else the
    /// first bend's. Returns `(radius m, easement length m, camber %)`.
    pub fn second_bend(&self) -> (f64, f64, f64) {
        let b = self.second_bend.as_ref();
        (
            b.and_then(|b| b.radius).unwrap_or(self.bend_radius),
            b.and_then(|b| b.easement_length).unwrap_or(self.easement_length),
            b.and_then(|b| b.camber).unwrap_or(self.camber_bend),
        )
    }

    /// Whether the two bends differ in radius or easement, so the plan view
    /// is the egg-shaped layout rather than the symmetric oval.
    pub fn is_asymmetric(&self) -> bool {
        let (r, le, _) = self.second_bend();
        r != self.bend_radius || le != self.easement_length
    }
}

/// The second bend of an asymmetric track; each field left out takes the
/// first bend's value.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BendSpec {
    /// Radius of the circular part at the running line, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Length of the clothoid easement at each end of the bend, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub easement_length: Option<f64>,
    /// Cross-fall on the bend, %.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camber: Option<f64>,
}

/// The value of a `[track]` plan-view or camber field left out of the file
/// (allowed only where a survey makes the field unused; the loader reports
/// it missing otherwise, and sets a left-out `easement_length` to 0).
pub const UNSET: f64 = f64::NAN;

fn unset() -> f64 {
    UNSET
}

fn is_unset(v: &f64) -> bool {
    v.is_nan()
}

/// A field that may be left out ([`UNSET`]) given in the file must be a
/// finite number: `nan` or `inf` written there is refused, never read as
/// "left out".
fn finite<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = <f64 as serde::Deserialize>::deserialize(d)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(serde::de::Error::custom(format!(
            "{v} is not a finite number (NaN and inf are refused: leave the field out for its default)"
        )))
    }
}

fn default_rail_spacing() -> f64 {
    0.5
}

fn default_surface_max_edge() -> f64 {
    1.0
}

/// A stretch of track whose surface differs from the rest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceZoneSpec {
    /// Start of the zone along the running line from the start of the home
    /// straight, m, in `[0, lap)`.
    pub from: f64,
    /// Length of the zone along the running line, m (may wrap past the lap).
    pub length: f64,
    /// Hardness multiplier, dimensionless (1 = nominal).
    pub hardness: f64,
    /// Paw-surface friction multiplier, dimensionless (1 = nominal).
    pub friction: f64,
}

/// The starting boxes, side by side across the track on the start line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxesSpec {
    /// Number of boxes, 1..=12.
    pub count: usize,
    /// Lateral distance from the inside rail to the centre of box 1, m.
    pub rail_clearance: f64,
    /// Lateral distance between neighbouring box centres, m.
    pub spacing: f64,
    /// Box heading relative to the track direction at the start line, deg;
    /// positive turns the boxes toward the inside rail (paper 4.1.3: boxes
    /// need not be aligned with the track). Within [-30, 30].
    pub angle: f64,
}

/// A normal distribution truncated to `[min, max]` (by resampling).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Distribution {
    /// Mean, in the field's unit.
    pub mean: f64,
    /// Standard deviation, in the field's unit (0 = every runner gets `mean`).
    pub sd: f64,
    /// Smallest value drawn.
    pub min: f64,
    /// Largest value drawn.
    pub max: f64,
}

/// A runner's preferred line, as the form guides class it (R/M/W).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunningStyle {
    /// Runs the rail.
    Railer,
    /// Runs off the rail, in the middle of the track.
    Middle,
    /// Runs wide and holds its line into the bends.
    Wide,
}

impl RunningStyle {
    /// Every style, in the order railer, middle, wide.
    pub const ALL: [Self; 3] = [Self::Railer, Self::Middle, Self::Wide];

    /// Name used in files (`railer`, `middle`, `wide`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Railer => "railer",
            Self::Middle => "middle",
            Self::Wide => "wide",
        }
    }
}

/// The shares of the running styles in a field (each in [0, 1], summing
/// to 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StyleShares {
    /// Share of railers.
    pub railer: f64,
    /// Share of middle runners.
    pub middle: f64,
    /// Share of wide runners.
    pub wide: f64,
}

impl Default for StyleShares {
    fn default() -> Self {
        Self {
            railer: 0.4,
            middle: 0.35,
            wide: 0.25,
        }
    }
}

impl StyleShares {
    /// The style of a uniform draw `u` in [0, 1): railers first, then
    /// middle, then wide runners.
    pub fn pick(&self, u: f64) -> RunningStyle {
        if u < self.railer {
            RunningStyle::Railer
        } else if u < self.railer + self.middle {
            RunningStyle::Middle
        } else {
            RunningStyle::Wide
        }
    }
}

/// Which way the lure is off its target separation in a [`LureRule`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LureGap {
    /// Separation A above the target B: the lure is too far ahead.
    Ahead,
    /// Separation A below the target B: the runners are closing in.
    Behind,
}

/// One row of the lure speed rule table (paper section 2.3, v9): when the
/// lure is `when` its target by more than `gap_over`, drive it at `speed`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LureRule {
    /// Sign of A − B the row applies to.
    pub when: LureGap,
    /// Threshold on C = |A − B|, m; the row matches when C > `gap_over`.
    pub gap_over: f64,
    /// Lure speed set by the row, m/s.
    pub speed: f64,
}

/// The lure: its path, its run-up and its speed rules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LureSpec {
    /// Lure speed at the start of its run-up, m/s.
    pub initial_speed: f64,
    /// Acceleration limit while the lure is below its rule speed in the
    /// first phase of the race (until it first reaches a rule speed), m/s².
    pub starting_acceleration: f64,
    /// Acceleration limit for speed changes after that, m/s².
    pub maintaining_acceleration: f64,
    /// Target separation B from the leader along the track, m.
    pub target_separation: f64,
    /// Distance behind the start line the lure starts its run-up from, m.
    pub offset_before_start: f64,
    /// Lateral offset of the lure path from the inside rail, m (negative:
    /// over the infield, where the lure arm runs).
    pub path_offset: f64,
    /// Speed rules, checked top-down, first match wins; no match holds the
    /// current speed.
    pub rules: Vec<LureRule>,
}

/// Time stepping and randomness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Time step of the explicit Euler integration, s, in [0.0005, 0.05], with
    /// `time_limit / dt` at most [`TICK_LIMIT`] ticks.
    pub dt: f64,
    /// Seed of every random stream in the race.
    pub seed: u64,
    /// Longest simulated race time, s, in (0, 600].
    pub time_limit: f64,
    /// Time simulated after the last runner finishes, s, in [0, 10].
    pub run_out: f64,
    /// Built-in velocity factors left out of the race, by name (`stride`,
    /// `lure_sight`, `steering`, `avoidance`, `camber`, `rail_avoidance`,
    /// `surface`, `rail_offset_habit`), for ablation studies: each keeps
    /// its column, zero. Empty (the default) races all of them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub factors_off: Vec<String>,
}

/// What a run writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputsSpec {
    /// Default output folder when `--out` is not given.
    pub dir: String,
    /// Write one per-tick row every this many ticks, 1..=1000.
    pub record_every: u32,
}
