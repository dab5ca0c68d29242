//! [`Race`]: builds the world from a scenario, owns the schedule, steps it
//! and feeds the recorders.

use super::components::*;
use super::factor::{FactorRegistry, VelocityFactor, accumulate, sum_eight};
use super::factors::*;
use super::inspect::InspectRegistry;
use super::outcome::RaceOutcome;
use super::record::{Recorder, SnapshotEveryTick, TickSnapshot, snapshot};
use super::reduce::{Fault, RuntimeFault};
use super::spawn::race_world;
use super::{AccumulateSlot, RaceSystems, ReduceSystems, tick_schedule};
use crate::error::SimError;
use crate::scenario::Scenario;
use crate::track::Track;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleConfigs;
use bevy_ecs::system::ScheduleSystem;
use std::sync::Arc;

/// A race being simulated.
pub struct Race {
    pub(super) world: World,
    schedule: Schedule,
    recorders: Vec<Box<dyn Recorder>>,
    started: bool,
    ended: bool,
    /// Race time at which every heat stops, s.
    pub(super) time_limit: f64,
    /// Time a heat runs on after its last runner finished, s.
    pub(super) run_out: f64,
    /// Per heat: its seed and, once it has ended, its outcome.
    pub(super) heats: Vec<HeatSlot>,
}

/// One heat of a [`Race`]'s world.
#[derive(Debug, Clone)]
pub(super) struct HeatSlot {
    /// The seed it runs.
    pub(super) seed: u64,
    /// Its results, taken at the tick it ended.
    pub(super) outcome: Option<RaceOutcome>,
}

impl Race {
    /// Builds the world of `scenario` (validated) with the eight built-in
    /// factors registered.
    pub fn new(scenario: &Scenario) -> Self {
        Self::with_track(scenario, Arc::new(Track::new(&scenario.track)))
    }

    /// Like [`Race::new`] with the scenario's track already built (many
    /// races on one track share it).
    pub fn with_track(scenario: &Scenario, track: Arc<Track>) -> Self {
        Self::with_world(scenario, race_world(scenario, track), &[scenario.simulation.seed])
    }

    /// The race of `world`, which holds one heat per seed of `seeds`, with
    /// the eight built-in factors registered.
    pub(super) fn with_world(scenario: &Scenario, world: World, seeds: &[u64]) -> Self {
        let schedule = tick_schedule();
        let mut race = Self {
            world,
            schedule,
            recorders: Vec::new(),
            started: false,
            ended: false,
            time_limit: scenario.simulation.time_limit,
            run_out: scenario.simulation.run_out,
            heats: seeds.iter().map(|&seed| HeatSlot { seed, outcome: None }).collect(),
        };
        race.register_factor::<StrideFactor, _>(stride);
        race.register_factor::<LureSightFactor, _>(lure_sight);
        race.register_factor::<SteeringFactor, _>(steering);
        race.register_factor::<AvoidanceFactor, _>(avoidance);
        race.register_factor::<CamberFactor, _>(camber);
        race.register_factor::<RailAvoidanceFactor, _>(rail_avoidance);
        race.register_factor::<SurfaceFactor, _>(surface);
        race.register_factor::<RailOffsetHabitFactor, _>(rail_offset_habit);
        race.schedule.add_systems(
            sum_eight::<
                StrideFactor,
                LureSightFactor,
                SteeringFactor,
                AvoidanceFactor,
                CamberFactor,
                RailAvoidanceFactor,
                SurfaceFactor,
                RailOffsetHabitFactor,
            >
                .in_set(ReduceSystems::Sum),
        );
        race
    }

    /// Registers velocity factor `F` written by `system`: the system goes in
    /// [`RaceSystems::Factors`], every runner gets an `F` component, and the
    /// reducer sums `F` after the factors registered before it. Registering
    /// a factor name twice, or after the race has started, does nothing.
    pub fn add_factor<F: VelocityFactor, M>(
        &mut self,
        system: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> &mut Self {
        if let Some(slot) = self.register_factor::<F, M>(system) {
            self.schedule.add_systems(accumulate::<F>.in_set(AccumulateSlot(slot)));
            self.schedule.set_apply_final_deferred(true);
        }
        self
    }

    /// Registers factor `F` and its system, without a summing system;
    /// returns its slot, or `None` when refused (see [`Self::add_factor`]).
    fn register_factor<F: VelocityFactor, M>(
        &mut self,
        system: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> Option<usize> {
        if self.started {
            return None;
        }
        let slot = self.world.resource_mut::<FactorRegistry>().register::<F>()?;
        let runners: Vec<Entity> = self
            .world
            .query_filtered::<Entity, With<Runner>>()
            .iter(&self.world)
            .collect();
        for e in runners {
            self.world.entity_mut(e).insert(F::default());
        }
        self.schedule.add_systems(system.in_set(RaceSystems::Factors));
        self.schedule
            .configure_sets(AccumulateSlot(slot).in_set(ReduceSystems::Accumulate));
        if slot > 0 {
            self.schedule
                .configure_sets(AccumulateSlot(slot - 1).before(AccumulateSlot(slot)));
        }
        self.world
            .resource_mut::<InspectRegistry>()
            .register_reader(F::NAME, |e| {
                e.get::<F>().map(|f| {
                    let v = f.velocity();
                    serde_json::json!({ "x": v.x, "y": v.y })
                })
            });
        Some(slot)
    }

    /// Adds systems that are not factors (a run condition, a recorder of
    /// one's own) to `set`.
    pub fn add_systems<M>(
        &mut self,
        set: RaceSystems,
        systems: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> &mut Self {
        let configs: ScheduleConfigs<ScheduleSystem> = systems.into_configs();
        self.schedule.add_systems(configs.in_set(set));
        self.schedule.set_apply_final_deferred(true);
        self
    }

    /// Ticks completed so far.
    pub fn tick(&self) -> u64 {
        self.world.resource::<RaceClock>().tick
    }

    /// Race time now, s.
    pub fn time(&self) -> f64 {
        self.world.resource::<RaceClock>().time
    }

    /// Attaches a recorder; it sees every tick from tick 0.
    pub fn add_recorder(&mut self, recorder: Box<dyn Recorder>) -> &mut Self {
        self.recorders.push(recorder);
        self
    }

    /// The world, for reading state between ticks.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The world, mutably (for a user's own set-up before the first tick).
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// The snapshot of the current tick (built now if the race has no
    /// recorders, which skip it otherwise).
    pub fn snapshot(&mut self) -> &TickSnapshot {
        let tick = self.world.resource::<RaceClock>().tick;
        let fresh = self.world.resource::<SnapshotEveryTick>().0 && self.started;
        if !fresh || self.world.resource::<TickSnapshot>().tick != tick {
            snapshot(&mut self.world);
        }
        self.world.resource::<TickSnapshot>()
    }

    /// Whether the race has ended.
    pub fn is_over(&self) -> bool {
        self.ended
    }

    /// Builds the schedule and records tick 0 (called by the first step).
    fn begin(&mut self) -> Result<(), SimError> {
        let every_tick = !self.recorders.is_empty();
        if every_tick {
            self.schedule.add_systems(snapshot.in_set(RaceSystems::Record));
        }
        self.schedule
            .initialize(&mut self.world)
            .map_err(|e| SimError::Runtime(format!("the race schedule does not build: {e}")))?;
        self.world.insert_resource(SnapshotEveryTick(every_tick));
        snapshot(&mut self.world);
        let names: Vec<&'static str> = self.world.resource::<FactorRegistry>().names().collect();
        for r in &mut self.recorders {
            r.begin(&names)?;
        }
        self.feed_recorders()?;
        self.started = true;
        Ok(())
    }

    fn feed_recorders(&mut self) -> Result<(), SimError> {
        if self.recorders.is_empty() {
            return Ok(());
        }
        let snap = self.world.resource::<TickSnapshot>();
        for r in &mut self.recorders {
            r.record(snap)?;
        }
        Ok(())
    }

    /// Simulates one tick. Returns `false` once the race is over (every
    /// runner finished plus the run-out, or the time limit).
    pub fn step(&mut self) -> Result<bool, SimError> {
        if !self.started {
            self.begin()?;
        }
        if self.ended {
            return Ok(false);
        }
        self.schedule.run(&mut self.world);
        self.world.clear_trackers();
        if let Some(fault) = self.world.resource::<RuntimeFault>().fault.clone() {
            self.ended = true;
            return Err(SimError::Runtime(self.describe_fault(&fault)));
        }
        self.feed_recorders()?;
        self.ended = self.end_heats();
        Ok(!self.ended)
    }

    /// Names the factor behind a non-finite velocity.
    fn describe_fault(&mut self, fault: &Fault) -> String {
        let Fault {
            tick,
            heat,
            box_number,
            what,
        } = fault;
        let registry = self.world.resource::<FactorRegistry>().clone();
        let entity = self
            .world
            .query_filtered::<(Entity, &Heat, &BoxNumber), With<Runner>>()
            .iter(&self.world)
            .find(|(_, h, b)| h.0 == *heat && b.0 == *box_number)
            .map(|(e, _, _)| e);
        let culprit = entity.and_then(|e| {
            let er = self.world.entity(e);
            registry
                .entries()
                .iter()
                .find(|f| (f.read)(&er).is_some_and(|v| !v.is_finite()))
                .map(|f| f.name)
        });
        match culprit {
            Some(name) => format!(
                "tick {tick}: runner in box {box_number}: factor `{name}` produced a non-finite velocity ({what})"
            ),
            None => format!("tick {tick}: runner in box {box_number}: {what}"),
        }
    }

    /// Runs to the end and finishes the recorders. On a runtime fault the
    /// recorders are finished too (what they wrote is kept) and the fault
    /// is returned.
    pub fn run(&mut self) -> Result<RaceOutcome, SimError> {
        let result = loop {
            match self.step() {
                Ok(true) => {}
                Ok(false) => break Ok(()),
                Err(e) => break Err(e),
            }
        };
        let finished = self.finish_recorders();
        result?;
        finished?;
        Ok(self.outcome())
    }

    /// Finishes every recorder (once).
    pub fn finish_recorders(&mut self) -> Result<(), SimError> {
        let mut first = Ok(());
        for mut r in std::mem::take(&mut self.recorders) {
            if let Err(e) = r.finish()
                && first.is_ok()
            {
                first = Err(e);
            }
        }
        first
    }
}
