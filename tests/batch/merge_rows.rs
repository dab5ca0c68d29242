//! `merge` checks every row against the folder's batch and scenario, and
//! refuses folders of different batches or builds: each a case the merge once
//! accepted with `complete: true` (a winner silently dropped, a gap or a
//! mix of seeds).

use super::{bin, ok, read, scratch, short_scenario};
use std::path::Path;

/// `merge` of `dirs` into `out`: exit 2, nothing written, the message.
fn refused(dirs: &[&Path], out: &Path) -> String {
    let o = bin().arg("merge").args(dirs).arg("--out").arg(out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(!out.join("summary.json").exists(), "written on refusal");
    err
}

/// A copy of `from` at `to` with line `line` (1-based) of `file` changed.
fn broken(from: &Path, to: &Path, file: &str, change: impl FnOnce(&mut Vec<String>)) {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
    let mut lines: Vec<String> = read(&to.join(file)).lines().map(str::to_string).collect();
    change(&mut lines);
    std::fs::write(to.join(file), lines.join("\n") + "\n").unwrap();
}

/// Field `i` of line `line` (1-based) set to `value`.
fn set(lines: &mut [String], line: usize, i: usize, value: &str) {
    let mut f: Vec<&str> = lines[line - 1].split(',').collect();
    f[i] = value;
    lines[line - 1] = f.join(",");
}

/// A change to a file's lines.
type Change = Box<dyn Fn(&mut Vec<String>)>;

#[test]
fn merge_checks_every_row_and_the_batch_of_every_folder() {
    let dir = scratch("merge-rows");
    let sc = short_scenario(&dir);
    let batch = |out: &str, args: &[&str]| {
        ok(bin()
            .args(["batch", "--scenario"])
            .arg(&sc)
            .args(args)
            .arg("--out")
            .arg(dir.join(out))
            .output()
            .unwrap());
        dir.join(out)
    };
    let s1 = batch("s1", &["--races", "6", "--seed", "9", "--shard", "1/2"]);
    let s2 = batch("s2", &["--races", "6", "--seed", "9", "--shard", "2/2"]);
    // Each shard records its whole batch.
    let summary: serde_json::Value = serde_json::from_str(&read(&s2.join("summary.json"))).unwrap();
    assert_eq!(
        (
            &summary["races"],
            &summary["races_requested"],
            &summary["first_seed"],
            &summary["shard"]
        ),
        (&3.into(), &6.into(), &9.into(), &serde_json::json!([2, 2]))
    );
    let out = dir.join("out");
    // results.csv line 2 is seed 9, box 1: `seed,box,place,finish_time_s,...`.
    let cases: Vec<(&str, Change, &[&str])> = vec![
        (
            "place-abc",
            Box::new(|l| set(l, 2, 2, "abc")),
            &["results.csv:2:", "field `place`"],
        ),
        (
            "time-abc",
            Box::new(|l| set(l, 2, 3, "abc")),
            &["results.csv:2:", "field `finish_time_s`"],
        ),
        (
            "time-nan",
            Box::new(|l| set(l, 2, 3, "NaN")),
            &["results.csv:2:", "field `finish_time_s`", "finite"],
        ),
        (
            "speed-negative",
            Box::new(|l| set(l, 2, 4, "-1.0")),
            &["results.csv:2:", "field `top_speed_mps`", ">= 0"],
        ),
        (
            "peak-jerk-negative",
            Box::new(|l| set(l, 2, 15, "-2.5")),
            &["results.csv:2:", "field `peak_jerk`", ">= 0"],
        ),
        (
            "entry-jerk-empty",
            Box::new(|l| set(l, 2, 16, "")),
            &["results.csv:2:", "field `peak_entry_jerk`", "finite"],
        ),
        (
            "box-99",
            Box::new(|l| set(l, 2, 1, "99")),
            &["results.csv:2:3:", "field `box`", "box 99", "1..=8"],
        ),
        (
            "box-twice",
            Box::new(|l| set(l, 3, 1, "1")),
            &["results.csv:3:3:", "box 1 twice for seed 9"],
        ),
        (
            "place-0",
            Box::new(|l| set(l, 2, 2, "0")),
            &["results.csv:2:5:", "field `place`", "1..=8, or empty"],
        ),
        (
            "place-9",
            Box::new(|l| set(l, 2, 2, "9")),
            &["results.csv:2:5:", "field `place`"],
        ),
        (
            "place-without-time",
            Box::new(|l| set(l, 2, 3, "")),
            &["results.csv:2:", "field `finish_time_s`", "both empty"],
        ),
        (
            "seven-rows",
            Box::new(|l| drop(l.remove(3))),
            &["results.csv:2:1:", "seed 9 has 7 rows, the race 8 runners"],
        ),
        (
            "extra-seed",
            Box::new(|l| {
                let extra: Vec<String> = l[1..9].iter().map(|r| r.replacen("9,", "100,", 1)).collect();
                l.extend(extra);
            }),
            &["results.csv:26:1:", "seed 100 is past the seeds of shard 1/2"],
        ),
        (
            "seed-of-other-shard",
            Box::new(|l| {
                for r in &mut l[9..17] {
                    *r = r.replacen("11,", "12,", 1);
                }
            }),
            &[
                "results.csv:10:1:",
                "seed 12 where the seeds of shard 1/2",
                "go on with 11",
            ],
        ),
        (
            "race-missing",
            Box::new(|l| l.truncate(17)),
            &["results.csv", "says complete, but seed 13"],
        ),
    ];
    for (case, change, parts) in cases {
        let bad = dir.join(case);
        broken(&s1, &bad, "results.csv", change);
        let err = refused(&[&bad, &s2], &out);
        for p in parts {
            assert!(err.contains(p), "{case}: `{p}` not in {err}");
        }
    }
    // sections.csv line 2 is seed 9's home straight: its jerk_peak_mean may
    // be empty (no runner there), not a negative or non-finite number.
    for (case, value) in [("section-jerk-nan", "NaN"), ("section-jerk-negative", "-1")] {
        let bad = dir.join(case);
        broken(&s1, &bad, "sections.csv", |l| set(l, 2, 6, value));
        let err = refused(&[&bad, &s2], &out);
        assert!(
            err.contains("sections.csv:2:") && err.contains("field `jerk_peak_mean`"),
            "{case}: {err}"
        );
    }
    let bad = dir.join("section-missing");
    broken(&s1, &bad, "sections.csv", |l| drop(l.remove(2)));
    let err = refused(&[&bad, &s2], &out);
    assert!(
        err.contains("sections.csv") && err.contains("seed 9 has 3 rows"),
        "{err}"
    );
    let bad = dir.join("event-box");
    broken(&s1, &bad, "events.csv", |l| {
        l.push("9,5,0.0500,bump,1,12,home_straight,0.300000".into())
    });
    let err = refused(&[&bad, &s2], &out);
    assert!(
        err.contains("events.csv:") && err.contains("field `box_b`") && err.contains("box 12"),
        "{err}"
    );

    // Shards of other batches: another race count, another first seed,
    // another shard count. Each names both folders and the field.
    for (name, args, field) in [
        (
            "r7",
            ["--races", "7", "--seed", "9", "--shard", "2/2"],
            "races_requested",
        ),
        (
            "f1000",
            ["--races", "6", "--seed", "1000", "--shard", "2/2"],
            "first_seed",
        ),
        ("k3", ["--races", "6", "--seed", "9", "--shard", "2/3"], "shard"),
    ] {
        let other = batch(name, &args);
        let err = refused(&[&s1, &other], &out);
        assert!(
            err.contains(&format!("{name}/summary.json"))
                && err.contains("s1/summary.json")
                && err.contains(&format!("field `{field}`")),
            "{name}: {err}"
        );
    }
    // Shards run by different builds (cluster nodes with another commit or
    // CPU flags): each build field named, with both folders.
    let build: serde_json::Value =
        serde_json::from_str::<serde_json::Value>(&read(&s1.join("summary.json"))).unwrap()["build"].clone();
    assert_eq!(build["version"], env!("CARGO_PKG_VERSION"));
    let commit = build["commit"].as_str().unwrap();
    assert!(
        commit == "unknown" || (commit.len() == 40 && commit.chars().all(|c| c.is_ascii_hexdigit())),
        "{build}"
    );
    #[cfg(target_arch = "x86_64")]
    assert!(
        build["target_features"]
            .as_str()
            .unwrap()
            .split(',')
            .any(|f| f == "sse2"),
        "{build}"
    );
    for field in ["commit", "target_features", "version"] {
        let other = dir.join(format!("build-{field}"));
        broken(&s2, &other, "summary.json", |l| {
            let mut v: serde_json::Value = serde_json::from_str(&l.join("\n")).unwrap();
            v["build"][field] = "something-else".into();
            *l = vec![serde_json::to_string_pretty(&v).unwrap()];
        });
        let err = refused(&[&s1, &other], &out);
        assert!(
            err.contains(&format!("build-{field}/summary.json"))
                && err.contains("s1/summary.json")
                && err.contains(&format!("field `build.{field}`"))
                && err.contains("different builds"),
            "{field}: {err}"
        );
    }
    let other = dir.join("build-missing");
    broken(&s2, &other, "summary.json", |l| {
        let mut v: serde_json::Value = serde_json::from_str(&l.join("\n")).unwrap();
        v.as_object_mut().unwrap().remove("build");
        *l = vec![serde_json::to_string_pretty(&v).unwrap()];
    });
    let err = refused(&[&s1, &other], &out);
    assert!(
        err.contains("build-missing/summary.json") && err.contains("field `build`"),
        "{err}"
    );
    // A summary without its `shard` key is blamed on that key, not on the
    // first row of results.csv the unsharded batch it seemed would lack.
    let other = dir.join("shard-missing");
    broken(&s2, &other, "summary.json", |l| {
        let mut v: serde_json::Value = serde_json::from_str(&l.join("\n")).unwrap();
        v.as_object_mut().unwrap().remove("shard");
        *l = vec![serde_json::to_string_pretty(&v).unwrap()];
    });
    let err = refused(&[&s1, &other], &out);
    assert!(
        err.contains("shard-missing/summary.json: field `shard`: is missing")
            && err.contains("null or [I, K]")
            && !err.contains("results.csv"),
        "{err}"
    );
    // The two shards of one batch still merge, complete.
    ok(bin()
        .arg("merge")
        .arg(&s1)
        .arg(&s2)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap());
    let merged: serde_json::Value = serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    assert_eq!((&merged["races"], &merged["complete"]), (&6.into(), &true.into()));
    assert_eq!(merged["build"], build, "the merge records the shards' build");
    std::fs::remove_dir_all(dir).unwrap();
}

/// Each race's places are a permutation of its finishers', its times
/// within its time limit, and its counts in `results.csv`, `sections.csv`
/// and `events.csv` agree; a folder where they do not is refused naming
/// the file and the line (issue #24, point 12: each once merged with
/// `complete: true`, win shares summing to 1.033).
#[test]
fn merge_refuses_races_whose_files_disagree() {
    let dir = scratch("merge-disagree");
    let sc = super::crowded_short_scenario(&dir);
    let shard = |out: &str, k: &str| {
        ok(bin()
            .args(["batch", "--scenario"])
            .arg(&sc)
            .args(["--races", "6", "--seed", "9", "--shard", k, "--out"])
            .arg(dir.join(out))
            .output()
            .unwrap());
        dir.join(out)
    };
    let (s1, s2) = (shard("s1", "1/2"), shard("s2", "2/2"));
    let out = dir.join("out");
    // The first results row of a runner that finished (a place and a time).
    let results = read(&s1.join("results.csv"));
    let placed = 1
        + results
            .lines()
            .skip(1)
            .position(|l| l.split(',').nth(2).is_some_and(|p| !p.is_empty()))
            .unwrap()
        + 1;
    let place = |lines: &[String], line: usize| lines[line - 1].split(',').nth(2).unwrap().to_string();
    let cases: Vec<(&str, &str, Change, Vec<String>)> = vec![
        (
            "two-firsts",
            "results.csv",
            Box::new(move |l| {
                // The runner after it gets its place (and a time).
                let p = place(l, placed);
                set(l, placed + 1, 2, &p);
                set(l, placed + 1, 3, "30.000000");
            }),
            vec!["results.csv:2:".into(), "field `place`".into(), "once each".into()],
        ),
        (
            "time-1e300",
            "results.csv",
            Box::new(move |l| set(l, placed, 3, "1e300")),
            vec![
                format!("results.csv:{placed}:"),
                "field `finish_time_s`".into(),
                "simulation.time_limit".into(),
            ],
        ),
        (
            "section-checks",
            "sections.csv",
            Box::new(|l| set(l, 2, 3, "99")),
            vec!["sections.csv:2:".into(), "field `checks`".into(), "99 checks".into()],
        ),
        (
            "event-duplicated",
            "events.csv",
            Box::new(|l| {
                assert!(l.len() > 1, "the crowded start logs events");
                let first = l[1].clone();
                l.insert(1, first);
            }),
            vec!["events.csv:2:".into(), "in results.csv".into()],
        ),
        (
            "event-deleted",
            "events.csv",
            Box::new(|l| drop(l.remove(1))),
            vec!["events.csv".into(), "in results.csv".into()],
        ),
    ];
    for (case, file, change, parts) in cases {
        let bad = dir.join(case);
        broken(&s1, &bad, file, change);
        let err = refused(&[&bad, &s2], &out);
        for p in &parts {
            assert!(err.contains(p.as_str()), "{case}: `{p}` not in {err}");
        }
    }
    // The shards as written merge.
    ok(bin()
        .arg("merge")
        .arg(&s1)
        .arg(&s2)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap());
    std::fs::remove_dir_all(dir).unwrap();
}
