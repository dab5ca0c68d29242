//! The same model, bit for bit (issue #37): a fixed set of seeds gives the
//! outputs whose SHA-256 hashes are recorded in `tests/golden/same_bits.txt`.
//!
//! A speed-up must not change a race. This test fails when any output of
//! the recorded runs changes by a single byte: a batch's `results.csv`,
//! `sections.csv` and `events.csv`, and one race's per-tick `runners.csv`
//! and its `events.csv`. A change that is meant to change the races (a
//! model change, or an optimisation that cannot keep the bits) records new
//! hashes with `GREYHOUND_SIM_BLESS_BITS=1 cargo test --test same_bits`, in a
//! commit that says why.

mod common;

use sha2::{Digest, Sha256};
use std::fmt::Write as _;
use std::path::Path;

/// The recorded hashes, one `NAME HASH` line each.
const RECORD: &str = "tests/golden/same_bits.txt";

/// The lowercase hex SHA-256 of a file's bytes.
fn sha256(path: &Path) -> String {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Sha256::digest(bytes).iter().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

/// The outputs' hashes, as the record's lines.
fn hashes(dir: &Path) -> String {
    let batch = dir.join("batch");
    let race = dir.join("race");
    let o = common::bin()
        .args(["batch", "--races", "6", "--seed", "9001", "--threads", "2", "--out"])
        .arg(&batch)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = common::bin()
        .args(["race", "--seed", "9001", "--no-plots", "--out"])
        .arg(&race)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut lines = String::new();
    for (name, path) in [
        ("batch/results.csv", batch.join("results.csv")),
        ("batch/sections.csv", batch.join("sections.csv")),
        ("batch/events.csv", batch.join("events.csv")),
        ("race/runners.csv", race.join("runners.csv")),
        ("race/events.csv", race.join("events.csv")),
    ] {
        let _ = writeln!(lines, "{name} {}", sha256(&path));
    }
    lines
}

#[test]
fn the_recorded_seeds_give_the_recorded_outputs_bit_for_bit() {
    let dir = common::scratch("recorded");
    let got = hashes(&dir);
    let record = common::root().join(RECORD);
    if std::env::var_os("GREYHOUND_SIM_BLESS_BITS").is_some() {
        std::fs::write(&record, &got).unwrap();
    }
    let want = std::fs::read_to_string(&record).unwrap();
    assert_eq!(
        got, want,
        "the races changed: outputs differ from {RECORD}. A speed-up must keep the bits; a change meant to \
         change the races records new hashes with GREYHOUND_SIM_BLESS_BITS=1, in a commit that says why"
    );
    std::fs::remove_dir_all(dir).unwrap();
}
