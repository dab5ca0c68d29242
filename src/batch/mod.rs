//! Monte Carlo: many independent races of one scenario, in parallel, with
//! per-race results streamed to disk and a summary with 95 % confidence
//! intervals.
//!
//! Each race depends on its seed alone, so results are identical whatever
//! the thread count: races run in chunks on a rayon pool and are written in
//! seed order. Memory stays flat (one chunk of results at a time), and the
//! summary is accumulated from the rows *as written*, so merging shard
//! folders ([`merge`]) gives exactly the summary of one run of the same
//! seeds.

mod compare;
mod stats;
mod summary;

pub use compare::{CompareRow, compare};
pub use stats::{Estimate, Z95, count_rate_ci, garwood, mean_ci, wilson};
pub use summary::{Accumulator, BatchSummary};

use crate::error::{InputError, SimError};
use crate::output::{AtomicFile, OutputDir};
use crate::scenario::Scenario;
use crate::sim::{Race, RaceOutcome};
use crate::track::Track;
use rayon::prelude::*;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Header of `results.csv`.
pub const RESULTS_HEADER: &str =
    "seed,box,place,finish_time_s,top_speed_mps,bumps,checks,max_abs_yaw_rate,first_bend_bumps,first_bend_checks";
/// Header of `sections.csv`.
pub const SECTIONS_HEADER: &str = "seed,section,bumps,checks";
/// Races simulated per parallel chunk.
const CHUNK: usize = 64;

/// Which seeds a batch runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Seeds {
    /// Number of races before sharding.
    pub races: u64,
    /// First seed.
    pub first: u64,
    /// `(i, k)`: the i-th (1-based) of k interleaved slices.
    pub shard: Option<(u64, u64)>,
}

impl Seeds {
    /// The seeds of this shard, in order.
    pub fn iter(&self) -> impl Iterator<Item = u64> + '_ {
        (0..self.races)
            .filter(move |j| self.shard.is_none_or(|(i, k)| j % k == i - 1))
            .map(move |j| self.first.wrapping_add(j))
    }
}

/// Parses a shard spec `I/K` (1 <= I <= K).
pub fn parse_shard(text: &str) -> Result<(u64, u64), SimError> {
    let bad = |why: &str| {
        SimError::Input(InputError::field(
            "command line",
            "--shard",
            format!("`{text}` {why}"),
            "I/K with 1 <= I <= K (e.g. 2/8)",
        ))
    };
    let (i, k) = text.split_once('/').ok_or_else(|| bad("is not I/K"))?;
    let (i, k): (u64, u64) = (
        i.trim().parse().map_err(|_| bad("is not I/K"))?,
        k.trim().parse().map_err(|_| bad("is not I/K"))?,
    );
    if k == 0 || i == 0 || i > k {
        return Err(bad("is out of range"));
    }
    Ok((i, k))
}

fn race_rows(seed: u64, o: &RaceOutcome, sections: &[&'static str]) -> (String, String) {
    let mut results = String::new();
    for r in &o.runners {
        let first_bend = sections
            .iter()
            .position(|s| *s == "first_bend")
            .map_or([0, 0], |i| r.by_section[i]);
        results.push_str(&format!(
            "{seed},{},{},{},{:.6},{},{},{:.6},{},{}\n",
            r.box_number,
            r.place.map_or(String::new(), |p| p.to_string()),
            r.finish_time_s.map_or(String::new(), |t| format!("{t:.6}")),
            r.top_speed_mps,
            r.bumps,
            r.checks,
            r.max_abs_yaw_rate,
            first_bend[0],
            first_bend[1]
        ));
    }
    let mut by_section = String::new();
    for (i, name) in sections.iter().enumerate() {
        // A bump involves two runners and is counted once for the race.
        let bumps: u32 = o.runners.iter().map(|r| r.by_section[i][0]).sum::<u32>() / 2;
        let checks: u32 = o.runners.iter().map(|r| r.by_section[i][1]).sum();
        by_section.push_str(&format!("{seed},{name},{bumps},{checks}\n"));
    }
    (results, by_section)
}

/// What a batch did.
#[derive(Debug, Clone)]
pub struct BatchRun {
    /// Races completed.
    pub races: u64,
    /// Whether it was stopped before the end.
    pub interrupted: bool,
    /// The summary written.
    pub summary: BatchSummary,
}

/// Runs the races of `seeds` on `threads` threads into `out`
/// (`results.csv`, `sections.csv`, `summary.json`). `stop` is checked
/// between chunks (Ctrl-C); `progress` is told the races done.
pub fn run_batch(
    scenario: &Scenario,
    seeds: Seeds,
    threads: usize,
    out: &OutputDir,
    stop: &AtomicBool,
    progress: &dyn Fn(u64),
) -> Result<BatchRun, SimError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| SimError::Runtime(format!("cannot start {threads} threads: {e}")))?;
    let track = Arc::new(Track::new(&scenario.track));
    let sections: Vec<&'static str> = track.sections().iter().map(|s| s.name).collect();
    let mut results = out.create("results.csv")?;
    let mut by_section = out.create("sections.csv")?;
    let io = |f: &AtomicFile, e: std::io::Error| SimError::io(f.path(), e);
    writeln!(results.writer(), "{RESULTS_HEADER}").map_err(|e| io(&results, e))?;
    writeln!(by_section.writer(), "{SECTIONS_HEADER}").map_err(|e| io(&by_section, e))?;
    let mut acc = Accumulator::new(scenario.runners.count, &sections);
    let all: Vec<u64> = seeds.iter().collect();
    let mut done = 0u64;
    let mut interrupted = false;
    for chunk in all.chunks(CHUNK) {
        if stop.load(Ordering::SeqCst) {
            interrupted = true;
            break;
        }
        let rows: Vec<Result<(String, String), SimError>> = pool.install(|| {
            chunk
                .par_iter()
                .map(|&seed| {
                    let mut s = scenario.clone();
                    s.simulation.seed = seed;
                    let mut race = Race::with_track(&s, Arc::clone(&track));
                    let outcome = race.run().map_err(|e| SimError::Runtime(format!("seed {seed}: {e}")))?;
                    Ok(race_rows(seed, &outcome, &sections))
                })
                .collect()
        });
        for row in rows {
            let (r, s) = row?;
            results.writer().write_all(r.as_bytes()).map_err(|e| io(&results, e))?;
            by_section
                .writer()
                .write_all(s.as_bytes())
                .map_err(|e| io(&by_section, e))?;
            acc.add_results(&r);
            acc.add_sections(&s);
            done += 1;
        }
        progress(done);
    }
    results.commit()?;
    by_section.commit()?;
    let summary = acc.summary(&scenario.name, seeds.first, seeds.shard, !interrupted);
    summary.write(out)?;
    Ok(BatchRun {
        races: done,
        interrupted,
        summary,
    })
}

/// Combines shard folders into `out`: their rows in seed order, and the
/// summary of all of them (identical to one run of the same seeds).
pub fn merge(dirs: &[&Path], out: &OutputDir) -> Result<BatchSummary, SimError> {
    let mut results: Vec<(u64, u64, String)> = Vec::new();
    let mut sections_rows: Vec<(u64, usize, String)> = Vec::new();
    let mut names: Vec<String> = Vec::new();
    let mut scenario = String::new();
    let mut runners = 0usize;
    for dir in dirs {
        let read = |name: &str| {
            let p = dir.join(name);
            std::fs::read_to_string(&p).map_err(|e| {
                SimError::Input(InputError::file(
                    p.display().to_string(),
                    format!("cannot read a batch folder's {name}: {e}"),
                ))
            })
        };
        let summary: serde_json::Value = serde_json::from_str(&read("summary.json")?).map_err(|e| {
            SimError::Input(InputError::file(
                dir.join("summary.json").display().to_string(),
                e.to_string(),
            ))
        })?;
        scenario = summary["scenario"].as_str().unwrap_or_default().to_string();
        runners = runners.max(summary["boxes"].as_array().map_or(0, Vec::len));
        for line in read("results.csv")?.lines().skip(1) {
            let mut f = line.split(',');
            let seed = f.next().and_then(|v| v.parse().ok()).unwrap_or(0);
            let b = f.next().and_then(|v| v.parse().ok()).unwrap_or(0);
            results.push((seed, b, format!("{line}\n")));
        }
        for line in read("sections.csv")?.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            let seed = f[0].parse().unwrap_or(0);
            let name = f.get(1).copied().unwrap_or_default().to_string();
            let idx = match names.iter().position(|n| *n == name) {
                Some(i) => i,
                None => {
                    names.push(name);
                    names.len() - 1
                }
            };
            sections_rows.push((seed, idx, format!("{line}\n")));
        }
    }
    results.sort_by_key(|r| (r.0, r.1));
    sections_rows.sort_by_key(|r| (r.0, r.1));
    let mut acc = Accumulator::new(runners, &names);
    let first = results.first().map_or(0, |r| r.0);
    out.write_with("results.csv", |w| {
        writeln!(w, "{RESULTS_HEADER}")?;
        for (_, _, line) in &results {
            w.write_all(line.as_bytes())?;
        }
        Ok(())
    })?;
    out.write_with("sections.csv", |w| {
        writeln!(w, "{SECTIONS_HEADER}")?;
        for (_, _, line) in &sections_rows {
            w.write_all(line.as_bytes())?;
        }
        Ok(())
    })?;
    for (_, _, line) in &results {
        acc.add_results(line);
    }
    for (_, _, line) in &sections_rows {
        acc.add_sections(line);
    }
    let summary = acc.summary(&scenario, first, None, true);
    summary.write(out)?;
    Ok(summary)
}
