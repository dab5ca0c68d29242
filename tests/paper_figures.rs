//! Calibration: the default 525 m race reproduces the paper's published
//! figures (MODEL.md; paper section 4 and the authors' later data), computed
//! from the files the race writes (`runners.csv`, `race.csv`, `lure.csv`),
//! over six seeds.
//!
//! Per-race checks hold for every seed; figures that the paper reports as a
//! tendency of its races rather than of each runner or race (the time to top
//! speed, the early yaw spike, the pack spreading out) are checked on the
//! field or seed mean, and loosely per runner or seed. Tolerances are stated next to each assertion; they are
//! the acceptance ranges around the paper's values.

use greyhound_sim::figures::RaceFigures;
use greyhound_sim::output::OutputDir;
use greyhound_sim::race_files::{run_with_files, write_scenario};
use greyhound_sim::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, parse_str};
use greyhound_sim::sim::Race;
use std::path::PathBuf;
use std::sync::OnceLock;

const SEEDS: [u64; 6] = [1, 2, 3, 4, 5, 6];

fn race_dir(seed: u64) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("greyhound-sim-figures-{}-{seed}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut scenario = parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME).unwrap();
    scenario.simulation.seed = seed;
    let out = OutputDir::prepare(&dir, false).unwrap();
    write_scenario(&out, &scenario).unwrap();
    run_with_files(Race::new(&scenario), &scenario, &out, 1).expect("the default race runs");
    dir
}

fn figures() -> &'static Vec<(u64, RaceFigures)> {
    static FIGURES: OnceLock<Vec<(u64, RaceFigures)>> = OnceLock::new();
    FIGURES.get_or_init(|| {
        SEEDS
            .iter()
            .map(|&seed| {
                let dir = race_dir(seed);
                let f = RaceFigures::from_dir(&dir).unwrap();
                std::fs::remove_dir_all(&dir).unwrap();
                (seed, f)
            })
            .collect()
    })
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn top_speed_and_acceleration_phase() {
    for (seed, f) in figures() {
        for (i, &v) in f.top_speed.iter().enumerate() {
            // Paper 4.1.2: top speed ~19.4-19.5 m/s; each runner within 18.5-20.5 m/s.
            assert!(
                (18.5..=20.5).contains(&v),
                "seed {seed} box {}: top speed {v:.2} m/s",
                i + 1
            );
            // Loosely per runner (one boxed in early tops out late): 2.5-6.5 s.
            let t = f.time_to_95[i];
            assert!(
                (2.5..=6.5).contains(&t),
                "seed {seed} box {}: 95 % of top speed at {t:.2} s",
                i + 1
            );
            // Paper: >= 3.9 m/s^2 average over the first 5 s, for the field's
            // median runner (below). Per runner loosely >= 3.0 m/s^2: one
            // checked or bumped at the start gets going late.
            let a = f.accel_5s[i];
            assert!(
                a >= 3.0,
                "seed {seed} box {}: speed at 5 s over 5 s = {a:.2} m/s^2",
                i + 1
            );
        }
        // Per seed loosely >= 3.80: a field of slower dogs cannot average
        // more than its top speeds over 5 s (seed 6: median 3.847 since the
        // push's pitch limit, 3.855 before; its runners top out near
        // 19.2 m/s). The paper's >= 3.9 is the 200-race `validate` row.
        let median = greyhound_sim::figures::median(&f.accel_5s);
        assert!(
            median >= 3.80,
            "seed {seed}: field median speed at 5 s over 5 s = {median:.2} m/s^2"
        );
        let field = mean(f.top_speed.iter().copied());
        assert!(
            (19.0..=20.0).contains(&field),
            "seed {seed}: field mean top speed {field:.2} m/s"
        );
        // Paper: about 5 s to top speed; the field's mean time to 95 % of
        // top speed within 2.5-5.5 s (from 2.5 s: the real first split, 5.23 s
        // to 75 m, puts 95 % of top speed before 3 s; src/validation/rows.rs).
        let t95 = mean(f.time_to_95.iter().copied());
        assert!(
            (2.5..=5.5).contains(&t95),
            "seed {seed}: mean time to 95 % of top speed {t95:.2} s"
        );
    }
}

#[test]
fn speed_is_lost_slowly_after_top_speed() {
    for (seed, f) in figures() {
        // Paper 4.1.2: ~0.13 m/s^2; accepted 0.07-0.20 m/s^2 for the field mean of the linear fits.
        // A runner that fell soon after its top speed has no slope (NaN).
        let d = mean(f.decel.iter().copied().filter(|x| x.is_finite()));
        assert!((0.07..=0.20).contains(&d), "seed {seed}: loss of speed {d:.3} m/s^2");
        // No runner collapses after its top speed (one checked or bumped
        // may gain a little again, so only the fall is bounded).
        for (i, &x) in f.decel.iter().enumerate() {
            assert!(
                x.is_nan() || x <= 0.3,
                "seed {seed} box {}: loss of speed {x:.3} m/s^2",
                i + 1
            );
        }
    }
}

#[test]
fn yaw_rate_through_the_bends_and_the_early_spike() {
    for (seed, f) in figures() {
        for (k, &y) in f.bend_yaw.iter().enumerate() {
            // Paper 4.1.3: ~0.37 rad/s through both bends; accepted 0.32-0.42
            // rad/s for the mean over seeds (below), 0.30-0.44 for one seed
            // (one race's field: a slow second bend after a rough first one
            // reads ~0.32).
            assert!(
                (0.30..=0.44).contains(&y),
                "seed {seed} bend {}: mean |yaw| {y:.3} rad/s",
                k + 1
            );
        }
        // Loosely per seed: a spike of 0.2-0.7 rad/s between 1 and 4 s (the
        // field's median runner; in a race whose runners mostly keep the
        // line they left the boxes on until the bend, it is small).
        assert!(
            (0.2..=0.7).contains(&f.early_spike),
            "seed {seed}: early spike {:.3} rad/s",
            f.early_spike
        );
        assert!((1.0..=4.0).contains(&f.early_spike_time));
    }
    // Paper: ~0.4 rad/s at 2.84 s (1.49 s in the real race); accepted
    // 0.3-0.6 rad/s at 1.5-3.4 s, over the run from the boxes, mean over seeds.
    let spike = mean(figures().iter().map(|(_, f)| f.early_spike));
    assert!((0.3..=0.6).contains(&spike), "mean early spike {spike:.3} rad/s");
    let when = mean(figures().iter().map(|(_, f)| f.early_spike_time));
    assert!((1.5..=3.4).contains(&when), "mean early spike time {when:.2} s");
    for k in 0..2 {
        let y = mean(figures().iter().map(|(_, f)| f.bend_yaw[k]));
        assert!(
            (0.32..=0.42).contains(&y),
            "bend {}: mean |yaw| {y:.3} rad/s over seeds",
            k + 1
        );
    }
}

#[test]
fn the_pack_spreads_out() {
    // Paper 4.3.1: mean distance from the pack centroid small early, growing
    // through the race. Mean over seeds: at 3 s smaller than at the winner's finish.
    let early = mean(figures().iter().map(|(_, f)| f.centroid_3s));
    let late = mean(figures().iter().map(|(_, f)| f.centroid_at_win));
    assert!(
        early < late,
        "centroid distance {early:.2} m at 3 s vs {late:.2} m at the finish"
    );
    // Per seed, the early pack is tight: under 3 m (the real races' ~2 m).
    for (seed, f) in figures() {
        assert!(f.centroid_3s < 3.0, "seed {seed}: {:.2} m at 3 s", f.centroid_3s);
    }
}

#[test]
fn the_lure_stays_ahead_and_is_driven_by_the_separation() {
    for (seed, f) in figures() {
        // Paper 4.3.6: mean distance from the lure always exceeds the lure's separation.
        assert!(
            f.lure_margin_min > 0.0,
            "seed {seed}: margin {:.3} m",
            f.lure_margin_min
        );
        // Paper 4.3.3: lure speed and separation inversely related.
        assert!(
            f.lure_speed_separation_r < 0.0,
            "seed {seed}: r = {:.3}",
            f.lure_speed_separation_r
        );
    }
}

#[test]
fn all_finish_avoidance_works_and_no_nan() {
    for (seed, f) in figures() {
        assert_eq!(f.finished + f.fallen, f.runners, "seed {seed}: all 8 finish or fall");
        assert_eq!(f.runners, 8);
        // No two runners closer than a quarter of their radii for more than 0.1 % of pair-ticks.
        assert!(
            f.close_pair_fraction <= 0.001,
            "seed {seed}: {:.5}",
            f.close_pair_fraction
        );
        assert_eq!(f.non_finite, 0, "seed {seed}: non-finite numbers in runners.csv");
    }
}

#[test]
fn the_validation_table_passes_on_the_same_races() {
    // `greyhound-sim validate` uses the same function: the two cannot disagree.
    // The seed paper's twelve rows; the real-race rows after them are
    // tests/real_race_bands.rs's. The acceleration row's accepted range
    // starts at the paper's 3.9 m/s^2 (issue #15), met by the stride thrust
    // that stays high until near top speed.
    let figures: Vec<RaceFigures> = figures().iter().map(|(_, f)| f.clone()).collect();
    let rows = greyhound_sim::validation::validate(&figures);
    assert_eq!(rows.len(), 27);
    for r in &rows[..12] {
        assert!(r.source.starts_with("seed paper"), "{}: {}", r.figure, r.source);
        assert!(r.pass, "{}: mean {:.3} outside {:?}", r.figure, r.mean, r.tolerance);
        assert!(r.p5 <= r.mean && r.mean <= r.p95 + 1e-12);
        assert!(r.interval.0 <= r.mean && r.mean <= r.interval.1);
    }
}
