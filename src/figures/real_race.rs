//! The real-race figures of one race (`REAL-RACES.md`: stewards' reports,
//! race records, tracking, form lines), from its race folder: the
//! interference and falls, the paths, the first split to 75 m, the ground
//! each running line costs, the fence on the run-up, the winner's place at
//! the first post and the yaw rates away from a runner's own events (definitions in `crate::figures`).

use super::{
    FIRST_BEND, HOME_STRAIGHT, RaceFigures, RunnerSeries, SPLIT_DISTANCE, YAW_EVENT_WINDOW, YAW_LIMIT, YAW_MIN_SPEED,
};
use crate::race_folder::RaceFolder;
use crate::scenario::RunningStyle;
use crate::sim::RunnerResult;
use crate::sim::components::EventKind;
use crate::sim::tolerance::TIME_EPSILON;

impl RaceFigures {
    /// The real-race figures (module doc) from the summary, the events and
    /// the runners' series.
    pub(super) fn real_race_figures(&mut self, folder: &RaceFolder, series: &[RunnerSeries]) {
        let distance = folder.scenario.race.distance;
        for r in &folder.summary.runners {
            self.fall |= r.fell;
            self.fallen += usize::from(r.fell);
            if r.fell || r.bumps + r.checks + r.crowds > 0 {
                self.interfered += 1;
            }
            if r.place.is_some() {
                self.path_excess.push(r.path_length_m / distance - 1.0);
            }
        }
        self.extra_ground = extra_ground(&folder.summary.runners);
        self.winner_at_first_post = winner_at_first_post(&folder.summary.runners);
        self.incidents = folder.events.len();
        let in_section = |name: &str| folder.events.iter().filter(|e| e.section == name).count();
        self.incidents_first_bend = in_section(FIRST_BEND);
        self.incidents_home_straight = in_section(HOME_STRAIGHT);
        for (runner, s) in folder.runners.iter().zip(series) {
            if let Some(i) = s.distance.iter().position(|&d| d >= SPLIT_DISTANCE) {
                self.time_to_75.push(s.t[i]);
            }
            let in_bend = s
                .section
                .iter()
                .position(|&x| x == FIRST_BEND)
                .map_or(f64::INFINITY, |i| s.t[i]);
            self.runup_fence |= folder.events.iter().any(|e| {
                e.kind == EventKind::Fence
                    && e.box_a == runner.box_number
                    && e.section == HOME_STRAIGHT
                    && e.time < in_bend
            });
            let own: Vec<f64> = folder
                .events
                .iter()
                .filter(|e| e.box_a == runner.box_number || e.box_b == Some(runner.box_number))
                .map(|e| e.time)
                .collect();
            let end = s.finished.iter().position(|&x| x).unwrap_or(s.t.len());
            for i in (0..end).filter(|&i| s.speed[i] >= YAW_MIN_SPEED) {
                self.moving_ticks += 1;
                let near_event = || {
                    own.iter()
                        .any(|&te| (s.t[i] - te).abs() <= YAW_EVENT_WINDOW + TIME_EPSILON)
                };
                if s.yaw[i] > YAW_LIMIT && !near_event() {
                    self.yaw_violations += 1;
                }
            }
        }
    }
}

/// The winner's place at the first post among the runners timed there
/// (1-based, ties to the lower box); `None` without a timed winner.
pub(super) fn winner_at_first_post(runners: &[RunnerResult]) -> Option<usize> {
    let winner = runners.iter().find(|r| r.place == Some(1))?;
    let split = winner.first_split_s?;
    Some(
        1 + runners
            .iter()
            .filter(|r| r.first_split_s.is_some_and(|t| t < split))
            .count(),
    )
}

/// The mean path length of the finishers of each style (middle, wide)
/// minus the railers', m; NaN where a style has no finisher.
fn extra_ground(runners: &[RunnerResult]) -> [f64; 2] {
    let mean_path = |style: RunningStyle| {
        let paths: Vec<f64> = runners
            .iter()
            .filter(|r| r.place.is_some() && r.style == style)
            .map(|r| r.path_length_m)
            .collect();
        if paths.is_empty() {
            f64::NAN
        } else {
            paths.iter().sum::<f64>() / paths.len() as f64
        }
    };
    let railer = mean_path(RunningStyle::Railer);
    [
        mean_path(RunningStyle::Middle) - railer,
        mean_path(RunningStyle::Wide) - railer,
    ]
}
