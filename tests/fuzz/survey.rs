//! The survey-file fuzzer (`[track.survey]`, issue #24 point 5): seeded
//! random closed rails — eggs and lobed loops of 20 to 2,000 points, 20 m
//! to 100 km across (past 10 km refused by size), some with centimetres of noise, some clockwise — with
//! a random `smoothing` (a few outside its range), each through
//! `scenario --check` and the first few accepted through `track --out`.
//! Each must fit (exit 0) or be refused (exit 2) with a message naming the
//! file at fault; never a panic (101), never a hang.

use super::common::{DEFAULT, bin, run_bounded, scratch};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use std::f64::consts::TAU;
use std::fmt::Write;

/// A random rail, m: `(points, what it is)` for the failure message.
fn random_rail(rng: &mut ChaCha8Rng) -> (Vec<(f64, f64)>, String) {
    let n = [20, 50, 200, 600, 2000][rng.random_range(0..5)];
    let size = [20.0, 100.0, 300.0, 1000.0, 3000.0, 1e5][rng.random_range(0..6)];
    let aspect = rng.random_range(0.3..1.0);
    let t0 = rng.random_range(0.0..TAU);
    let noise = [0.0, 0.0, 0.02, 0.5][rng.random_range(0..4)];
    let egg = rng.random_bool(0.5);
    // An egg: one end blunter than the other; else up to four lobes.
    let lobes: Vec<(f64, f64, f64)> = (2..=4)
        .map(|k| {
            (
                k as f64,
                rng.random_range(0.0..0.3 / k as f64),
                rng.random_range(0.0..TAU),
            )
        })
        .collect();
    let squash = rng.random_range(0.0..0.4);
    let mut points: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            let t = t0 + TAU * i as f64 / n as f64;
            let (r, y) = if egg {
                (1.0, t.sin() * (1.0 + squash * t.cos()))
            } else {
                let r = 1.0 + lobes.iter().map(|(k, a, p)| a * (k * t + p).cos()).sum::<f64>();
                (r, r * t.sin())
            };
            let jitter = |rng: &mut ChaCha8Rng| noise * rng.random_range(-1.0..1.0);
            (
                0.5 * size * r * t.cos() + jitter(rng),
                0.5 * size * aspect * y + jitter(rng),
            )
        })
        .collect();
    let clockwise = rng.random_bool(0.1);
    if clockwise {
        points.reverse();
    }
    let kind = if egg { "egg" } else { "lobed" };
    let what = format!("{kind}, {n} points, {size} m, noise {noise} m, clockwise {clockwise}");
    (points, what)
}

#[test]
fn random_survey_rails_fit_or_are_refused_naming_the_file() {
    let dir = scratch("survey");
    let mut rng = ChaCha8Rng::seed_from_u64(245);
    let (mut fitted, mut refused, mut built) = (0, 0, 0);
    let cases = 60;
    for case in 0..cases {
        let (points, what) = random_rail(&mut rng);
        let smoothing = if rng.random_bool(0.1) {
            [0.1, 25.0][rng.random_range(0..2)]
        } else {
            rng.random_range(0.5..=20.0)
        };
        let rail = dir.join(format!("rail-{case}.csv"));
        let mut text = String::from("x,y\n");
        for (x, y) in &points {
            writeln!(text, "{x},{y}").unwrap();
        }
        std::fs::write(&rail, text).unwrap();
        let scenario = dir.join(format!("case-{case}.toml"));
        let survey = format!("[track.survey]\nrail = \"rail-{case}.csv\"\nsmoothing = {smoothing:?}\n");
        std::fs::write(&scenario, format!("{DEFAULT}\n{survey}")).unwrap();
        let case_line = format!("case {case} ({what}, smoothing {smoothing})");
        let out = run_bounded(bin().args(["scenario", "--check"]).arg(&scenario), 30.0);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{case_line}: {stderr}");
        match out.status.code() {
            Some(0) => fitted += 1,
            Some(2) => {
                refused += 1;
                // The rail file at fault, or the scenario's field.
                let names_file = stderr.contains(&format!("rail-{case}.csv"))
                    || (stderr.contains(&format!("case-{case}.toml")) && stderr.contains("field `"));
                assert!(names_file, "{case_line}: no file named: {stderr}");
                continue;
            }
            other => panic!("{case_line}: exit {other:?}: {stderr}"),
        }
        // Accepted: the track is built and written (a handful, for time).
        if built == 4 {
            continue;
        }
        built += 1;
        let track = dir.join(format!("track-{case}"));
        let out = run_bounded(
            bin()
                .arg("track")
                .arg("--scenario")
                .arg(&scenario)
                .arg("--out")
                .arg(&track),
            60.0,
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{case_line}: track: {stderr}");
        std::fs::remove_dir_all(&track).unwrap();
    }
    // The shapes reach both ends.
    eprintln!("{fitted} of {cases} random rails fitted, {refused} refused, {built} built");
    assert!(fitted >= 5 && refused >= 10, "{fitted} fitted, {refused} refused");
    std::fs::remove_dir_all(dir).unwrap();
}
