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

use crate::error::SimError;
use crate::race_folder::{RaceFolder, RunnerRows};
use crate::scenario::resolve_runners;
use crate::track::{FIRST_BEND, HOME_STRAIGHT, SECOND_BEND};
use std::path::Path;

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
    x: Vec<f64>,
    y: Vec<f64>,
    section: Vec<&'static str>,
    finished: Vec<bool>,
}

impl RunnerSeries {
    fn of(r: &RunnerRows) -> Self {
        Self {
            t: r.series(|row| row.t),
            speed: r.series(|row| row.speed),
            yaw: r.series(|row| row.yaw_rate.abs()),
            x: r.series(|row| row.position.x),
            y: r.series(|row| row.position.y),
            section: r.series(|row| row.section),
            finished: r.series(|row| row.finished),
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
        let winner = folder.winner_time();
        let n_runners = radii.len();
        let series: Vec<RunnerSeries> = folder.runners.iter().map(RunnerSeries::of).collect();
        let non_finite = folder
            .runners
            .iter()
            .flat_map(|r| &r.rows)
            .map(|row| row.non_finite())
            .sum();
        let mut f = Self {
            runners: n_runners,
            non_finite,
            ..Self::default()
        };
        let mut bend = [Vec::new(), Vec::new()];
        let mut spikes = Vec::new();
        let mut spike_times = Vec::new();
        for s in &series {
            let end = s.finished.iter().position(|&x| x).unwrap_or(s.t.len());
            if end < s.t.len() {
                f.finished += 1;
            }
            let (imax, vmax) = s.speed[..end]
                .iter()
                .copied()
                .enumerate()
                .fold((0, f64::MIN), |b, (i, v)| if v > b.1 { (i, v) } else { b });
            f.top_speed.push(vmax);
            let i95 = s.speed[..end].iter().position(|&v| v >= 0.95 * vmax).unwrap_or(0);
            f.time_to_95.push(s.t[i95]);
            let i5 = s.t.iter().position(|&t| t >= 5.0 - 1e-9).unwrap_or(0);
            f.accel_5s.push(s.speed[i5] / 5.0);
            let i1 = s.t[..end].iter().position(|&t| t >= s.t[imax] + 1.0).unwrap_or(end);
            f.decel.push(if end > i1 + 2 {
                -slope(&s.t[i1..end], &s.speed[i1..end])
            } else {
                f64::NAN
            });
            for (k, name) in [FIRST_BEND, SECOND_BEND].iter().enumerate() {
                let idx: Vec<usize> = (0..end).filter(|&i| s.section[i] == *name).collect();
                if idx.len() >= 4 {
                    let mid = &idx[idx.len() / 4..3 * idx.len() / 4];
                    bend[k].push(mid.iter().map(|&i| s.yaw[i]).sum::<f64>() / mid.len() as f64);
                }
            }
            let window: Vec<usize> = (0..end)
                .filter(|&i| (1.0..=4.0).contains(&s.t[i]) && s.section[i] == HOME_STRAIGHT)
                .collect();
            if let Some(&peak) = window.iter().max_by(|&&a, &&b| s.yaw[a].total_cmp(&s.yaw[b])) {
                spikes.push(s.yaw[peak]);
                spike_times.push(s.t[peak]);
            }
        }
        for (out, values) in f.bend_yaw.iter_mut().zip(&bend) {
            *out = values.iter().sum::<f64>() / values.len().max(1) as f64;
        }
        f.early_spike = median(&spikes);
        f.early_spike_time = median(&spike_times);

        let rt: Vec<f64> = folder.race.iter().map(|r| r.t).collect();
        let at = |t: f64| {
            rt.iter()
                .position(|&x| x >= t - 1e-9)
                .unwrap_or(rt.len().saturating_sub(1))
        };
        let centroid: Vec<f64> = folder.race.iter().map(|r| r.centroid_mean_dist).collect();
        f.centroid_3s = centroid[at(3.0)];
        f.centroid_at_win = centroid[at(winner)];
        let lt: Vec<f64> = folder.lure.iter().map(|l| l.t).collect();
        let sep: Vec<f64> = folder.lure.iter().map(|l| l.separation).collect();
        let lure_speed: Vec<f64> = folder.lure.iter().map(|l| l.speed).collect();
        let mean_dist: Vec<f64> = folder.race.iter().map(|r| r.lure_mean_dist).collect();
        f.lure_margin_min = (0..lt.len())
            .filter(|&i| lt[i] > 2.0)
            .map(|i| mean_dist[i] - sep[i])
            .fold(f64::INFINITY, f64::min);
        let late: Vec<usize> = (0..lt.len()).filter(|&i| lt[i] > 3.0).collect();
        let ls: Vec<f64> = late.iter().map(|&i| lure_speed[i]).collect();
        let lsep: Vec<f64> = late.iter().map(|&i| sep[i]).collect();
        f.lure_speed_separation_r = pearson(&ls, &lsep);
        let after2: Vec<usize> = (0..lt.len()).filter(|&i| lt[i] > 2.0).collect();
        let s2: Vec<f64> = after2.iter().map(|&i| sep[i]).collect();
        let d2: Vec<f64> = after2.iter().map(|&i| mean_dist[i]).collect();
        f.separation_mean_distance_r = pearson(&s2, &d2);

        let (mut close, mut pairs) = (0usize, 0usize);
        let ticks = series.iter().map(|s| s.t.len()).min().unwrap_or(0);
        for k in 0..ticks {
            for a in 0..n_runners {
                for b in a + 1..n_runners {
                    pairs += 1;
                    let d = (series[a].x[k] - series[b].x[k]).hypot(series[a].y[k] - series[b].y[k]);
                    if d < 0.25 * (radii[a] + radii[b]) {
                        close += 1;
                    }
                }
            }
        }
        f.close_pair_fraction = close as f64 / pairs.max(1) as f64;
        f
    }
}
