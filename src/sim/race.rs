//! [`Race`]: builds the world from a scenario, owns the schedule, steps it,
//! feeds the recorders and answers for its heats. Every method of `Race` is
//! here; the modules beside it hold the free functions it calls (outcomes,
//! inspection, the heats' bookkeeping).

use super::components::*;
use super::contact::ContactChange;
use super::factor::{FactorRegistry, RegisterFactor, VelocityFactor, accumulate};
use super::factors::register_built_ins;
use super::heats::Heats;
use super::inspect::{self, EntitySelector, InspectRegistry};
use super::integrate::{Fault, LimitsChange, RailsChange, RuntimeFault};
use super::outcome::{RaceOutcome, heat_outcome};
use super::record::{Recorder, SnapshotEveryTick, TickSnapshot, snapshot};
use super::spawn::heats_world;
use super::{AccumulateSlot, RaceSystems, ReduceSystems, tick_schedule};
use crate::error::SimError;
use crate::scenario::Scenario;
use crate::track::Track;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleConfigs;
use bevy_ecs::system::ScheduleSystem;
use std::sync::Arc;

/// A race being simulated: one heat, or several heats of one scenario
/// ticked in lockstep (see `sim::heats`).
pub struct Race {
    world: World,
    schedule: Schedule,
    recorders: Vec<Box<dyn Recorder>>,
    started: bool,
    ended: bool,
    heats: Heats,
}

impl Race {
    /// Builds the world of `scenario` (validated) with the built-in factors
    /// registered.
    pub fn new(scenario: &Scenario) -> Self {
        Self::with_track(scenario, Arc::new(Track::new(&scenario.track)))
    }

    /// Like [`Race::new`] with the scenario's track already built (many
    /// races on one track share it).
    pub fn with_track(scenario: &Scenario, track: Arc<Track>) -> Self {
        Self::with_heats(scenario, track, &[scenario.simulation.seed])
    }

    /// The race of one heat of `scenario` per seed of `seeds`, on `track`,
    /// with the built-in factors registered.
    pub(super) fn with_heats(scenario: &Scenario, track: Arc<Track>, seeds: &[u64]) -> Self {
        let mut race = Self {
            world: heats_world(scenario, track, seeds),
            schedule: tick_schedule(),
            recorders: Vec::new(),
            started: false,
            ended: false,
            heats: Heats::new(scenario, seeds),
        };
        register_built_ins(&mut race, &scenario.simulation.factors_off)
            .expect("the built-in factors have distinct names");
        let mut registry = race.world.resource_mut::<FactorRegistry>();
        registry
            .register_correction::<LimitsChange>()
            .and_then(|()| registry.register_correction::<ContactChange>())
            .and_then(|()| registry.register_correction::<RailsChange>())
            .expect("the corrections' names are not factor names");
        race
    }

    /// Runs one race of `scenario` (validated) per seed of `seeds` on
    /// `track`, as heats of one world, and returns their outcomes in the
    /// order of `seeds`. A runtime fault stops them all; the error names the
    /// seed of the heat it happened in.
    pub fn run_heats(scenario: &Scenario, track: Arc<Track>, seeds: &[u64]) -> Result<Vec<RaceOutcome>, SimError> {
        Self::with_heats(scenario, track, seeds).run_heats_to_end()
    }

    /// Steps every heat to its end; see [`Race::run_heats`].
    pub(super) fn run_heats_to_end(mut self) -> Result<Vec<RaceOutcome>, SimError> {
        loop {
            match self.step() {
                Ok(true) => {}
                Ok(false) => break,
                Err(e) => {
                    let heat = self.world.resource::<RuntimeFault>().fault.as_ref().map(|f| f.heat);
                    return Err(match heat.and_then(|h| self.heats.seed(h)) {
                        Some(seed) => SimError::Runtime(format!("seed {seed}: {e}")),
                        None => e,
                    });
                }
            }
        }
        Ok(self.heats.take_outcomes())
    }

    /// Refuses a change of the race's set-up once it has stepped.
    fn before_first_step(&self, what: &str) -> Result<(), SimError> {
        if self.started {
            return Err(SimError::Runtime(format!(
                "cannot {what} after the race's first step (set the race up before stepping it)"
            )));
        }
        Ok(())
    }

    /// Registers velocity factor `F` written by `system`: the system goes in
    /// [`RaceSystems::Factors`], every runner gets an `F` component, and the
    /// reducer sums `F` after the factors registered before it. Refused
    /// with an error naming the factor when its name is taken or the race
    /// has already stepped.
    pub fn add_factor<F: VelocityFactor, M>(
        &mut self,
        system: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> Result<&mut Self, SimError> {
        let slot = self.register_factor::<F, M>(system)?;
        self.schedule.add_systems(accumulate::<F>.in_set(AccumulateSlot(slot)));
        self.schedule.set_apply_final_deferred(true);
        Ok(self)
    }

    /// Adds systems that are not factors (a run condition, a recorder of
    /// one's own) to `set`; refused once the race has stepped.
    pub fn add_systems<M>(
        &mut self,
        set: RaceSystems,
        systems: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> Result<&mut Self, SimError> {
        self.before_first_step("add systems")?;
        let configs: ScheduleConfigs<ScheduleSystem> = systems.into_configs();
        self.schedule.add_systems(configs.in_set(set));
        self.schedule.set_apply_final_deferred(true);
        Ok(self)
    }

    /// Attaches a recorder; it sees every tick from tick 0, so it is
    /// refused once the race has stepped.
    pub fn add_recorder(&mut self, recorder: Box<dyn Recorder>) -> Result<&mut Self, SimError> {
        self.before_first_step("add a recorder")?;
        self.recorders.push(recorder);
        Ok(self)
    }

    /// Makes component `C` inspectable under `name` (see [`Race::inspect`]);
    /// a name already registered is refused.
    pub fn register_inspect<C: Component + serde::Serialize>(
        &mut self,
        name: &'static str,
    ) -> Result<&mut Self, SimError> {
        let taken = self.world.resource::<FactorRegistry>().names().any(|n| n == name);
        if taken {
            return Err(SimError::Runtime(format!("`{name}` is the name of a factor column")));
        }
        self.world
            .resource_mut::<InspectRegistry>()
            .register::<C>(name)
            .map_err(SimError::Runtime)?;
        Ok(self)
    }

    /// Every inspectable component of the selected entities, as JSON
    /// objects labelled `box:N` or `lure`, in box order then the lure.
    pub fn inspect(&mut self, selector: EntitySelector) -> Vec<(String, serde_json::Value)> {
        inspect::inspect(&mut self.world, selector)
    }

    /// One [`WatchRow`](inspect::WatchRow) per selected entity at this tick
    /// (what `greyhound-sim inspect --watch` prints), in the order of
    /// [`Race::inspect`].
    pub fn watch(&mut self, selector: EntitySelector) -> Vec<inspect::WatchRow> {
        inspect::watch(&mut self.world, selector)
    }

    /// Ticks completed so far.
    pub fn tick(&self) -> u64 {
        self.world.resource::<RaceClock>().tick
    }

    /// Race time now, s.
    pub fn time(&self) -> f64 {
        self.world.resource::<RaceClock>().time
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

    /// The results so far (of the first heat, in a world of several).
    pub fn outcome(&mut self) -> RaceOutcome {
        match self.heats.outcome(0) {
            Some(o) => o.clone(),
            None => heat_outcome(&mut self.world, 0),
        }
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
    /// heat's runners finished plus the run-out, or the time limit).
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

    /// Ends every heat whose end has come this tick: takes its outcome and,
    /// while other heats still run, despawns it. Returns whether every heat
    /// has ended.
    fn end_heats(&mut self) -> bool {
        let time = self.world.resource::<RaceClock>().time;
        let ending = self.heats.ending(time, &self.world.resource::<RaceLogs>().0);
        for &i in &ending {
            let outcome = heat_outcome(&mut self.world, i);
            self.heats.set_outcome(i, outcome);
        }
        let over = self.heats.all_ended();
        if !over && !ending.is_empty() {
            let gone: Vec<Entity> = self
                .world
                .query_filtered::<(Entity, &Heat), Or<(With<Runner>, With<Lure>, With<StartBoxEntity>)>>()
                .iter(&self.world)
                .filter(|(_, h)| ending.contains(&h.0))
                .map(|(e, _)| e)
                .collect();
            for e in gone {
                self.world.despawn(e);
            }
        }
        over
    }

    /// Names the factor behind a non-finite velocity.
    fn describe_fault(&mut self, fault: &Fault) -> String {
        let Fault {
            tick,
            heat,
            box_number,
            what,
        } = fault;
        if *box_number == RuntimeFault::LURE {
            return format!("tick {tick}: the lure: {what}");
        }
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
                .factors()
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

impl RegisterFactor for Race {
    /// Registers factor `F` and its system, without a summing system (the
    /// built-ins are summed together); returns its slot.
    fn register_factor<F: VelocityFactor, M>(
        &mut self,
        system: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> Result<usize, SimError> {
        let slot = self.register_idle_factor::<F>()?;
        self.schedule.add_systems(system.in_set(RaceSystems::Factors));
        Ok(slot)
    }

    /// Registers `F`'s column and component and its slot in the sum.
    fn register_idle_factor<F: VelocityFactor>(&mut self) -> Result<usize, SimError> {
        self.before_first_step(&format!("add factor `{}`", F::NAME))?;
        let slot = self
            .world
            .resource_mut::<FactorRegistry>()
            .register::<F>()
            .map_err(SimError::Runtime)?;
        let runners: Vec<Entity> = self
            .world
            .query_filtered::<Entity, With<Runner>>()
            .iter(&self.world)
            .collect();
        for e in runners {
            self.world.entity_mut(e).insert(F::default());
        }
        self.schedule
            .configure_sets(AccumulateSlot(slot).in_set(ReduceSystems::Accumulate));
        if slot > 0 {
            self.schedule
                .configure_sets(AccumulateSlot(slot - 1).before(AccumulateSlot(slot)));
        }
        Ok(slot)
    }
}
