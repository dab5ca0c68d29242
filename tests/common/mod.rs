//! Helpers shared by the integration tests: the binary under test,
//! per-test scratch folders under the system temp dir (one per test file,
//! test name and process, so parallel tests and repeated runs never share
//! one), the default scenario's text, the crowded-start scenario and a
//! failing fake `ffmpeg`.

#![allow(dead_code)] // each test file uses its own subset

pub mod process;
pub mod survey;

use std::path::{Path, PathBuf};

/// The files every race run writes.
pub const RACE_FILES: [&str; 6] = [
    "runners.csv",
    "lure.csv",
    "race.csv",
    "events.csv",
    "summary.json",
    "scenario.toml",
];
use std::process::Command;

/// The legacy 486.7 m layout parsed (its figures have closed forms; the
/// survey round trips run on it).
pub fn legacy_scenario() -> greyhound_sim::scenario::Scenario {
    greyhound_sim::scenario::parse_str(LEGACY, "legacy").unwrap()
}

/// The path of the `greyhound-sim` binary built for these tests (for a
/// script or a scheduler to run).
pub fn bin_path() -> &'static str {
    env!("CARGO_BIN_EXE_greyhound-sim")
}

/// The package's root folder (the checkout).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The `greyhound-sim` binary built for these tests.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_greyhound-sim"))
}

/// `o`, asserting that its command succeeded (its stderr in the message).
pub fn ok(o: std::process::Output) -> std::process::Output {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// A fresh, empty scratch folder `greyhound-sim-<test file>-<name>-<pid>`
/// (a command may write into it: an empty output folder needs no `--force`).
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "greyhound-sim-{}-{name}-{}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The default scenario file's text, as shipped (the binary's embedded
/// default is checked against it).
pub const DEFAULT: &str = include_str!("../../assets/scenarios/meadows-525.toml");

/// The legacy 486.7 m layout (plan-view straights and semicircular bends,
/// no easements), kept for earlier studies.
#[allow(dead_code)]
pub const LEGACY: &str = include_str!("../../assets/scenarios/legacy-meadows-525-486m.toml");

/// The default race with a crowded start: boxes packed tight and angled
/// hard at the rail, weak avoidance, so the field bumps.
pub fn crowded_start() -> greyhound_sim::scenario::Scenario {
    greyhound_sim::scenario::crowded_start()
}

/// The box number of the winner in a race's `summary.json`.
pub fn winner_box(summary: &serde_json::Value) -> u64 {
    summary["runners"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["place"] == 1)
        .unwrap()["box"]
        .as_u64()
        .unwrap()
}

/// Runs the crowded start into `dir` (its files, no plots) and adds by
/// hand what the contact model does not yet make there: a check (box 2,
/// 1.5 s), a crowd (box 4 squeezed by 5, 1.8 s), another crowd (box 7 by
/// 8, 9 s) and a fall (box 6, 12 s, then without a place), each where its
/// runner is at that tick, in `events.csv` and `summary.json`. Returns the
/// added events' times, s.
pub fn race_with_every_kind(dir: &std::path::Path) -> Vec<f64> {
    use greyhound_sim::output::OutputDir;
    use greyhound_sim::race_files::{run_with_files, write_scenario};
    let mut s = crowded_start();
    // No runner reaches 30 m/s: the race itself brings none down.
    s.model.fall_min_speed = 30.0;
    let out = OutputDir::prepare(dir, true).unwrap();
    write_scenario(&out, &s).unwrap();
    run_with_files(greyhound_sim::sim::Race::new(&s), &s, &out, s.outputs.record_every).unwrap();
    let runners = std::fs::read_to_string(dir.join("runners.csv")).unwrap();
    // kind, box, other box, tick, severity
    let added = [
        ("check", 2, "", 150, 1.2),
        ("crowd", 4, "5", 180, 0.15),
        ("crowd", 7, "8", 900, 0.08),
        ("fall", 6, "", 1200, 17.5),
    ];
    let events_path = dir.join("events.csv");
    let events = std::fs::read_to_string(&events_path).unwrap();
    let mut lines: Vec<String> = events.lines().map(str::to_string).collect();
    let header = lines.remove(0);
    // The race's own bumps stay; its checks, crowds and falls are replaced
    // by the ones added here, so the tests know exactly which there are.
    lines.retain(|l| l.split(',').nth(2) == Some("bump"));
    for (kind, b, other, tick, severity) in added {
        // tick,t,box,x,y,...,distance(10),rail_offset,section(12)
        let row: Vec<&str> = runners
            .lines()
            .map(|l| l.split(',').collect::<Vec<_>>())
            .find(|f| f[0] == tick.to_string() && f[2] == b.to_string())
            .expect("the runner's row at that tick");
        lines.push(format!(
            "{tick},{},{kind},{b},{other},{},{},{},{},{severity:.6}",
            row[1], row[3], row[4], row[10], row[12]
        ));
    }
    lines.sort_by_key(|l| l.split(',').next().unwrap().parse::<u64>().unwrap());
    std::fs::write(&events_path, format!("{header}\n{}\n", lines.join("\n"))).unwrap();
    let path = dir.join("summary.json");
    let mut summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    summary["checks"] = 1.into();
    summary["crowds"] = 2.into();
    summary["falls"] = 1.into();
    for r in summary["runners"].as_array_mut().unwrap() {
        let b = r["box"].as_u64().unwrap();
        r["checks"] = u64::from(b == 2).into();
        r["crowds"] = u64::from(b == 4 || b == 7).into();
        r["fell"] = (b == 6).into();
        if b == 6 {
            r["place"] = serde_json::Value::Null;
            r["finish_time_s"] = serde_json::Value::Null;
        }
    }
    // Edited by hand, so no longer what the race recorded: the folder is
    // made one written before content records (no `files`, no manifest).
    summary.as_object_mut().unwrap().remove("files");
    std::fs::write(&path, serde_json::to_string_pretty(&summary).unwrap()).unwrap();
    std::fs::remove_file(dir.join(".greyhound-sim-manifest.csv")).unwrap();
    added.iter().map(|a| f64::from(a.3) / 100.0).collect()
}

/// Runs `cmd` to its end, killing it (and failing the test) if it takes
/// longer than `secs`: a hang is a failure, not a stuck suite.
pub fn run_bounded(cmd: &mut Command, secs: f64) -> std::process::Output {
    use std::process::Stdio;
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read the pipes on threads so a chatty child never blocks on a full pipe.
    let mut stdout = child.stdout.take().unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let out = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut stdout, &mut v).map(|_| v)
    });
    let err = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut stderr, &mut v).map(|_| v)
    });
    let started = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed().as_secs_f64() > secs {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{cmd:?} ran past its bound of {secs} s");
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    };
    std::process::Output {
        status,
        stdout: out.join().unwrap().unwrap(),
        stderr: err.join().unwrap().unwrap(),
    }
}

/// The lines of the text file at `path` (line 1 at index 0).
pub fn lines_of(path: &std::path::Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

/// `greyhound-sim race --no-plots --scenario <scenario> --out <out>`,
/// asserted to succeed.
pub fn race_scenario_into(scenario: &std::path::Path, out: &std::path::Path) {
    let run = bin()
        .args(["race", "--no-plots", "--scenario"])
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
}

/// The DOM of `page` after headless Chromium has loaded it and run its
/// scripts (10 s of virtual time), its profile in `profile`. Chromium
/// missing is a failure naming its Debian package.
pub fn chromium_dom(page: &std::path::Path, profile: &std::path::Path) -> String {
    chromium_dom_url(&format!("file://{}", page.display()), profile)
}

/// The Chromium on this machine (a failure naming its package if none).
fn chromium() -> &'static str {
    ["chromium", "chromium-browser"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
        .expect("Chromium is needed for this test: Debian package `chromium` (installed by `cargo xtask test` as root)")
}

/// Headless Chromium's flags for a page: 10 s of virtual time, the profile
/// in `profile`.
fn chromium_args(profile: &std::path::Path) -> Vec<String> {
    vec![
        "--headless".into(),
        "--no-sandbox".into(),
        "--disable-gpu".into(),
        "--virtual-time-budget=10000".into(),
        format!("--user-data-dir={}", profile.display()),
    ]
}

/// [`chromium_dom`] of a URL (a `file://` page with a `#fragment`).
pub fn chromium_dom_url(url: &str, profile: &std::path::Path) -> String {
    let o = Command::new(chromium())
        .args(chromium_args(profile))
        .arg("--dump-dom")
        .arg(url)
        .output()
        .unwrap();
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A screenshot of `url` in a `width` x `height` window into `png`.
pub fn chromium_screenshot(url: &str, png: &std::path::Path, (width, height): (u32, u32), profile: &std::path::Path) {
    let o = Command::new(chromium())
        .args(chromium_args(profile))
        .args(["--hide-scrollbars", "--force-device-scale-factor=1"])
        .arg(format!("--window-size={width},{height}"))
        .arg(format!("--screenshot={}", png.display()))
        .arg(url)
        .output()
        .unwrap();
    assert!(png.is_file(), "no screenshot: {}", String::from_utf8_lossy(&o.stderr));
}

/// A folder holding a fake `ffmpeg` that answers `-version` and then fails
/// at once without reading a frame.
pub fn failing_ffmpeg(root: &Path) -> PathBuf {
    let bin_dir = root.join("fake-bin");
    std::fs::create_dir_all(&bin_dir).unwrap();
    let path = bin_dir.join("ffmpeg");
    std::fs::write(&path, "#!/bin/sh\nif [ \"$1\" = -version ]; then exit 0; fi\nexit 3\n").unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    bin_dir
}
