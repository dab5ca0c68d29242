//! The velocity-factor contract and the one registry of factors.
//!
//! Paper eq. 1: the velocity at the next step is the superposition
//! `V = V(v1) + … + V(v9)` of independent factor contributions. Here the
//! reducer starts each runner's sum from its current velocity `v`, and every
//! factor is a component holding only its own **change** of velocity this
//! tick (m/s, horizontal plane), written by one system in
//! [`RaceSystems::Factors`](super::RaceSystems::Factors):
//!
//! `V = v + Δv1 + … + Δv8 (+ user factors)`.
//!
//! So each factor column of `runners.csv` reads on its own, and removing a
//! factor removes only its effect. The built-in factors are summed by one
//! system (`factors::sum_built_ins`); [`accumulate`] adds each factor a user
//! registers, in registration order. What the integrator's limits and the
//! solid rails then change is recorded as two more columns (`limits`,
//! `rails`; see `sim::integrate`), so a tick's columns add up to its change
//! of velocity.
//!
//! [`FactorRegistry`] is the one list of what a race sums and records: the
//! recorders' columns, the inspector and the fault report all read it.

use super::components::{ReflexSum, VelocitySum};
use crate::error::SimError;
use bevy_ecs::prelude::*;
use bevy_ecs::system::ScheduleSystem;
use bevy_ecs::world::EntityRef;
use glam::DVec2;

/// What the built-in factors are registered with (the race): the list in
/// `sim::factors` names only this, not the race that implements it, so the
/// factors do not depend on the race that runs them.
pub(crate) trait RegisterFactor {
    /// Registers factor `F`, computed by `system`; its slot in the sum.
    fn register_factor<F: VelocityFactor, M>(
        &mut self,
        system: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> Result<usize, SimError>;

    /// Registers factor `F` left out of the race: its component (zero) and
    /// column, its slot in the sum, but no system computing it.
    fn register_idle_factor<F: VelocityFactor>(&mut self) -> Result<usize, SimError>;
}

/// What kind of change a factor makes, which decides how the integrator
/// limits it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FactorKind {
    /// Part of the line the runner chooses to run (its stride, its aim at
    /// the lure, its turn): the gait's lateral jerk limit applies to it
    /// (`model.lateral_jerk_limit`).
    Gait,
    /// A reflex or a push from outside (a dodge of another runner or of the
    /// rail, the camber's slope, the ground's unevenness): added on top of
    /// the gait-limited line, within the grip only.
    Reflex,
}

/// A velocity factor component: one change of a runner's velocity this
/// tick, m/s.
pub trait VelocityFactor: Component + Default + Send + Sync + 'static {
    /// Snake-case name, used for the `<name>_x,<name>_y` columns and the
    /// inspector.
    const NAME: &'static str;
    /// How the integrator limits it: [`FactorKind::Gait`] unless declared
    /// otherwise.
    const KIND: FactorKind = FactorKind::Gait;
    /// The change of velocity, m/s.
    fn velocity(&self) -> DVec2;
}

/// Declares a factor component: a newtype over its change of velocity
/// (m/s) implementing [`VelocityFactor`](crate::sim::VelocityFactor).
///
/// ```
/// greyhound_sim::velocity_factor!(
///     /// A gust from the infield, m/s.
///     GustFactor,
///     "gust"
/// );
/// greyhound_sim::velocity_factor!(
///     /// A flinch from a noise, m/s: a reflex, not part of the gait.
///     FlinchFactor,
///     "flinch",
///     Reflex
/// );
/// use greyhound_sim::sim::{FactorKind, VelocityFactor};
/// assert_eq!(GustFactor::NAME, "gust");
/// assert_eq!(GustFactor::KIND, FactorKind::Gait);
/// assert_eq!(FlinchFactor::KIND, FactorKind::Reflex);
/// ```
///
/// The optional third argument is its [`FactorKind`](crate::sim::FactorKind)
/// (`Gait`, the default, or `Reflex`).
///
/// Its paths go through this crate (`greyhound_sim::bevy_ecs`,
/// `greyhound_sim::glam`), so the crate using it needs no dependency of its
/// own on either.
#[macro_export]
macro_rules! velocity_factor {
    ($(#[$meta:meta])* $ty:ident, $name:literal) => {
        $crate::velocity_factor!($(#[$meta])* $ty, $name, Gait);
    };
    ($(#[$meta:meta])* $ty:ident, $name:literal, $kind:ident) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, Default, PartialEq)]
        pub struct $ty(pub $crate::glam::DVec2);

        // By hand, not derived: the derive names `bevy_ecs` from the
        // user's own dependencies.
        impl $crate::bevy_ecs::component::Component for $ty {
            const STORAGE_TYPE: $crate::bevy_ecs::component::StorageType =
                $crate::bevy_ecs::component::StorageType::Table;
            type Mutability = $crate::bevy_ecs::component::Mutable;
        }

        impl $crate::sim::VelocityFactor for $ty {
            const NAME: &'static str = $name;
            const KIND: $crate::sim::FactorKind = $crate::sim::FactorKind::$kind;
            fn velocity(&self) -> $crate::glam::DVec2 {
                self.0
            }
        }
    };
}
pub(crate) use velocity_factor;

/// Adds factor `F`'s change of velocity to each runner's [`VelocitySum`]
/// (and, for a [`FactorKind::Reflex`], to its [`ReflexSum`] too).
pub fn accumulate<F: VelocityFactor>(
    mut runners: Query<(&F, &mut VelocitySum, &mut ReflexSum), With<super::components::Running>>,
) {
    for (factor, mut sum, mut reflex) in &mut runners {
        sum.0 += factor.velocity();
        if F::KIND == FactorKind::Reflex {
            reflex.0 += factor.velocity();
        }
    }
}

/// One registered column: its name and how to read it from an entity.
#[derive(Clone, Copy)]
pub struct FactorEntry {
    /// Snake-case name.
    pub name: &'static str,
    /// Reads the change of velocity from a runner entity, m/s.
    pub read: fn(&EntityRef) -> Option<DVec2>,
    /// Zeroes it on a runner that no factor acts on any more (a fall).
    pub clear: fn(&mut bevy_ecs::system::EntityCommands),
}

impl std::fmt::Debug for FactorEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FactorEntry").field("name", &self.name).finish()
    }
}

impl FactorEntry {
    fn of<F: VelocityFactor>() -> Self {
        Self {
            name: F::NAME,
            read: |e| e.get::<F>().map(VelocityFactor::velocity),
            clear: |e| {
                e.insert(F::default());
            },
        }
    }
}

/// Every factor registered with a race, in summation order, then the
/// integrator's corrections (recorded, not summed).
#[derive(Resource, Debug, Clone, Default)]
pub struct FactorRegistry {
    factors: Vec<FactorEntry>,
    corrections: Vec<FactorEntry>,
}

impl FactorRegistry {
    /// Registers factor `F`; returns its slot (summation position). A name
    /// already taken (by a factor or a correction) is refused with a
    /// message naming it.
    pub fn register<F: VelocityFactor>(&mut self) -> Result<usize, String> {
        self.check_free(F::NAME)?;
        self.factors.push(FactorEntry::of::<F>());
        Ok(self.factors.len() - 1)
    }

    /// Registers correction `F`: recorded after the factors, not summed.
    pub fn register_correction<F: VelocityFactor>(&mut self) -> Result<(), String> {
        self.check_free(F::NAME)?;
        self.corrections.push(FactorEntry::of::<F>());
        Ok(())
    }

    fn check_free(&self, name: &str) -> Result<(), String> {
        if self.columns().any(|e| e.name == name) {
            return Err(format!("a factor named `{name}` is already registered"));
        }
        Ok(())
    }

    /// The registered factors, in summation order.
    pub fn factors(&self) -> &[FactorEntry] {
        &self.factors
    }

    /// Every recorded column: the factors in summation order, then the
    /// corrections.
    pub fn columns(&self) -> impl Iterator<Item = &FactorEntry> + '_ {
        self.factors.iter().chain(&self.corrections)
    }

    /// The column names, in [`Self::columns`] order.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.columns().map(|e| e.name)
    }
}
