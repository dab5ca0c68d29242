//! The race simulation: a `bevy_ecs` world and one schedule per tick.
//!
//! Each tick runs the sets of [`RaceSystems`] in this order, chained here
//! and nowhere else:
//!
//! 1. `Clock`: advance the race clock, clear the tick's events;
//! 2. `Sense`: what each runner perceives (neighbours, sight point, surface);
//! 3. `Factors`: one system per velocity factor v1-v8 (`factors`), each
//!    writing its own component;
//! 4. `Reduce`: sum the registered factors in registration order (the
//!    built-in eight in one [`factor::sum_eight`] system, each user factor
//!    in its own [`factor::accumulate`]), limit and integrate;
//! 5. `Lure`: v9, the lure;
//! 6. `Bookkeeping`: sections, finishes, bumps and checks;
//! 7. `Record`: the snapshot recorders read (only when recorders are
//!    attached).
//!
//! The executor is single-threaded and ambiguity detection is an error, so
//! two systems with conflicting access and no order between them make the
//! schedule fail to build rather than run in an arbitrary order.

pub mod bookkeeping;
pub mod components;
pub mod factor;
pub mod factors;
pub mod inspect;
pub mod lure;
mod outcome;
mod race;
pub mod record;
pub mod reduce;
pub mod sense;

pub use factor::{FactorRegistry, VelocityFactor};
pub use inspect::EntitySelector;
pub use outcome::{RaceOutcome, RunnerResult};
pub use race::Race;
pub use record::{Recorder, TickSnapshot};

use bevy_ecs::schedule::SystemSet;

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
    /// Set the velocity sums to the built-in factors' total.
    Sum,
    /// Add each user factor (one [`AccumulateSlot`] per factor).
    Accumulate,
    /// Limits and explicit Euler.
    Integrate,
}

/// The position of one factor in the summation order (the built-in eight
/// take slots 0-7; a user factor's accumulate system is in its slot).
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct AccumulateSlot(pub usize);
