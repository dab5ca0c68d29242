//! `cargo xtask bench [--races N] [--baseline EXE] [--skip-criterion]`: the
//! speed and scale benchmarks, checked against the targets of the Monte Carlo
//! issue on the 2-core reference machine.
//!
//! 1. criterion's `race_525` bench file: one default race without files (CPU
//!    per race; target <= 10 ms), left out with `--skip-criterion` (it takes
//!    minutes);
//! 2. a timed release run of `greyhound-sim race` with all its per-tick files;
//! 3. the replay at 1280×720 (`render_bench.rs`): `render DIR` as PNGs and
//!    as `--video` through each camera, frames/s end to end (target >= 100
//!    each) and peak memory, flat in race length; then tracks from survey
//!    data (`survey_bench.rs`): building a track from a 2,000-point survey
//!    (target < 50 ms) and a race's cost per tick on it (target within
//!    10 % of the parametric track's);
//! 4. `greyhound-sim batch` of N default races (`--races N`, default 1,000)
//!    on one thread and on every core: races/s, the projected wall time of
//!    10,000 races (target <= 60 s), the scaling from one thread to all
//!    (target within 10 % of linear) and the peak resident memory (target
//!    < 200 MB), read from `/proc/<pid>/status` while the batch runs;
//! 5. with `--baseline EXE` (another build of `greyhound-sim`, e.g. from an
//!    older commit): the same batch of N on every core, [`ROUNDS`] rounds
//!    each, alternately with the baseline and the current
//!    `target/release/greyhound-sim` (so drift in the machine's speed hits
//!    both alike). For each build: the median wall time, races/s and user+sys
//!    CPU per race (the children's `cutime` + `cstime` of `/proc/self/stat`
//!    before and after each batch is reaped), then current/baseline of
//!    races/s. When `valgrind` is on PATH, also each build's instruction count
//!    (cachegrind's `I refs`, without cache simulation) for a batch of
//!    [`VALGRIND_RACES`] on one thread: deterministic, so a change of a
//!    fraction of a percent is visible where wall times are noisy.
//!
//! The targets are reported, not enforced: a benchmark is not a test.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// Races/s needed for 10,000 races in 60 s.
const TARGET_RACES_PER_S: f64 = 10_000.0 / 60.0;
/// Peak memory target, MB.
const TARGET_PEAK_MB: f64 = 200.0;
/// Rounds of each build in a `--baseline` comparison.
pub const ROUNDS: usize = 3;
/// Races of the batch counted under cachegrind (on one thread).
pub const VALGRIND_RACES: u64 = 16;
/// The options of `cargo xtask bench`.
pub const USAGE: &str = "usage: cargo xtask bench [--races N] [--baseline EXE] [--skip-criterion]";

/// The parsed words after `bench`.
#[derive(Debug, PartialEq)]
struct Options {
    races: u64,
    baseline: Option<PathBuf>,
    skip_criterion: bool,
}

/// Parses the words after `bench`, in any order; `--races=N` and
/// `--baseline=EXE` are accepted too.
fn parse_args(args: &[String]) -> Result<Options, String> {
    let mut races = None;
    let mut baseline = None;
    let mut skip_criterion = false;
    let mut words = args.iter();
    while let Some(word) = words.next() {
        let (flag, inline) = match word.split_once('=') {
            Some((flag, value)) if flag.starts_with("--") => (flag, Some(value.to_string())),
            _ => (word.as_str(), None),
        };
        let mut value = |flag: &str| {
            inline
                .clone()
                .or_else(|| words.next().cloned())
                .ok_or_else(|| format!("{flag} needs a value\n{USAGE}"))
        };
        match flag {
            "--races" if races.is_none() => {
                let n = value(flag)?;
                races = Some(
                    n.parse::<u64>()
                        .ok()
                        .filter(|n| (1..=1_000_000).contains(n))
                        .ok_or_else(|| format!("--races: `{n}` is not a whole number in 1..=1000000"))?,
                );
            }
            "--baseline" if baseline.is_none() => baseline = Some(PathBuf::from(value(flag)?)),
            "--skip-criterion" if inline.is_none() => skip_criterion = true,
            "--races" | "--baseline" => return Err(format!("{flag} given twice\n{USAGE}")),
            _ => return Err(format!("unexpected `{word}`\n{USAGE}")),
        }
    }
    Ok(Options {
        races: races.unwrap_or(1000),
        baseline,
        skip_criterion,
    })
}

/// The baseline executable as an absolute path, or why it cannot be run.
fn check_baseline(path: &Path) -> Result<PathBuf, String> {
    let shown = path.display();
    let exe = std::fs::canonicalize(path).map_err(|e| format!("--baseline: cannot find `{shown}`: {e}"))?;
    let meta = std::fs::metadata(&exe).map_err(|e| format!("--baseline: cannot read `{shown}`: {e}"))?;
    if !meta.is_file() {
        return Err(format!("--baseline: `{shown}` is not a file"));
    }
    std::fs::File::open(&exe).map_err(|e| format!("--baseline: cannot read `{shown}`: {e}"))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        if meta.permissions().mode() & 0o111 == 0 {
            return Err(format!("--baseline: `{shown}` is not executable"));
        }
    }
    Ok(exe)
}

/// Runs the benchmarks; `args` are the words after `bench`.
pub fn run(args: &[String], cargo: impl Fn(&[&str]) -> Result<(), String>) -> Result<(), String> {
    let options = parse_args(args)?;
    let races = options.races;
    // Checked before anything runs, so a wrong path fails at once.
    let baseline = options.baseline.as_deref().map(check_baseline).transpose()?;
    if options.skip_criterion {
        eprintln!("xtask: --skip-criterion: not running the criterion bench race_525");
    } else {
        cargo(&["bench", "--bench", "race_525"])?;
    }
    cargo(&["build", "--release", "--bin", "greyhound-sim"])?;
    // Where cargo put it: CARGO_TARGET_DIR when set, else `target/`.
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| PathBuf::from("target"), PathBuf::from);
    let exe_path = target.join("release/greyhound-sim");
    let exe = exe_path.as_path();
    let dir = std::env::temp_dir().join("greyhound-sim-xtask-bench");
    timed_race(exe, &dir)?;
    crate::render_bench::run(exe, &dir)?;
    crate::survey_bench::run_all(exe, &std::env::temp_dir().join("greyhound-sim-xtask-survey"))?;
    let _ = std::fs::remove_dir_all(&dir);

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
    if let Some(baseline) = baseline {
        compare(&baseline, exe, &dir, races, cores)?;
        let _ = std::fs::remove_dir_all(&dir);
    }
    Ok(())
}

/// The `--baseline` comparison: [`ROUNDS`] alternating batches of each build
/// on every core, then the instruction counts under cachegrind.
fn compare(baseline: &Path, current: &Path, dir: &Path, races: u64, cores: usize) -> Result<(), String> {
    println!(
        "xtask bench: baseline {} vs current {}: batch of {races} on {cores} thread(s), {ROUNDS} rounds each, alternating",
        baseline.display(),
        current.display()
    );
    let builds = [("baseline", baseline), ("current", current)];
    let mut runs: [Vec<BatchTiming>; 2] = [Vec::new(), Vec::new()];
    for round in 1..=ROUNDS {
        for (k, (name, exe)) in builds.iter().enumerate() {
            let b = timed_batch(exe, dir, races, cores).map_err(|e| format!("{name}: {e}"))?;
            println!(
                "xtask bench:   round {round} {name:<8}: {:.2} s wall, {:.1} races/s, {} CPU per race",
                b.wall_s,
                b.races_per_s(),
                ms_per_race(b.cpu_s, races)
            );
            runs[k].push(b);
        }
    }
    let mut rate = [0.0; 2];
    for (k, (name, _)) in builds.iter().enumerate() {
        let wall_s = median(runs[k].iter().map(|b| b.wall_s));
        let cpu_s = runs[k]
            .iter()
            .map(|b| b.cpu_s)
            .collect::<Option<Vec<f64>>>()
            .map(median);
        let peak_mb = runs[k].iter().map(|b| b.peak_mb).fold(0.0, f64::max);
        rate[k] = races as f64 / wall_s;
        println!(
            "xtask bench: {name:<8} median of {ROUNDS}: {wall_s:.2} s wall, {:.1} races/s, {} user+sys CPU per race, peak {peak_mb:.1} MB",
            rate[k],
            ms_per_race(cpu_s, races)
        );
    }
    let ratio = rate[1] / rate[0];
    println!(
        "xtask bench: current/baseline races/s: {ratio:.3} ({:+.1} %)",
        100.0 * (ratio - 1.0)
    );

    if !crate::have("valgrind") {
        println!("xtask bench: valgrind is not on PATH: no instruction counts");
        return Ok(());
    }
    let mut irefs = [0u64; 2];
    for (k, (name, exe)) in builds.iter().enumerate() {
        irefs[k] = instructions(exe, dir).map_err(|e| format!("{name}: {e}"))?;
        println!(
            "xtask bench: {name:<8} instructions (cachegrind, batch of {VALGRIND_RACES} on 1 thread): {} ({:.2} M per race)",
            grouped(irefs[k]),
            irefs[k] as f64 / VALGRIND_RACES as f64 / 1e6
        );
    }
    let ratio = irefs[1] as f64 / irefs[0] as f64;
    println!(
        "xtask bench: current/baseline instructions: {ratio:.4} ({:+.2} %)",
        100.0 * (ratio - 1.0)
    );
    Ok(())
}

/// The instruction count (`I refs`) of a batch of [`VALGRIND_RACES`] on one
/// thread under cachegrind without cache simulation.
fn instructions(exe: &Path, dir: &Path) -> Result<u64, String> {
    let output = Command::new("valgrind")
        .args(["--tool=cachegrind", "--cache-sim=no", "--cachegrind-out-file=/dev/null"])
        .arg(exe)
        .args([
            "batch",
            "--races",
            &VALGRIND_RACES.to_string(),
            "--threads",
            "1",
            "--force",
            "--out",
        ])
        .arg(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .map_err(|e| format!("cannot run valgrind: {e}"))?;
    let stderr = String::from_utf8_lossy(&output.stderr);
    if !output.status.success() {
        return Err(format!(
            "valgrind {} failed ({}):\n{stderr}",
            exe.display(),
            output.status
        ));
    }
    i_refs(&stderr).ok_or_else(|| format!("no `I refs:` line in valgrind's output:\n{stderr}"))
}

/// The count of cachegrind's `==PID== I   refs:      1,234,567` line.
fn i_refs(stderr: &str) -> Option<u64> {
    stderr.lines().find_map(|line| {
        let line = line.strip_prefix("==")?;
        let rest = &line[line.find("==")? + 2..];
        let mut words = rest.split_whitespace();
        if (words.next()?, words.next()?) != ("I", "refs:") {
            return None;
        }
        words.next()?.replace(',', "").parse().ok()
    })
}

/// The median of a non-empty list (the mean of the middle two when even).
fn median(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut v: Vec<f64> = values.into_iter().collect();
    v.sort_by(f64::total_cmp);
    let mid = v.len() / 2;
    if v.len() % 2 == 1 {
        v[mid]
    } else {
        (v[mid - 1] + v[mid]) / 2.0
    }
}

/// CPU seconds of a batch as `12.34 ms` per race, `n/a` when unknown.
fn ms_per_race(cpu_s: Option<f64>, races: u64) -> String {
    cpu_s.map_or_else(|| "n/a".into(), |s| format!("{:.2} ms", 1e3 * s / races as f64))
}

/// `1234567` as `1,234,567`.
fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// One timed batch.
struct BatchTiming {
    races: u64,
    wall_s: f64,
    peak_mb: f64,
    /// User+sys CPU seconds of the batch, `None` without `/proc/self/stat`.
    cpu_s: Option<f64>,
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
    let cpu_before = children_cpu_s();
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
    // `try_wait` has reaped the child, so its CPU time is in our `cutime`.
    let cpu_s = cpu_before.zip(children_cpu_s()).map(|(before, after)| after - before);
    if !status.success() {
        return Err(format!("the timed batch on {threads} thread(s) failed ({status})"));
    }
    Ok(BatchTiming {
        races,
        wall_s,
        peak_mb: peak_kb as f64 / 1024.0,
        cpu_s,
    })
}

/// User+sys CPU seconds of this process's reaped children: `cutime` +
/// `cstime`, fields 16 and 17 of `/proc/self/stat`, in clock ticks.
pub(crate) fn children_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Field 2, the command name in parentheses, may hold spaces; after it
    // come fields 3, 4, ...
    let fields: Vec<&str> = stat[stat.rfind(')')? + 1..].split_whitespace().collect();
    let ticks = |field: usize| fields.get(field - 3)?.parse::<u64>().ok();
    Some((ticks(16)? + ticks(17)?) as f64 / clock_ticks_per_s())
}

/// The kernel's clock ticks per second (`getconf CLK_TCK`, 100 if unknown).
fn clock_ticks_per_s() -> f64 {
    static TICKS: OnceLock<f64> = OnceLock::new();
    *TICKS.get_or_init(|| {
        Command::new("getconf")
            .arg("CLK_TCK")
            .output()
            .ok()
            .and_then(|o| String::from_utf8_lossy(&o.stdout).trim().parse().ok())
            .filter(|&t: &f64| t > 0.0)
            .unwrap_or(100.0)
    })
}

/// The `VmHWM` line of a `/proc/<pid>/status` text, kB.
pub(crate) fn vm_hwm_kb(status: &str) -> Option<u64> {
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The `PPid` line of a `/proc/<pid>/status` text.
fn parent_pid(status: &str) -> Option<u32> {
    let line = status.lines().find(|l| l.starts_with("PPid:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The summed `VmHWM` (kB) of process `root` and every process below it,
/// read from `/proc`. A rendering command re-runs itself quietly in a child
/// (`src/cli/quiet_gpu.rs`) and makes the frames there, so the parent's own
/// peak says nothing of the render's; the sum of the tree's peaks bounds
/// what it held at once.
pub(crate) fn tree_hwm_kb(root: u32) -> u64 {
    let mut procs = Vec::new();
    if let Ok(dir) = std::fs::read_dir("/proc") {
        for entry in dir.flatten() {
            let Some(pid) = entry.file_name().to_str().and_then(|n| n.parse::<u32>().ok()) else {
                continue;
            };
            if let Ok(status) = std::fs::read_to_string(entry.path().join("status")) {
                procs.push((pid, parent_pid(&status).unwrap_or(0), vm_hwm_kb(&status).unwrap_or(0)));
            }
        }
    }
    tree_sum(root, &procs)
}

/// The summed peak of `root` and its descendants among `procs` (pid, parent
/// pid, kB).
fn tree_sum(root: u32, procs: &[(u32, u32, u64)]) -> u64 {
    let mut tree = vec![root];
    let mut grew = true;
    while grew {
        grew = false;
        for &(pid, parent, _) in procs {
            if tree.contains(&parent) && !tree.contains(&pid) {
                tree.push(pid);
                grew = true;
            }
        }
    }
    procs.iter().filter(|p| tree.contains(&p.0)).map(|p| p.2).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_process_trees_peak_sums_the_root_and_every_descendant() {
        // 10 is the root, 11 its child, 12 a grandchild; 20 and 21 are not
        // below it.
        let procs = [
            (10, 1, 5_000),
            (11, 10, 90_000),
            (12, 11, 1_000),
            (20, 1, 7_000),
            (21, 20, 3_000),
        ];
        assert_eq!(tree_sum(10, &procs), 96_000);
        assert_eq!(tree_sum(11, &procs), 91_000);
        assert_eq!(tree_sum(99, &procs), 0, "a process that is gone");
        let status = "Name:\tgreyhound-sim\nPPid:\t4242\nVmHWM:\t  123456 kB\n";
        assert_eq!((parent_pid(status), vm_hwm_kb(status)), (Some(4242), Some(123_456)));
    }

    fn words(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn options_in_any_order() {
        let want = Options {
            races: 200,
            baseline: Some("/tmp/gs-base".into()),
            skip_criterion: true,
        };
        for args in [
            "--races 200 --baseline /tmp/gs-base --skip-criterion",
            "--skip-criterion --baseline /tmp/gs-base --races 200",
            "--baseline=/tmp/gs-base --skip-criterion --races=200",
        ] {
            assert_eq!(parse_args(&words(args)).as_ref(), Ok(&want), "{args}");
        }
        let none = parse_args(&[]).unwrap();
        assert_eq!((none.races, none.baseline, none.skip_criterion), (1000, None, false));
        for bad in [
            "--races",
            "--races 0",
            "--races 2 --races 3",
            "--baseline",
            "--frob",
            "200",
        ] {
            assert!(parse_args(&words(bad)).is_err(), "{bad}");
        }
    }

    #[test]
    fn missing_baseline_is_an_error() {
        let e = check_baseline(Path::new("/nonexistent/greyhound-sim")).unwrap_err();
        assert!(e.contains("/nonexistent/greyhound-sim"), "{e}");
        assert!(check_baseline(Path::new("/")).is_err());
    }

    #[test]
    fn cachegrind_count() {
        let stderr = "==7689== Command: x\n==7689== \n==7689== I   refs:      1,284,708,445\n";
        assert_eq!(i_refs(stderr), Some(1_284_708_445));
        assert_eq!(i_refs("==1== I refs: 12\n"), Some(12));
        assert_eq!(i_refs("==1== D   refs: 12\n"), None);
    }

    #[test]
    fn helpers() {
        assert_eq!(grouped(1_284_708_445), "1,284,708,445");
        assert_eq!(grouped(999), "999");
        assert_eq!(median([3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median([4.0, 1.0]), 2.5);
    }
}
