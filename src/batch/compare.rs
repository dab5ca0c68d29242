//! Two scenarios on the same seeds (common random numbers): the paired
//! difference B − A of each metric, with its 95 % interval.
//!
//! The seeds run a chunk at a time and each metric is kept as running sums
//! ([`RunningMean`]), so memory does not grow with the number of races.

use super::stats::{Estimate, RunningMean};
use crate::error::SimError;
use crate::scenario::Scenario;
use crate::sim::RaceOutcome;
use crate::sim::components::EventKind;
use crate::track::Track;
use serde::Serialize;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// What a compared metric measures, which sets its unit (and its panel of
/// `compare.png`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MetricKind {
    /// A box's share of wins (0..1).
    WinShare,
    /// A time, s.
    Time,
    /// Events per race (a count).
    Events,
    /// A lateral jerk, m/s³.
    Jerk,
}

/// One compared metric.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompareRow {
    /// Metric name.
    pub metric: String,
    /// What it measures.
    pub kind: MetricKind,
    /// Mean under A.
    pub a: f64,
    /// Mean under B.
    pub b: f64,
    /// Paired difference B − A with its 95 % interval.
    pub difference: Estimate,
}

/// The event metrics after the win shares and the winning time, in the
/// order [`metrics`] computes them: the race's totals of each kind, then
/// those in the first bend.
const EVENT_METRICS: [&str; 8] = [
    "bumps per race",
    "checks per race",
    "crowds per race",
    "falls per race",
    "first-bend bumps per race",
    "first-bend checks per race",
    "first-bend crowds per race",
    "first-bend falls per race",
];

/// The metrics after [`EVENT_METRICS`], with their kinds: the first bend's
/// incidents (bumps, once per pair, + checks + crowds + falls there: the sum
/// a design should lower), the race's checks + crowds (the congestion the
/// lure's driving changes, seed paper 4.3.3 and 4.3.6), then the race's
/// mean over its runners of their `peak_jerk` and of their
/// `peak_entry_jerk` (`sim::jerk`).
const LATER_METRICS: [(&str, MetricKind); 4] = [
    ("first_bend_incidents", MetricKind::Events),
    ("checks_and_crowds", MetricKind::Events),
    ("mean peak jerk (m/s^3)", MetricKind::Jerk),
    ("mean peak entry jerk (m/s^3)", MetricKind::Jerk),
];

/// Per-race metrics, in a fixed order: win (0/1) per box, winning time,
/// then [`EVENT_METRICS`] (a bump once per pair of runners), then
/// [`LATER_METRICS`].
fn metrics(o: &RaceOutcome, runners: usize, first_bend: Option<usize>) -> Vec<f64> {
    let mut m: Vec<f64> = (1..=runners)
        .map(|b| {
            f64::from(u8::from(
                o.runners.iter().any(|r| r.box_number == b && r.place == Some(1)),
            ))
        })
        .collect();
    m.push(o.winner_time_s.unwrap_or(f64::NAN));
    // Events are per runner: a bump is in both runners' counts.
    let per_race = |k: EventKind, n: u32| if k == EventKind::Bump { n / 2 } else { n };
    let total = |k: EventKind| {
        o.runners
            .iter()
            .map(|r| match k {
                EventKind::Bump => r.bumps,
                EventKind::Check => r.checks,
                EventKind::Crowd => r.crowds,
                EventKind::Fall => u32::from(r.fell),
            })
            .sum::<u32>()
    };
    let fb = |k: EventKind| first_bend.map_or(0, |i| o.runners.iter().map(|r| r.by_section[i].of(k)).sum::<u32>());
    m.extend(EventKind::ALL.map(|k| f64::from(per_race(k, total(k)))));
    let congestion = total(EventKind::Check) + total(EventKind::Crowd);
    let first_bend = EventKind::ALL.map(|k| per_race(k, fb(k)));
    m.extend(first_bend.map(f64::from));
    m.push(f64::from(first_bend.iter().sum::<u32>()));
    m.push(f64::from(congestion));
    m.push(o.mean_peak_jerk());
    m.push(o.mean_peak_entry_jerk());
    m
}

fn run_all(
    s: &Scenario,
    track: &Arc<Track>,
    seeds: &[u64],
    pool: &rayon::ThreadPool,
) -> Result<Vec<Vec<f64>>, SimError> {
    let first_bend = track.sections().iter().position(|x| x.name == crate::track::FIRST_BEND);
    super::race_seeds(s, track, seeds, pool, |_, o| metrics(o, s.runners.count, first_bend))
        .map_err(|e| SimError::Runtime(format!("{}: {e}", s.name)))
}

/// Compares `a` and `b` over `races` seeds from `first_seed` on `threads`
/// threads. Both must have the same number of runners. `progress` is told
/// the seeds done (both scenarios run) after each chunk; once `stop` is
/// set (a signal) it stops before the next chunk with an error.
pub fn compare(
    a: &Scenario,
    b: &Scenario,
    races: u64,
    first_seed: u64,
    threads: usize,
    progress: &dyn Fn(u64),
    stop: &AtomicBool,
) -> Result<Vec<CompareRow>, SimError> {
    super::check_seed_range(first_seed, races)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| SimError::Runtime(format!("cannot start {threads} threads: {e}")))?;
    let (track_a, track_b) = (Arc::new(Track::new(&a.track)), Arc::new(Track::new(&b.track)));
    let runners = a.runners.count;
    let mut names: Vec<(String, MetricKind)> = (1..=runners)
        .map(|b| (format!("win share box {b}"), MetricKind::WinShare))
        .collect();
    names.push(("winning time (s)".into(), MetricKind::Time));
    names.extend(EVENT_METRICS.map(|m| (m.to_string(), MetricKind::Events)));
    names.extend(LATER_METRICS.map(|(m, kind)| (m.to_string(), kind)));
    // Per metric: A's values, B's values, and the paired differences (each
    // over the races where it is finite).
    let mut sums = vec![[RunningMean::default(); 3]; names.len()];
    let chunk = super::chunk_len(threads) as u64;
    let mut start = 0u64;
    while start < races {
        if stop.load(Ordering::Relaxed) {
            return Err(SimError::Runtime("compare stopped by a signal: nothing written".into()));
        }
        let seeds: Vec<u64> = (start..races.min(start + chunk)).map(|k| first_seed + k).collect();
        let ma = run_all(a, &track_a, &seeds, &pool)?;
        let mb = run_all(b, &track_b, &seeds, &pool)?;
        for (ra, rb) in ma.iter().zip(&mb) {
            for (metric, (x, y)) in sums.iter_mut().zip(ra.iter().zip(rb)) {
                for (m, v) in metric.iter_mut().zip([*x, *y, y - x]) {
                    if v.is_finite() {
                        m.add(v);
                    }
                }
            }
        }
        start += chunk;
        progress(start.min(races));
    }
    Ok(names
        .into_iter()
        .zip(sums)
        .map(|((metric, kind), [xa, xb, diff])| CompareRow {
            metric,
            kind,
            a: xa.estimate().value,
            b: xb.estimate().value,
            difference: diff.estimate(),
        })
        .collect())
}
