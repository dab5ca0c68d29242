//! `--set FIELD=VALUE` on the commands that load a scenario (issue #26,
//! point 1): an overridden field runs exactly as the same value written in
//! the file (a batch's files byte for byte, a comparison's table), the
//! scenario as run shows it, and a bad override exits 2 naming the flag,
//! the field, the value and the allowed range, with nothing written.

use std::path::{Path, PathBuf};

mod common;
use common::{DEFAULT, bin, ok, scratch};

/// A 100 m race (quick in a debug build), with `from` replaced by `to`.
fn scenario(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let file = dir.join(name);
    let text = DEFAULT.replacen("distance = 525.0 ", "distance = 100.0 ", 1);
    assert!(text.contains(from), "{from}");
    std::fs::write(&file, text.replacen(from, to, 1)).unwrap();
    file
}

#[test]
fn a_batch_with_an_override_is_the_batch_of_the_edited_file() {
    let dir = scratch("set-batch");
    let base = scenario(&dir, "base.toml", "", "");
    let edited = scenario(
        &dir,
        "edited.toml",
        "target_separation = 8.0 ",
        "target_separation = 12.5 ",
    );
    let batch = |sc: &Path, out: &str, set: &[&str]| {
        let mut cmd = bin();
        cmd.args(["batch", "--races", "4", "--threads", "2", "--scenario"])
            .arg(sc);
        for s in set {
            cmd.args(["--set", s]);
        }
        ok(cmd.arg("--out").arg(dir.join(out)).output().unwrap());
    };
    batch(&base, "set", &["lure.target_separation=12.5"]);
    batch(&edited, "file", &[]);
    for f in ["results.csv", "sections.csv", "events.csv"] {
        let (a, b) = (dir.join("set").join(f), dir.join("file").join(f));
        assert_eq!(std::fs::read(a).unwrap(), std::fs::read(b).unwrap(), "{f}");
    }
    // The scenario as run shows the value.
    let ran = std::fs::read_to_string(dir.join("set/scenario.toml")).unwrap();
    assert!(ran.contains("target_separation = 12.5"), "{ran}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn race_shows_its_overrides_and_compare_sets_each_side() {
    let dir = scratch("set-race");
    let base = scenario(&dir, "base.toml", "", "");
    ok(bin()
        .args(["race", "--no-plots", "--scenario"])
        .arg(&base)
        .args([
            "--set",
            "boxes.rail_clearance=1.2",
            "--set",
            "lure.rules[3].speed=16.5",
            "--set",
            "runners.overrides=[{ box = 1, name = \"Fast Freddie\" }]",
            "--out",
        ])
        .arg(dir.join("race"))
        .output()
        .unwrap());
    let ran = std::fs::read_to_string(dir.join("race/scenario.toml")).unwrap();
    assert!(ran.contains("rail_clearance = 1.2"), "{ran}");
    assert!(ran.contains("speed = 16.5"), "{ran}");
    assert!(ran.contains("Fast Freddie"), "{ran}");
    // compare A A with B's value set equals compare A B.
    let edited = scenario(&dir, "b.toml", "rail_clearance = 0.75 ", "rail_clearance = 1.2 ");
    let compare = |b: &Path, out: &str, set: &[&str]| {
        let mut cmd = bin();
        cmd.args(["compare"]).arg(&base).arg(b).args(["--races", "4"]);
        for s in set {
            cmd.args(["--set-b", s]);
        }
        ok(cmd.arg("--out").arg(dir.join(out)).output().unwrap());
        std::fs::read_to_string(dir.join(out).join("compare.md")).unwrap()
    };
    let by_flag = compare(&base, "by-flag", &["boxes.rail_clearance=1.2"]);
    let by_file = compare(&edited, "by-file", &[]);
    let rows = |t: &str| {
        t.lines()
            .filter(|l| l.starts_with("| "))
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    assert_eq!(rows(&by_flag), rows(&by_file));
    assert!(rows(&by_flag).len() > 5);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_bad_override_exits_2_naming_it_and_writes_nothing() {
    let dir = scratch("set-bad");
    let cases: [(&[&str], &[&str]); 5] = [
        (
            &["race", "--set", "lure.target_separation=500"],
            &[
                "--set lure.target_separation=500",
                "lure.target_separation",
                "(0, 100] m",
            ],
        ),
        (
            &["batch", "--races", "2", "--set", "model.grip=slippery"],
            &["--set model.grip=slippery", "model.grip"],
        ),
        (
            &["validate", "--set", "track.nonsense=1"],
            &["--set track.nonsense=1", "is not a scenario field", "scenario --fields"],
        ),
        (
            &["track", "--set", "lure.rules[40].speed=3"],
            &["--set lure.rules[40].speed", "11 elements"],
        ),
        (
            &["race", "--set", "runners.styles.railer=0.7"],
            &["--set runners.styles.railer=0.7", "runners.styles"],
        ),
    ];
    for (i, (args, parts)) in cases.iter().enumerate() {
        let out = dir.join(format!("out{i}"));
        let o = bin().args(*args).arg("--out").arg(&out).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        for p in *parts {
            assert!(err.contains(p), "{args:?}: `{p}` not in {err}");
        }
        assert!(!out.exists(), "{args:?}: wrote {}", out.display());
    }
    let o = bin()
        .args(["inspect", "--tick", "3", "--set", "noequals"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("has no `=`"));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_readme_lists_every_field_as_scenario_fields_prints_it() {
    let o = ok(bin().args(["scenario", "--fields"]).output().unwrap());
    let table = String::from_utf8(o.stdout).unwrap();
    assert!(table.lines().count() > 100, "{table}");
    let readme = std::fs::read_to_string(common::root().join("README.md")).unwrap();
    assert!(
        readme.contains(&table),
        "README.md's field list is not `greyhound-sim scenario --fields`: paste its output there"
    );
}

/// Issue #34, class 8: a seed past 2^63 (TOML's integers end at i64::MAX)
/// is never silently changed or dropped: given by `--set` or `--vary` it
/// is refused, naming `--seed`; in a file, the file runs exactly, but an
/// override on it is refused rather than ignored.
#[test]
fn a_seed_past_2_63_is_refused_by_set_and_never_drops_the_overrides() {
    let dir = scratch("big-seed");
    let big = "9223372036854775809";
    let file = scenario(&dir, "big.toml", "seed = 525", &format!("seed = {big}"));
    let o = bin()
        .args([
            "batch",
            "--races",
            "1",
            "--set",
            &format!("simulation.seed={big}"),
            "--out",
        ])
        .arg(dir.join("set"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(big) && stderr.contains("--seed"), "{stderr}");
    assert!(!dir.join("set").exists(), "written on a refusal");
    // In the file: runs with that exact seed.
    ok(bin()
        .args(["batch", "--races", "1", "--scenario"])
        .arg(&file)
        .arg("--out")
        .arg(dir.join("file"))
        .output()
        .unwrap());
    let summary = std::fs::read_to_string(dir.join("file/summary.json")).unwrap();
    assert!(summary.contains(&format!("\"first_seed\": {big}")), "{summary}");
    // With an override: refused, not run without it.
    let o = bin()
        .args([
            "batch",
            "--races",
            "1",
            "--set",
            "lure.target_separation=12",
            "--scenario",
        ])
        .arg(&file)
        .arg("--out")
        .arg(dir.join("both"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("cannot be applied") && stderr.contains("--seed"),
        "{stderr}"
    );
    assert!(!dir.join("both").exists(), "written on a refusal");
    std::fs::remove_dir_all(dir).unwrap();
}

/// Issue #39 point 9: a misspelt field, on the command line or in a file,
/// gets the field it meant.
#[test]
fn a_misspelt_field_gets_the_field_it_meant() {
    let dir = scratch("set-typo");
    let typo = scenario(&dir, "typo.toml", "easement_length = ", "easment_length = ");
    for (args, file) in [
        (vec!["race", "--set", "track.easment_length=30"], None),
        (
            vec!["sweep", "--vary", "boxes.rail_clearence=0.5,0.75", "--races", "2"],
            None,
        ),
        (vec!["race", "--scenario"], Some(&typo)),
    ] {
        let mut cmd = bin();
        cmd.args(&args);
        if let Some(f) = file {
            cmd.arg(f);
        }
        let o = cmd.arg("--out").arg(dir.join("out")).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        let meant = if args.iter().any(|a| a.contains("clearence")) {
            "did you mean `boxes.rail_clearance`?"
        } else {
            "did you mean `track.easement_length`?"
        };
        assert!(err.contains(meant), "{args:?}: {err}");
        assert!(!dir.join("out").exists(), "nothing written");
    }
    std::fs::remove_dir_all(dir).unwrap();
}
