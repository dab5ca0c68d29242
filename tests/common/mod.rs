//! Helpers shared by the integration tests: the binary under test,
//! per-test scratch folders under the system temp dir (one per test file,
//! test name and process, so parallel tests and repeated runs never share
//! one), the default scenario's text and the crowded-start scenario.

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
