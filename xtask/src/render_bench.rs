//! The replay part of `cargo xtask bench`: `greyhound-sim render DIR` of
//! the default race at 1280×720, 50 fps, end to end (process start to
//! exit), as PNGs through each camera and, with ffmpeg on PATH, as
//! `--video` alone (overview and follow); frames/s against the replay
//! issue's targets (>= 100 frames/s, i.e. twice real time for the video)
//! and the peak resident memory of the render's process tree (< 200 MB; the
//! command re-runs itself quietly in a child, which makes the frames). Memory must stay flat in race
//! length: the same replay of a race twice as long (1,050 m) is timed too,
//! and its peak compared with the 525 m race's.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Frames/s target of both replays.
const TARGET_FPS: f64 = 100.0;
/// Frames per second of race time rendered.
const FPS: f64 = 50.0;
/// Peak memory target, MB.
const TARGET_PEAK_MB: f64 = 200.0;

/// One timed render: frames written, wall seconds, peak MB.
struct RenderTiming {
    frames: u64,
    wall_s: f64,
    peak_mb: f64,
}

fn timed_render(exe: &Path, dir: &Path, extra: &[&str]) -> Result<RenderTiming, String> {
    let start = Instant::now();
    let mut child = Command::new(exe)
        .arg("render")
        .arg(dir)
        .args(["--size", "1280x720", "--fps", "50"])
        .args(extra)
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    let mut peak_kb = 0u64;
    let status = loop {
        // The whole tree: the render makes its frames in a quiet child.
        peak_kb = peak_kb.max(crate::bench::tree_hwm_kb(child.id()));
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            break status;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let wall_s = start.elapsed().as_secs_f64();
    let mut stdout = String::new();
    if let Some(mut out) = child.stdout.take() {
        std::io::Read::read_to_string(&mut out, &mut stdout).map_err(|e| e.to_string())?;
    }
    if !status.success() {
        return Err(format!("render {extra:?} failed ({status})"));
    }
    // "1607 frames -> DIR/..."
    let frames = stdout
        .split_whitespace()
        .next()
        .and_then(|n| n.parse().ok())
        .ok_or_else(|| format!("render {extra:?}: no frame count in `{stdout}`"))?;
    Ok(RenderTiming {
        frames,
        wall_s,
        peak_mb: peak_kb as f64 / 1024.0,
    })
}

/// Races the default race into `dir` and times its replays.
pub fn run(exe: &Path, dir: &Path) -> Result<(), String> {
    let status = Command::new(exe)
        .args(["race", "--force", "--no-plots", "--out"])
        .arg(dir)
        .stdout(Stdio::null())
        .status()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    if !status.success() {
        return Err(format!("the race for the replay bench failed ({status})"));
    }
    let mut runs = vec![
        ("PNG overview", &[][..]),
        ("PNG follow", &["--camera", "follow"][..]),
        ("PNG pack", &["--camera", "pack"][..]),
    ];
    if crate::have("ffmpeg") {
        runs.push(("--video overview", &["--video"][..]));
        runs.push(("--video follow", &["--video", "--camera", "follow"][..]));
    } else {
        println!("xtask bench: ffmpeg is not on PATH: no video replay timed");
    }
    let mut overview_peak = 0.0;
    for (name, extra) in runs {
        let t = timed_render(exe, dir, extra)?;
        let rate = t.frames as f64 / t.wall_s;
        let verdict = |ok: bool| if ok { "met" } else { "MISSED" };
        println!(
            "xtask bench: replay {name} 1280x720: {} frames in {:.2} s, {rate:.1} frames/s ({:.2}x real time at {FPS} fps; target >= {TARGET_FPS} frames/s): {}; peak {:.1} MB (target < {TARGET_PEAK_MB} MB): {}",
            t.frames,
            t.wall_s,
            rate / FPS,
            verdict(rate >= TARGET_FPS),
            t.peak_mb,
            verdict(t.peak_mb < TARGET_PEAK_MB)
        );
        if extra.is_empty() {
            overview_peak = t.peak_mb;
        }
    }
    long_race(exe, dir, overview_peak)
}

/// The overview PNG replay of a 1,050 m race (twice the default):
/// its peak memory against the 525 m race's (flat: within 10 %).
fn long_race(exe: &Path, dir: &Path, short_peak_mb: f64) -> Result<(), String> {
    let out = Command::new(exe)
        .args(["scenario", "--print-default"])
        .output()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    let default = String::from_utf8_lossy(&out.stdout).into_owned();
    let long = default.replacen("distance = 525.0", "distance = 1050.0", 1).replacen(
        "time_limit = 60.0",
        "time_limit = 120.0",
        1,
    );
    if !long.contains("distance = 1050.0") || !long.contains("time_limit = 120.0") {
        return Err("the default scenario has no `distance = 525.0` or `time_limit = 60.0` line to lengthen".into());
    }
    let scenario = dir.with_extension("long.toml");
    std::fs::write(&scenario, long).map_err(|e| e.to_string())?;
    let long_dir = dir.with_extension("long");
    let status = Command::new(exe)
        .args(["race", "--force", "--no-plots", "--scenario"])
        .arg(&scenario)
        .arg("--out")
        .arg(&long_dir)
        .stdout(Stdio::null())
        .status()
        .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
    if !status.success() {
        return Err(format!("the 1,050 m race for the replay bench failed ({status})"));
    }
    let t = timed_render(exe, &long_dir, &[])?;
    let ratio = t.peak_mb / short_peak_mb;
    println!(
        "xtask bench: replay PNG overview of a 1,050 m race: {} frames, {:.1} frames/s, peak {:.1} MB = {ratio:.2}x the 525 m race's (target flat, within 1.10x): {}",
        t.frames,
        t.frames as f64 / t.wall_s,
        t.peak_mb,
        if ratio <= 1.10 { "met" } else { "MISSED" }
    );
    Ok(())
}
