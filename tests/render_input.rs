//! `render` on damaged race folders: every value the replay reads is
//! checked before a frame is drawn, so a bad `t`, a NaN position, a box
//! not in the race, a truncated file or a `lure.csv` of another run is
//! refused with exit 2 naming `file:line` and the column, within seconds
//! and without writing frames (these once rendered frames until the disk
//! was full). No graphics adapter is needed: the checks come first.

use std::path::Path;

mod common;
use common::{bin, run_bounded, scratch};

/// A fresh race folder (no plots) of `seed` in `dir`.
fn race(dir: &Path, seed: u64) {
    let out = bin()
        .args(["race", "--no-plots", "--seed", &seed.to_string(), "--out"])
        .arg(dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// Copies the files of `from` (not its folders) into a new folder `to`.
fn copy(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_file() {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// Rewrites the lines of `file` in `dir` (line 1 at index 0).
fn edit(dir: &Path, file: &str, change: impl FnOnce(&mut Vec<String>)) {
    let path = dir.join(file);
    let mut lines = common::lines_of(&path);
    change(&mut lines);
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
}

/// Sets column `column` of line `line` (1-based) to `value`.
fn set(lines: &mut [String], line: usize, column: usize, value: &str) {
    let mut cells: Vec<&str> = lines[line - 1].split(',').collect();
    cells[column] = value;
    lines[line - 1] = cells.join(",");
}

/// `render` of `dir` exits 2 within 20 s naming every part, and draws nothing.
fn assert_refused(case: &str, dir: &Path, parts: &[&str]) {
    let out = run_bounded(bin().args(["render", "--fps", "1", "--size", "64x64"]).arg(dir), 20.0);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{case}: exit code; stderr:\n{stderr}");
    for part in parts {
        assert!(stderr.contains(part), "{case}: `{part}` missing from:\n{stderr}");
    }
    assert!(!stderr.contains("panicked"), "{case}: {stderr}");
    let frames = dir.join("frames");
    let drawn = frames.is_dir() && std::fs::read_dir(&frames).unwrap().next().is_some();
    assert!(!drawn, "{case}: frames drawn from a refused folder");
}

type Change = Box<dyn Fn(&mut Vec<String>)>;

/// A change to a whole race folder.
type FolderChange = Box<dyn Fn(&Path)>;

#[test]
fn damaged_race_folders_are_refused_naming_the_line_and_column() {
    let root = scratch("damaged");
    let good = root.join("good");
    race(&good, 525);
    let other = root.join("other");
    race(&other, 1);
    // The race's last tick, from its own summary (the default race's length
    // follows the model).
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(good.join("summary.json")).unwrap()).unwrap();
    let last = summary["ticks"].as_u64().unwrap() as usize;
    let first_is_last = format!("the first tick is {last}, not 0");
    let cut_at = format!("tick {last}");
    let lure_long_line = format!("lure.csv:{}:", last + 3);
    // Line 1001 of runners.csv is tick 124, box 8 (8 rows a tick, header first).
    let runners: Vec<(&str, Change, Vec<&str>)> = vec![
        (
            "t-huge",
            Box::new(|l| set(l, 1001, 1, "1e12")),
            vec!["runners.csv:1001:", "column `t`"],
        ),
        (
            "t-nan",
            Box::new(|l| set(l, 1001, 1, "NaN")),
            vec!["runners.csv:1001:", "column `t`"],
        ),
        (
            "t-inf",
            Box::new(|l| set(l, 1001, 1, "inf")),
            vec!["runners.csv:1001:", "column `t`"],
        ),
        (
            "x-nan",
            Box::new(|l| set(l, 1001, 3, "NaN")),
            vec!["runners.csv:1001:", "column `x`", "finite"],
        ),
        (
            "y-inf",
            Box::new(|l| set(l, 1001, 4, "-inf")),
            vec!["runners.csv:1001:", "column `y`"],
        ),
        (
            "heading-huge",
            Box::new(|l| set(l, 1001, 8, "1e308")),
            vec!["runners.csv:1001:", "column `heading`"],
        ),
        (
            "speed-negative",
            Box::new(|l| set(l, 1001, 7, "-3")),
            vec!["runners.csv:1001:", "column `speed`", "[0, 100] m/s"],
        ),
        (
            "box-0",
            Box::new(|l| set(l, 1001, 2, "0")),
            vec!["runners.csv:1001:", "column `box`", "1..=8"],
        ),
        (
            "box-99",
            Box::new(|l| set(l, 1001, 2, "99")),
            vec!["runners.csv:1001:", "column `box`"],
        ),
        (
            "box-minus-1",
            Box::new(|l| set(l, 1001, 2, "-1")),
            vec!["runners.csv:1001:", "column `box`"],
        ),
        (
            "box-twice",
            Box::new(|l| set(l, 1001, 2, "7")),
            vec!["runners.csv:1001:", "box 7 twice at tick 124"],
        ),
        (
            "tick-minus-1",
            Box::new(|l| set(l, 1001, 0, "-1")),
            vec!["runners.csv:1001:", "column `tick`"],
        ),
        (
            "ticks-swapped",
            Box::new(|l| l.swap(1001, 1009)),
            vec![
                "runners.csv:1002:",
                "tick 126 after tick 124",
                "a recorded tick is missing",
            ],
        ),
        (
            "ticks-reversed",
            Box::new(|l| l[1..].reverse()),
            vec!["runners.csv:2:", &first_is_last],
        ),
        (
            "half",
            Box::new(|l| l.truncate(12_865)),
            vec!["runners.csv", "cut short", &cut_at],
        ),
        (
            "header-only",
            Box::new(|l| l.truncate(1)),
            vec!["runners.csv:1:", "only its header"],
        ),
    ];
    for (case, change, parts) in runners {
        let dir = root.join(case);
        copy(&good, &dir);
        edit(&dir, "runners.csv", change);
        assert_refused(case, &dir, &parts);
    }
    let lure: Vec<(&str, Change, Vec<&str>)> = vec![
        (
            "lure-x-nan",
            Box::new(|l| set(l, 500, 2, "NaN")),
            vec!["lure.csv:500:", "column `x`"],
        ),
        (
            "lure-tick-minus-1",
            Box::new(|l| set(l, 3214, 0, "-1")),
            vec!["lure.csv:3214:", "column `tick`"],
        ),
        (
            "lure-duplicated",
            Box::new(|l| l[3213] = l[3212].clone()),
            vec!["lure.csv:3214:", "tick 3211, but runners.csv:25698 records tick 3212"],
        ),
        (
            "lure-short",
            Box::new(|l| l.truncate(100)),
            vec!["lure.csv", "ends", "before runners.csv's tick 99"],
        ),
        (
            "lure-long",
            Box::new(move |l| l.push(l[last + 1].replacen(&format!("{last},"), &format!("{},", last + 1), 1))),
            vec![&lure_long_line, "past runners.csv's last tick"],
        ),
    ];
    for (case, change, parts) in lure {
        let dir = root.join(case);
        copy(&good, &dir);
        edit(&dir, "lure.csv", change);
        assert_refused(case, &dir, &parts);
    }
    // The lure of another race (seed 1 ends at another tick).
    let dir = root.join("lure-other-seed");
    copy(&good, &dir);
    std::fs::copy(other.join("lure.csv"), dir.join("lure.csv")).unwrap();
    assert_refused("lure-other-seed", &dir, &["lure.csv:"]);
    // The scenario of a 6-runner race beside the 8 runners' rows.
    let six = root.join("six");
    let file = root.join("six.toml");
    std::fs::write(&file, common::DEFAULT.replacen("count = 8", "count = 6", 2)).unwrap();
    common::race_scenario_into(&file, &six);
    let dir = root.join("six-runners");
    copy(&good, &dir);
    std::fs::copy(six.join("scenario.toml"), dir.join("scenario.toml")).unwrap();
    assert_refused(
        "six-runners",
        &dir,
        &["runners.csv:8:", "box 7 is not in the race (1..=6)"],
    );
    // An event of a box not in the race.
    let dir = root.join("event-box");
    copy(&good, &dir);
    edit(&dir, "events.csv", |l| set(l, 2, 3, "99"));
    assert_refused("event-box", &dir, &["events.csv:2:", "column `box_a`"]);
    // A summary that does not parse, and one claiming a longer race.
    let dir = root.join("summary-cut");
    copy(&good, &dir);
    edit(&dir, "summary.json", |l| l.truncate(3));
    assert_refused("summary-cut", &dir, &["summary.json:"]);
    let dir = root.join("summary-ticks");
    copy(&good, &dir);
    edit(&dir, "summary.json", |l| {
        l[5] = "  \"ticks\": 3300,".into();
    });
    assert_refused("summary-ticks", &dir, &["runners.csv", "ran to tick 3300"]);
    // A folder where a file should be, a file where the frames folder should be.
    let dir = root.join("runners-folder");
    copy(&good, &dir);
    std::fs::remove_file(dir.join("runners.csv")).unwrap();
    std::fs::create_dir(dir.join("runners.csv")).unwrap();
    assert_refused("runners-folder", &dir, &["runners.csv", "is a folder"]);
    let dir = root.join("frames-file");
    copy(&good, &dir);
    std::fs::write(dir.join("frames"), "not a folder").unwrap();
    assert_refused("frames-file", &dir, &["frames", "is not a folder"]);
    // A report.html without the plots it embeds (`render` rewrites the
    // report): refused before anything is drawn, naming the missing plot,
    // where it exited 1 after rendering.
    let dir = root.join("report-no-plots");
    copy(&good, &dir);
    std::fs::write(dir.join("report.html"), "<html></html>\n").unwrap();
    assert_refused(
        "report-no-plots",
        &dir,
        &[
            "report-no-plots/plots/paths.png: missing: report.html embeds the race's plots",
            "allowed: the plots/ folder `race` wrote beside report.html",
        ],
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("report.html")).unwrap(),
        "<html></html>\n"
    );
    std::fs::remove_dir_all(root).unwrap();
}

/// `race.csv`, `lure.csv` and `summary.json` are checked like
/// `runners.csv` before anything is drawn or the report rewritten (these
/// once panicked rewriting the report), and a folder whose files are not
/// the ones its `summary.json` records (edited, or mixed from two races)
/// is refused, naming the file (issue #24, points 6 and 14).
#[test]
fn mixed_or_edited_race_folders_are_refused_naming_the_file() {
    let root = scratch("mixed");
    let good = root.join("good");
    // With plots and a report: `render` rewrites the report too.
    let out = bin()
        .args(["race", "--seed", "525", "--out"])
        .arg(&good)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let other = root.join("other");
    race(&other, 44);
    let cases: Vec<(&str, FolderChange, Vec<&str>)> = vec![
        (
            "race-header-only",
            Box::new(|d| edit(d, "race.csv", |l| l.truncate(1))),
            vec!["race.csv", "ends", "before runners.csv's tick 0"],
        ),
        (
            "race-row-missing",
            Box::new(|d| edit(d, "race.csv", |l| drop(l.remove(500)))),
            vec!["race.csv:501:", "column `tick`", "tick 500, but runners.csv"],
        ),
        (
            "race-nan",
            Box::new(|d| edit(d, "race.csv", |l| set(l, 700, 3, "NaN"))),
            vec!["race.csv:700:", "column `centroid_mean_dist`", "finite"],
        ),
        (
            "race-leader-99",
            Box::new(|d| edit(d, "race.csv", |l| set(l, 700, 2, "99"))),
            vec!["race.csv:700:", "column `leader_box`", "1..=8"],
        ),
        (
            "events-of-another-race",
            Box::new(|d| {
                let other = d.parent().unwrap().join("other");
                std::fs::copy(other.join("events.csv"), d.join("events.csv")).unwrap();
            }),
            vec!["events.csv", "edited or from another race"],
        ),
        (
            "summary-edited",
            Box::new(|d| {
                let path = d.join("summary.json");
                let text = std::fs::read_to_string(&path).unwrap();
                let edited = text.replacen("\"bumps\": ", "\"bumps\": 1", 1);
                assert_ne!(edited, text);
                std::fs::write(&path, edited).unwrap();
            }),
            vec!["summary.json", "edited since greyhound-sim wrote it"],
        ),
    ];
    for (case, change, parts) in cases {
        let dir = root.join(case);
        copy(&good, &dir);
        copy(&good.join("plots"), &dir.join("plots"));
        change(&dir);
        let report = std::fs::read(dir.join("report.html")).unwrap();
        assert_refused(case, &dir, &parts);
        assert_eq!(
            std::fs::read(dir.join("report.html")).unwrap(),
            report,
            "{case}: report rewritten"
        );
    }
    // The untouched copy renders.
    let dir = root.join("copy");
    copy(&good, &dir);
    copy(&good.join("plots"), &dir.join("plots"));
    let out = run_bounded(bin().args(["render", "--fps", "1", "--size", "64x64"]).arg(&dir), 60.0);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::remove_dir_all(root).unwrap();
}
