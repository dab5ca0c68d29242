//! Helpers shared by the integration tests: the binary under test and
//! per-test scratch folders under the system temp dir (one per test name
//! and process, so parallel tests and repeated runs never share one).

#![allow(dead_code)] // each test file uses its own subset

use std::path::PathBuf;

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

/// The `greyhound-sim` binary built for these tests.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_greyhound-sim"))
}

/// A fresh, empty scratch folder `greyhound-sim-<area>-<name>-<pid>`.
pub fn scratch(area: &str, name: &str) -> PathBuf {
    let dir = scratch_path(area, name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The same path with nothing there yet, for a command that creates it.
pub fn scratch_path(area: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("greyhound-sim-{area}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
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
