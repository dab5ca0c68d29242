//! A race's results: places by finish time, top speeds, congestion counts.

use super::components::{
    Character, Congestion, CongestionEvent, EventCounts, Heat, RaceClock, RaceLogs, RaceProgress, Runner,
};
use crate::scenario::RunningStyle;
use bevy_ecs::prelude::*;
use serde::Serialize;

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
    /// Crowding episodes it suffered.
    pub crowds: u32,
    /// Whether it fell (then it has no place and no finish time).
    pub fell: bool,
    /// Length of the path it actually ran, m (to its finish; to where it
    /// stopped if it fell or the race ended first).
    pub path_length_m: f64,
    /// Its running style.
    pub style: RunningStyle,
    /// Largest |yaw rate| before finishing, rad/s.
    pub max_abs_yaw_rate: f64,
    /// Its events by section, in the track's section order (one entry per
    /// section).
    #[serde(skip)]
    pub by_section: Vec<EventCounts>,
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
    /// Every congestion event of the race, in the order logged (tick, then
    /// kind: bumps, checks, crowds, falls; box order within a kind).
    #[serde(skip)]
    pub events: Vec<CongestionEvent>,
}

/// The results of heat `heat` of `world` as they stand now.
pub fn heat_outcome(world: &mut World, heat: usize) -> RaceOutcome {
    let clock = *world.resource::<RaceClock>();
    let mut runners: Vec<(RunnerResult, Option<f64>)> = world
        .query_filtered::<(&Heat, &Character, &RaceProgress, &Congestion), With<Runner>>()
        .iter(world)
        .filter(|(h, ..)| h.0 == heat)
        .map(|(_, c, p, cong)| {
            (
                RunnerResult {
                    box_number: c.0.box_number,
                    name: c.0.name.clone(),
                    place: None,
                    finish_time_s: p.finish_time,
                    top_speed_mps: p.top_speed,
                    bumps: cong.bumps,
                    checks: cong.checks,
                    crowds: cong.crowds,
                    fell: cong.fell,
                    path_length_m: p.path_length,
                    style: c.0.style,
                    max_abs_yaw_rate: p.max_abs_yaw_rate,
                    by_section: cong.by_section.clone(),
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
        events: world
            .resource::<RaceLogs>()
            .0
            .get(heat)
            .map(|l| l.history.clone())
            .unwrap_or_default(),
    }
}
