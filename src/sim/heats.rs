//! Several heats in one world: the races of one scenario for a run of
//! seeds, ticked in lockstep by one schedule.
//!
//! Why: a tick's fixed cost (the executor, each system's parameter fetch)
//! is about a quarter of a default race's CPU time when the world holds one
//! race; a world of `H` heats pays it once for all of them. Heats never
//! interact (every system that looks at other runners or at the lure keeps
//! to the runner's own [`Heat`]), every heat starts at tick 0, and the
//! per-runner arithmetic is the same, so each heat's outcome is
//! bit-for-bit that of its race run alone, whatever `H` is.
//!
//! A heat ends by the single-race rule (every runner finished plus the
//! run-out, or the time limit). Its outcome is taken at that tick and its
//! runners, lure and boxes are despawned, so the heats still running do
//! not carry it; the world's run ends with its last heat.

use super::Race;
use super::components::{Heat, Lure, RaceClock, RaceLogs, Runner, StartBoxEntity};
use super::outcome::RaceOutcome;
use super::reduce::RuntimeFault;
use super::spawn::heats_world;
use crate::error::SimError;
use crate::scenario::Scenario;
use crate::track::Track;
use bevy_ecs::prelude::*;
use std::sync::Arc;

impl Race {
    /// Runs one race of `scenario` (validated) per seed of `seeds` on
    /// `track`, as heats of one world, and returns their outcomes in the
    /// order of `seeds`. A runtime fault stops them all; the error names the
    /// seed of the heat it happened in.
    pub fn run_heats(scenario: &Scenario, track: Arc<Track>, seeds: &[u64]) -> Result<Vec<RaceOutcome>, SimError> {
        let world = heats_world(scenario, track, seeds);
        Self::with_world(scenario, world, seeds).run_heats_to_end()
    }

    /// Steps every heat to its end; see [`Race::run_heats`].
    fn run_heats_to_end(mut self) -> Result<Vec<RaceOutcome>, SimError> {
        loop {
            match self.step() {
                Ok(true) => {}
                Ok(false) => break,
                Err(e) => {
                    let heat = self.world.resource::<RuntimeFault>().fault.as_ref().map(|f| f.heat);
                    return Err(match heat.and_then(|h| self.heats.get(h)) {
                        Some(slot) => SimError::Runtime(format!("seed {}: {e}", slot.seed)),
                        None => e,
                    });
                }
            }
        }
        Ok(self
            .heats
            .iter_mut()
            .map(|h| h.outcome.take().expect("a finished run has every heat's outcome"))
            .collect())
    }

    /// Ends every heat whose end has come this tick: takes its outcome and,
    /// while other heats still run, despawns it. Returns whether every heat
    /// has ended.
    pub(super) fn end_heats(&mut self) -> bool {
        let time = self.world.resource::<RaceClock>().time;
        let logs = &self.world.resource::<RaceLogs>().0;
        let ending: Vec<usize> = (0..self.heats.len())
            .filter(|&i| {
                let done = logs[i].all_finished_at.is_some_and(|t| time + 1e-9 >= t + self.run_out);
                self.heats[i].outcome.is_none() && (done || time + 1e-9 >= self.time_limit)
            })
            .collect();
        for &i in &ending {
            let outcome = self.heat_outcome(i);
            self.heats[i].outcome = Some(outcome);
        }
        let over = self.heats.iter().all(|h| h.outcome.is_some());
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, parse_str};
    use crate::sim::VelocityFactor;
    use glam::DVec2;

    /// The default race with a crowded start, so that heats bump and check.
    fn crowded() -> Scenario {
        let mut s = parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME).expect("default is valid");
        s.boxes.spacing = 0.72;
        s.boxes.angle = 20.0;
        s.model.avoidance_gain = 0.2;
        s
    }

    fn alone(s: &Scenario, track: &Arc<Track>, seed: u64) -> RaceOutcome {
        let mut one = s.clone();
        one.simulation.seed = seed;
        Race::with_track(&one, Arc::clone(track)).run().expect("the race runs")
    }

    #[test]
    fn heats_in_one_world_finish_exactly_as_their_races_run_alone() {
        let s = crowded();
        let track = Arc::new(Track::new(&s.track));
        let seeds = [11, 12, 13, 14, 15];
        let heats = Race::run_heats(&s, Arc::clone(&track), &seeds).expect("the heats run");
        assert_eq!(heats.len(), seeds.len());
        for (&seed, heat) in seeds.iter().zip(&heats) {
            // Every f64 equal, not close: the heats share nothing.
            assert_eq!(*heat, alone(&s, &track, seed), "seed {seed}");
        }
        // The heats end at different ticks, so heats were taken out of the
        // world while others ran on; and they bumped.
        let ends: std::collections::BTreeSet<u64> = heats.iter().map(|o| o.ticks).collect();
        assert!(ends.len() >= 3, "end ticks {ends:?}");
        let bumps: u32 = heats.iter().flat_map(|o| &o.runners).map(|r| r.bumps).sum();
        assert!(bumps >= 10, "{bumps} bumps");
    }

    /// Turns non-finite at 1 s for the runners of heat 1 only.
    #[derive(Component, Default, Clone, Copy)]
    struct Faulty(DVec2);

    impl VelocityFactor for Faulty {
        const NAME: &'static str = "faulty";
        fn velocity(&self) -> DVec2 {
            self.0
        }
    }

    fn faulty(clock: Res<RaceClock>, mut q: Query<(&Heat, &mut Faulty)>) {
        for (heat, mut f) in &mut q {
            f.0 = if heat.0 == 1 && clock.time >= 1.0 {
                DVec2::NAN
            } else {
                DVec2::ZERO
            };
        }
    }

    #[test]
    fn a_fault_names_the_seed_of_its_heat_and_its_lowest_box() {
        let s = crowded();
        let seeds = [40, 41, 42];
        let world = heats_world(&s, Arc::new(Track::new(&s.track)), &seeds);
        let mut race = Race::with_world(&s, world, &seeds);
        race.add_factor::<Faulty, _>(faulty);
        let err = race.run_heats_to_end().expect_err("heat 1 faults").to_string();
        assert!(err.starts_with("seed 41: tick 100: runner in box 1:"), "{err}");
        assert!(err.contains("factor `faulty`"), "{err}");
    }
}
