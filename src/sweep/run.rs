//! Running a sweep's points, each a complete `batch` folder under
//! `points/`, and the resume rule: a point whose folder holds a
//! `point.json` the sweep wrote after its batch completed, for the same
//! values, scenario, seeds and build (commit and SHA-256 of the binary),
//! with its batch files still as written, is reused; any other point
//! (never run, stopped part-way, run by another build or scenario) has its
//! folder's own files removed and is run again.

use super::plan::Point;
use crate::batch::{Seeds, run_batch};
use crate::error::SimError;
use crate::output::OutputDir;
use crate::output::manifest::{Manifest, Written};
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// The record of a completed point, `points/<folder>/point.json`.
pub const POINT_FILE: &str = "point.json";
/// The batch files a reused point must still hold as written.
const BATCH_FILES: [&str; 5] = [
    "results.csv",
    "sections.csv",
    "events.csv",
    "scenario.toml",
    "summary.json",
];

/// The build that ran a point: a rebuilt binary, committed or not, does
/// not reuse its points.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SweepBuild {
    /// The git commit it was built from (`unknown` outside a checkout).
    pub commit: String,
    /// SHA-256 of the running binary.
    pub binary_sha256: String,
}

impl SweepBuild {
    /// This process's build: its commit and its binary's hash.
    pub fn current() -> Result<Self, SimError> {
        let exe = std::env::current_exe().map_err(|e| SimError::Runtime(format!("cannot find this program: {e}")))?;
        let written = Written::of_file(&exe).map_err(|e| SimError::io(&exe, e))?;
        Ok(Self {
            commit: crate::batch::Build::current().commit,
            binary_sha256: written.sha256,
        })
    }
}

/// What `point.json` records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointRecord {
    /// The point's number.
    pub index: usize,
    /// Its fields and values as given to the scenario.
    pub values: Vec<(String, String)>,
    /// Races run.
    pub races: u64,
    /// First seed.
    pub first_seed: u64,
    /// SHA-256 of the point's scenario as run (TOML).
    pub scenario_sha256: String,
    /// The build that ran it.
    pub build: SweepBuild,
}

impl PointRecord {
    /// The record `point` run as `scenario` would have.
    pub fn of(point: &Point, scenario: &Scenario, seeds: Seeds, build: &SweepBuild) -> Result<Self, SimError> {
        Ok(Self {
            index: point.index,
            values: point.values.clone(),
            races: seeds.races,
            first_seed: seeds.first,
            scenario_sha256: scenario_sha256(scenario)?,
            build: build.clone(),
        })
    }
}

/// SHA-256 of `scenario` as TOML.
fn scenario_sha256(scenario: &Scenario) -> Result<String, SimError> {
    use sha2::Digest as _;
    let text =
        toml::to_string(scenario).map_err(|e| SimError::Runtime(format!("cannot serialise the scenario: {e}")))?;
    Ok(sha2::Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

/// Whether the point folder `dir` holds `expected`'s completed batch.
pub fn is_complete(dir: &OutputDir, expected: &PointRecord) -> bool {
    is_complete_at(dir.path(), expected)
}

/// [`is_complete`] of the folder at `dir`, its manifest only read (a
/// scheduler's tasks ask it concurrently).
pub fn is_complete_at(dir: &Path, expected: &PointRecord) -> bool {
    let Some(manifest) = Manifest::read_only(dir) else {
        return false;
    };
    if !manifest.is_own_file(POINT_FILE) || !BATCH_FILES.iter().all(|f| manifest.is_own_file(f)) {
        return false;
    }
    std::fs::read_to_string(dir.join(POINT_FILE))
        .ok()
        .and_then(|t| serde_json::from_str::<PointRecord>(&t).ok())
        .is_some_and(|r| r == *expected)
}

/// How a point went.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointRun {
    /// Reused from an earlier run.
    Reused,
    /// Run now.
    Ran,
    /// Stopped by a signal before its last race.
    Stopped,
}

/// Runs (or reuses) one point into `dir`: `progress` is told the point's
/// races done.
pub fn run_point(
    dir: &OutputDir,
    scenario: &Scenario,
    record: &PointRecord,
    threads: usize,
    stop: &AtomicBool,
    progress: &dyn Fn(u64),
) -> Result<PointRun, SimError> {
    if is_complete(dir, record) {
        progress(record.races);
        return Ok(PointRun::Reused);
    }
    // The record first: a folder without it is incomplete to every reader.
    dir.remove_own(&|_| true, POINT_FILE)?;
    let seeds = Seeds {
        races: record.races,
        first: record.first_seed,
        shard: None,
    };
    let run = run_batch(scenario, seeds, threads, dir, stop, progress)?;
    if run.interrupted {
        return Ok(PointRun::Stopped);
    }
    dir.write_with(POINT_FILE, |w| {
        serde_json::to_writer_pretty(&mut *w, record)?;
        writeln!(w)
    })?;
    Ok(PointRun::Ran)
}
