//! The survey part of `cargo xtask bench` (the survey issue's targets):
//!
//! 1. the default track exported by `greyhound-sim track` with rails every
//!    0.24 m (a 2,002-point inside rail) and re-imported as a
//!    `[track.survey]`: the wall time of `greyhound-sim track` on it (read,
//!    check and fit the survey, build the track, write its files) and the
//!    same command on the parametric track, median of [`RUNS`] each; target:
//!    building a track from a 2,000-point survey under 50 ms;
//! 2. a batch of [`RACES`] races on one thread on each track, alternately,
//!    [`ROUNDS`] rounds: CPU time per tick (ticks counted from each race's
//!    last finish time, plus the run-out, over the time step); target: the
//!    survey's within 10 % of the parametric track's.
//!
//! Reported, not enforced.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

/// Timed runs of `track` per scenario.
const RUNS: usize = 7;
/// Races per timed batch.
const RACES: u64 = 200;
/// Alternating rounds of the batches.
const ROUNDS: usize = 3;
/// Building a track from a 2,000-point survey, ms.
const TARGET_BUILD_MS: f64 = 50.0;
/// The survey track's cost per tick over the parametric one's.
const TARGET_TICK_RATIO: f64 = 1.10;

fn run(exe: &Path, args: &[&str], dir: &Path) -> Result<(), String> {
    let status = Command::new(exe)
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .status()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("greyhound-sim {} failed ({status})", args.join(" ")))
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// CPU seconds per tick of a batch of [`RACES`] on `scenario`.
fn tick_cost(exe: &Path, dir: &Path, scenario: &str) -> Result<f64, String> {
    let before = crate::bench::children_cpu_s();
    run(
        exe,
        &[
            "batch",
            "--scenario",
            scenario,
            "--races",
            &RACES.to_string(),
            "--threads",
            "1",
            "--force",
            "--out",
            "b",
        ],
        dir,
    )?;
    let cpu = crate::bench::children_cpu_s()
        .zip(before)
        .map(|(a, b)| a - b)
        .ok_or("no CPU time in /proc/self/stat")?;
    // Each race runs to its last finish, plus the 1 s run-out, in 0.01 s ticks.
    let text = std::fs::read_to_string(dir.join("b/results.csv")).map_err(|e| e.to_string())?;
    let mut last: std::collections::BTreeMap<String, f64> = Default::default();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if let Ok(t) = f[3].parse::<f64>() {
            let e = last.entry(f[0].to_string()).or_insert(0.0);
            *e = e.max(t);
        }
    }
    let ticks: f64 = last.values().map(|t| ((t + 1.0) / 0.01).ceil()).sum();
    Ok(cpu / ticks)
}

/// Runs both parts in `dir` (created, then removed).
pub fn run_all(exe: &Path, dir: &Path) -> Result<(), String> {
    // The commands run in `dir`.
    let exe = &std::fs::canonicalize(exe).map_err(|e| format!("{}: {e}", exe.display()))?;
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let default = Command::new(exe)
        .args(["scenario", "--print-default"])
        .output()
        .map_err(|e| e.to_string())?;
    let text = String::from_utf8_lossy(&default.stdout).replace("rail_spacing = 0.5 ", "rail_spacing = 0.24");
    std::fs::write(dir.join("parametric.toml"), &text).map_err(|e| e.to_string())?;
    run(exe, &["track", "--scenario", "parametric.toml", "--out", "export"], dir)?;
    let survey = format!("{text}\n[track.survey]\nrail = \"export/rails.csv\"\ncamber = \"export/camber.csv\"\n");
    std::fs::write(dir.join("survey.toml"), survey).map_err(|e| e.to_string())?;
    let mut times = [Vec::new(), Vec::new()];
    for _ in 0..RUNS {
        for (k, sc) in ["parametric.toml", "survey.toml"].iter().enumerate() {
            let start = Instant::now();
            run(exe, &["track", "--scenario", sc, "--out", "t", "--force"], dir)?;
            times[k].push(start.elapsed().as_secs_f64() * 1e3);
        }
    }
    let [param, surv] = times.map(median);
    let verdict = |ok: bool| if ok { "met" } else { "MISSED" };
    println!(
        "xtask bench: track from a 2,002-point survey: {surv:.1} ms wall for `track` (read, check, fit, build, \
         write its files), {param:.1} ms on the parametric track (target: build < {TARGET_BUILD_MS:.0} ms): {}",
        verdict(surv < TARGET_BUILD_MS)
    );
    let mut costs = [Vec::new(), Vec::new()];
    for _ in 0..ROUNDS {
        for (k, sc) in ["parametric.toml", "survey.toml"].iter().enumerate() {
            costs[k].push(tick_cost(exe, dir, sc)?);
        }
    }
    let [param, surv] = costs.map(median);
    println!(
        "xtask bench: cost per tick, {RACES} races on one thread: {:.2} us on the survey, {:.2} us on the \
         parametric track, ratio {:.3} (target <= {TARGET_TICK_RATIO}): {}",
        surv * 1e6,
        param * 1e6,
        surv / param,
        verdict(surv / param <= TARGET_TICK_RATIO)
    );
    let _ = std::fs::remove_dir_all(dir);
    Ok(())
}
