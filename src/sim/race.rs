//! [`Race`]: builds the world from a scenario, owns the schedule, steps it
//! and feeds the recorders.

use super::bookkeeping::{begin_tick, congestion, track_progress};
use super::components::*;
use super::factor::{FactorRegistry, VelocityFactor, accumulate};
use super::factors::*;
use super::inspect::InspectRegistry;
use super::lure::drive_lure;
use super::record::{Recorder, SnapshotEveryTick, TickSnapshot, record, snapshot};
use super::reduce::{RuntimeFault, clear_sum, integrate};
use super::sense::sense;
use super::{AccumulateSlot, RaceSystems, ReduceSystems};
use crate::error::SimError;
use crate::scenario::{Scenario, resolve_runners};
use crate::track::{RaceLayout, Track, TrackCoord};
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings, ScheduleConfigs, SingleThreadedExecutor};
use bevy_ecs::system::ScheduleSystem;
use glam::DVec2;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::{Distribution, Uniform};
use serde::Serialize;
use std::sync::Arc;

/// Random stream of the per-runner stride variation (v7); box `k` uses word
/// position `k·2^32` of it.
pub const STRIDE_STREAM: u64 = 2;

/// Which entities [`Race::inspect`] shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EntitySelector {
    /// The runner from this box.
    Box(usize),
    /// The lure.
    Lure,
    /// Every runner, then the lure.
    All,
}

/// One runner's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunnerResult {
    /// Box number.
    #[serde(rename = "box")]
    pub box_number: usize,
    /// Runner name.
    pub name: String,
    /// Place, 1 = winner; `None` if it did not finish.
    pub place: Option<usize>,
    /// Finish time, s; `None` if it did not finish.
    pub finish_time_s: Option<f64>,
    /// Highest speed, m/s.
    pub top_speed_mps: f64,
    /// Bumps it took part in.
    pub bumps: u32,
    /// Checks it suffered.
    pub checks: u32,
    /// Largest |yaw rate| before finishing, rad/s.
    pub max_abs_yaw_rate: f64,
    /// Bumps and checks by section, in the track's section order
    /// (`[bumps, checks]`).
    #[serde(skip)]
    pub by_section: [[u32; 2]; 4],
}

/// How a race went.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RaceOutcome {
    /// Ticks simulated.
    pub ticks: u64,
    /// Race time at the end, s.
    pub time_s: f64,
    /// Winning time, s, if anyone finished.
    pub winner_time_s: Option<f64>,
    /// Runners in box order.
    pub runners: Vec<RunnerResult>,
    /// Whether every runner finished before the time limit.
    pub all_finished: bool,
}

/// A race being simulated.
pub struct Race {
    world: World,
    schedule: Schedule,
    recorders: Vec<Box<dyn Recorder>>,
    started: bool,
    ended: bool,
    time_limit: f64,
    run_out: f64,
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
                    section: track_section(&track, b.coord),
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

        let mut schedule = Schedule::default();
        schedule.set_executor(SingleThreadedExecutor::new());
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
            (
                ReduceSystems::Clear,
                ReduceSystems::Accumulate,
                ReduceSystems::Integrate,
            )
                .chain()
                .in_set(RaceSystems::Reduce),
        );
        schedule.add_systems((
            begin_tick.in_set(RaceSystems::Clock),
            sense.in_set(RaceSystems::Sense),
            clear_sum.in_set(ReduceSystems::Clear),
            integrate.in_set(ReduceSystems::Integrate),
            drive_lure.in_set(RaceSystems::Lure),
            (track_progress, congestion).chain().in_set(RaceSystems::Bookkeeping),
            record.in_set(RaceSystems::Record),
        ));
        let mut race = Self {
            world,
            schedule,
            recorders: Vec::new(),
            started: false,
            ended: false,
            time_limit: scenario.simulation.time_limit,
            run_out: scenario.simulation.run_out,
        };
        race.add_factor::<StrideFactor, _>(stride)
            .add_factor::<LureSightFactor, _>(lure_sight)
            .add_factor::<SteeringFactor, _>(steering)
            .add_factor::<AvoidanceFactor, _>(avoidance)
            .add_factor::<CamberFactor, _>(camber)
            .add_factor::<RailAvoidanceFactor, _>(rail_avoidance)
            .add_factor::<SurfaceFactor, _>(surface)
            .add_factor::<RailOffsetHabitFactor, _>(rail_offset_habit);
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
        if self.started {
            return self;
        }
        let Some(slot) = self.world.resource_mut::<FactorRegistry>().register::<F>() else {
            return self;
        };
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
        self.schedule.add_systems(accumulate::<F>.in_set(AccumulateSlot(slot)));
        self.world
            .resource_mut::<InspectRegistry>()
            .register_reader(F::NAME, |e| {
                e.get::<F>().map(|f| {
                    let v = f.velocity();
                    serde_json::json!({ "x": v.x, "y": v.y })
                })
            });
        self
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
        self
    }

    /// Makes component `C` inspectable under `name` (see [`Race::inspect`]).
    pub fn register_inspect<C: Component + serde::Serialize>(&mut self, name: &'static str) -> &mut Self {
        self.world.resource_mut::<InspectRegistry>().register::<C>(name);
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

    /// Every inspectable component of the selected entities, as JSON
    /// objects labelled `box:N` or `lure`, in box order then the lure.
    pub fn inspect(&mut self, selector: EntitySelector) -> Vec<(String, serde_json::Value)> {
        let registry = self.world.resource::<InspectRegistry>().clone();
        let sections: Vec<&'static str> = {
            let mut q = self.world.query_filtered::<&TrackGeometry, With<TrackEntity>>();
            q.single(&self.world)
                .map(|t| t.track.sections().iter().map(|s| s.name).collect())
                .unwrap_or_default()
        };
        let mut runners: Vec<(usize, Entity)> = self
            .world
            .query_filtered::<(Entity, &BoxNumber), With<Runner>>()
            .iter(&self.world)
            .map(|(e, b)| (b.0, e))
            .collect();
        runners.sort_unstable();
        let lure: Vec<Entity> = self
            .world
            .query_filtered::<Entity, With<Lure>>()
            .iter(&self.world)
            .collect();
        let mut chosen: Vec<(String, Entity)> = Vec::new();
        match selector {
            EntitySelector::Box(n) => chosen.extend(
                runners
                    .iter()
                    .filter(|r| r.0 == n)
                    .map(|r| (format!("box:{}", r.0), r.1)),
            ),
            EntitySelector::Lure => chosen.extend(lure.iter().map(|&e| ("lure".to_string(), e))),
            EntitySelector::All => {
                chosen.extend(runners.iter().map(|r| (format!("box:{}", r.0), r.1)));
                chosen.extend(lure.iter().map(|&e| ("lure".to_string(), e)));
            }
        }
        let clock = *self.world.resource::<RaceClock>();
        chosen
            .into_iter()
            .map(|(label, e)| {
                let entity = self.world.entity(e);
                let mut map = registry.inspect(&entity);
                if let Some(p) = entity.get::<RaceProgress>() {
                    map.insert("section".into(), sections.get(p.section).copied().unwrap_or("").into());
                }
                if let Some(sum) = super::inspect::velocity_sum(&entity) {
                    map.insert("velocity_sum".into(), sum);
                }
                map.insert("tick".into(), clock.tick.into());
                map.insert("t".into(), clock.time.into());
                (label, serde_json::Value::Object(map))
            })
            .collect()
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
        self.schedule
            .initialize(&mut self.world)
            .map_err(|e| SimError::Runtime(format!("the race schedule does not build: {e}")))?;
        let every_tick = !self.recorders.is_empty();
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
        if let Some((tick, box_number, what)) = self.world.resource::<RuntimeFault>().fault.clone() {
            self.ended = true;
            return Err(SimError::Runtime(self.describe_fault(tick, box_number, &what)));
        }
        self.feed_recorders()?;
        let clock = *self.world.resource::<RaceClock>();
        let done = self
            .world
            .resource::<RaceLog>()
            .all_finished_at
            .is_some_and(|t| clock.time + 1e-9 >= t + self.run_out);
        if done || clock.time + 1e-9 >= self.time_limit {
            self.ended = true;
        }
        Ok(!self.ended)
    }

    /// Names the factor behind a non-finite velocity.
    fn describe_fault(&mut self, tick: u64, box_number: usize, what: &str) -> String {
        let registry = self.world.resource::<FactorRegistry>().clone();
        let entity = self
            .world
            .query_filtered::<(Entity, &BoxNumber), With<Runner>>()
            .iter(&self.world)
            .find(|(_, b)| b.0 == box_number)
            .map(|(e, _)| e);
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

    /// The results so far.
    pub fn outcome(&mut self) -> RaceOutcome {
        let clock = *self.world.resource::<RaceClock>();
        let mut runners: Vec<(RunnerResult, Option<f64>)> = self
            .world
            .query_filtered::<(&Character, &RaceProgress, &Congestion), With<Runner>>()
            .iter(&self.world)
            .map(|(c, p, cong)| {
                (
                    RunnerResult {
                        box_number: c.0.box_number,
                        name: c.0.name.clone(),
                        place: None,
                        finish_time_s: p.finish_time,
                        top_speed_mps: p.top_speed,
                        bumps: cong.bumps,
                        checks: cong.checks,
                        max_abs_yaw_rate: p.max_abs_yaw_rate,
                        by_section: cong.by_section,
                    },
                    p.finish_time,
                )
            })
            .collect();
        runners.sort_by_key(|r| r.0.box_number);
        let mut order: Vec<(f64, usize)> = runners
            .iter()
            .filter_map(|(r, t)| t.map(|t| (t, r.box_number)))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (place, (_, b)) in order.iter().enumerate() {
            runners[b - 1].0.place = Some(place + 1);
        }
        let all_finished = order.len() == runners.len();
        RaceOutcome {
            ticks: clock.tick,
            time_s: clock.time,
            winner_time_s: order.first().map(|o| o.0),
            runners: runners.into_iter().map(|r| r.0).collect(),
            all_finished,
        }
    }
}

fn track_section(track: &Track, c: TrackCoord) -> usize {
    let section = track.section_at(c.s);
    track
        .sections()
        .iter()
        .position(|s| s.start == section.start)
        .unwrap_or(0)
}
