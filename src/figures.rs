//! The published figures of a race (MODEL.md, "Published figures to
//! reproduce"), computed from a race folder's own files (`runners.csv`,
//! `race.csv`, `lure.csv`, `summary.json`, `scenario.toml`), as read by
//! [`crate::race_folder`].
//!
//! One function, [`RaceFigures::from_dir`], so the calibration tests and any
//! later report compute the figures the same way. Definitions (all per
//! race; "before finishing" means ticks before the runner's `finished`
//! flag is set):
//!
//! - `top_speed[i]`: runner i's highest speed before finishing, m/s;
//! - `time_to_95[i]`: first time its speed reaches 95 % of that, s;
//! - `accel_5s[i]`: its speed at t = 5 s divided by 5 s, m/s²;
//! - `decel[i]`: minus the slope of a least-squares line through its speed
//!   from 1 s after its top speed to its finish, m/s²;
//! - `bend_yaw[b]`: the field mean of each runner's mean |yaw rate| over the
//!   middle half of its ticks in bend `b` (first, second), rad/s;
//! - `early_spike`: each runner's peak |yaw rate| between 1 s and 4 s while
//!   still on the home straight; the figure is the field median (robust to
//!   one runner squeezed against the rail), rad/s, with the median time;
//! - `centroid_3s`, `centroid_at_win`: `race.csv`'s mean distance from the
//!   pack centroid at 3 s and at the winner's finish, m;
//! - `lure_margin_min`: the smallest `lure_mean_dist − separation` after
//!   2 s, m (positive: the runners' mean distance from the lure always
//!   exceeds the lure's lead);
//! - `lure_speed_separation_r`: Pearson r of lure speed and separation
//!   after 3 s;
//! - `separation_mean_distance_r`: Pearson r of the separation and the
//!   runners' mean distance from the lure after 2 s;
//! - `close_pair_fraction`: the share of runner-pair-ticks with centres
//!   closer than a quarter of the two radii summed;
//! - `non_finite`: the count of NaN or infinite numbers in `runners.csv`.
//!
//! The real-race figures (`../shared/REAL-RACES.md`), per race, to be
//! pooled over races by [`crate::validation`]:
//!
//! - `interfered`: runners that took part in a bump or suffered a check or
//!   a crowd, or fell (`summary.json`'s `bumps`, `checks`, `crowds`,
//!   `fell`);
//! - `incidents`: events of all four kinds (`events.csv` rows), and of
//!   those `incidents_first_bend` and `incidents_home_straight` by the
//!   event's `section`;
//! - `fall`: whether any runner fell;
//! - `centroid_7s`: `race.csv`'s mean distance from the pack centroid (over
//!   the whole field) at [`CENTROID_TIME`] = 7 s, m;
//! - `path_excess[i]`: per finisher (a runner with a place; fallers and
//!   runners still running at the end are left out), in box order,
//!   `path_length_m / race distance − 1` (dimensionless);
//! - `time_to_75[i]`: per runner (fallers before it included only if
//!   they got there), the first time its distance run reaches
//!   [`SPLIT_DISTANCE`] = 75 m from the boxes, s (the real first split at
//!   The Meadows is timed over about 75 m);
//! - `extra_ground`: the mean path length of the finishers of each style
//!   minus the railers', middle and wide, m (NaN where the race has no
//!   finisher of the style or no railer);
//! - `runup_fence`: whether a runner met the outside fence on the run-up to
//!   the first bend (a `fence` event in the home straight before that
//!   runner's first tick in the first bend);
//! - `moving_ticks`: runner-ticks of `runners.csv` before the runner
//!   finished at a speed of at least [`YAW_MIN_SPEED`] = 3 m/s; of those,
//!   `yaw_violations` turn faster than [`YAW_LIMIT`] = 0.6 rad/s with none of
//!   the runner's own events (any kind with it as `box_a` or `box_b`)
//!   within [`YAW_EVENT_WINDOW`] = 0.5 s.

use crate::error::SimError;
use crate::race_folder::{RaceFolder, RunnerRows};
use crate::scenario::resolve_runners;
use crate::track::{FIRST_BEND, HOME_STRAIGHT, SECOND_BEND};
use std::path::Path;

mod real_race;

/// Least speed at which the early yaw spike is looked for, m/s: below it a
/// heading swings at the box exit without meaning a turn (the yaw-rate
/// band's and `check_swerve_min_speed`'s 3 m/s).
const EARLY_SPIKE_MIN_SPEED: f64 = 3.0;
/// Time of the early-pack figure `centroid_7s`, s (the seed paper, 4.3.1:
/// the real pack stays about 2 m from its centroid until ~7 s).
pub const CENTROID_TIME: f64 = 7.0;

/// Yaw rate above which a moving runner must be near one of its own
/// events, rad/s (real dogs stay at or under ~0.4 rad/s except in bumps,
/// Eager et al., Animals 2021; 0.6 leaves room for the early spike).
pub const YAW_LIMIT: f64 = 0.6;

/// How close in time, s, a runner's own event must be to excuse a yaw rate
/// above [`YAW_LIMIT`] (either side of the event).
pub const YAW_EVENT_WINDOW: f64 = 0.5;

/// Speed below which any yaw rate is allowed, m/s (a runner leaving its box,
/// pulling up or down after a fall turns sharply at walking pace).
pub const YAW_MIN_SPEED: f64 = 3.0;

/// Distance from the boxes of the first split as the real one is timed,
/// m (REAL-RACES.md: at The Meadows 525 m the boxes to the post on the
/// first pass is about 75 m, 525 m less the 450 m lap post to post).
pub const SPLIT_DISTANCE: f64 = 75.0;

/// How far short of the race distance a finisher may run, as a share of it
/// (0.5 %: the running line is measured 1 m off the rail, and a railer may
/// run a little inside it, but not by more).
pub const SHORT_PATH: f64 = 0.005;

/// The figures of one race.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RaceFigures {
    /// Per runner (box order): top speed, m/s.
    pub top_speed: Vec<f64>,
    /// Per runner: time to 95 % of top speed, s.
    pub time_to_95: Vec<f64>,
    /// Per runner: speed at 5 s over 5 s, m/s².
    pub accel_5s: Vec<f64>,
    /// Per runner: loss of speed after top speed, m/s².
    pub decel: Vec<f64>,
    /// Field mean |yaw rate| mid-bend, first and second bend, rad/s.
    pub bend_yaw: [f64; 2],
    /// Field median of the early peak |yaw rate|, rad/s.
    pub early_spike: f64,
    /// Field median of the time of that peak, s.
    pub early_spike_time: f64,
    /// Mean distance from the pack centroid at 3 s, m.
    pub centroid_3s: f64,
    /// Mean distance from the pack centroid at the winner's finish, m.
    pub centroid_at_win: f64,
    /// Smallest `lure_mean_dist − separation` after 2 s, m.
    pub lure_margin_min: f64,
    /// Pearson r of lure speed and separation after 3 s.
    pub lure_speed_separation_r: f64,
    /// Pearson r of the lure's separation and the runners' mean distance
    /// from the lure after 2 s.
    pub separation_mean_distance_r: f64,
    /// Runners that finished.
    pub finished: usize,
    /// Runners in the race.
    pub runners: usize,
    /// Share of runner-pair-ticks closer than a quarter of the radii sum.
    pub close_pair_fraction: f64,
    /// NaN or infinite values in `runners.csv`.
    pub non_finite: usize,
    /// Runners with at least one bump, check or crowd, or a fall.
    pub interfered: usize,
    /// Events of all four kinds in `events.csv`.
    pub incidents: usize,
    /// Of those, in the first bend.
    pub incidents_first_bend: usize,
    /// Of those, in the home straight (the start, the run to the first bend
    /// and the run home).
    pub incidents_home_straight: usize,
    /// Whether any runner fell.
    pub fall: bool,
    /// Runners that fell.
    pub fallen: usize,
    /// Mean distance from the pack centroid at [`CENTROID_TIME`], m.
    pub centroid_7s: f64,
    /// Per finisher, box order: path length over the race distance, minus 1.
    pub path_excess: Vec<f64>,
    /// Per runner that got there: time to [`SPLIT_DISTANCE`] from the
    /// boxes, s.
    pub time_to_75: Vec<f64>,
    /// Mean finisher path of middle and of wide runners minus the
    /// railers', m (NaN where a style is missing).
    pub extra_ground: [f64; 2],
    /// Whether a runner met the fence on the run-up to the first bend.
    pub runup_fence: bool,
    /// The winner's place at the first post (1 = it led there), by
    /// `first_split_s`; `None` without a winner timed there.
    pub winner_at_first_post: Option<usize>,
    /// Runner-ticks before finishing at [`YAW_MIN_SPEED`] or faster.
    pub moving_ticks: usize,
    /// Of those, |yaw rate| > [`YAW_LIMIT`] with no own event within
    /// [`YAW_EVENT_WINDOW`].
    pub yaw_violations: usize,
}

/// Least-squares slope of `y` on `x`.
pub fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

/// Pearson correlation of `x` and `y`.
pub fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let syy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    sxy / (sxx * syy).sqrt()
}

/// Median of `v` (NaN when empty).
pub fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    match s.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => s[n / 2],
        n => 0.5 * (s[n / 2 - 1] + s[n / 2]),
    }
}

/// Per-runner series from `runners.csv`.
struct RunnerSeries {
    t: Vec<f64>,
    speed: Vec<f64>,
    yaw: Vec<f64>,
    distance: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    section: Vec<&'static str>,
    finished: Vec<bool>,
    /// Whether it has fallen, per row.
    fallen: Vec<bool>,
}

impl RunnerSeries {
    fn of(r: &RunnerRows) -> Self {
        Self {
            t: r.series(|row| row.t),
            speed: r.series(|row| row.speed),
            yaw: r.series(|row| row.yaw_rate.abs()),
            distance: r.series(|row| row.distance),
            x: r.series(|row| row.position.x),
            y: r.series(|row| row.position.y),
            section: r.series(|row| row.section),
            finished: r.series(|row| row.finished),
            fallen: r.series(|row| row.fallen),
        }
    }
}

impl RaceFigures {
    /// Computes the figures of the race written in `dir`.
    pub fn from_dir(dir: &Path) -> Result<Self, SimError> {
        Ok(Self::from_folder(&RaceFolder::read(dir)?))
    }

    /// Computes the figures of a race folder already read.
    pub fn from_folder(folder: &RaceFolder) -> Self {
        let radii: Vec<f64> = resolve_runners(&folder.scenario)
            .iter()
            .map(|c| c.body_radius)
            .collect();
        let series: Vec<RunnerSeries> = folder.runners.iter().map(RunnerSeries::of).collect();
        let non_finite = folder
            .runners
            .iter()
            .flat_map(|r| &r.rows)
            .map(|row| row.non_finite())
            .sum();
        let mut f = Self {
            runners: radii.len(),
            non_finite,
            ..Self::default()
        };
        f.runner_figures(&series);
        f.field_figures(folder);
        f.close_pair_fraction = close_pair_fraction(&series, &radii);
        f.real_race_figures(folder, &series);
        f
    }

    /// Each runner's speed figures, the field's mean mid-bend yaw rates
    /// and the median early spike.
    fn runner_figures(&mut self, series: &[RunnerSeries]) {
        let mut bend = [Vec::new(), Vec::new()];
        let mut spikes = Vec::new();
        let mut spike_times = Vec::new();
        for s in series {
            // A runner's figures end at its finish, or at its fall: a
            // fallen runner leaves the speed figures from the tick it falls.
            let end = (0..s.t.len())
                .find(|&i| s.finished[i] || s.fallen[i])
                .unwrap_or(s.t.len());
            if s.finished.iter().any(|&x| x) {
                self.finished += 1;
            }
            self.speed_figures(s, end);
            for (k, name) in [FIRST_BEND, SECOND_BEND].iter().enumerate() {
                let idx: Vec<usize> = (0..end).filter(|&i| s.section[i] == *name).collect();
                if idx.len() >= 4 {
                    let mid = &idx[idx.len() / 4..3 * idx.len() / 4];
                    bend[k].push(mid.iter().map(|&i| s.yaw[i]).sum::<f64>() / mid.len() as f64);
                }
            }
            // The early spike is looked for over the run from the boxes to
            // the first bend (the start phase, labelled home_straight
            // wherever the boxes stand), once the runner is moving (3 m/s,
            // as the yaw-rate band counts).
            let first_bend = (0..end).find(|&i| s.section[i] == FIRST_BEND).unwrap_or(end);
            let window: Vec<usize> = (0..first_bend)
                .filter(|&i| s.section[i] == HOME_STRAIGHT && s.speed[i] >= EARLY_SPIKE_MIN_SPEED)
                .collect();
            if let Some(&peak) = window.iter().max_by(|&&a, &&b| s.yaw[a].total_cmp(&s.yaw[b])) {
                spikes.push(s.yaw[peak]);
                spike_times.push(s.t[peak]);
            }
        }
        for (out, values) in self.bend_yaw.iter_mut().zip(&bend) {
            *out = values.iter().sum::<f64>() / values.len().max(1) as f64;
        }
        self.early_spike = median(&spikes);
        self.early_spike_time = median(&spike_times);
    }

    /// One runner's top speed, time to 95 % of it, mean acceleration over
    /// the first 5 s and loss of speed after the top, up to row `end`.
    fn speed_figures(&mut self, s: &RunnerSeries, end: usize) {
        let (imax, vmax) = s.speed[..end]
            .iter()
            .copied()
            .enumerate()
            .fold((0, f64::MIN), |b, (i, v)| if v > b.1 { (i, v) } else { b });
        self.top_speed.push(vmax);
        let i95 = s.speed[..end].iter().position(|&v| v >= 0.95 * vmax).unwrap_or(0);
        self.time_to_95.push(s.t[i95]);
        let i5 = s.t.iter().position(|&t| t >= 5.0 - 1e-9).unwrap_or(0);
        self.accel_5s.push(s.speed[i5] / 5.0);
        let i1 = s.t[..end].iter().position(|&t| t >= s.t[imax] + 1.0).unwrap_or(end);
        self.decel.push(if end > i1 + 2 {
            -slope(&s.t[i1..end], &s.speed[i1..end])
        } else {
            f64::NAN
        });
    }

    /// The field's figures from `race.csv` and `lure.csv`: the pack's
    /// spread and the lure's relations to the field.
    fn field_figures(&mut self, folder: &RaceFolder) {
        let winner = folder.winner_time();
        let rt: Vec<f64> = folder.race.iter().map(|r| r.t).collect();
        let at = |t: f64| {
            rt.iter()
                .position(|&x| x >= t - 1e-9)
                .unwrap_or(rt.len().saturating_sub(1))
        };
        let centroid: Vec<f64> = folder.race.iter().map(|r| r.centroid_mean_dist).collect();
        self.centroid_3s = centroid[at(3.0)];
        self.centroid_at_win = centroid[at(winner)];
        let lt: Vec<f64> = folder.lure.iter().map(|l| l.t).collect();
        let sep: Vec<f64> = folder.lure.iter().map(|l| l.separation).collect();
        let lure_speed: Vec<f64> = folder.lure.iter().map(|l| l.speed).collect();
        let mean_dist: Vec<f64> = folder.race.iter().map(|r| r.lure_mean_dist).collect();
        self.lure_margin_min = (0..lt.len())
            .filter(|&i| lt[i] > 2.0)
            .map(|i| mean_dist[i] - sep[i])
            .fold(f64::INFINITY, f64::min);
        let late: Vec<usize> = (0..lt.len()).filter(|&i| lt[i] > 3.0).collect();
        let ls: Vec<f64> = late.iter().map(|&i| lure_speed[i]).collect();
        let lsep: Vec<f64> = late.iter().map(|&i| sep[i]).collect();
        self.lure_speed_separation_r = pearson(&ls, &lsep);
        let after2: Vec<usize> = (0..lt.len()).filter(|&i| lt[i] > 2.0).collect();
        let s2: Vec<f64> = after2.iter().map(|&i| sep[i]).collect();
        let d2: Vec<f64> = after2.iter().map(|&i| mean_dist[i]).collect();
        self.separation_mean_distance_r = pearson(&s2, &d2);
        self.centroid_7s = centroid.get(at(CENTROID_TIME)).copied().unwrap_or(f64::NAN);
    }
}

/// The share of (tick, pair of runners) whose centres are closer than a
/// quarter of their two body radii (`radii`, m): bodies overlapping.
fn close_pair_fraction(series: &[RunnerSeries], radii: &[f64]) -> f64 {
    let (mut close, mut pairs) = (0usize, 0usize);
    let ticks = series.iter().map(|s| s.t.len()).min().unwrap_or(0);
    let n = radii.len();
    for k in 0..ticks {
        for a in 0..n {
            for b in a + 1..n {
                pairs += 1;
                let d = (series[a].x[k] - series[b].x[k]).hypot(series[a].y[k] - series[b].y[k]);
                if d < 0.25 * (radii[a] + radii[b]) {
                    close += 1;
                }
            }
        }
    }
    close as f64 / pairs.max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::race_folder::{RaceRecord, RaceSummary, Recorded, RunnerRecord};
    use crate::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, RunningStyle, parse_str};
    use crate::sim::RunnerResult;
    use crate::sim::components::{CongestionEvent, EventKind};
    use crate::sim::record::{RaceRow, RunnerRow};
    use glam::DVec2;

    const DT: f64 = 0.1;
    const TICKS: u64 = 100; // 0 to 9.9 s

    fn event(kind: EventKind, time: f64, box_a: usize, box_b: Option<usize>, section: &'static str) -> CongestionEvent {
        CongestionEvent {
            tick: (time / DT).round() as u64,
            time,
            kind,
            box_a,
            box_b,
            position: DVec2::ZERO,
            distance: 0.0,
            section,
            severity: 1.0,
        }
    }

    /// A made-up default race of 8 runners at 10 m/s, 10 m apart, turning
    /// at 0.1 rad/s, except where `row` says otherwise (box, t → speed,
    /// |yaw rate|, finished).
    fn folder(
        summary: RaceSummary,
        events: Vec<CongestionEvent>,
        row: impl Fn(usize, f64) -> Option<(f64, f64, bool)>,
    ) -> RaceFolder {
        let scenario = parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME).unwrap();
        let runners = (1..=8)
            .map(|b| RunnerRows {
                box_number: b,
                rows: (0..TICKS)
                    .map(|tick| {
                        let t = tick as f64 * DT;
                        let (speed, yaw, finished) = row(b, t).unwrap_or((10.0, 0.1, false));
                        RunnerRecord {
                            tick,
                            t,
                            row: RunnerRow {
                                box_number: b,
                                position: DVec2::new(10.0 * t, 10.0 * b as f64),
                                speed,
                                yaw_rate: -yaw,
                                section: HOME_STRAIGHT,
                                finished,
                                ..RunnerRow::default()
                            },
                        }
                    })
                    .collect(),
            })
            .collect();
        let race = (0..TICKS)
            .map(|tick| RaceRecord {
                tick,
                t: tick as f64 * DT,
                row: RaceRow {
                    centroid_mean_dist: 1.0 + 0.25 * tick as f64 * DT,
                    ..RaceRow::default()
                },
            })
            .collect();
        RaceFolder {
            dir: "made-up".into(),
            scenario,
            summary,
            factor_names: Vec::new(),
            runners,
            lure: (0..TICKS)
                .map(|tick| Recorded {
                    tick,
                    t: tick as f64 * DT,
                    row: Default::default(),
                })
                .collect(),
            race,
            events,
        }
    }

    fn summary_runner(b: usize, counts: [u32; 3], fell: bool, path: f64) -> RunnerResult {
        RunnerResult {
            box_number: b,
            name: format!("runner {b}"),
            place: (!fell).then_some(b),
            finish_time_s: (!fell).then_some(30.0),
            first_split_s: (!fell).then_some(5.3),
            top_speed_mps: 19.5,
            bumps: counts[0],
            checks: counts[1],
            crowds: counts[2],
            fell,
            fences: 0,
            path_length_m: path,
            style: RunningStyle::Railer,
            max_abs_yaw_rate: 0.4,
            peak_jerk: f64::NAN,
            peak_entry_jerk: f64::NAN,
            by_section: Vec::new(),
            jerk_by_section: Vec::new(),
        }
    }

    /// A summary holding only `runners` (the rest as a default race's).
    fn made_up_summary(runners: Vec<RunnerResult>) -> RaceSummary {
        RaceSummary {
            scenario: DEFAULT_SCENARIO_NAME.into(),
            seed: 1,
            dt: DT,
            race_distance_m: 525.0,
            ticks: TICKS,
            time_s: TICKS as f64 * DT,
            winner_time_s: Some(30.0),
            complete: true,
            error: None,
            all_finished: false,
            bumps: 0,
            checks: 0,
            crowds: 0,
            falls: 0,
            peak_jerk_mean: f64::NAN,
            peak_entry_jerk_mean: f64::NAN,
            sections: Vec::new(),
            files: None,
            runners,
        }
    }

    #[test]
    fn real_race_figures_from_a_made_up_folder() {
        let runners: Vec<RunnerResult> = (1..=8)
            .map(|b| match b {
                1 | 4 => summary_runner(b, [1, 0, 0], false, 530.25),
                2 => summary_runner(b, [0, 1, 0], false, 520.0),
                3 => summary_runner(b, [0, 0, 0], true, 200.0),
                5 => summary_runner(b, [0, 0, 2], false, 525.0),
                _ => summary_runner(b, [0, 0, 0], false, 535.5),
            })
            .collect();
        let events = vec![
            event(EventKind::Bump, 2.0, 1, Some(4), FIRST_BEND),
            event(EventKind::Check, 3.0, 2, None, FIRST_BEND),
            event(EventKind::Fall, 6.0, 3, None, SECOND_BEND),
            event(EventKind::Crowd, 1.0, 5, Some(6), HOME_STRAIGHT),
            event(EventKind::Crowd, 8.0, 5, Some(7), HOME_STRAIGHT),
        ];
        let f = RaceFigures::from_folder(&folder(made_up_summary(runners), events, |b, t| {
            let between = |a: f64, z: f64| t > a - 1e-9 && t < z - 1e-9;
            match b {
                // Box 1 swerves at 0.8 rad/s from 2.0 s to 2.8 s after its
                // bump at 2.0 s: excused up to 2.5 s, 3 ticks beyond.
                1 if between(2.0, 2.9) => Some((10.0, 0.8, false)),
                // Box 4, the bump's box_b, turns hard at 2.4 s: excused.
                4 if between(2.4, 2.5) => Some((10.0, 0.9, false)),
                // Box 6 turns hard at 5.0-5.4 s, 4 s after the crowd it
                // squeezed: 5 violations.
                6 if between(5.0, 5.5) => Some((10.0, 0.7, false)),
                // Box 7 turns hard slowly, then after finishing: neither counts.
                7 if between(5.0, 6.0) => Some((2.5, 1.5, false)),
                7 if t > 9.0 - 1e-9 => Some((10.0, 1.5, true)),
                // Box 8 at exactly 0.6 rad/s: not above the limit.
                8 => Some((10.0, 0.6, false)),
                // Box 3 falls at 6 s and stops.
                3 if t > 6.0 - 1e-9 => Some((0.0, 0.0, false)),
                _ => None,
            }
        }));
        // Interfered: boxes 1, 2, 3 (fell), 4, 5; not 6 (it squeezed), 7, 8.
        assert_eq!(f.interfered, 5);
        assert_eq!(
            (f.incidents, f.incidents_first_bend, f.incidents_home_straight, f.fall),
            (5, 2, 2, true)
        );
        // race.csv's centroid distance at 7 s: 1 + 0.25 * 7 = 2.75 m (to 1e-12 m).
        assert!((f.centroid_7s - 2.75).abs() < 1e-12, "{}", f.centroid_7s);
        // Finishers in box order (box 3 fell): 530.25/525 - 1 = 0.01, ...
        let expected = [0.01, 520.0 / 525.0 - 1.0, 0.01, 0.0, 535.5 / 525.0 - 1.0, 0.02, 0.02];
        assert_eq!(f.path_excess.len(), expected.len());
        for (got, want) in f.path_excess.iter().zip(expected) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        // Moving ticks: 8 runners x 100, less box 3 after its fall (40),
        // box 7's 10 slow ticks and its 10 after finishing.
        assert_eq!(f.moving_ticks, 800 - 40 - 10 - 10);
        // Violations: box 1 at 2.6, 2.7, 2.8 s (more than 0.5 s after its
        // bump), box 6 at 5.0-5.4 s.
        assert_eq!(f.yaw_violations, 3 + 5);
        // Every runner at the post in 5.3 s: the winner (box 1) ties the
        // lead, and a tie is a lead.
        assert_eq!(f.winner_at_first_post, Some(1));
    }

    #[test]
    fn the_winners_place_at_the_first_post_counts_the_runners_ahead_of_it() {
        let mut runners: Vec<RunnerResult> = (1..=4).map(|b| summary_runner(b, [0; 3], false, 525.0)).collect();
        // Box 1 wins; boxes 3 and 4 passed the post before it, box 2 after.
        for (r, t) in runners.iter_mut().zip([5.30, 5.40, 5.20, 5.25]) {
            r.first_split_s = Some(t);
        }
        assert_eq!(real_race::winner_at_first_post(&runners), Some(3));
        runners[0].first_split_s = None;
        assert_eq!(
            real_race::winner_at_first_post(&runners),
            None,
            "a winner not timed there"
        );
    }
}
