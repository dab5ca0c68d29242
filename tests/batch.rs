//! `batch`, `merge` and `compare`: results independent of the thread count,
//! shards that merge into the single-machine run (every file, and the
//! summary's contact fields checked against the rows, `contact.rs`), merge
//! refusals naming file, line, column and field, a comparison of a scenario
//! with itself, the example design pairs, bad input, Ctrl-C (`ctrl_c.rs`),
//! every row of a merge checked against its batch (`merge_rows.rs`), the
//! intervals of a few races (`intervals.rs`), and the lateral-jerk columns
//! and summary fields against the rows (`jerk.rs`).

use std::path::{Path, PathBuf};

mod common;
use common::{DEFAULT, bin, ok, scratch};
#[path = "batch/contact.rs"]
mod contact;
#[cfg(unix)]
#[path = "batch/ctrl_c.rs"]
mod ctrl_c;
#[path = "batch/intervals.rs"]
mod intervals;
#[path = "batch/jerk.rs"]
mod jerk;
#[path = "batch/merge_rows.rs"]
mod merge_rows;
#[path = "batch/table.rs"]
mod table;
use contact::check_contact_summary;
use jerk::check_jerk_summary;

/// A short race (100 m) so debug-build tests stay quick.
fn short_scenario(dir: &Path) -> PathBuf {
    let file = dir.join("short.toml");
    std::fs::write(&file, DEFAULT.replacen("distance = 525.0 ", "distance = 100.0 ", 1)).unwrap();
    file
}

/// The short race with the crowded start of `scenario::crowded_start`
/// (boxes 0.72 m apart, angled 20° at the rail, weak avoidance), so its
/// races bump.
fn crowded_short_scenario(dir: &Path) -> PathBuf {
    let file = dir.join("crowded.toml");
    let mut text = DEFAULT.replacen("distance = 525.0 ", "distance = 100.0 ", 1);
    for (from, to) in [
        ("\nspacing = 0.75 ", "\nspacing = 0.72 "),
        ("\nangle = 3.0 ", "\nangle = 20.0 "),
        ("\navoidance_gain = 4.0 ", "\navoidance_gain = 0.2 "),
    ] {
        assert!(text.contains(from), "{from}");
        text = text.replacen(from, to, 1);
    }
    std::fs::write(&file, text).unwrap();
    file
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap()
}

#[test]
fn thread_count_does_not_change_results_and_shards_merge_into_one_run() {
    let dir = scratch("threads");
    let sc = crowded_short_scenario(&dir);
    let batch = |out: &str, extra: &[&str]| {
        ok(bin()
            .args(["batch", "--races", "10", "--seed", "40", "--scenario"])
            .arg(&sc)
            .arg("--out")
            .arg(dir.join(out))
            .args(extra)
            .output()
            .unwrap())
    };
    batch("t1", &["--threads", "1"]);
    batch("t2", &["--threads", "2"]);
    for f in ["results.csv", "sections.csv", "events.csv", "summary.json"] {
        assert_eq!(
            read(&dir.join("t1").join(f)),
            read(&dir.join("t2").join(f)),
            "{f}: 1 vs 2 threads"
        );
    }
    let results = read(&dir.join("t1/results.csv"));
    assert_eq!(results.lines().count(), 1 + 10 * 8);
    assert!(results.starts_with(
        "seed,box,place,finish_time_s,top_speed_mps,bumps,checks,max_abs_yaw_rate,first_bend_bumps,first_bend_checks,\
         crowds,fell,path_length_m,first_bend_crowds,style,peak_jerk,peak_entry_jerk,first_split_s,fences\n40,1,"
    ));
    let sections = read(&dir.join("t1/sections.csv"));
    assert!(sections.starts_with(
        "seed,section,bumps,checks,crowds,falls,jerk_peak_mean,fences,runners_interfered\n40,home_straight,"
    ));
    assert_eq!(sections.lines().count(), 1 + 10 * 4);
    let events = read(&dir.join("t1/events.csv"));
    assert!(events.starts_with("seed,tick,t,kind,box_a,box_b,section,severity\n40,"));
    let summary: serde_json::Value = serde_json::from_str(&read(&dir.join("t1/summary.json"))).unwrap();
    assert_eq!(summary["races"], 10);
    assert_eq!(summary["complete"], true);
    let shares: f64 = summary["boxes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["win_share"]["value"].as_f64().unwrap())
        .sum();
    assert!((shares - 1.0).abs() < 1e-12, "win shares sum to 1");
    check_contact_summary(&summary, &results, &sections, &events);
    check_jerk_summary(&summary, &results, &sections);
    // Two interleaved shards, merged, equal the single run byte for byte.
    batch("s1", &["--shard", "1/2"]);
    batch("s2", &["--shard", "2/2"]);
    assert_eq!(read(&dir.join("s1/results.csv")).lines().count(), 1 + 5 * 8);
    ok(bin()
        .arg("merge")
        .arg(dir.join("s2"))
        .arg(dir.join("s1"))
        .arg("--out")
        .arg(dir.join("merged"))
        .output()
        .unwrap());
    for f in [
        "results.csv",
        "sections.csv",
        "events.csv",
        "summary.json",
        "scenario.toml",
    ] {
        assert_eq!(
            read(&dir.join("t1").join(f)),
            read(&dir.join("merged").join(f)),
            "{f}: merged shards"
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn merge_refuses_repeated_seeds_and_other_scenarios_and_marks_a_partial_merge() {
    let dir = scratch("merge-checks");
    let sc = short_scenario(&dir);
    let batch = |out: &str, scenario: &Path, shard: &str| {
        ok(bin()
            .args(["batch", "--races", "6", "--seed", "9", "--shard", shard, "--scenario"])
            .arg(scenario)
            .arg("--out")
            .arg(dir.join(out))
            .output()
            .unwrap())
    };
    batch("s1", &sc, "1/3");
    batch("s2", &sc, "2/3");
    let merge = |dirs: &[&str], out: &str| {
        let mut cmd = bin();
        cmd.arg("merge");
        for d in dirs {
            cmd.arg(dir.join(d));
        }
        cmd.arg("--out").arg(dir.join(out)).output().unwrap()
    };
    // A refused merge exits 2; its message is returned.
    let refused = |out: std::process::Output| {
        assert_eq!(out.status.code(), Some(2));
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    // The same shard twice: seed 9 would count twice.
    let err = refused(merge(&["s1", "s1"], "twice"));
    assert!(
        err.contains("results.csv") && err.contains("seed 9 is also in"),
        "{err}"
    );
    assert!(!dir.join("twice/summary.json").exists(), "nothing written on refusal");
    // A shard of another scenario.
    let other = dir.join("other.toml");
    std::fs::write(&other, read(&sc).replacen("distance = 100.0 ", "distance = 120.0 ", 1)).unwrap();
    batch("o3", &other, "3/3");
    let err = refused(merge(&["s1", "o3"], "mixed"));
    assert!(
        err.contains("o3/scenario.toml") && err.contains("differs from"),
        "{err}"
    );
    // A malformed row names its file and line.
    std::fs::create_dir_all(dir.join("broken")).unwrap();
    for f in ["summary.json", "scenario.toml", "sections.csv", "events.csv"] {
        std::fs::copy(dir.join("s2").join(f), dir.join("broken").join(f)).unwrap();
    }
    let rows = read(&dir.join("s2/results.csv"));
    let cut = rows.lines().take(3).collect::<Vec<_>>().join("\n") + "\n10,1,3\n";
    std::fs::write(dir.join("broken/results.csv"), cut).unwrap();
    let err = refused(merge(&["s1", "broken"], "broken-out"));
    assert!(err.contains("broken/results.csv") && err.contains(":4:"), "{err}");
    // A field that does not parse names its line, column and field: the
    // second row's `fell` (column 12) says `maybe`.
    let mut lines: Vec<String> = rows.lines().map(str::to_string).collect();
    let mut f: Vec<&str> = lines[2].split(',').collect();
    let column = 1 + f[..11].iter().map(|x| x.len() + 1).sum::<usize>();
    f[11] = "maybe";
    lines[2] = f.join(",");
    std::fs::write(dir.join("broken/results.csv"), lines.join("\n") + "\n").unwrap();
    let err = refused(merge(&["s1", "broken"], "broken-out"));
    assert!(
        err.contains(&format!("broken/results.csv:3:{column}:")) && err.contains("field `fell`"),
        "{err}"
    );
    // An event row of a race the folder does not have, and one whose
    // severity does not parse.
    std::fs::copy(dir.join("s2/results.csv"), dir.join("broken/results.csv")).unwrap();
    let events = read(&dir.join("s2/events.csv"));
    let header = events.lines().next().unwrap();
    std::fs::write(
        dir.join("broken/events.csv"),
        format!("{header}\n7,1,0.0100,check,2,,home_straight,0.500000\n"),
    )
    .unwrap();
    let err = refused(merge(&["s1", "broken"], "broken-out"));
    assert!(
        err.contains("broken/events.csv:2:1:") && err.contains("seed 7 has no rows"),
        "{err}"
    );
    std::fs::write(
        dir.join("broken/events.csv"),
        format!("{header}\n10,1,0.0100,check,2,,home_straight,fast\n"),
    )
    .unwrap();
    let err = refused(merge(&["s1", "broken"], "broken-out"));
    assert!(
        err.contains("broken/events.csv:2:36:") && err.contains("field `severity`"),
        "{err}"
    );
    // Two of three shards: merged, but not claimed to be the whole batch.
    let partial = ok(merge(&["s2", "s1"], "partial"));
    let said = String::from_utf8_lossy(&partial.stdout);
    assert!(
        said.contains("4 races from 2 folders") && said.contains("shard 3/3 not given"),
        "{said}"
    );
    let summary: serde_json::Value = serde_json::from_str(&read(&dir.join("partial/summary.json"))).unwrap();
    assert_eq!(summary["races"], 4);
    assert_eq!(summary["complete"], false);
    assert_eq!(summary["missing"], serde_json::json!(["shard 3/3 not given"]));
    std::fs::remove_dir_all(dir).unwrap();
}

/// Issue #39 point 9: `compare` with no file is the embedded default
/// against itself with the `--set-b` change, and a run whose stderr is not
/// a terminal logs a progress line at each tenth, the last at 100 %.
#[test]
fn compare_without_files_compares_the_default_with_its_change_and_logs_progress() {
    let dir = scratch("compare-default");
    let o = bin()
        .args([
            "compare",
            "--set",
            "race.distance=100",
            "--set-b",
            "lure.target_separation=12",
            "--races",
            "3",
            "--out",
        ])
        .arg(dir.join("c"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let json: serde_json::Value = serde_json::from_str(&read(&dir.join("c/compare.json"))).unwrap();
    assert_eq!(json["a_file"], "(embedded default: The Meadows 525 m)");
    assert_eq!(json["b_file"], json["a_file"]);
    assert_eq!(json["set_b"], serde_json::json!(["lure.target_separation=12"]));
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("progress: races")).collect();
    assert!(!lines.is_empty() && lines.len() <= 10, "{err}");
    assert!(
        lines.last().unwrap().starts_with("progress: races 3/3 (100 %)"),
        "{err}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// Issue #39 point 9: `--json` prints the folder's summary document on
/// stdout, and nothing else there.
#[test]
fn json_on_stdout_is_the_summary_the_folder_holds() {
    let dir = scratch("json-stdout");
    let sc = short_scenario(&dir);
    for (cmd, file) in [("batch", "summary.json"), ("compare", "compare.json")] {
        let mut c = bin();
        c.arg(cmd);
        if cmd == "batch" {
            c.arg("--scenario").arg(&sc);
        } else {
            c.arg(&sc).args(["--set-b", "lure.target_separation=12"]);
        }
        let o = c
            .args(["--races", "3", "--json", "--out"])
            .arg(dir.join(cmd))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let printed: serde_json::Value = serde_json::from_slice(&o.stdout).expect("stdout is one JSON document");
        let held: serde_json::Value = serde_json::from_str(&read(&dir.join(cmd).join(file))).unwrap();
        assert_eq!(printed, held, "{cmd}");
        assert_eq!(printed["races"], 3);
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn compare_with_itself_is_zero_and_the_design_pairs_run() {
    let dir = scratch("compare");
    let sc = short_scenario(&dir);
    ok(bin()
        .arg("compare")
        .arg(&sc)
        .arg(&sc)
        .args(["--races", "6", "--out"])
        .arg(dir.join("self"))
        .output()
        .unwrap());
    let json: serde_json::Value = serde_json::from_str(&read(&dir.join("self/compare.json"))).unwrap();
    let rows = json["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 8 + 20);
    let names: Vec<&str> = rows.iter().map(|r| r["metric"].as_str().unwrap()).collect();
    assert_eq!(
        names[8..],
        [
            "winning time (s)",
            "bumps per race",
            "checks per race",
            "crowds per race",
            "falls per race",
            "first-bend bumps per race",
            "first-bend checks per race",
            "first-bend crowds per race",
            "first-bend falls per race",
            "first_bend_incidents",
            "checks_and_crowds",
            "mean peak jerk (m/s^3)",
            "mean peak entry jerk (m/s^3)",
            "share of runners interfered with",
            "margin winner to second (s)",
            "margin winner to last (s)",
            "mean first split (s)",
            "fence meetings per race",
            "share of runners interfered with in the first bend",
            "box fairness (worst box's win share / best's)",
        ]
    );
    let kinds: Vec<&str> = rows.iter().map(|r| r["kind"].as_str().unwrap()).collect();
    assert_eq!(
        (kinds[0], kinds[7], kinds[8], kinds[9], kinds[16], kinds[17]),
        ("win_share", "win_share", "time", "events", "events", "events")
    );
    assert_eq!(
        kinds[18..],
        [
            "events", "jerk", "jerk", "share", "time", "time", "time", "events", "share", "ratio"
        ]
    );
    for r in rows {
        let d = &r["difference"];
        if r["metric"] == "mean first split (s)" {
            // A 100 m race is shorter than a lap: no runner passes the post
            // before the finish, so there is no first split to compare.
            assert!(d["value"].is_null() && r["a"].is_null(), "{r}");
            continue;
        }
        assert_eq!(d["value"].as_f64().unwrap(), 0.0, "{}", r["metric"]);
        assert!(d["lo"].as_f64().unwrap() <= 0.0 && d["hi"].as_f64().unwrap() >= 0.0);
    }
    assert!(dir.join("self/compare.md").is_file());
    let png = image::open(dir.join("self/compare.png")).unwrap().to_rgb8();
    // 1200 × 800, taller where its rows need more room for their labels.
    assert_eq!(png.width(), 1200);
    assert!(png.height() >= 800);
    // Every metric is named beside its row: the label column (left of the
    // panels' bars and their axes' numbers; the captions are centred) holds
    // one line of text per row.
    let inked = |y: u32| (20..255).any(|x| png.get_pixel(x, y).0.iter().all(|&c| c < 128));
    // A line starts at inked pixel rows after at least 6 blank ones (an
    // i's dot is closer to its stem than that, rows are ~29 px apart).
    let lines = (6..png.height())
        .filter(|&y| inked(y) && (y - 6..y).all(|u| !inked(u)))
        .count();
    assert_eq!(lines, rows.len(), "text lines in the label column");
    // The shipped design pairs are valid scenarios that differ where they say.
    for (a, b, field) in [
        (
            "design-transition-none",
            "design-transition-clothoid",
            "easement_length",
        ),
        ("design-lure-default", "design-lure-plus5", "target_separation"),
        ("design-boxes-angled", "design-boxes-aligned", "angle"),
    ] {
        let (ta, tb) = (
            read(Path::new(&format!("assets/scenarios/{a}.toml"))),
            read(Path::new(&format!("assets/scenarios/{b}.toml"))),
        );
        let line = |t: &str| t.lines().find(|l| l.starts_with(field)).unwrap().to_string();
        assert_ne!(line(&ta), line(&tb), "{a} vs {b}");
        for f in [a, b] {
            ok(bin()
                .args(["scenario", "--check"])
                .arg(format!("assets/scenarios/{f}.toml"))
                .output()
                .unwrap());
        }
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_batch_input_is_exit_code_2() {
    let dir = scratch("bad");
    let file = dir.join("not-a-dir");
    std::fs::write(&file, "x").unwrap();
    let cases: Vec<Vec<String>> = vec![
        vec!["batch".into(), "--races".into(), "0".into()],
        vec![
            "batch".into(),
            "--races".into(),
            "4".into(),
            "--shard".into(),
            "3/2".into(),
        ],
        vec![
            "batch".into(),
            "--races".into(),
            "4".into(),
            "--shard".into(),
            "0/2".into(),
        ],
        vec![
            "batch".into(),
            "--races".into(),
            "4".into(),
            "--scenario".into(),
            "missing.toml".into(),
        ],
        vec![
            "batch".into(),
            "--races".into(),
            "4".into(),
            "--out".into(),
            file.display().to_string(),
        ],
        vec!["merge".into(), dir.join("nope").display().to_string()],
        // More shards than races: a shard would run none.
        vec![
            "batch".into(),
            "--races".into(),
            "2".into(),
            "--shard".into(),
            "3/3".into(),
        ],
        // Seeds past u64::MAX would wrap around to seed 0.
        vec![
            "batch".into(),
            "--races".into(),
            "3".into(),
            "--seed".into(),
            "18446744073709551614".into(),
        ],
        vec![
            "compare".into(),
            "a.toml".into(),
            "a.toml".into(),
            "--races".into(),
            "2".into(),
            "--seed".into(),
            u64::MAX.to_string(),
        ],
    ];
    std::fs::write(dir.join("a.toml"), DEFAULT).unwrap();
    for args in cases {
        let o = bin().args(&args).current_dir(&dir).output().unwrap();
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!String::from_utf8_lossy(&o.stderr).contains("panicked"));
    }
    std::fs::remove_dir_all(dir).unwrap();
}
