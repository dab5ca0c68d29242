//! `cargo xtask bench`: the speed and scale benchmarks, checked against the
//! targets of the Monte Carlo issue on the 2-core reference machine.
//!
//! 1. criterion's `race_525`: one default race without files (CPU per race;
//!    target <= 10 ms);
//! 2. a timed release run of `greyhound-sim race` with all its per-tick files;
//! 3. `greyhound-sim batch` of N default races (`--races N`, default 1,000)
//!    on one thread and on every core: races/s, the projected wall time of
//!    10,000 races (target <= 60 s), the scaling from one thread to all
//!    (target within 10 % of linear) and the peak resident memory (target
//!    < 200 MB), read from `/proc/<pid>/status` while the batch runs.
//!
//! The targets are reported, not enforced: a benchmark is not a test.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Races/s needed for 10,000 races in 60 s.
const TARGET_RACES_PER_S: f64 = 10_000.0 / 60.0;
/// Peak memory target, MB.
const TARGET_PEAK_MB: f64 = 200.0;

/// Runs the benchmarks; `args` are the words after `bench`.
pub fn run(args: &[String], cargo: impl Fn(&[&str]) -> Result<(), String>) -> Result<(), String> {
    let races = match args {
        [] => 1000,
        [flag, n] if flag == "--races" => n
            .parse::<u64>()
            .ok()
            .filter(|n| (1..=1_000_000).contains(n))
            .ok_or_else(|| format!("--races: `{n}` is not a whole number in 1..=1000000"))?,
        _ => return Err("usage: cargo xtask bench [--races N]".into()),
    };
    cargo(&["bench", "--bench", "race_525"])?;
    cargo(&["build", "--release", "--bin", "greyhound-sim"])?;
    let exe = Path::new("target/release/greyhound-sim");
    let dir = std::env::temp_dir().join("greyhound-sim-xtask-bench");
    timed_race(exe, &dir)?;

    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let one = timed_batch(exe, &dir, races, 1)?;
    let all = timed_batch(exe, &dir, races, cores)?;
    let _ = std::fs::remove_dir_all(&dir);
    let verdict = |ok: bool| if ok { "met" } else { "MISSED" };
    for (threads, b) in [(1, &one), (cores, &all)] {
        println!(
            "xtask bench: batch of {races} on {threads} thread(s): {:.1} s wall, {:.1} races/s, {:.2} ms CPU per race, peak {:.1} MB",
            b.wall_s,
            b.races_per_s(),
            1e3 * b.wall_s * threads as f64 / races as f64,
            b.peak_mb
        );
    }
    let projected = 10_000.0 / all.races_per_s();
    println!(
        "xtask bench: 10,000 races would take {projected:.0} s on {cores} cores (target <= 60 s, {:.0} races/s): {}",
        TARGET_RACES_PER_S,
        verdict(all.races_per_s() >= TARGET_RACES_PER_S)
    );
    let scaling = all.races_per_s() / (one.races_per_s() * cores as f64);
    println!(
        "xtask bench: scaling 1 -> {cores} threads {:.2}x, {:.0} % of linear (target >= 90 %): {}",
        all.races_per_s() / one.races_per_s(),
        100.0 * scaling,
        verdict(scaling >= 0.9)
    );
    let peak = one.peak_mb.max(all.peak_mb);
    println!(
        "xtask bench: peak memory {peak:.1} MB (target < {TARGET_PEAK_MB:.0} MB): {}",
        verdict(peak < TARGET_PEAK_MB)
    );
    Ok(())
}

/// One timed batch.
struct BatchTiming {
    races: u64,
    wall_s: f64,
    peak_mb: f64,
}

impl BatchTiming {
    fn races_per_s(&self) -> f64 {
        self.races as f64 / self.wall_s
    }
}

fn timed_race(exe: &Path, dir: &Path) -> Result<(), String> {
    let start = Instant::now();
    let status = Command::new(exe)
        .args(["race", "--force", "--out"])
        .arg(dir)
        .stdout(Stdio::null())
        .status()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    let wall = start.elapsed();
    if !status.success() {
        return Err(format!("the timed race failed ({status})"));
    }
    let bytes: u64 = std::fs::read_dir(dir)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok()?.metadata().ok())
        .map(|m| m.len())
        .sum();
    println!(
        "xtask bench: default race with per-tick files: {:.1} ms wall, {:.1} MB written",
        wall.as_secs_f64() * 1e3,
        bytes as f64 / 1e6
    );
    let _ = std::fs::remove_dir_all(dir);
    Ok(())
}

fn timed_batch(exe: &Path, dir: &Path, races: u64, threads: usize) -> Result<BatchTiming, String> {
    let start = Instant::now();
    let mut child = Command::new(exe)
        .args([
            "batch",
            "--force",
            "--races",
            &races.to_string(),
            "--threads",
            &threads.to_string(),
        ])
        .arg("--out")
        .arg(dir)
        .stdout(Stdio::null())
        .spawn()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak_kb = 0u64;
    let status = loop {
        // VmHWM is the high-water mark, so the last reading is the peak.
        if let Some(kb) = std::fs::read_to_string(&status_file).ok().and_then(|s| vm_hwm_kb(&s)) {
            peak_kb = peak_kb.max(kb);
        }
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            break status;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let wall_s = start.elapsed().as_secs_f64();
    if !status.success() {
        return Err(format!("the timed batch on {threads} thread(s) failed ({status})"));
    }
    Ok(BatchTiming {
        races,
        wall_s,
        peak_mb: peak_kb as f64 / 1024.0,
    })
}

/// The `VmHWM` line of a `/proc/<pid>/status` text, kB.
fn vm_hwm_kb(status: &str) -> Option<u64> {
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}
