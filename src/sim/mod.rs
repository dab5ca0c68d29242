//! The race simulation: a `bevy_ecs` world and one schedule per tick.
//!
//! Each tick runs the sets of [`RaceSystems`] in this order, chained here
//! and nowhere else:
//!
//! 1. `Clock`: advance the race clock, clear the tick's events, start the
//!    runners whose reaction time has passed (`integrate::start_runners`);
//! 2. `Sense`: what each runner perceives (neighbours, sight point, surface);
//! 3. `Factors`: one system per velocity factor v1-v8 (`factors`), each
//!    writing its own change of velocity, for the [`Running`](components::Running) runners;
//! 4. `Reduce`: sum the current velocity and the registered factors in
//!    registration order (the built-ins in one
//!    [`factors::sum_built_ins`] system, each user factor in its own
//!    [`factor::accumulate`]), then the integrator's chain
//!    ([`integrate::IntegrateSystems`]: limits, Euler step, solid rails,
//!    track progress);
//! 5. `Lure`: v9, the lure;
//! 6. `Bookkeeping`: sections and finishes, each runner's lateral jerk
//!    (`jerk`), contacts and bumps (`contact`), checks, falls, crowding;
//! 7. `Record`: the snapshot recorders read (only when recorders are
//!    attached).
//!
//! The executor is single-threaded and ambiguity detection is an error, so
//! two systems with conflicting access and no order between them make the
//! schedule fail to build rather than run in an arbitrary order.
//!
//! A world holds one race, or several heats of one scenario for a batch
//! (`heats`); the same schedule runs both.

pub mod body;
pub mod bookkeeping;
pub mod components;
pub mod contact;
pub mod crowding;
pub mod factor;
pub mod factors;
pub mod falls;
pub mod fence;
mod field;
pub mod heats;
pub mod inspect;
pub mod integrate;
pub mod jerk;
pub mod lure;
mod outcome;
mod race;
pub mod record;
pub mod sense;
mod spawn;
pub mod tolerance;

pub use factor::{FactorKind, FactorRegistry, VelocityFactor};
pub use inspect::EntitySelector;
pub use outcome::{RaceOutcome, RunnerResult};
pub use race::Race;
pub use record::{Recorder, TickSnapshot};

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings, SingleThreadedExecutor, SystemSet};
use bookkeeping::{begin_tick, detect_checks, sections_and_finishes};
use contact::{log_bumps, resolve_contacts};
use crowding::detect_crowding;
use factors::sum_built_ins;
use falls::{clear_fallen_factors, falls};
use fence::log_fence_contacts;
use integrate::{
    IntegrateSystems, apply_limits, euler_step, slide_fallen, solid_rails, start_runners, track_progress_step,
};
use jerk::lateral_jerk;
use lure::drive_lure;
use sense::sense;

/// The ordered stages of a tick.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RaceSystems {
    /// Advance the clock.
    Clock,
    /// Perception: neighbours, sight point, track lookups.
    Sense,
    /// The velocity factors (user factors go here too).
    Factors,
    /// Sum, limit, integrate.
    Reduce,
    /// The lure (v9).
    Lure,
    /// Finishes and congestion events.
    Bookkeeping,
    /// Snapshot for recorders.
    Record,
}

/// The ordered steps inside [`RaceSystems::Reduce`].
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ReduceSystems {
    /// Set the velocity sums to the velocity plus the built-in factors.
    Sum,
    /// Add each user factor (one [`AccumulateSlot`] per factor).
    Accumulate,
    /// Limits, explicit Euler, contact, rails, progress
    /// ([`IntegrateSystems`]; the start runs in `Clock`).
    Integrate,
}

/// The position of one factor in the summation order (the built-ins take
/// the first slots; a user factor's accumulate system is in its slot).
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct AccumulateSlot(pub usize);

/// The tick's schedule with the sets chained and the systems that are not
/// factors in place; [`Race`] registers the factors and their sum.
fn tick_schedule() -> Schedule {
    let mut schedule = Schedule::default();
    schedule.set_executor(SingleThreadedExecutor::new());
    // The built-in systems that queue commands (`clear_fallen_factors`,
    // `start_runners`, `falls`)
    // are each followed by another, so an automatic sync point applies
    // them; the end-of-tick pass over every system's command buffer is
    // skipped until a user adds systems of their own.
    schedule.set_apply_final_deferred(false);
    schedule.set_build_settings(ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..Default::default()
    });
    schedule.configure_sets(
        (
            RaceSystems::Clock,
            RaceSystems::Sense,
            RaceSystems::Factors,
            RaceSystems::Reduce,
            RaceSystems::Lure,
            RaceSystems::Bookkeeping,
            RaceSystems::Record,
        )
            .chain(),
    );
    schedule.configure_sets(
        (ReduceSystems::Sum, ReduceSystems::Accumulate, ReduceSystems::Integrate)
            .chain()
            .in_set(RaceSystems::Reduce),
    );
    schedule.configure_sets(
        (
            IntegrateSystems::Limits,
            IntegrateSystems::Step,
            IntegrateSystems::Contact,
            IntegrateSystems::Rails,
            IntegrateSystems::Progress,
        )
            .chain()
            .in_set(ReduceSystems::Integrate),
    );
    schedule.add_systems((
        (begin_tick, clear_fallen_factors, start_runners)
            .chain()
            .in_set(RaceSystems::Clock),
        sense.in_set(RaceSystems::Sense),
        sum_built_ins.in_set(ReduceSystems::Sum),
        (apply_limits, slide_fallen).chain().in_set(IntegrateSystems::Limits),
        euler_step.in_set(IntegrateSystems::Step),
        resolve_contacts.in_set(IntegrateSystems::Contact),
        solid_rails.in_set(IntegrateSystems::Rails),
        track_progress_step.in_set(IntegrateSystems::Progress),
        drive_lure.in_set(RaceSystems::Lure),
        (
            sections_and_finishes,
            lateral_jerk,
            log_bumps,
            detect_checks,
            falls,
            detect_crowding,
            log_fence_contacts,
        )
            .chain()
            .in_set(RaceSystems::Bookkeeping),
    ));
    schedule
}
