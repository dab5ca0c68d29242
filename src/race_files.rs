//! The files of a race run: `runners.csv`, `lure.csv`, `race.csv`,
//! `events.csv` (streamed tick by tick by [`RaceFiles`]), and
//! `summary.json` and `scenario.toml` (written at the end).
//!
//! Every file goes through a temporary name and is renamed into place when
//! complete. Numbers are written with fixed decimals (6 for state, 4 for
//! time), so the same race gives the same bytes on every machine.
//!
//! The file and column names are constants here, read back by
//! [`race_folder`](crate::race_folder), so the writer and the reader cannot
//! drift apart.

use crate::error::SimError;
use crate::output::{AtomicFile, OutputDir};
use crate::race_summary::{RaceSummary, SectionSummary};
use crate::scenario::{RunnerOverride, Scenario, resolve_runners};
use crate::sim::{RaceOutcome, Recorder, TickSnapshot};
use std::io::Write;

/// `runners.csv`: one row per runner per recorded tick.
pub const RUNNERS_FILE: &str = "runners.csv";
/// `lure.csv`: one row per recorded tick.
pub const LURE_FILE: &str = "lure.csv";
/// `race.csv`: one row per recorded tick.
pub const RACE_FILE: &str = "race.csv";
/// `events.csv`: one row per bump, check, crowd or fall.
pub const EVENTS_FILE: &str = "events.csv";
/// `summary.json`.
pub const SUMMARY_FILE: &str = crate::output::SUMMARY_FILE;
/// `scenario.toml`: the resolved scenario.
pub const SCENARIO_FILE: &str = "scenario.toml";

/// The files of a race whose content `summary.json` records (`files`).
pub const RACE_DATA_FILES: [&str; 5] = [RUNNERS_FILE, LURE_FILE, RACE_FILE, EVENTS_FILE, SCENARIO_FILE];

/// The fixed columns of `runners.csv` (m, s, m/s, rad, rad/s; `finished`
/// and `fell` 0 or 1), before [`RUNNER_OPTIONAL_COLUMNS`] and the factor
/// columns `<factor>_x,<factor>_y` (m/s), one pair per registered factor in
/// summation order.
pub const RUNNER_COLUMNS: [&str; 15] = [
    "tick",
    "t",
    "box",
    "x",
    "y",
    "vx",
    "vy",
    "speed",
    "heading",
    "yaw_rate",
    "distance",
    "rail_offset",
    "section",
    "finished",
    "fell",
];
/// The columns of `lure.csv` (m, s, m/s).
pub const LURE_COLUMNS: [&str; 7] = ["tick", "t", "x", "y", "speed", "distance", "separation"];
/// The columns of `race.csv` (m, s; `bumps`, `checks`, `crowds`, `falls`
/// totals so far).
pub const RACE_COLUMNS: [&str; 9] = [
    "tick",
    "t",
    "leader_box",
    "centroid_mean_dist",
    "lure_mean_dist",
    "bumps",
    "checks",
    "crowds",
    "falls",
];
/// The columns of `events.csv` (m, s; `box_b` empty for a check or a fall;
/// `severity`: a bump's relative normal speed m/s, a check's speed lost m/s
/// or forced yaw rate rad/s, a crowd's lateral room lacking m, a fall's
/// speed m/s).
pub const EVENT_COLUMNS: [&str; 10] = [
    "tick", "t", "kind", "box_a", "box_b", "x", "y", "distance", "section", "severity",
];
/// The columns of `runners.csv` after [`RUNNER_COLUMNS`] and before the
/// factor columns that a reader takes as optional, since race folders
/// written before them lack them: `lateral_jerk` (m/s³, `sim::jerk`: the
/// time derivative of the centripetal acceleration `v·ω`, box-averaged over
/// one stride and so belonging to the moment half a stride before the row's
/// tick; 0 before a runner's first stride and while it is not running) and
/// `perceived` (the boxes the runner perceived that tick, as a whole number
/// with bit `b − 1` set for box `b`: `sim::sense`'s neighbours, within the
/// avoidance radius and field of view, seen a perception delay ago).
pub const RUNNER_OPTIONAL_COLUMNS: [&str; 2] = [LATERAL_JERK_COLUMN, PERCEIVED_COLUMN];
/// `runners.csv`'s column of the boxes a runner perceived (a bit mask).
pub const PERCEIVED_COLUMN: &str = "perceived";
/// `runners.csv`'s lateral-jerk column (m/s³).
pub const LATERAL_JERK_COLUMN: &str = "lateral_jerk";
/// The endings of a factor's two columns in `runners.csv`: `<factor>_x`,
/// `<factor>_y`.
pub const FACTOR_SUFFIXES: [&str; 2] = ["_x", "_y"];

/// Streams the per-tick CSV files of a race.
pub struct RaceFiles {
    runners: Option<AtomicFile>,
    lure: Option<AtomicFile>,
    race: Option<AtomicFile>,
    events: Option<AtomicFile>,
    record_every: u64,
}

impl RaceFiles {
    /// Opens the four CSV files in `out`; rows are written every
    /// `record_every` ticks (events always).
    pub fn create(out: &OutputDir, record_every: u32) -> Result<Self, SimError> {
        Ok(Self {
            runners: Some(out.create(RUNNERS_FILE)?),
            lure: Some(out.create(LURE_FILE)?),
            race: Some(out.create(RACE_FILE)?),
            events: Some(out.create(EVENTS_FILE)?),
            record_every: u64::from(record_every.max(1)),
        })
    }
}

fn io(file: &AtomicFile, e: std::io::Error) -> SimError {
    SimError::io(file.path(), e)
}

fn put(
    file: &mut Option<AtomicFile>,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), SimError> {
    let f = file.as_mut().expect("files stay open until finish");
    let result = write(f.writer());
    result.map_err(|e| io(f, e))
}

impl Recorder for RaceFiles {
    fn begin(&mut self, factor_names: &[&'static str]) -> Result<(), SimError> {
        put(&mut self.runners, |w| {
            write!(w, "{},{}", RUNNER_COLUMNS.join(","), RUNNER_OPTIONAL_COLUMNS.join(","))?;
            for name in factor_names {
                for suffix in FACTOR_SUFFIXES {
                    write!(w, ",{name}{suffix}")?;
                }
            }
            writeln!(w)
        })?;
        put(&mut self.lure, |w| writeln!(w, "{}", LURE_COLUMNS.join(",")))?;
        put(&mut self.race, |w| writeln!(w, "{}", RACE_COLUMNS.join(",")))?;
        put(&mut self.events, |w| writeln!(w, "{}", EVENT_COLUMNS.join(",")))
    }

    fn record(&mut self, s: &TickSnapshot) -> Result<(), SimError> {
        let (tick, t) = (s.tick, s.time);
        put(&mut self.events, |w| {
            for e in &s.events {
                let b = e.box_b.map(|b| b.to_string()).unwrap_or_default();
                writeln!(
                    w,
                    "{},{:.4},{},{},{},{:.6},{:.6},{:.6},{},{:.6}",
                    e.tick,
                    e.time,
                    e.kind.name(),
                    e.box_a,
                    b,
                    e.position.x,
                    e.position.y,
                    e.distance,
                    e.section,
                    e.severity
                )?;
            }
            Ok(())
        })?;
        if tick % self.record_every != 0 {
            return Ok(());
        }
        put(&mut self.runners, |w| {
            for r in &s.runners {
                write!(
                    w,
                    "{tick},{t:.4},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{},{},{},",
                    r.box_number,
                    r.position.x,
                    r.position.y,
                    r.velocity.x,
                    r.velocity.y,
                    r.speed,
                    r.heading,
                    r.yaw_rate,
                    r.distance,
                    r.rail_offset,
                    r.section,
                    u8::from(r.finished),
                    u8::from(r.fallen)
                )?;
                if let Some(j) = r.lateral_jerk {
                    write!(w, "{j:.6}")?;
                }
                write!(w, ",")?;
                if let Some(p) = r.perceived {
                    write!(w, "{p}")?;
                }
                for f in &r.factors {
                    write!(w, ",{:.6},{:.6}", f.x, f.y)?;
                }
                writeln!(w)?;
            }
            Ok(())
        })?;
        let l = s.lure;
        put(&mut self.lure, |w| {
            writeln!(
                w,
                "{tick},{t:.4},{:.6},{:.6},{:.6},{:.6},{:.6}",
                l.position.x, l.position.y, l.speed, l.distance, l.separation
            )
        })?;
        let r = s.race;
        put(&mut self.race, |w| {
            writeln!(
                w,
                "{tick},{t:.4},{},{:.6},{:.6},{},{},{},{}",
                r.leader_box, r.centroid_mean_dist, r.lure_mean_dist, r.bumps, r.checks, r.crowds, r.falls
            )
        })
    }

    fn finish(&mut self) -> Result<(), SimError> {
        for file in [&mut self.runners, &mut self.lure, &mut self.race, &mut self.events] {
            if let Some(f) = file.take() {
                f.commit()?;
            }
        }
        Ok(())
    }
}

/// Runs `race` (built from `scenario`, other recorders attached as wished)
/// with its CSV files streamed into `out` every `record_every` ticks, and
/// writes `summary.json`, also after a runtime fault (marked incomplete,
/// the files so far kept); returns the outcome or that fault.
pub fn run_with_files(
    mut race: crate::sim::Race,
    scenario: &Scenario,
    out: &OutputDir,
    record_every: u32,
) -> Result<RaceOutcome, SimError> {
    let (outcome, result) = run_files(&mut race, out, record_every)?;
    write_summary(out, scenario, &outcome, result.as_ref().err())?;
    result.map(|()| outcome)
}

impl crate::sim::Race {
    /// Runs the race to its end with its files in the folder `dir` (made
    /// if needed; a folder that is not empty is refused unless `force`,
    /// which removes only what an earlier run wrote there): the resolved
    /// `scenario.toml`, the per-tick CSVs and `summary.json`, as `race
    /// --no-plots` writes them. `scenario` is the one the race was built
    /// from. Returns the outcome, or the runtime fault that stopped it (the
    /// files then kept, marked incomplete).
    /// The race stays, for its world afterwards.
    pub fn run_to_folder(
        &mut self,
        scenario: &Scenario,
        dir: &std::path::Path,
        force: bool,
    ) -> Result<RaceOutcome, SimError> {
        let out = OutputDir::for_run(dir, force)?;
        write_scenario(&out, scenario)?;
        let (outcome, result) = run_files(self, &out, scenario.outputs.record_every)?;
        write_summary(&out, scenario, &outcome, result.as_ref().err())?;
        result.map(|()| outcome)
    }
}

/// Runs `race` with its CSV files streamed into `out`, without the
/// summary (for a command that writes more before it: `summary.json`
/// comes last, once everything it promised exists). Returns the outcome
/// and the race's runtime fault, if any; an error only when the files
/// cannot be opened.
pub fn run_files(
    race: &mut crate::sim::Race,
    out: &OutputDir,
    record_every: u32,
) -> Result<(RaceOutcome, Result<(), SimError>), SimError> {
    race.add_recorder(Box::new(RaceFiles::create(out, record_every)?))?;
    let result = race.run().map(|_| ());
    Ok((race.outcome(), result))
}

/// Writes `summary.json`.
pub fn write_summary(
    out: &OutputDir,
    scenario: &Scenario,
    outcome: &RaceOutcome,
    error: Option<&SimError>,
) -> Result<(), SimError> {
    let summary = RaceSummary {
        scenario: scenario.name.clone(),
        seed: scenario.simulation.seed,
        dt: scenario.simulation.dt,
        race_distance_m: scenario.race.distance,
        ticks: outcome.ticks,
        time_s: outcome.time_s,
        winner_time_s: outcome.winner_time_s,
        complete: error.is_none(),
        error: error.map(ToString::to_string),
        all_finished: outcome.all_finished,
        bumps: outcome.runners.iter().map(|r| r.bumps).sum::<u32>() / 2,
        checks: outcome.runners.iter().map(|r| r.checks).sum(),
        crowds: outcome.runners.iter().map(|r| r.crowds).sum(),
        falls: outcome.runners.iter().map(|r| u32::from(r.fell)).sum(),
        peak_jerk_mean: outcome.mean_peak_jerk(),
        peak_entry_jerk_mean: outcome.mean_peak_entry_jerk(),
        sections: (outcome.sections.iter().enumerate())
            .map(|(i, &section)| SectionSummary {
                section: section.to_string(),
                jerk_peak_mean: outcome.jerk_peak_mean(i),
            })
            .collect(),
        files: Some(
            (RACE_DATA_FILES.iter())
                .filter_map(|&name| out.written_sha256(name).map(|h| (name.to_string(), h)))
                .collect(),
        ),
        runners: outcome.runners.clone(),
    };
    out.write_with(SUMMARY_FILE, |w| {
        serde_json::to_writer_pretty(&mut *w, &summary)?;
        writeln!(w)
    })
}

/// The scenario with every runner's character written out as an override,
/// so the run can be reproduced from its own folder even if the
/// distributions are edited later.
pub fn resolved_scenario(scenario: &Scenario) -> Scenario {
    let mut s = scenario.clone();
    s.runners.overrides = resolve_runners(scenario)
        .into_iter()
        .map(|c| RunnerOverride::pinning(&c))
        .collect();
    s
}

/// Writes `scenario.toml`: the fully resolved scenario.
pub fn write_scenario(out: &OutputDir, scenario: &Scenario) -> Result<(), SimError> {
    let text = toml::to_string(&resolved_scenario(scenario))
        .map_err(|e| SimError::Runtime(format!("cannot serialise the scenario: {e}")))?;
    out.write_with(SCENARIO_FILE, |w| {
        writeln!(
            w,
            "# The fully resolved scenario of this run: `greyhound-sim race --scenario scenario.toml`"
        )?;
        w.write_all(text.as_bytes())
    })
}
