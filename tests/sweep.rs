//! `greyhound-sim sweep` (issue #26, point 2): a point's folder is the
//! batch of `batch --set` with its values byte for byte, a two-value sweep
//! is `compare`'s A and B - A, a killed sweep re-run with the same
//! arguments reuses its complete points and finishes with the table of an
//! uninterrupted one, bad input exits 2 naming the flag and the value with
//! nothing written, and `sweep.html` shows its curves in Chromium.

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

mod common;
use common::{DEFAULT, bin, ok, scratch};

/// A 100 m race (quick in a debug build).
fn short_race(dir: &Path) -> PathBuf {
    let file = dir.join("short.toml");
    std::fs::write(&file, DEFAULT.replacen("distance = 525.0 ", "distance = 100.0 ", 1)).unwrap();
    file
}

fn sweep(scenario: &Path, out: &Path, args: &[&str]) -> std::process::Output {
    bin()
        .args(["sweep", "--threads", "2", "--scenario"])
        .arg(scenario)
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_point_is_the_batch_of_its_values_and_two_points_are_the_comparison() {
    let dir = scratch("equal");
    let sc = short_race(&dir);
    let out = dir.join("sweep");
    ok(sweep(
        &sc,
        &out,
        &[
            "--vary",
            "lure.target_separation=8,12.5",
            "--races",
            "12",
            "--seed",
            "40",
        ],
    ));
    let batch = dir.join("batch");
    ok(bin()
        .args([
            "batch",
            "--races",
            "12",
            "--seed",
            "40",
            "--set",
            "lure.target_separation=12.5",
            "--scenario",
        ])
        .arg(&sc)
        .arg("--out")
        .arg(&batch)
        .output()
        .unwrap());
    let point = out.join("points/001_lure.target_separation=12.5");
    for f in ["results.csv", "sections.csv", "events.csv", "scenario.toml"] {
        let (a, b) = (
            std::fs::read(point.join(f)).unwrap(),
            std::fs::read(batch.join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs from batch --set");
    }
    let cmp = dir.join("compare");
    ok(bin()
        .args([
            "compare",
            "--races",
            "12",
            "--seed",
            "40",
            "--set-b",
            "lure.target_separation=12.5",
            "--threads",
            "2",
        ])
        .arg(&sc)
        .arg(&sc)
        .arg("--out")
        .arg(&cmp)
        .output()
        .unwrap());
    let (c, s) = (json(&cmp.join("compare.json")), json(&out.join("sweep.json")));
    // #39 point 4: each point's derived geometry beside point 0's; a lure
    // change moves none of it.
    let geometry = s["points"][1]["geometry"].as_array().unwrap();
    assert_eq!(geometry.len(), 7);
    assert!(geometry.iter().all(|g| g["changed"] == false), "{geometry:?}");
    let sweep_md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    assert!(
        sweep_md.contains("## Derived geometry") && sweep_md.contains("| 1 | none |"),
        "{sweep_md}"
    );
    let rows = c["rows"].as_array().unwrap();
    assert!(rows.len() >= 20, "{}", rows.len());
    // #39: a `--set-b` comparison of one scenario names what B was given.
    assert_eq!(c["set_b"], serde_json::json!(["lure.target_separation=12.5"]));
    assert_eq!(c["a_label"], c["a"], "A had no overrides");
    assert!(
        c["b_label"]
            .as_str()
            .unwrap()
            .ends_with(", --set-b lure.target_separation=12.5"),
        "{}",
        c["b_label"]
    );
    let md = std::fs::read_to_string(cmp.join("compare.md")).unwrap();
    assert!(md.contains("with `--set-b lure.target_separation=12.5`"), "{md}");
    // #39 point 4: what else the sides' fields moved; a lure change moves
    // no part of the geometry.
    let geometry = c["geometry"].as_array().unwrap();
    assert_eq!(geometry.len(), 7, "{geometry:?}");
    assert!(
        geometry.iter().all(|g| g["changed"] == false && g["difference"] == 0.0),
        "{geometry:?}"
    );
    assert!(
        md.contains("## Derived geometry of each side")
            && md.contains("| lap at the running line (m) | 446.726 | 446.726 | held |"),
        "{md}"
    );
    let metric = |p: usize, name: &str| -> serde_json::Value {
        s["points"][p]["metrics"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["metric"] == name)
            .cloned()
            .unwrap_or_else(|| panic!("{name} not in point {p}"))
    };
    for r in rows {
        let name = r["metric"].as_str().unwrap();
        assert_eq!(metric(0, name)["mean"]["value"], r["a"], "{name}: point 0 is A");
        assert_eq!(metric(1, name)["mean"]["value"], r["b"], "{name}: point 1 is B");
        assert_eq!(metric(1, name)["difference"], r["difference"], "{name}: B - A");
    }
    // The csv has a row per point and metric, the varied value in its column.
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert!(csv.starts_with("point,lure.target_separation,metric,"), "{csv}");
    assert_eq!(csv.lines().count(), 1 + 2 * rows.len());
    assert!(
        std::fs::read_to_string(out.join("sweep.md"))
            .unwrap()
            .contains("not simultaneous")
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_killed_sweep_rerun_reuses_its_complete_points_and_ends_as_an_uninterrupted_one() {
    let dir = scratch("resume");
    let sc = short_race(&dir);
    let args = ["--vary", "boxes.angle=0,3,6", "--races", "48"];
    let out = dir.join("killed");
    let mut child = bin()
        .args(["sweep", "--threads", "2", "--scenario"])
        .arg(&sc)
        .args(args)
        .arg("--out")
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let first = out.join("points/000_boxes.angle=0/point.json");
    let started = Instant::now();
    while !first.exists() {
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "the first point never completed"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!out.join("sweep.csv").exists(), "killed before its summary");
    let kept = std::fs::metadata(out.join("points/000_boxes.angle=0/results.csv"))
        .unwrap()
        .modified()
        .unwrap();
    let again = ok(sweep(&sc, &out, &args));
    let said = String::from_utf8_lossy(&again.stdout);
    assert!(said.contains("reused from an earlier run"), "{said}");
    assert!(!said.contains(" 0 reused"), "the complete point was run again: {said}");
    let now = std::fs::metadata(out.join("points/000_boxes.angle=0/results.csv"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(kept, now, "point 0 was rewritten");
    let whole = dir.join("whole");
    ok(sweep(&sc, &whole, &args));
    for f in ["sweep.csv", "sweep.md"] {
        assert_eq!(
            std::fs::read_to_string(out.join(f)).unwrap(),
            std::fs::read_to_string(whole.join(f)).unwrap(),
            "{f}"
        );
    }
    // The same arguments on an edited scenario reuse nothing.
    std::fs::write(
        &sc,
        std::fs::read_to_string(&sc)
            .unwrap()
            .replacen("grip = 0.8 ", "grip = 0.75 ", 1),
    )
    .unwrap();
    let edited = ok(sweep(&sc, &out, &args));
    let said = String::from_utf8_lossy(&edited.stdout);
    assert!(said.contains("(3 run, 0 reused"), "{said}");
    // Another sweep in the folder needs --force.
    let o = sweep(&sc, &out, &["--vary", "boxes.angle=1,2", "--races", "4"]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_input_exits_2_naming_the_flag_and_the_value_and_writes_nothing() {
    let dir = scratch("bad");
    let sc = short_race(&dir);
    let cases: [(&[&str], &[&str]); 8] = [
        (
            &["--vary", "track.nonsense=1,2"],
            &["--vary track.nonsense=1,2", "not a scenario field"],
        ),
        (
            &["--vary", "track.name=1,2"],
            &["--vary track.name=1,2", "not a number"],
        ),
        (&["--vary", "boxes.angle=0:3:0"], &["--vary boxes.angle=0:3:0", "step"]),
        (
            &["--vary", "boxes.angle=3:0:1"],
            &["--vary boxes.angle=3:0:1", "sign of b - a"],
        ),
        (
            &["--vary", "boxes.angle=0:100:1", "--vary", "model.grip=0.01:1:0.001"],
            &["--vary", "too many", "10000"],
        ),
        (
            &[
                "--vary",
                "track.easement_length=0,10,20",
                "--with",
                "track.straight_length=60,50",
            ],
            &["--with track.straight_length=60,50", "has 2 values"],
        ),
        (
            &["--vary", "track.easement_length=20,200"],
            &["sweep point 1", "track.easement_length=200", "track.easement_length"],
        ),
        (
            &["--vary", "lure.target_separation=5,500"],
            &["sweep point 1", "(0, 100] m"],
        ),
    ];
    for (i, (args, parts)) in cases.iter().enumerate() {
        let out = dir.join(format!("out{i}"));
        let mut all = args.to_vec();
        all.extend(["--races", "2"]);
        let o = sweep(&sc, &out, &all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        for p in *parts {
            assert!(err.contains(p), "{args:?}: `{p}` not in {err}");
        }
        assert!(!out.exists(), "{args:?}: wrote {}", out.display());
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_sweep_page_shows_its_curves_in_headless_chromium() {
    let dir = scratch("html");
    let sc = short_race(&dir);
    let out = dir.join("sweep");
    ok(sweep(
        &sc,
        &out,
        &[
            "--vary",
            "lure.target_separation=6,10",
            "--vary",
            "boxes.angle=0,3",
            "--races",
            "4",
        ],
    ));
    let html = std::fs::read_to_string(out.join("sweep.html")).unwrap();
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "self-contained"
    );
    assert!(html.contains("not simultaneous"));
    let png = image::open(out.join("sweep.png")).unwrap().to_rgb8();
    let dom = common::chromium_dom(&out.join("sweep.html"), &dir.join("profile"));
    assert!(
        dom.contains("data-images-loaded=\"1\""),
        "{}",
        &dom[..dom.len().min(600)]
    );
    assert!(
        dom.contains(&format!("data-curves-width=\"{}\"", png.width())),
        "the curves decoded"
    );
    assert!(dom.contains("data-errors=\"0\""), "no script errors");
    // Two curves per panel (one per box angle): both colours are drawn.
    let count = |c: [u8; 3]| png.pixels().filter(|p| p.0 == c).count();
    assert!(count([31, 119, 180]) > 500 && count([214, 39, 40]) > 500);
    std::fs::remove_dir_all(dir).unwrap();
}
