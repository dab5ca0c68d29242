//! The race's entities, spawned from a scenario: the start boxes, the
//! runners (with their characters drawn from the seed), the lure and the
//! track, plus the resources every system reads.

use super::components::*;
use super::factor::FactorRegistry;
use super::factors::RailNeighbourhood;
use super::inspect::InspectRegistry;
use super::record::{SnapshotEveryTick, TickSnapshot};
use super::reduce::RuntimeFault;
use crate::scenario::{Scenario, resolve_runners};
use crate::track::{RaceLayout, Track};
use bevy_ecs::prelude::*;
use glam::DVec2;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::{Distribution, Uniform};
use std::sync::Arc;

/// Random stream of the per-runner stride variation (v7); box `k` uses word
/// position `k·2^32` of it.
pub const STRIDE_STREAM: u64 = 2;

/// A world holding the race of `scenario` (validated) on `track` before
/// its first tick. The factor components are added when the factors are
/// registered.
pub(super) fn race_world(scenario: &Scenario, track: Arc<Track>) -> World {
    let layout = Arc::new(RaceLayout::new(
        &track,
        scenario.race.distance,
        &scenario.boxes,
        &scenario.lure,
    ));
    let mut world = World::new();
    world.insert_resource(RaceClock {
        tick: 0,
        time: 0.0,
        dt: scenario.simulation.dt,
    });
    world.insert_resource(RaceParams {
        model: scenario.model.clone(),
        distance: scenario.race.distance,
        min_speed: scenario.runners.min_speed,
        dt: scenario.simulation.dt,
    });
    world.insert_resource(RaceLog::default());
    world.insert_resource(RuntimeFault::default());
    world.insert_resource(FactorRegistry::default());
    world.insert_resource(InspectRegistry::with_builtins());
    world.insert_resource(TickSnapshot::default());
    world.insert_resource(SnapshotEveryTick(false));

    for b in &layout.boxes {
        world.spawn((
            StartBoxEntity,
            StartBoxState {
                geometry: *b,
                open: true,
            },
        ));
    }
    let characters = resolve_runners(scenario);
    let pace = characters.iter().map(|c| c.top_speed).sum::<f64>() / characters.len().max(1) as f64;
    for c in characters {
        let b = layout.boxes[c.box_number - 1];
        let mut rng = ChaCha8Rng::seed_from_u64(scenario.simulation.seed);
        rng.set_stream(STRIDE_STREAM);
        rng.set_word_pos(u128::from(c.box_number as u64) << 32);
        let phase = Uniform::new(0.0, 1.0).expect("valid range").sample(&mut rng);
        world.spawn((
            (Runner, BoxNumber(c.box_number), Character(c)),
            Kinematics {
                position: b.position,
                heading: b.heading,
                direction: DVec2::from_angle(b.heading),
                ..Default::default()
            },
            RaceProgress {
                s: b.coord.s,
                rail_offset: b.coord.n,
                section: track.section_index_at(b.coord.s),
                track_direction: track.line().pose(b.coord.s).direction,
                ..Default::default()
            },
            Senses::default(),
            VelocitySum::default(),
            StrideRng {
                rng,
                current: 0.0,
                phase,
            },
            Congestion::default(),
            RailNeighbourhood::default(),
        ));
    }
    let start = layout.start_s;
    world.spawn((
        Lure,
        LureDrive {
            spec: scenario.lure.clone(),
            pace,
        },
        LureState {
            position: layout.lure_point(&track, start),
            speed: scenario.lure.initial_speed,
            distance: 0.0,
            separation: 0.0,
            phase: LurePhase::Starting,
        },
    ));
    world.spawn((TrackEntity, TrackGeometry { track, layout }));
    world
}
