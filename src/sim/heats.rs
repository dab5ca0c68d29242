//! Several heats in one world: the races of one scenario for a run of
//! seeds, ticked in lockstep by one schedule.
//!
//! Why: a tick's fixed cost (the executor, each system's parameter fetch)
//! is about a quarter of a default race's CPU time when the world holds one
//! race; a world of `H` heats pays it once for all of them. Heats never
//! interact (every system that looks at other runners or at the lure keeps
//! to the runner's own [`Heat`](super::components::Heat)), every heat starts at tick 0, and the
//! per-runner arithmetic is the same, so each heat's outcome is
//! bit-for-bit that of its race run alone, whatever `H` is.
//!
//! A heat ends by the single-race rule (every runner finished plus the
//! run-out, or the time limit). Its outcome is taken at that tick and its
//! runners, lure and boxes are despawned, so the heats still running do
//! not carry it; the world's run ends with its last heat. [`Heats`] owns
//! the heats' seeds, outcomes and end rule; `Race` steps them.

use super::components::RaceLog;
use super::outcome::RaceOutcome;
use super::tolerance::TIME_EPSILON;
use crate::scenario::Scenario;

/// The heats of a [`Race`](super::Race)'s world: each one's seed and, once
/// it has ended, its outcome; and the rule that ends them.
#[derive(Debug, Clone)]
pub struct Heats {
    /// Race time at which every heat stops, s.
    time_limit: f64,
    /// Time a heat runs on after its last runner finished, s.
    run_out: f64,
    /// Per heat, indexed by [`Heat`](super::components::Heat): its seed and its outcome once ended.
    slots: Vec<(u64, Option<RaceOutcome>)>,
}

impl Heats {
    /// One heat of `scenario` per seed of `seeds`, none ended.
    pub fn new(scenario: &Scenario, seeds: &[u64]) -> Self {
        Self {
            time_limit: scenario.simulation.time_limit,
            run_out: scenario.simulation.run_out,
            slots: seeds.iter().map(|&seed| (seed, None)).collect(),
        }
    }

    /// The seed heat `heat` runs.
    pub fn seed(&self, heat: usize) -> Option<u64> {
        self.slots.get(heat).map(|s| s.0)
    }

    /// The heats still running whose end has come at race time `time` (s):
    /// every runner finished (`all_finished_at` in its log) plus the
    /// run-out, or the time limit.
    pub fn ending(&self, time: f64, logs: &[RaceLog]) -> Vec<usize> {
        let reached = |t: f64| time + TIME_EPSILON >= t;
        (0..self.slots.len())
            .filter(|&i| {
                let done = logs[i].all_finished_at.is_some_and(|t| reached(t + self.run_out));
                self.slots[i].1.is_none() && (done || reached(self.time_limit))
            })
            .collect()
    }

    /// Records heat `heat`'s outcome: it has ended.
    pub fn set_outcome(&mut self, heat: usize, outcome: RaceOutcome) {
        self.slots[heat].1 = Some(outcome);
    }

    /// Heat `heat`'s outcome, once it has ended.
    pub fn outcome(&self, heat: usize) -> Option<&RaceOutcome> {
        self.slots.get(heat).and_then(|s| s.1.as_ref())
    }

    /// Whether every heat has ended.
    pub fn all_ended(&self) -> bool {
        self.slots.iter().all(|s| s.1.is_some())
    }

    /// Every heat's outcome, in heat order (all must have ended).
    pub fn take_outcomes(&mut self) -> Vec<RaceOutcome> {
        self.slots
            .iter_mut()
            .map(|s| s.1.take().expect("a finished run has every heat's outcome"))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;
    use crate::sim::Race;
    use crate::sim::components::{Heat, RaceClock};
    use crate::track::Track;
    use bevy_ecs::prelude::*;
    use glam::DVec2;
    use std::sync::Arc;

    fn alone(s: &Scenario, track: &Arc<Track>, seed: u64) -> RaceOutcome {
        let mut one = s.clone();
        one.simulation.seed = seed;
        Race::with_track(&one, Arc::clone(track)).run().expect("the race runs")
    }

    #[test]
    fn heats_in_one_world_finish_exactly_as_their_races_run_alone() {
        let s = crate::scenario::crowded_start();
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

    crate::velocity_factor!(
        /// Turns non-finite at 1 s for the runners of heat 1 only.
        Faulty,
        "faulty"
    );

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
        let s = crate::scenario::crowded_start();
        let seeds = [40, 41, 42];
        let mut race = Race::with_heats(&s, Arc::new(Track::new(&s.track)), &seeds);
        race.add_factor::<Faulty, _>(faulty).expect("a new factor");
        let err = race.run_heats_to_end().expect_err("heat 1 faults").to_string();
        assert!(err.starts_with("seed 41: tick 100: runner in box 1:"), "{err}");
        assert!(err.contains("factor `faulty`"), "{err}");
    }
}
