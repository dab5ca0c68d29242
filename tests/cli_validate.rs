//! `greyhound-sim validate`: on the default scenario every row is
//! reported, with its source and interval, and the exit code, `all_pass`
//! and the rows named on stderr agree (whether each row passes is the
//! calibration tests' business: tests/paper_figures.rs and
//! tests/real_race_bands.rs); a field of 25 m/s runners fails (exit 1, the
//! top-speed row named); bad input is exit 2.

mod common;
use common::{DEFAULT, bin, scratch};

/// The seed paper's rows, then the real-race rows of REAL-RACES.md.
const ROWS: usize = 12 + 15;

#[test]
fn validate_reports_every_row_and_fails_a_25_mps_field() {
    let dir = scratch("validate");
    let o = bin()
        .args(["validate", "--races", "5", "--out"])
        .arg(dir.join("ok"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("ok/validation.json")).unwrap()).unwrap();
    assert_eq!(
        (json["races"].as_u64(), json["first_seed"].as_u64()),
        (Some(5), Some(525))
    );
    let rows = json["rows"].as_array().unwrap();
    assert_eq!(rows.len(), ROWS);
    let md = std::fs::read_to_string(dir.join("ok/validation.md")).unwrap();
    assert!(
        md.contains("| figure | published | source | estimate | 95 % interval |"),
        "{md}"
    );
    let mut failed = Vec::new();
    let mut all_pass = true;
    for r in rows {
        let figure = r["figure"].as_str().unwrap();
        let (mean, lo, hi) = (r["mean"].as_f64(), r["interval"][0].as_f64(), r["interval"][1].as_f64());
        let (tlo, thi) = (r["tolerance"][0].as_f64().unwrap(), r["tolerance"][1].as_f64());
        // NaN and infinity are written as null: an undefined estimate fails,
        // an open tolerance (null above) accepts anything above its lower end.
        let inside = mean.is_some_and(|m| m >= tlo && thi.is_none_or(|t| m <= t));
        assert_eq!(r["pass"].as_bool(), Some(inside), "{figure}: {r}");
        if let (Some(m), Some(lo), Some(hi)) = (mean, lo, hi) {
            // The interval holds its estimate (to rounding, 1e-12).
            assert!(lo <= m + 1e-12 && m <= hi + 1e-12, "{figure}: {m} outside {lo}..{hi}");
        }
        assert!(!r["source"].as_str().unwrap().is_empty(), "{figure} names its source");
        // Outside its range, a row whose interval still reaches into it is
        // inconclusive (too few races to tell), not failed.
        let reaches = matches!((lo, hi), (Some(lo), Some(hi)) if hi >= tlo && thi.is_none_or(|t| lo <= t));
        let inconclusive = !inside && mean.is_some() && reaches;
        assert_eq!(r["inconclusive"].as_bool(), Some(inconclusive), "{figure}: {r}");
        let line = md.lines().find(|l| l.starts_with(&format!("| {figure} ("))).unwrap();
        let verdict = match (inside, inconclusive) {
            (true, _) => "| pass |",
            (false, true) => "| inconclusive |",
            (false, false) => "| FAIL |",
        };
        assert!(line.ends_with(verdict), "{line}");
        if !inside && !inconclusive {
            failed.push(figure);
        }
        if !inside {
            all_pass = false;
        }
    }
    assert_eq!(json["all_pass"].as_bool(), Some(all_pass));
    assert_eq!(json["none_failed"].as_bool(), Some(failed.is_empty()));
    if failed.is_empty() {
        assert_eq!(o.status.code(), Some(0), "{stderr}");
    } else {
        assert_eq!(o.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains(&format!("validation failed: {}", failed.join("; "))),
            "{stderr}"
        );
    }
    // No scratch race folders are left behind: the two outputs and the
    // folder's manifest.
    let mut names: Vec<String> = std::fs::read_dir(dir.join("ok"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 3, "{names:?}");
    assert_eq!(names[0], ".greyhound-sim-manifest.csv", "{names:?}");

    let line = DEFAULT.lines().find(|l| l.starts_with("top_speed = ")).unwrap();
    let fast = DEFAULT.replacen(line, "top_speed = { mean = 25.0, sd = 0.0, min = 25.0, max = 25.0 }", 1);
    let file = dir.join("fast.toml");
    std::fs::write(&file, fast).unwrap();
    let o = bin()
        .args(["validate", "--races", "3", "--scenario"])
        .arg(&file)
        .arg("--out")
        .arg(dir.join("fast"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("top speed (field mean)"), "{stderr}");
    let md = std::fs::read_to_string(dir.join("fast/validation.md")).unwrap();
    assert!(md.contains("| FAIL |"));
    // Bad input is exit 2.
    let o = bin().args(["validate", "--races", "0"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(dir).unwrap();
}
