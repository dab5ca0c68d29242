//! Inspecting entities: every registered component of an entity as JSON.
//!
//! A component type is registered once ([`InspectRegistry::register`], or
//! [`Race::register_inspect`](super::Race::register_inspect)) and then shows
//! up in `greyhound-sim inspect` and [`Race::inspect`](super::Race::inspect)
//! for every entity that has it, with no more code. Velocity factors are
//! registered automatically by `add_factor`, under their factor names.

use super::components::{BoxNumber, Character, Congestion, Kinematics, LureState, RaceProgress, Senses, VelocitySum};
use bevy_ecs::prelude::*;
use bevy_ecs::world::EntityRef;
use serde::Serialize;
use serde_json::Value;

/// One inspectable component: its name and how to read it as JSON.
#[derive(Clone, Copy)]
pub struct InspectEntry {
    /// Name shown for the component.
    pub name: &'static str,
    /// Reads the component from an entity, if it has one.
    pub read: fn(&EntityRef) -> Option<Value>,
}

impl std::fmt::Debug for InspectEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}

/// The inspectable component types, in registration order.
#[derive(Resource, Debug, Clone, Default)]
pub struct InspectRegistry {
    entries: Vec<InspectEntry>,
}

fn read_as_json<C: Component + Serialize>(e: &EntityRef) -> Option<Value> {
    e.get::<C>().and_then(|c| serde_json::to_value(c).ok())
}

impl InspectRegistry {
    /// The registry with the built-in components.
    pub fn with_builtins() -> Self {
        let mut r = Self::default();
        r.register::<BoxNumber>("box");
        r.register::<Character>("character");
        r.register::<Kinematics>("kinematics");
        r.register::<RaceProgress>("progress");
        r.register::<Senses>("senses");
        r.register::<Congestion>("congestion");
        r.register::<LureState>("lure");
        r
    }

    /// Registers component `C` under `name` (a second registration of the
    /// same name is ignored).
    pub fn register<C: Component + Serialize>(&mut self, name: &'static str) {
        if !self.entries.iter().any(|e| e.name == name) {
            self.entries.push(InspectEntry {
                name,
                read: read_as_json::<C>,
            });
        }
    }

    /// Registers a reader directly (used for velocity factors).
    pub fn register_reader(&mut self, name: &'static str, read: fn(&EntityRef) -> Option<Value>) {
        if !self.entries.iter().any(|e| e.name == name) {
            self.entries.push(InspectEntry { name, read });
        }
    }

    /// Every registered component of `entity`, by name.
    pub fn inspect(&self, entity: &EntityRef) -> serde_json::Map<String, Value> {
        self.entries
            .iter()
            .filter_map(|e| (e.read)(entity).map(|v| (e.name.to_string(), v)))
            .collect()
    }
}

/// The velocity sum as JSON, for the inspector.
pub fn velocity_sum(e: &EntityRef) -> Option<Value> {
    e.get::<VelocitySum>().map(|v| serde_json::json!([v.0.x, v.0.y]))
}
