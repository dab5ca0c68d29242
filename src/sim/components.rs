//! Components and resources of the race world.
//!
//! Entities: one track (marker [`TrackEntity`]), one per starting box
//! ([`StartBoxEntity`]), one per runner ([`Runner`]) and one lure
//! ([`Lure`]) per race. Resources hold the clock, the model constants and
//! each race's log. Units are SI throughout: m, s, m/s, rad, rad/s.
//!
//! A world usually holds one race. A batch packs several **heats** (races
//! of one scenario with different seeds) into one world and ticks them in
//! lockstep, so the schedule's fixed cost per tick is paid once for all of
//! them; every runner, lure and box carries its [`Heat`], and no system
//! lets one heat see another, so each heat's numbers are exactly those of
//! its race run alone.

use crate::scenario::{LureSpec, ModelSpec, RunnerCharacter};
use crate::track::{RaceLayout, StartBox, Track};
use bevy_ecs::prelude::*;
use glam::{DVec2, DVec3};
use rand::rngs::ChaCha8Rng;
use std::sync::Arc;

/// Marks the track entity.
#[derive(Component, Debug, Clone, Copy, Default)]
pub struct TrackEntity;

/// The built track (plan view, surface, rail index) and the race layout on
/// it, shared read-only by every system.
#[derive(Component, Debug, Clone)]
pub struct TrackGeometry {
    /// The track.
    pub track: Arc<Track>,
    /// Start line, finish post, boxes and lure path.
    pub layout: Arc<RaceLayout>,
}

/// Marks a starting-box entity.
#[derive(Component, Debug, Clone, Copy, Default)]
pub struct StartBoxEntity;

/// A starting box's geometry (its front opens at t = 0 for every box).
#[derive(Component, Debug, Clone, Copy)]
pub struct StartBoxState {
    /// Where the box is and which way it faces.
    pub geometry: StartBox,
}

/// The heat an entity belongs to: an index into [`RaceLogs`] (0 in a
/// world that holds one race).
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, serde::Serialize)]
pub struct Heat(pub usize);

/// Marks a runner entity. The per-tick state that starts at its default
/// comes with it (bevy's required components), so a runner is spawned with
/// only what needs values of its own (`sim::spawn`). The state of this
/// file's components is required here; a factor's or correction's own
/// state is required where the world is built
/// (`sim::spawn::require_runner_state`), so this file names no factor.
#[derive(Component, Debug, Clone, Copy, Default)]
#[require(Senses, VelocitySum, ReflexSum, TickStart, Landing, Forced, FallHazard, AskedTurn)]
pub struct Runner;

/// The turn rate a runner's factors ask for by choice this tick, rad/s
/// (positive to the left): written by the factor that turns it (v2, the
/// sight turn), read by v3 (the voluntary turn-rate limit); zero when no
/// factor asks (v2 left out of the race).
#[derive(Component, Debug, Clone, Copy, Default, PartialEq)]
pub struct AskedTurn(pub f64);

/// A runner's box number, 1 at the rail; the stable identity of a runner.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub struct BoxNumber(pub usize);

/// A runner's fixed traits.
#[derive(Component, Debug, Clone, serde::Serialize)]
pub struct Character(pub RunnerCharacter);

/// A runner's kinematic state at the end of the last tick.
#[derive(Component, Debug, Clone, Copy, Default, serde::Serialize)]
pub struct Kinematics {
    /// Position, m.
    pub position: DVec2,
    /// Velocity, m/s.
    pub velocity: DVec2,
    /// Speed `|velocity|`, m/s.
    pub speed: f64,
    /// Heading (direction of travel), rad, unwrapped.
    pub heading: f64,
    /// Unit vector of the heading, `(cos ψ, sin ψ)` (cached for the factors).
    pub direction: DVec2,
    /// Yaw rate over the last tick, rad/s (positive: turning left, toward
    /// the infield on this anticlockwise track).
    pub yaw_rate: f64,
    /// The lateral part of the acceleration the runner's own legs made
    /// over the last tick, m/s² (positive toward the left of its heading,
    /// the infield on this anticlockwise track): `v·ω` of its own turn,
    /// what the jerk limit of `sim::integrate` changes gradually.
    pub lateral_accel: f64,
    /// The part of [`Kinematics::lateral_accel`] the runner chose for its
    /// line (every factor but its avoidance), m/s²: what the voluntary jerk
    /// limit changes gradually.
    pub line_lateral_accel: f64,
    /// Time the runner left its box, s (meaningful once it is
    /// [`Running`]).
    pub start_time: f64,
}

/// Marks a runner that has left its box (added by
/// [`start_runners`](super::integrate::start_runners) once its reaction
/// time has passed). Every factor runs only for runners with this marker,
/// so a runner in its box keeps zero contributions without checking a flag.
#[derive(Component, Debug, Clone, Copy, Default)]
pub struct Running;

/// Where this tick's Euler step landed on the track, before the contacts,
/// the solid rails and the progress bookkeeping use it (written by
/// [`euler_step`](super::integrate::euler_step)).
#[derive(Component, Debug, Clone, Copy, Default)]
pub struct Landing {
    /// Position before the step, m (for the path length).
    pub from: DVec2,
    /// Track coordinates of the new position, m.
    pub coord: crate::track::TrackCoord,
    /// Unit tangent of the running line there.
    pub track_direction: DVec2,
}

/// The heading at the start of this tick's integration and the turn the
/// hard limit allows this tick (written by
/// [`apply_limits`](super::integrate::apply_limits), read by the solid
/// rails, which may turn the runner only within the same limit).
#[derive(Component, Debug, Clone, Copy, Default)]
pub struct TickStart {
    /// Heading before this tick, rad (unwrapped).
    pub heading: f64,
    /// Its unit vector.
    pub direction: DVec2,
    /// Largest heading change allowed this tick, rad.
    pub max_turn: f64,
}

/// What others forced on a runner this tick: the speed it lost (m/s, ≥ 0)
/// and the yaw rate it was turned at (rad/s, signed, positive to the left),
/// by its own avoidance of them (published by the avoidance factor) and by
/// contacts (added by the contact response). The check detector reads it,
/// so bookkeeping does not read a factor's internals.
#[derive(Component, Debug, Clone, Copy, Default, serde::Serialize)]
pub struct Forced {
    /// Speed lost to braking for others and to contacts this tick, m/s.
    pub braking: f64,
    /// Yaw rate forced by avoidance and contacts this tick, rad/s.
    pub swerve: f64,
}

/// Marks a runner that has fallen: it slides to a stop, does not finish and
/// stays on the track as an obstacle (it loses its [`Running`] marker, so
/// no factor acts on it).
#[derive(Component, Debug, Clone, Copy, Default, serde::Serialize)]
pub struct Fallen {
    /// Race time of the fall, s.
    pub time: f64,
}

/// A runner's own random stream for falls: one uniform draw per tick in
/// which an event could bring it down (seeded from the scenario seed and its
/// box number).
#[derive(Component, Debug)]
pub struct FallRng(pub ChaCha8Rng);

/// The chance a runner comes through this tick's events on its feet: the
/// product of `1 − p` over the events that could bring it down (reset each
/// tick by `sim::falls`).
#[derive(Component, Debug, Clone, Copy, serde::Serialize)]
pub struct FallHazard {
    /// Probability of staying up, in [0, 1].
    pub survive: f64,
}

impl Default for FallHazard {
    fn default() -> Self {
        Self { survive: 1.0 }
    }
}

impl FallHazard {
    /// Adds an event that brings the runner down with probability `p`.
    pub fn add(&mut self, p: f64) {
        self.survive *= 1.0 - p.clamp(0.0, 1.0);
    }
}

/// Where a runner is on the track and how far it has run.
#[derive(Component, Debug, Clone, Copy, Default, serde::Serialize)]
pub struct RaceProgress {
    /// Running-line `s` under the runner, m, in `[0, lap)`.
    pub s: f64,
    /// Lateral offset from the inside rail, m.
    pub rail_offset: f64,
    /// Distance run along the running line from the start line, m.
    pub distance: f64,
    /// `distance` one tick earlier, m (for finish interpolation).
    pub previous_distance: f64,
    /// Index of the track section under the runner.
    pub section: usize,
    /// Unit tangent of the running line at the runner's `s`.
    pub track_direction: DVec2,
    /// Finish time, s, interpolated within the tick; `None` until finished.
    pub finish_time: Option<f64>,
    /// Time at the finish post on the first pass (the first split), s,
    /// interpolated within the tick as the finish is; `None` until then,
    /// and for a race of at most one lap (whose first pass is its finish).
    pub first_split: Option<f64>,
    /// Highest speed so far, m/s.
    pub top_speed: f64,
    /// Length of the path actually run until the finish, m (the sum of
    /// each tick's step).
    pub path_length: f64,
    /// Largest |yaw rate| before finishing, rad/s.
    pub max_abs_yaw_rate: f64,
}

impl RaceProgress {
    /// The name of the section the runner is in, as `sections.csv` and
    /// `events.csv` name it (by race phase: the run from the boxes to the
    /// first bend is `home_straight`, whatever piece of track it is on).
    pub fn section_name(&self, geometry: &TrackGeometry) -> &'static str {
        geometry.track.sections()[self.section].name
    }

    /// The kind (straight or bend) of that section.
    pub fn section_kind(&self, geometry: &TrackGeometry) -> crate::track::SectionKind {
        geometry.track.sections()[self.section].kind
    }
}

/// What a runner perceives this tick (written by the sense set).
#[derive(Component, Debug, Clone, Default, serde::Serialize)]
pub struct Senses {
    /// Point the runner looks at along the lure path, m.
    pub sight_point: DVec2,
    /// Direction from the runner to the sight point, rad (unwrapped near
    /// the runner's heading).
    pub sight_heading: f64,
    /// Unit vector toward the sight point.
    pub sight_direction: DVec2,
    /// Straight-line distance to the lure, m.
    pub lure_distance: f64,
    /// Along-track distance from the runner to the lure, m.
    pub lure_gap: f64,
    /// Upward unit normal of the surface triangle under the runner.
    pub surface_normal: DVec3,
    /// Banking angle of that triangle, rad.
    pub bank_angle: f64,
    /// Index of that triangle, if the runner is on the surface.
    pub surface_triangle: Option<usize>,
    /// Hardness multiplier of the surface zone under the runner.
    pub hardness: f64,
    /// Friction multiplier of the surface zone under the runner.
    pub friction: f64,
    /// Outward unit normal of the track at the runner (toward the fence).
    pub outward: DVec2,
    /// Rail offset of the runner's preferred line (its running style), m.
    pub preferred_line: f64,
    /// The share of its grip the curvature at its sight point asks at its
    /// speed, `v²·κ/(μ·g)` capped at 1, dimensionless (0 with no bend in
    /// sight, or the boxes' own bend in the start phase).
    pub bend_demand: f64,
    /// The speed the runner picks for the curvature at its sight point,
    /// m/s (`sim::sense::bend_speed`; `None` when nothing ahead limits
    /// it): its stride eases off above it.
    pub bend_speed: Option<f64>,
    /// How far across (m) the sight point may lie from the runner's own
    /// line this tick: `lane_change·L` (a bend in sight) or
    /// `lane_change_straight·L`. What moves a runner toward its line.
    pub line_reach: f64,
    /// Room between the runner's body and the outside fence, m
    /// (`width − rail_offset − body_radius`, at most the track's width):
    /// how far out it can still pass a runner ahead (`sim::factors::avoidance`).
    pub fence_room: f64,
    /// Runners within the avoidance radius, by box number.
    pub neighbours: Vec<Neighbour>,
}

/// Another runner near this one.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Neighbour {
    /// Its box number.
    pub box_number: usize,
    /// Its position relative to this runner, m.
    pub offset: DVec2,
    /// Its velocity, m/s.
    pub velocity: DVec2,
    /// Its unit heading (its body is a capsule along it, `sim::body`).
    pub direction: DVec2,
}

/// The sum of all registered factors this tick: the velocity the reducer
/// integrates, m/s, before its limits.
#[derive(Component, Debug, Clone, Copy, Default)]
pub struct VelocitySum(pub DVec2);

/// The part of [`VelocitySum`] from the [`Reflex`](crate::sim::FactorKind::Reflex)
/// factors this tick, m/s: the integrator limits the rest (the gait's line)
/// by the jerk limit and adds this on top, within the grip.
#[derive(Component, Debug, Clone, Copy, Default)]
pub struct ReflexSum(pub DVec2);

/// A runner's own random stream (v7), seeded from the scenario seed and the
/// box number.
#[derive(Component, Debug)]
pub struct StrideRng {
    /// The generator.
    pub rng: ChaCha8Rng,
    /// Stride thrust variation of the current stride, relative.
    pub current: f64,
    /// Phase of the current stride in `[0, 1)`.
    pub phase: f64,
}

/// Counts of each kind of congestion event, in one track section or a
/// whole race.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct EventCounts {
    /// Bumps (two bodies first touching).
    pub bumps: u32,
    /// Checks (a forced loss of speed, or a forced swerve).
    pub checks: u32,
    /// Crowding episodes (squeezed with less lateral room than the body needs).
    pub crowds: u32,
    /// Falls.
    pub falls: u32,
    /// Meetings with the outside fence.
    pub fences: u32,
}

impl EventCounts {
    /// Adds one event of `kind`.
    pub fn add(&mut self, kind: EventKind) {
        match kind {
            EventKind::Bump => self.bumps += 1,
            EventKind::Check => self.checks += 1,
            EventKind::Crowd => self.crowds += 1,
            EventKind::Fall => self.falls += 1,
            EventKind::Fence => self.fences += 1,
        }
    }

    /// The count of `kind`.
    pub fn of(&self, kind: EventKind) -> u32 {
        match kind {
            EventKind::Bump => self.bumps,
            EventKind::Check => self.checks,
            EventKind::Crowd => self.crowds,
            EventKind::Fall => self.falls,
            EventKind::Fence => self.fences,
        }
    }
}

/// Congestion counters and the state of the detectors.
#[derive(Component, Debug, Clone, Default, serde::Serialize)]
pub struct Congestion {
    /// Bumps this runner took part in.
    pub bumps: u32,
    /// Checks this runner suffered.
    pub checks: u32,
    /// Crowding episodes this runner suffered.
    pub crowds: u32,
    /// Whether it fell.
    pub fell: bool,
    /// Meetings with the outside fence (`sim::fence`).
    pub fences: u32,
    /// This runner's events by track section index, one entry per section
    /// of the track.
    pub by_section: Vec<EventCounts>,
    /// Whether a crowding episode is in progress.
    pub in_crowd: bool,
    /// Since when a crowded runner has had the lateral room it needs, s
    /// (NaN while it has not; the episode ends after `check_window` of
    /// room).
    #[serde(skip)]
    pub roomy_since: f64,
    /// Recent (speed, avoidance braking) samples over the check window.
    #[serde(skip)]
    pub window: std::collections::VecDeque<(f64, f64)>,
    /// Whether a check is in progress (not counted again until it clears).
    pub in_check: bool,
    /// Whether a forced swerve (a check) is in progress.
    pub in_swerve: bool,
    /// Sum of the avoidance braking over the window, m/s.
    pub braked: f64,
}

/// Marks the lure entity.
#[derive(Component, Debug, Clone, Copy, Default)]
pub struct Lure;

/// Phase of the lure drive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub enum LurePhase {
    /// From the box opening until the separation first reaches the target:
    /// speed rises at the starting acceleration.
    #[default]
    Starting,
    /// Afterwards: speed follows the rule table at the maintaining
    /// acceleration.
    Maintaining,
}

/// The lure's state.
#[derive(Component, Debug, Clone, Copy, Default, serde::Serialize)]
pub struct LureState {
    /// Position, m.
    pub position: DVec2,
    /// Speed along its path, m/s.
    pub speed: f64,
    /// Distance along the running line from the start line, m (negative
    /// during the run-up).
    pub distance: f64,
    /// Along-track distance from the leader to the lure, m.
    pub separation: f64,
    /// Drive phase.
    pub phase: LurePhase,
}

/// The lure's driving parameters.
#[derive(Component, Debug, Clone)]
pub struct LureDrive {
    /// The scenario's lure section (rule table, accelerations).
    pub spec: LureSpec,
    /// Pace of the field the rule table is scaled to: the mean top speed of
    /// the race's runners, m/s (see `sim::lure`).
    pub pace: f64,
    /// The rule table's reference speed `X_ref`, m/s (see `sim::lure`).
    pub reference_speed: f64,
}

/// The race clock.
#[derive(Resource, Debug, Clone, Copy, Default)]
pub struct RaceClock {
    /// Ticks completed.
    pub tick: u64,
    /// Race time at the end of the current tick, s (0 = boxes open).
    pub time: f64,
    /// Time step, s.
    pub dt: f64,
}

/// Race-wide parameters the systems read (the time step is
/// [`RaceClock::dt`], and only there).
#[derive(Resource, Debug, Clone)]
pub struct RaceParams {
    /// Calibrated model constants.
    pub model: ModelSpec,
    /// Race distance, m.
    pub distance: f64,
    /// Minimum speed once running, m/s.
    pub min_speed: f64,
    /// Distance from the start line to the finish post on its first pass,
    /// m: the race distance less one lap at the running line; `None` for a
    /// race of at most one lap.
    pub split_distance: Option<f64>,
}

/// One congestion event.
#[derive(Debug, Clone, PartialEq)]
pub struct CongestionEvent {
    /// Tick it happened in.
    pub tick: u64,
    /// Race time, s.
    pub time: f64,
    /// `bump`, `check`, `crowd`, `fall` or `fence`.
    pub kind: EventKind,
    /// The runner (the lower box of a bump; the one checked, crowded or
    /// fallen otherwise).
    pub box_a: usize,
    /// The other runner of a bump; the nearest runner squeezing a crowded
    /// one; none for a check or a fall.
    pub box_b: Option<usize>,
    /// Where, m.
    pub position: DVec2,
    /// Distance run by `box_a` when it happened, m.
    pub distance: f64,
    /// Track section name.
    pub section: &'static str,
    /// How severe: a bump's relative normal speed (m/s), a check's speed
    /// lost (m/s) or forced yaw rate (rad/s, a swerve), a crowd's lateral
    /// room lacking (m), a fall's speed at the fall (m/s), a fence
    /// meeting's speed into the fence (m/s).
    pub severity: f64,
}

/// Kind of congestion event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EventKind {
    /// Two runners' bodies first touched.
    Bump,
    /// A runner was forced to lose speed, or to swerve, by another.
    Check,
    /// A runner was squeezed with less lateral room than its body needs.
    Crowd,
    /// A runner fell.
    Fall,
    /// A runner met the outside fence (`sim::fence`).
    Fence,
}

impl EventKind {
    /// The four kinds of interference between runners, in file order (the
    /// congestion the sections' columns, plots and marks count).
    pub const ALL: [Self; 4] = [Self::Bump, Self::Check, Self::Crowd, Self::Fall];
    /// Every kind an event file may hold: [`Self::ALL`] and the fence.
    pub const EVERY: [Self; 5] = [Self::Bump, Self::Check, Self::Crowd, Self::Fall, Self::Fence];

    /// Name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bump => "bump",
            Self::Check => "check",
            Self::Crowd => "crowd",
            Self::Fall => "fall",
            Self::Fence => "fence",
        }
    }
}

/// Race-level bookkeeping of one heat: events of this tick, pairs in
/// contact, totals.
#[derive(Debug, Clone, Default)]
pub struct RaceLog {
    /// Events of the current tick (cleared at the start of each tick).
    pub events: Vec<CongestionEvent>,
    /// Pairs `(box_a, box_b)` whose bodies overlap now.
    pub contacts: Vec<(usize, usize)>,
    /// Events so far, by kind.
    pub totals: EventCounts,
    /// Every event so far, in the order logged.
    pub history: Vec<CongestionEvent>,
    /// Time the last runner finished, s.
    pub all_finished_at: Option<f64>,
}

impl RaceLog {
    /// Logs `event` this tick and counts it in the race's totals.
    pub fn push(&mut self, event: CongestionEvent) {
        self.totals.add(event.kind);
        self.history.push(event.clone());
        self.events.push(event);
    }
}

/// Every heat's [`RaceLog`], indexed by [`Heat`].
#[derive(Resource, Debug, Clone, Default)]
pub struct RaceLogs(pub Vec<RaceLog>);
