//! The velocity-factor contract and the registry the reducer sums over.
//!
//! Paper eq. 1: the velocity at the next step is the superposition
//! `V = V(v1) + … + V(v9)` of independent factor contributions. Here each
//! runner factor is a component holding its contribution (m/s, horizontal
//! plane) to the next tick's velocity, written by one system in
//! [`RaceSystems::Factors`](super::RaceSystems::Factors). The reducer never
//! names a factor: [`sum_eight`] is instantiated with the eight built-in
//! factor types and sets the sum, then [`accumulate`] adds each factor a
//! user registers, in registration order; the registry also tells recorders
//! the factor names and how to read them.

use super::components::VelocitySum;
use bevy_ecs::prelude::*;
use bevy_ecs::world::EntityRef;
use glam::DVec2;

/// A velocity factor component: one contribution to a runner's next
/// velocity, m/s.
pub trait VelocityFactor: Component + Default + Send + Sync + 'static {
    /// Snake-case name, used for the `<name>_x,<name>_y` columns and the
    /// inspector.
    const NAME: &'static str;
    /// The contribution, m/s.
    fn velocity(&self) -> DVec2;
}

/// Declares a factor component: a newtype over its contribution (m/s).
macro_rules! velocity_factor {
    ($(#[$meta:meta])* $ty:ident, $name:literal) => {
        $(#[$meta])*
        #[derive(bevy_ecs::component::Component, Debug, Clone, Copy, Default, PartialEq)]
        pub struct $ty(pub glam::DVec2);

        impl $crate::sim::VelocityFactor for $ty {
            const NAME: &'static str = $name;
            fn velocity(&self) -> glam::DVec2 {
                self.0
            }
        }
    };
}
pub(crate) use velocity_factor;

/// Sets each runner's [`VelocitySum`] to the sum of eight factors, in the
/// order of the type parameters. [`Race`](super::Race) sums its eight
/// built-in factors with this one system rather than eight [`accumulate`]
/// systems (the result is the same sum in the same order; a system costs
/// ~70 ns per tick to dispatch).
#[allow(clippy::type_complexity, clippy::many_single_char_names)]
pub fn sum_eight<A, B, C, D, E, F, G, H>(mut runners: Query<(&A, &B, &C, &D, &E, &F, &G, &H, &mut VelocitySum)>)
where
    A: VelocityFactor,
    B: VelocityFactor,
    C: VelocityFactor,
    D: VelocityFactor,
    E: VelocityFactor,
    F: VelocityFactor,
    G: VelocityFactor,
    H: VelocityFactor,
{
    for (a, b, c, d, e, f, g, h, mut sum) in &mut runners {
        sum.0 = DVec2::ZERO
            + a.velocity()
            + b.velocity()
            + c.velocity()
            + d.velocity()
            + e.velocity()
            + f.velocity()
            + g.velocity()
            + h.velocity();
    }
}

/// Adds factor `F`'s contribution to each runner's [`VelocitySum`].
pub fn accumulate<F: VelocityFactor>(mut runners: Query<(&F, &mut VelocitySum)>) {
    for (factor, mut sum) in &mut runners {
        sum.0 += factor.velocity();
    }
}

/// One registered factor: its name and how to read it from an entity.
#[derive(Clone, Copy)]
pub struct FactorEntry {
    /// Snake-case name.
    pub name: &'static str,
    /// Reads the factor's contribution from a runner entity, m/s.
    pub read: fn(&EntityRef) -> Option<DVec2>,
    /// Inserts the factor's default component on a runner.
    pub insert: fn(&mut EntityWorldMut),
}

impl std::fmt::Debug for FactorEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FactorEntry").field("name", &self.name).finish()
    }
}

/// Every factor registered with a race, in summation order.
#[derive(Resource, Debug, Clone, Default)]
pub struct FactorRegistry {
    entries: Vec<FactorEntry>,
}

impl FactorRegistry {
    /// Registers `F`; returns its slot (summation position), or `None` if a
    /// factor of that name is already registered.
    pub fn register<F: VelocityFactor>(&mut self) -> Option<usize> {
        if self.entries.iter().any(|e| e.name == F::NAME) {
            return None;
        }
        self.entries.push(FactorEntry {
            name: F::NAME,
            read: |e| e.get::<F>().map(VelocityFactor::velocity),
            insert: |e| {
                e.insert(F::default());
            },
        });
        Some(self.entries.len() - 1)
    }

    /// The registered factors, in summation order.
    pub fn entries(&self) -> &[FactorEntry] {
        &self.entries
    }

    /// The factor names, in summation order.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.entries.iter().map(|e| e.name)
    }
}
