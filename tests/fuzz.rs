//! A seeded fuzzer over the inputs a user hands the binary: scenario
//! files (the default scenario with values swapped for hostile ones, lines
//! dropped or doubled), race folders (cells, lines and files of a real
//! race folder damaged) and batch shards given to `merge`. Every case runs under a time bound (a hang fails
//! the test) and must end as one of:
//!
//! - refused: exit 2 with one message naming the field (a scenario) or
//!   `file:line` (a race folder), never a panic;
//! - run: a race that ends complete, with no NaN or infinity in any of its
//!   files, or `complete: false` with the fault named (exit 1);
//! - rendered or merged: exit 0 (a merge's summary without NaN).
//!
//! The seeds are fixed, so a failure reproduces; the whole test takes well
//! under a minute on a debug build. Survey files (`[track.survey]` rails)
//! are fuzzed in `fuzz/survey.rs`, race folders mixed from two races in
//! `fuzz/mixer.rs`, and the kill loop over `merge`, `race --force` and
//! `render --video` in `fuzz/kills.rs`.

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use std::path::Path;

mod common;
use common::{DEFAULT, bin, run_bounded, scratch};
// Beside the crate root a plain `mod survey;` would be `tests/survey.rs`,
// the survey test binary of its own.
#[path = "fuzz/survey.rs"]
mod survey_files;

#[path = "fuzz/mixer.rs"]
mod race_folder_mixer;

#[path = "fuzz/kills.rs"]
mod kill_loop;

/// Values a hostile user puts in a field.
const HOSTILE: [&str; 20] = [
    "0",
    "-1",
    "0.0",
    "-0.5",
    "1e-300",
    "1e300",
    "nan",
    "inf",
    "-inf",
    "1e6",
    "4294967296",
    "\"x\"",
    "\"\"",
    "true",
    "[1, 2]",
    "{}",
    "0.0005",
    "0.05",
    "1000",
    "3",
];

/// Cells a damaged race file holds.
const BAD_CELLS: [&str; 12] = [
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1",
    "0",
    "99",
    "",
    "abc",
    "1e12",
    "0.5",
    "home_straight",
];

/// A short race (100 m, 15 s at most) so the runs the fuzzer lets through
/// stay quick in a debug build.
fn base() -> String {
    DEFAULT
        .replacen("distance = 525.0 ", "distance = 100.0 ", 1)
        .replacen("time_limit = 60.0", "time_limit = 15.0", 1)
}

/// `text` with 1 to 3 of its `key = value` lines changed: a value swapped
/// for a hostile one or scaled, a line dropped or doubled.
fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut values: Vec<usize> = (0..lines.len())
        .filter(|&i| {
            let l = lines[i].trim_start();
            // Not a line that opens an array over several lines: changing
            // it breaks the TOML itself, which no field can be named for.
            !l.starts_with('#') && !l.starts_with('[') && l.contains(" = ") && !l.trim_end().ends_with('[')
        })
        .collect();
    for _ in 0..rng.random_range(1..=3) {
        // Each line changed once (a doubled line is two).
        let i = values.swap_remove(rng.random_range(0..values.len()));
        let line = lines[i].clone();
        let hostile = HOSTILE[rng.random_range(0..HOSTILE.len())];
        lines[i] = match rng.random_range(0..10) {
            0 => String::new(),
            1 => format!("{line}\n{line}"),
            _ if line.trim_start().starts_with('{') => inline_field(&line, hostile, rng),
            2..=3 => {
                let (key, rest) = line.split_once(" = ").unwrap();
                match rest.split('#').next().unwrap().trim().parse::<f64>() {
                    Ok(v) => format!("{key} = {:?}", v * [1e-3, 0.5, 2.0, 10.0, 1e4][rng.random_range(0..5)]),
                    Err(_) => format!("{key} = {hostile}"),
                }
            }
            _ => format!("{} = {hostile}", line.split_once(" = ").unwrap().0),
        };
    }
    lines.join("\n") + "\n"
}

/// A line of an array of inline tables (`{ when = "ahead", ... },`) with
/// one of its fields set to `hostile`.
fn inline_field(line: &str, hostile: &str, rng: &mut ChaCha8Rng) -> String {
    let indent = &line[..line.len() - line.trim_start().len()];
    // The table ends at its last `}`; a comma and a comment may follow.
    let end = line.rfind('}').unwrap();
    let body = line[..end].trim().trim_start_matches('{').trim();
    let fields: Vec<&str> = body.split(", ").collect();
    let j = rng.random_range(0..fields.len());
    let new: Vec<String> = fields
        .iter()
        .enumerate()
        .map(|(k, f)| match f.split_once(" = ") {
            Some((name, _)) if k == j => format!("{name} = {hostile}"),
            _ => f.to_string(),
        })
        .collect();
    format!("{indent}{{ {} }}{}", new.join(", "), &line[end + 1..])
}

/// The files of a finished race folder hold no NaN or infinity.
fn assert_finite(case: &str, dir: &Path) {
    for file in ["runners.csv", "lure.csv", "race.csv", "events.csv", "summary.json"] {
        let text = std::fs::read_to_string(dir.join(file)).unwrap();
        for bad in ["NaN", "nan", "inf"] {
            assert!(!text.contains(bad), "{case}: `{bad}` in {file} of a complete race");
        }
    }
}

#[test]
fn mutated_scenarios_are_refused_naming_the_field_or_run_to_an_end() {
    let dir = scratch("scenarios");
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let (mut refused, mut ran) = (0, 0);
    for case in 0..400 {
        let file = dir.join(format!("case-{case}.toml"));
        let text = mutate(&base(), &mut rng);
        std::fs::write(&file, &text).unwrap();
        let out = run_bounded(bin().args(["scenario", "--check"]).arg(&file), 10.0);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "case {case}: {stderr}\n{text}");
        match out.status.code() {
            Some(2) => {
                refused += 1;
                assert!(stderr.contains(&format!("case-{case}.toml")), "case {case}: {stderr}");
                assert!(stderr.contains("field `"), "case {case}: no field named: {stderr}");
                continue;
            }
            Some(0) => {}
            other => panic!("case {case}: exit {other:?}: {stderr}\n{text}"),
        }
        // Accepted: a race that ends (at most a handful, for time).
        if ran == 8 {
            continue;
        }
        ran += 1;
        let out_dir = dir.join(format!("race-{case}"));
        let out = run_bounded(
            bin()
                .args(["race", "--no-plots", "--scenario"])
                .arg(&file)
                .arg("--out")
                .arg(&out_dir),
            40.0,
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "case {case}: {stderr}");
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap()).unwrap();
        match (out.status.code(), &summary["complete"]) {
            (Some(0), serde_json::Value::Bool(true)) => assert_finite(&format!("case {case}"), &out_dir),
            (Some(1), serde_json::Value::Bool(false)) => {
                assert!(
                    summary["error"].as_str().is_some_and(|e| !e.is_empty()),
                    "case {case}: no fault named"
                );
            }
            (code, complete) => panic!("case {case}: exit {code:?} with complete {complete}: {stderr}"),
        }
        std::fs::remove_dir_all(&out_dir).unwrap();
    }
    // The mutations reach both ends.
    eprintln!("{refused} of 400 scenarios refused, {ran} of the others run");
    assert!(refused > 100 && ran == 8, "{refused} refused, {ran} run");
    std::fs::remove_dir_all(dir).unwrap();
}

/// `dir`'s `file` damaged one way, chosen by `rng`.
fn damage(dir: &Path, rng: &mut ChaCha8Rng) -> String {
    let files = ["runners.csv", "lure.csv", "events.csv", "summary.json"];
    let file = files[rng.random_range(0..files.len())];
    let path = dir.join(file);
    let mut lines = common::lines_of(&path);
    let n = lines.len();
    let i = rng.random_range(1..n.max(2)).min(n - 1);
    let how = match rng.random_range(0..6) {
        0 => {
            lines.truncate(i);
            format!("cut at line {}", i + 1)
        }
        1 => {
            let j = rng.random_range(1..n.max(2)).min(n - 1);
            lines.swap(i, j);
            format!("lines {} and {} swapped", i + 1, j + 1)
        }
        2 => {
            lines.insert(i, lines[i].clone());
            format!("line {} doubled", i + 1)
        }
        _ => {
            let cells: Vec<&str> = lines[i].split(',').collect();
            let c = rng.random_range(0..cells.len());
            let bad = BAD_CELLS[rng.random_range(0..BAD_CELLS.len())];
            let mut changed: Vec<String> = cells.iter().map(|s| s.to_string()).collect();
            changed[c] = if file == "summary.json" {
                // A JSON line: its value swapped.
                match lines[i].split_once(": ") {
                    Some((k, _)) => format!("{k}: {bad},"),
                    None => bad.to_string(),
                }
            } else {
                bad.to_string()
            };
            lines[i] = if file == "summary.json" {
                changed[c].clone()
            } else {
                changed.join(",")
            };
            format!("line {} cell {c} set to `{bad}`", i + 1)
        }
    };
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    format!("{file}: {how}")
}

#[test]
fn damaged_race_folders_are_refused_naming_the_line_or_render() {
    let dir = scratch("folders");
    let good = dir.join("good");
    let scenario = dir.join("short.toml");
    std::fs::write(&scenario, base()).unwrap();
    common::race_scenario_into(&scenario, &good);
    let mut rng = ChaCha8Rng::seed_from_u64(1016);
    let (mut refused, mut rendered) = (0, 0);
    for case in 0..120 {
        let folder = dir.join(format!("case-{case}"));
        std::fs::create_dir_all(&folder).unwrap();
        for e in std::fs::read_dir(&good).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), folder.join(e.file_name())).unwrap();
        }
        let how = damage(&folder, &mut rng);
        let out = run_bounded(
            bin().args(["render", "--fps", "1", "--size", "16x16"]).arg(&folder),
            30.0,
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "case {case} ({how}): {stderr}");
        match out.status.code() {
            Some(2) if stderr.contains("mesa-vulkan-drivers") => {}
            Some(2) => {
                refused += 1;
                let named = ["runners.csv:", "lure.csv:", "events.csv:", "summary.json"]
                    .iter()
                    .any(|f| stderr.contains(f));
                assert!(named, "case {case} ({how}): no file:line named: {stderr}");
            }
            Some(0) => {
                rendered += 1;
                // At most one frame a second of the race's 15 s (and one at 0).
                let frames = std::fs::read_dir(folder.join("frames")).unwrap().count();
                assert!(frames <= 16, "case {case} ({how}): {frames} frames");
            }
            other => panic!("case {case} ({how}): exit {other:?}: {stderr}"),
        }
        std::fs::remove_dir_all(&folder).unwrap();
    }
    eprintln!("{refused} of 120 folders refused, {rendered} rendered");
    assert!(refused > 60, "{refused} refused, {rendered} rendered");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn damaged_shards_are_refused_naming_the_line_or_merge_complete() {
    let dir = scratch("shards");
    let scenario = dir.join("short.toml");
    std::fs::write(&scenario, base()).unwrap();
    let shard = |i: u64| {
        let out = dir.join(format!("s{i}"));
        let o = bin()
            .args([
                "batch",
                "--races",
                "4",
                "--seed",
                "3",
                "--shard",
                &format!("{i}/2"),
                "--scenario",
            ])
            .arg(&scenario)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let (s1, s2) = (shard(1), shard(2));
    let mut rng = ChaCha8Rng::seed_from_u64(2016);
    let (mut refused, mut merged) = (0, 0);
    for case in 0..80 {
        let folder = dir.join(format!("case-{case}"));
        std::fs::create_dir_all(&folder).unwrap();
        for e in std::fs::read_dir(&s1).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), folder.join(e.file_name())).unwrap();
        }
        // A batch folder's CSVs: any line, any cell.
        let file = ["results.csv", "sections.csv", "events.csv"][rng.random_range(0..3)];
        let path = folder.join(file);
        let mut lines: Vec<String> = std::fs::read_to_string(&path)
            .unwrap()
            .lines()
            .map(str::to_string)
            .collect();
        let i = rng.random_range(0..lines.len());
        let how = if rng.random_range(0..4) == 0 {
            lines.insert(i, lines[i].clone());
            format!("{file}: line {} doubled", i + 1)
        } else {
            let mut cells: Vec<String> = lines[i].split(',').map(str::to_string).collect();
            let c = rng.random_range(0..cells.len());
            cells[c] = BAD_CELLS[rng.random_range(0..BAD_CELLS.len())].to_string();
            lines[i] = cells.join(",");
            format!("{file}: line {} cell {c} set to `{}`", i + 1, cells[c])
        };
        std::fs::write(&path, lines.join("\n") + "\n").unwrap();
        let out_dir = dir.join(format!("merged-{case}"));
        let out = run_bounded(
            bin().arg("merge").arg(&folder).arg(&s2).arg("--out").arg(&out_dir),
            20.0,
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "case {case} ({how}): {stderr}");
        match out.status.code() {
            Some(2) => {
                refused += 1;
                assert!(
                    stderr.contains(&format!("case-{case}/{file}")),
                    "case {case} ({how}): {stderr}"
                );
                assert!(
                    !out_dir.join("summary.json").exists(),
                    "case {case}: written on refusal"
                );
            }
            Some(0) => {
                merged += 1;
                let text = std::fs::read_to_string(out_dir.join("summary.json")).unwrap();
                assert!(
                    !text.contains("NaN") && !text.contains("inf"),
                    "case {case} ({how}): {text}"
                );
                std::fs::remove_dir_all(&out_dir).unwrap();
            }
            other => panic!("case {case} ({how}): exit {other:?}: {stderr}"),
        }
        std::fs::remove_dir_all(&folder).unwrap();
    }
    eprintln!("{refused} of 80 damaged shards refused, {merged} merged");
    assert!(refused > 40, "{refused} refused, {merged} merged");
    std::fs::remove_dir_all(dir).unwrap();
}
