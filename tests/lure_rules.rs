//! A lure rule table that cannot drive the lure: one whose only speed is
//! 0 m/s is refused at load (exit 2, `lure.rules`), and a lure that goes
//! non-finite anyway (a table built in code, past the loader) stops the
//! race with `complete: false` and the fault named, as a runner's NaN
//! does, instead of a "successful" race of NaN rows.

use greyhound_sim::output::OutputDir;
use greyhound_sim::race_files::{run_with_files, write_scenario};
use greyhound_sim::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, LureGap, LureRule, parse_str};
use greyhound_sim::sim::Race;

mod common;
use common::{DEFAULT, bin, scratch};

/// The default scenario with its rule table replaced by `rules` (TOML).
fn with_rules(rules: &str) -> String {
    let start = DEFAULT.find("rules = [").unwrap();
    let end = start + DEFAULT[start..].find("]\n").unwrap() + 2;
    format!("{}rules = {rules}\n{}", &DEFAULT[..start], &DEFAULT[end..])
}

#[test]
fn a_table_without_a_positive_speed_is_refused_at_load() {
    let dir = scratch("zero");
    for (case, rules) in [
        ("only-zero", r#"[{ when = "ahead", gap_over = 0.0, speed = 0.0 }]"#),
        (
            "zero-both-sides",
            r#"[{ when = "ahead", gap_over = 1.0, speed = 0.0 }, { when = "behind", gap_over = 1.0, speed = 0.0 }]"#,
        ),
        // The only positive row is unreachable (the row before it matches first).
        (
            "positive-unreachable",
            r#"[{ when = "ahead", gap_over = 0.2, speed = 0.0 }, { when = "ahead", gap_over = 0.5, speed = 9.0 }]"#,
        ),
    ] {
        let file = dir.join(format!("{case}.toml"));
        std::fs::write(&file, with_rules(rules)).unwrap();
        let out = bin().args(["scenario", "--check"]).arg(&file).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{case}: {stderr}");
        assert!(
            stderr.contains("field `lure.rules`") && stderr.contains("speed > 0 m/s"),
            "{case}: {stderr}"
        );
        let out = bin()
            .args(["race", "--no-plots", "--scenario"])
            .arg(&file)
            .arg("--out")
            .arg(dir.join(case))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{case}: race runs it");
        assert!(!dir.join(case).exists(), "{case}: files written");
    }
    // One positive row is enough.
    let file = dir.join("one.toml");
    std::fs::write(
        &file,
        with_rules(r#"[{ when = "ahead", gap_over = 0.0, speed = 17.0 }]"#),
    )
    .unwrap();
    let out = bin().args(["scenario", "--check"]).arg(&file).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_non_finite_lure_stops_the_race_incomplete() {
    let mut s = parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME).unwrap();
    // Past the loader: 0 / 0 m/s once the lure reaches its target separation.
    s.lure.rules = vec![LureRule {
        when: LureGap::Ahead,
        gap_over: 0.0,
        speed: 0.0,
    }];
    let dir = scratch("nan");
    let out = OutputDir::prepare(&dir, true).unwrap();
    write_scenario(&out, &s).unwrap();
    let err = run_with_files(Race::new(&s), &s, &out, 1).unwrap_err().to_string();
    assert!(err.contains("the lure: non-finite lure speed NaN"), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["complete"], false);
    assert!(summary["error"].as_str().unwrap().contains("the lure"), "{summary}");
    // The tick it went NaN is not recorded: no NaN in any file.
    let ticks = summary["ticks"].as_u64().unwrap();
    assert!((100..400).contains(&ticks), "stopped at tick {ticks}");
    for file in ["lure.csv", "race.csv", "runners.csv"] {
        let text = std::fs::read_to_string(dir.join(file)).unwrap();
        assert!(!text.contains("NaN") && !text.contains("inf"), "{file} holds a NaN");
    }
    let lure = std::fs::read_to_string(dir.join("lure.csv")).unwrap();
    // The header and ticks 0 to the one before the fault.
    assert_eq!(
        lure.lines().count() as u64,
        ticks + 1,
        "ticks 0..{ticks}, the faulty one left out"
    );
    std::fs::remove_dir_all(dir).unwrap();
}
