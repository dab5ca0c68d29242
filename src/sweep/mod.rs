//! Design studies: a grid of scenario settings run on common seeds, with a
//! table and a response curve per metric (`greyhound-sim sweep`).
//!
//! A sweep is a plan ([`plan`]: axes of `--vary` fields, each with the
//! `--with` fields that follow it, and the grid of points they make), one
//! complete `batch` folder per point under `points/` ([`run`], which also
//! holds the resume rule), and the summary streamed back from those
//! folders in seed order ([`summary`]) into `sweep.csv`, `sweep.json`,
//! `sweep.md`, `sweep.png` and `sweep.html` ([`write`](mod@write)). Every point runs
//! the same seeds, so a point's folder is byte for byte the folder of
//! `batch --set` with its values, and its difference from the first point
//! is `compare`'s B − A.

pub mod cluster;
pub mod plan;
pub mod run;
pub mod summary;
pub mod values;
pub mod write;

pub use plan::{Axis, Point};
pub use run::{PointRecord, PointRun, SweepBuild};
pub use summary::SweepRow;
pub use values::{FieldValues, MAX_POINTS};

use crate::batch::{Seeds, check_seed_range};
use crate::error::{InputError, SimError};
use crate::output::OutputDir;
use crate::scenario::{Override, Scenario};
use serde::Serialize;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// The sweep's plan as run, `sweep-plan.json`: a re-run whose plan is the
/// same resumes in the folder; another plan needs `--force`.
pub const PLAN_FILE: &str = "sweep-plan.json";
/// The folder of the points' batch folders.
pub const POINTS_DIR: &str = "points";

/// A sweep, planned and validated.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The axes, in command-line order.
    pub axes: Vec<Axis>,
    /// The grid's points, the first axis slowest.
    pub points: Vec<Point>,
    /// Each point's scenario.
    pub scenarios: Vec<Scenario>,
    /// The seeds every point runs.
    pub seeds: Seeds,
    /// The `--set` overrides every point has, as given.
    pub set: Vec<String>,
}

/// `sweep-plan.json`.
#[derive(Serialize)]
struct PlanRecord<'a> {
    scenario: &'a str,
    set: &'a [String],
    axes: Vec<Vec<(&'a str, Vec<String>)>>,
    races: u64,
    first_seed: u64,
    points: usize,
}

impl Sweep {
    /// Plans the sweep of `axes` with `set` on every point over `races`
    /// seeds from `first_seed` (default: the first point's scenario's),
    /// each point's scenario from `load` (the scenario file with the
    /// overrides given); every point is validated here.
    pub fn new(
        axes: Vec<Axis>,
        set: &[Override],
        races: u64,
        first_seed: Option<u64>,
        load: &dyn Fn(&[Override]) -> Result<Scenario, InputError>,
    ) -> Result<Self, SimError> {
        let points = plan::points(&axes)?;
        let scenarios = plan::scenarios(&axes, &points, set, load)?;
        let runners = scenarios[0].runners.count;
        if let Some((p, s)) = points.iter().zip(&scenarios).find(|(_, s)| s.runners.count != runners) {
            return Err(InputError::field(
                format!("sweep point {}", p.index),
                "runners.count",
                format!("{} runners against {runners} at point 0", s.runners.count),
                "the same number of runners at every point (the metrics pair box with box)",
            )
            .into());
        }
        let first = first_seed.unwrap_or(scenarios[0].simulation.seed);
        check_seed_range(first, races)?;
        Ok(Self {
            axes,
            points,
            scenarios,
            seeds: Seeds {
                races,
                first,
                shard: None,
            },
            set: set.iter().map(|o| format!("{}={}", o.path, o.text)).collect(),
        })
    }

    /// The digits of a point's number in its folder name (at least 3).
    pub fn index_width(&self) -> usize {
        (self.points.len().saturating_sub(1)).to_string().len().max(3)
    }

    /// Each point's folder, relative to the sweep's.
    pub fn point_folders(&self) -> Vec<PathBuf> {
        let w = self.index_width();
        self.points
            .iter()
            .map(|p| PathBuf::from(POINTS_DIR).join(p.folder(w)))
            .collect()
    }

    /// The text of `sweep-plan.json`.
    pub fn plan_json(&self) -> String {
        let record = PlanRecord {
            scenario: &self.scenarios[0].name,
            set: &self.set,
            axes: self
                .axes
                .iter()
                .map(|a| {
                    a.fields
                        .iter()
                        .map(|f| (f.path.as_str(), (0..f.values.len()).map(|i| f.text(i)).collect()))
                        .collect()
                })
                .collect(),
            races: self.seeds.races,
            first_seed: self.seeds.first,
            points: self.points.len(),
        };
        serde_json::to_string_pretty(&record).unwrap_or_default() + "\n"
    }

    /// The first axis's varied field with its unit, as the x axis shows it.
    pub fn x_desc(&self) -> String {
        let f = &self.axes[0].fields[0];
        if f.unit.is_empty() {
            f.path.clone()
        } else {
            format!("{} ({})", f.path, f.unit)
        }
    }
}

/// What a sweep did.
#[derive(Debug, Clone)]
pub struct SweepRun {
    /// Points reused from an earlier run.
    pub reused: usize,
    /// Points run now.
    pub ran: usize,
    /// Whether a signal stopped it (no summary then).
    pub stopped: bool,
    /// The table written (empty when stopped).
    pub table: Vec<SweepRow>,
}

/// Runs (or reuses) every point of `sweep` into `out/points/` on `threads`
/// threads, then writes the summary files into `out`. `progress` is told
/// the races done over all points; `stop` (a signal) ends it after the
/// races of the current chunk, the point left incomplete for a re-run.
pub fn run_sweep(
    sweep: &Sweep,
    out: &OutputDir,
    build: &SweepBuild,
    threads: usize,
    stop: &AtomicBool,
    progress: &dyn Fn(u64),
) -> Result<SweepRun, SimError> {
    let points_dir = out.subdir(POINTS_DIR)?;
    let (mut reused, mut ran) = (0, 0);
    let width = sweep.index_width();
    for (k, (point, scenario)) in sweep.points.iter().zip(&sweep.scenarios).enumerate() {
        let dir = points_dir.subdir(&point.folder(width))?;
        let record = PointRecord::of(point, scenario, sweep.seeds, build)?;
        let before = k as u64 * sweep.seeds.races;
        match run::run_point(&dir, scenario, &record, threads, stop, &|d| progress(before + d))? {
            PointRun::Reused => reused += 1,
            PointRun::Ran => ran += 1,
            PointRun::Stopped => {
                return Ok(SweepRun {
                    reused,
                    ran,
                    stopped: true,
                    table: Vec::new(),
                });
            }
        }
    }
    let dirs: Vec<PathBuf> = sweep.point_folders().iter().map(|d| out.path().join(d)).collect();
    let dirs: Vec<&std::path::Path> = dirs.iter().map(PathBuf::as_path).collect();
    let table = summary::summarise(&dirs, sweep.scenarios[0].runners.count, &|| stop.load(Ordering::SeqCst))?;
    write::write_all(sweep, &table, out)?;
    Ok(SweepRun {
        reused,
        ran,
        stopped: false,
        table,
    })
}
