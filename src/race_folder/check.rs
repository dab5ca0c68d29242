//! The checks a replay makes on a race folder before it draws anything:
//! every value it reads finite and in a physical range, the ticks strictly
//! increasing from 0, every tick with each of the race's boxes exactly
//! once, `lure.csv` recording the same ticks as `runners.csv`, events of
//! known boxes inside the race, and the last tick the one `summary.json`
//! says the race ran to. A folder that fails is an [`InputError`]-kind
//! error (exit 2) naming `file:line`, the column and the allowed range,
//! so a damaged or mixed-up folder never renders frames without end.
//!
//! [`InputError`]: crate::error::InputError

use super::{LureRecord, RaceRecord, RaceSummary, Rows, RunnerRecord, read_summary};
use crate::error::{InputError, SimError};
use crate::output::manifest::{Manifest, Written};
use crate::race_files::SUMMARY_FILE;
use crate::scenario::{Scenario, TICK_LIMIT};
use crate::sim::components::CongestionEvent;
use std::path::Path;

/// Positions, m: a track is at most a few hundred metres across.
const POSITION: (f64, f64, &str) = (-10_000.0, 10_000.0, "m");
/// Speeds and velocity components, m/s.
const SPEED: (f64, f64, &str) = (0.0, 100.0, "m/s");
/// A velocity component or a factor's change of velocity, m/s.
const VELOCITY: (f64, f64, &str) = (-100.0, 100.0, "m/s");
/// Headings (unwrapped, rad) and yaw rates (rad/s).
const ANGLE: (f64, f64, &str) = (-1_000.0, 1_000.0, "rad or rad/s");
/// Distances along the track, m (three laps at most, and the run-out).
const DISTANCE: (f64, f64, &str) = (-1_000.0, 100_000.0, "m");
/// Lateral jerk, m/s³ (optional: folders written before it lack it).
const JERK: (f64, f64, &str) = (-100_000.0, 100_000.0, "m/s^3");
/// How far a row's `t` may be from `tick · dt`, s (4 decimals written).
const TIME_SLACK: f64 = 1e-3;

/// What a checked folder tells the replay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplayBounds {
    /// The last recorded tick.
    pub last_tick: u64,
    /// Its race time, s: no frame is drawn after it.
    pub time_s: f64,
    /// Recorded ticks (rows of `lure.csv`, groups of `runners.csv`).
    pub ticks: u64,
}

/// `v` of `column` checked to be finite and in `[lo, hi]`.
fn value<R: super::Row>(
    rows: &Rows<R>,
    column: &str,
    v: f64,
    (lo, hi, unit): (f64, f64, &str),
) -> Result<(), SimError> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        return Ok(());
    }
    Err(rows.error(&format!(
        "column `{column}`: {v} is not a finite number in range (allowed: [{lo}, {hi}] {unit})"
    )))
}

/// The row's `t` checked against its tick.
fn time<R: super::Row>(rows: &Rows<R>, tick: u64, t: f64, dt: f64) -> Result<(), SimError> {
    let expected = tick as f64 * dt;
    if t.is_finite() && (t - expected).abs() <= TIME_SLACK {
        return Ok(());
    }
    Err(rows.error(&format!(
        "column `t`: {t} s is not tick {tick} × dt {dt} s = {expected:.4} s (allowed: within {TIME_SLACK} s of it)"
    )))
}

fn check_runner(rows: &Rows<RunnerRecord>, r: &RunnerRecord, dt: f64) -> Result<(), SimError> {
    time(rows, r.tick, r.t, dt)?;
    value(rows, "x", r.position.x, POSITION)?;
    value(rows, "y", r.position.y, POSITION)?;
    value(rows, "vx", r.velocity.x, VELOCITY)?;
    value(rows, "vy", r.velocity.y, VELOCITY)?;
    value(rows, "speed", r.speed, SPEED)?;
    value(rows, "heading", r.heading, ANGLE)?;
    value(rows, "yaw_rate", r.yaw_rate, ANGLE)?;
    value(rows, "distance", r.distance, DISTANCE)?;
    value(rows, "rail_offset", r.rail_offset, POSITION)?;
    if let Some(j) = r.lateral_jerk {
        value(rows, crate::race_files::LATERAL_JERK_COLUMN, j, JERK)?;
    }
    for (name, f) in rows.columns().factor_names().iter().zip(&r.factors) {
        value(rows, &format!("{name}_x"), f.x, VELOCITY)?;
        value(rows, &format!("{name}_y"), f.y, VELOCITY)?;
    }
    Ok(())
}

fn check_lure(rows: &Rows<LureRecord>, l: &LureRecord, dt: f64) -> Result<(), SimError> {
    time(rows, l.tick, l.t, dt)?;
    value(rows, "x", l.position.x, POSITION)?;
    value(rows, "y", l.position.y, POSITION)?;
    value(rows, "speed", l.speed, SPEED)?;
    value(rows, "distance", l.distance, DISTANCE)?;
    value(rows, "separation", l.separation, DISTANCE)
}

fn check_race_row(rows: &Rows<RaceRecord>, r: &RaceRecord, dt: f64, count: usize) -> Result<(), SimError> {
    time(rows, r.tick, r.t, dt)?;
    if !(1..=count).contains(&r.leader_box) {
        return Err(rows.error(&format!(
            "column `leader_box`: box {} is not in the race (1..={count})",
            r.leader_box
        )));
    }
    value(rows, "centroid_mean_dist", r.centroid_mean_dist, (0.0, POSITION.1, "m"))?;
    value(rows, "lure_mean_dist", r.lure_mean_dist, (0.0, POSITION.1, "m"))
}

/// The files of the folder checked against what was written: each file
/// `summary.json` records (`files`, its SHA-256) has that content, and
/// `summary.json` itself is as the folder's manifest records it (where
/// one lists it). Folders written before either record pass unchecked.
fn check_contents(dir: &Path, summary: &RaceSummary) -> Result<(), SimError> {
    let differs = |name: &str, want: &str| {
        let path = dir.join(name);
        Written::of_file(&path).map_or(true, |w| w.sha256 != want)
    };
    if let Some(files) = &summary.files {
        for (name, want) in files {
            if differs(name, want) {
                return Err(InputError::file(
                    dir.join(name).display().to_string(),
                    format!(
                        "edited or from another race: its content is not the one {SUMMARY_FILE} records (SHA-256 {want}); re-run the race to replay it"
                    ),
                )
                .into());
            }
        }
    }
    if let Some(written) = Manifest::read_only(dir).and_then(|m| m.written(SUMMARY_FILE))
        && differs(SUMMARY_FILE, &written.sha256)
    {
        return Err(InputError::file(
            dir.join(SUMMARY_FILE).display().to_string(),
            "edited since greyhound-sim wrote it (its SHA-256 is not the one the folder's manifest records)",
        )
        .into());
    }
    Ok(())
}

/// `summary.json`'s `ticks`, checked against the scenario.
fn summary_ticks(dir: &Path, scenario: &Scenario, summary: &RaceSummary) -> Result<u64, SimError> {
    let file = dir.join(SUMMARY_FILE).display().to_string();
    let bound = ((scenario.simulation.time_limit / scenario.simulation.dt).ceil() as u64).min(TICK_LIMIT);
    if summary.ticks > bound {
        return Err(InputError::field(
            &file,
            "ticks",
            format!("{} is not a tick count of this scenario", summary.ticks),
            format!("0..={bound} (time_limit / dt)"),
        )
        .into());
    }
    Ok(summary.ticks)
}

/// Checks the files of the race folder `dir` (its scenario already read)
/// that a replay reads.
pub fn check_replay(dir: &Path, scenario: &Scenario) -> Result<ReplayBounds, SimError> {
    check_replay_with(dir, scenario, &read_summary(dir)?)
}

/// [`check_replay`] with the folder's `summary.json` already read.
pub fn check_replay_with(dir: &Path, scenario: &Scenario, summary: &RaceSummary) -> Result<ReplayBounds, SimError> {
    let summary_ticks = summary_ticks(dir, scenario, summary)?;
    let complete = summary.complete;
    let every = u64::from(scenario.outputs.record_every.max(1));
    let expected_last = summary_ticks / every * every;
    let dt = scenario.simulation.dt;
    let count = scenario.runners.count;
    let mut runners = Rows::<RunnerRecord>::open(dir)?;
    let mut lure = Rows::<LureRecord>::open(dir)?;
    let mut race = Rows::<RaceRecord>::open(dir)?;
    let mut seen = vec![false; count];
    // The tick being read, the line it began at and its rows so far.
    let mut group: Option<(u64, usize, usize)> = None;
    let mut bounds = ReplayBounds {
        last_tick: 0,
        time_s: 0.0,
        ticks: 0,
    };
    while let Some(row) = runners.next_of(count)? {
        check_runner(&runners, &row, dt)?;
        match group {
            Some((tick, ..)) if tick == row.tick => {}
            Some(g) if row.tick != g.0 + every => return Err(out_of_order(&runners, row.tick, g.0, every)),
            previous => {
                if let Some(g) = previous {
                    close(&runners, &mut seen, g)?;
                } else if row.tick != 0 {
                    return Err(runners.error(&format!("column `tick`: the first tick is {}, not 0", row.tick)));
                }
                if row.tick > summary_ticks {
                    return Err(runners.error(&format!(
                        "column `tick`: tick {} is past the race's last, {summary_ticks} ({SUMMARY_FILE} `ticks`)",
                        row.tick
                    )));
                }
                group = Some((row.tick, runners.line(), 0));
                check_tick_rows(&runners, &mut lure, &mut race, &row, dt, count)?;
                bounds.ticks += 1;
                bounds.last_tick = row.tick;
                bounds.time_s = row.t;
            }
        }
        let b = row.box_number - 1;
        if std::mem::replace(&mut seen[b], true) {
            return Err(runners.error(&format!(
                "column `box`: box {} twice at tick {}",
                row.box_number, row.tick
            )));
        }
        if let Some(g) = group.as_mut() {
            g.2 += 1;
        }
    }
    let Some(last) = group else {
        return Err(runners.error("no rows: the file has only its header"));
    };
    close(&runners, &mut seen, last)?;
    check_ends(
        &runners,
        &mut lure,
        &mut race,
        bounds.last_tick,
        expected_last,
        summary_ticks,
        complete,
    )?;
    check_events(dir, count, bounds.last_tick)?;
    // Last, so a damaged value is named by its line and column first.
    check_contents(dir, summary)?;
    Ok(bounds)
}

/// The error for `tick` read after `previous` where the next recorded
/// tick is `previous + every`.
fn out_of_order(runners: &Rows<RunnerRecord>, tick: u64, previous: u64, every: u64) -> SimError {
    let order = if tick < previous {
        "ticks must increase, rows in tick order"
    } else {
        "a recorded tick is missing"
    };
    runners.error(&format!(
        "column `tick`: tick {tick} after tick {previous}: {order} (one every outputs.record_every = {every} ticks)"
    ))
}

/// The rows of `lure.csv` and `race.csv` at the tick `runners.csv`'s row
/// `row` opens, read and checked.
fn check_tick_rows(
    runners: &Rows<RunnerRecord>,
    lure: &mut Rows<LureRecord>,
    race: &mut Rows<RaceRecord>,
    row: &RunnerRecord,
    dt: f64,
    count: usize,
) -> Result<(), SimError> {
    let l = same_tick(lure, row.tick, runners.line())?;
    check_lure(lure, &l, dt)?;
    let r = same_tick(race, row.tick, runners.line())?;
    check_race_row(race, &r, dt, count)
}

/// The three per-tick files end together, where `summary.json` says the
/// race ended (`expected_last`, the last recorded tick of a race of
/// `summary_ticks`; earlier for a race stopped by a fault, not `complete`).
fn check_ends(
    runners: &Rows<RunnerRecord>,
    lure: &mut Rows<LureRecord>,
    race: &mut Rows<RaceRecord>,
    last_tick: u64,
    expected_last: u64,
    summary_ticks: u64,
    complete: bool,
) -> Result<(), SimError> {
    // A race stopped by a fault ends early; a complete one at its last tick.
    if last_tick != expected_last && (complete || last_tick > expected_last) {
        return Err(runners.error(&format!(
            "the file ends at tick {last_tick}, but {SUMMARY_FILE} says the race ran to tick {summary_ticks} \
             (last recorded: {expected_last}): runners.csv is cut short or from another run"
        )));
    }
    if let Some(l) = lure.next().transpose()? {
        return Err(lure.error(&format!("tick {} is past runners.csv's last tick, {last_tick}", l.tick)));
    }
    if let Some(r) = race.next().transpose()? {
        return Err(race.error(&format!("tick {} is past runners.csv's last tick, {last_tick}", r.tick)));
    }
    Ok(())
}

/// The next row of `rows` (`lure.csv` or `race.csv`), which records the
/// same ticks as `runners.csv`: `tick`, the one `runners.csv` records at
/// its line `line`.
fn same_tick<T>(rows: &mut Rows<super::Recorded<T>>, tick: u64, line: usize) -> Result<super::Recorded<T>, SimError>
where
    super::Recorded<T>: super::Row,
{
    match rows.next().transpose()? {
        Some(r) if r.tick == tick => Ok(r),
        Some(r) => Err(rows.error(&format!(
            "column `tick`: tick {}, but runners.csv:{line} records tick {tick} here \
             (the two files record the same ticks, in the same order)",
            r.tick
        ))),
        None => Err(rows.error(&format!(
            "ends (after line {}) before runners.csv's tick {tick} at runners.csv:{line}",
            rows.line()
        ))),
    }
}

/// Ends the tick `(tick, first line, rows)`: every box of the race seen once.
fn close(
    runners: &Rows<RunnerRecord>,
    seen: &mut [bool],
    (tick, line, rows): (u64, usize, usize),
) -> Result<(), SimError> {
    if rows != seen.len() {
        let missing: Vec<String> = (1..=seen.len())
            .filter(|b| !seen[b - 1])
            .map(|b| b.to_string())
            .collect();
        return Err(runners.error_at(
            line,
            &format!(
                "tick {tick} has {rows} rows, the race {} runners (boxes missing: {})",
                seen.len(),
                missing.join(", ")
            ),
        ));
    }
    seen.iter_mut().for_each(|s| *s = false);
    Ok(())
}

/// Every event of a box in the race, at a tick inside it, finite.
fn check_events(dir: &Path, count: usize, last_tick: u64) -> Result<(), SimError> {
    let mut events = Rows::<CongestionEvent>::open(dir)?;
    let mut previous = 0;
    while let Some(e) = events.next().transpose()? {
        let boxes = format!("1..={count}");
        if !(1..=count).contains(&e.box_a) {
            return Err(events.error(&format!("column `box_a`: box {} is not in the race ({boxes})", e.box_a)));
        }
        if let Some(b) = e.box_b.filter(|b| !(1..=count).contains(b)) {
            return Err(events.error(&format!(
                "column `box_b`: box {b} is not in the race ({boxes} or empty)"
            )));
        }
        if e.tick < previous || e.tick > last_tick {
            return Err(events.error(&format!(
                "column `tick`: tick {} is not in order or not in the race (allowed: {previous}..={last_tick})",
                e.tick
            )));
        }
        previous = e.tick;
        value(&events, "t", e.time, (0.0, 1e6, "s"))?;
        value(&events, "x", e.position.x, POSITION)?;
        value(&events, "y", e.position.y, POSITION)?;
        value(&events, "distance", e.distance, DISTANCE)?;
        value(&events, "severity", e.severity, (0.0, 1e3, ""))?;
    }
    Ok(())
}
