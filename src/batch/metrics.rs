//! The per-race metrics that `compare` and `sweep` report, computed from a
//! race's rows as the batch files hold them ([`RaceRows`]), so a metric of
//! a race run in memory (`compare`) and of one read back from a batch
//! folder (`sweep`) is the same number.
//!
//! The order is fixed: a win (0/1) per box, the winning time, the race's
//! events of each kind, those in the first bend, the first bend's
//! incidents, the checks and crowds, the runners' mean peak jerks, and the
//! share of runners interfered with.

use super::rows::RaceRows;
use serde::Serialize;

/// What a metric measures, which sets its unit (and its panel of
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
    /// A share of the race's runners (0..1).
    Share,
    /// A ratio of two shares (0..1): the box fairness of a comparison.
    Ratio,
}

impl MetricKind {
    /// The unit of a metric of this kind, as axis labels show it.
    pub fn unit(self) -> &'static str {
        match self {
            Self::WinShare => "share of races",
            Self::Time => "s",
            Self::Events => "per race",
            Self::Jerk => "m/s^3",
            Self::Share => "share of runners",
            Self::Ratio => "ratio",
        }
    }
}

/// The event metrics after the win shares and the winning time, in the
/// order [`race_metrics`] computes them: the race's totals of each kind,
/// then those in the first bend (a bump once per pair of runners).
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
/// incidents (bumps + checks + crowds + falls + fence meetings there: the
/// sum a design should lower), the race's checks + crowds (the congestion the lure's
/// driving changes, seed paper 4.3.3 and 4.3.6), the race's mean over its
/// runners of their `peak_jerk` and of their `peak_entry_jerk`
/// (`sim::jerk`), the share of its runners with a bump, check, crowd
/// or fall, the margins from the winner to the second and to the last
/// finisher (NaN with fewer than two finishers), and the mean of its
/// runners' first splits (NaN for a race of at most one lap), the
/// runners' meetings with the outside fence, and the share of its runners
/// with anything in the first bend (`sections.csv`'s `runners_interfered`).
const LATER_METRICS: [(&str, MetricKind); 10] = [
    ("first_bend_incidents", MetricKind::Events),
    ("checks_and_crowds", MetricKind::Events),
    ("mean peak jerk (m/s^3)", MetricKind::Jerk),
    ("mean peak entry jerk (m/s^3)", MetricKind::Jerk),
    ("share of runners interfered with", MetricKind::Share),
    ("margin winner to second (s)", MetricKind::Time),
    ("margin winner to last (s)", MetricKind::Time),
    ("mean first split (s)", MetricKind::Time),
    ("fence meetings per race", MetricKind::Events),
    ("share of runners interfered with in the first bend", MetricKind::Share),
];

/// The metrics' names and kinds for a race of `runners` runners, in the
/// order of [`race_metrics`].
pub fn metric_names(runners: usize) -> Vec<(String, MetricKind)> {
    let mut names: Vec<(String, MetricKind)> = (1..=runners)
        .map(|b| (format!("win share box {b}"), MetricKind::WinShare))
        .collect();
    names.push(("winning time (s)".into(), MetricKind::Time));
    names.extend(EVENT_METRICS.map(|m| (m.to_string(), MetricKind::Events)));
    names.extend(LATER_METRICS.map(|(m, kind)| (m.to_string(), kind)));
    names
}

/// One race's metrics from its rows, in the order of [`metric_names`]
/// (`runners` boxes): NaN where a race has none (no winner, no runner).
pub fn race_metrics(rows: &RaceRows, runners: usize) -> Vec<f64> {
    let results = &rows.results;
    let mut m: Vec<f64> = (1..=runners)
        .map(|b| {
            f64::from(u8::from(
                results.iter().any(|r| r.box_number == b && r.place == Some(1)),
            ))
        })
        .collect();
    m.push(
        results
            .iter()
            .find(|r| r.place == Some(1))
            .and_then(|r| r.finish_time_s)
            .unwrap_or(f64::NAN),
    );
    // A bump is in both runners' counts: once per race here.
    let sum = |f: fn(&super::ResultRow) -> u64| results.iter().map(f).sum::<u64>();
    let falls = results.iter().filter(|r| r.fell).count() as u64;
    let totals = [sum(|r| r.bumps) / 2, sum(|r| r.checks), sum(|r| r.crowds), falls];
    let first_bend_row = rows.sections.iter().find(|s| s.section == crate::track::FIRST_BEND);
    let first_bend = first_bend_row.map_or([0; 4], |s| s.events);
    let first_bend_fences = first_bend_row.map_or(0, |s| s.fences);
    m.extend(totals.iter().chain(&first_bend).map(|&n| n as f64));
    // A runner meeting the fence is interfered with as one bumped is.
    m.push((first_bend.iter().sum::<u64>() + first_bend_fences) as f64);
    m.push((totals[1] + totals[2]) as f64);
    let mean = |value: fn(&super::ResultRow) -> f64| results.iter().map(value).sum::<f64>() / results.len() as f64;
    m.push(mean(|r| r.peak_jerk));
    m.push(mean(|r| r.peak_entry_jerk));
    m.push(mean(|r| f64::from(u8::from(r.interfered()))));
    let mut times: Vec<f64> = results.iter().filter_map(|r| r.finish_time_s).collect();
    times.sort_by(f64::total_cmp);
    let margin = |i: usize| {
        if times.len() >= 2 {
            times[i] - times[0]
        } else {
            f64::NAN
        }
    };
    m.push(margin(1));
    m.push(margin(times.len().saturating_sub(1)));
    let splits: Vec<f64> = results.iter().filter_map(|r| r.first_split_s).collect();
    m.push(if splits.is_empty() {
        f64::NAN
    } else {
        splits.iter().sum::<f64>() / splits.len() as f64
    });
    m.push(sum(|r| r.fences) as f64);
    m.push(if results.is_empty() {
        f64::NAN
    } else {
        first_bend_row.map_or(0, |s| s.interfered) as f64 / results.len() as f64
    });
    m
}
