//! The contact fields of a batch's `summary.json` (events by section,
//! runners interfered with, bump severity) checked against the batch's own
//! rows, counted here independently of the library's code.

use super::table::{Row, table};

/// The contact fields of `summary.json` against the batch's own rows,
/// counted here independently: every field present and a real number
/// where the rows give one.
pub fn check_contact_summary(summary: &serde_json::Value, results: &str, sections: &str, events: &str) {
    let (results, sections, events) = (table(results), table(sections), table(events));
    let n = |r: &Row, c: &str| r[c].parse::<u64>().unwrap();
    let value = |v: &serde_json::Value| v["value"].as_f64().unwrap();
    // Interfered with: a bump, check or crowd, a meeting with the fence
    // (issue #33: it counts as interference), or a fall.
    let hit = |r: &Row| n(r, "bumps") + n(r, "checks") + n(r, "crowds") + n(r, "fences") > 0 || r["fell"] == "true";
    let interfered = &summary["interfered"];
    let share = results.iter().filter(|r| hit(r)).count() as f64 / results.len() as f64;
    assert!(share > 0.0, "the crowded start interferes");
    assert_eq!(value(&interfered["share"]), share);
    let b3: Vec<_> = results.iter().filter(|r| r["box"] == "3").collect();
    let b3_share = b3.iter().filter(|r| hit(r)).count() as f64 / b3.len() as f64;
    assert_eq!(interfered["by_box"][2]["box"], 3);
    assert_eq!(value(&interfered["by_box"][2]["share"]), b3_share);
    let styles = interfered["by_style"].as_array().unwrap();
    let names: Vec<&str> = styles.iter().map(|s| s["style"].as_str().unwrap()).collect();
    assert_eq!(names, ["railer", "middle", "wide"]);
    for s in styles {
        let of_style = results.iter().filter(|r| r["style"] == s["style"].as_str().unwrap());
        assert_eq!(s["runners"].as_u64().unwrap(), of_style.count() as u64);
    }
    let runners: u64 = styles.iter().map(|s| s["runners"].as_u64().unwrap()).sum();
    assert_eq!(runners, results.len() as u64);
    // Per section, every kind per race: the sections.csv column's mean.
    for (i, s) in summary["sections"].as_array().unwrap().iter().enumerate() {
        let name = s["section"].as_str().unwrap();
        let rows: Vec<_> = sections.iter().filter(|r| r["section"] == name).collect();
        assert_eq!(rows.len(), 10, "{name} (section {i})");
        for kind in ["bumps", "checks", "crowds", "falls"] {
            let mean = rows.iter().map(|r| n(r, kind) as f64).sum::<f64>() / 10.0;
            let e = &s[format!("{kind}_per_race")];
            assert_eq!(value(e), mean, "{name} {kind}");
            assert!(e["lo"].as_f64().unwrap() <= mean && mean < e["hi"].as_f64().unwrap());
        }
    }
    // Bump severities: the quartiles of the bump rows of events.csv,
    // within the histogram's 0.05 %, inside their intervals.
    let mut sev: Vec<f64> = events
        .iter()
        .filter(|e| e["kind"] == "bump")
        .map(|e| e["severity"].parse().unwrap())
        .collect();
    sev.sort_by(f64::total_cmp);
    let bumps: u64 = results.iter().map(|r| n(r, "bumps")).sum();
    assert!(!sev.is_empty());
    assert_eq!(2 * sev.len() as u64, bumps, "a bump row per pair");
    let severity = &summary["bump_severity_mps"];
    assert_eq!(severity["bumps"].as_u64().unwrap(), sev.len() as u64);
    for (q, p) in [("q1", 0.25), ("median", 0.5), ("q3", 0.75)] {
        let k = ((p * sev.len() as f64).ceil() as usize).max(1);
        let got = value(&severity[q]);
        assert!(
            (got - sev[k - 1]).abs() <= 5e-4 * sev[k - 1] + 1e-6,
            "{q}: {got} vs {}",
            sev[k - 1]
        );
        // An end is null only where too few bumps bound it: 13 bound a
        // quartile (0.75^13 < 2.5 %).
        for end in ["lo", "hi"] {
            assert!(
                !severity[q][end].is_null() || sev.len() < 13,
                "{q} {end}: {} bumps",
                sev.len()
            );
        }
        if let (Some(lo), Some(hi)) = (severity[q]["lo"].as_f64(), severity[q]["hi"].as_f64()) {
            assert!(lo <= got && got <= hi, "{q}: {lo} {got} {hi}");
        }
    }
}
