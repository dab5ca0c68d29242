//! The batch summary's intervals: none (`null`, with the reason) below 10
//! races, where `--races 1` once gave zero-width intervals and 2 races a
//! mean-place interval of [-1.40, 8.40]; from 10 races on, the mean
//! places' clipped to the places possible.

use super::{bin, ok, read, scratch, short_scenario};

#[test]
fn few_races_give_no_interval_and_mean_places_stay_in_range() {
    let dir = scratch("intervals");
    let sc = short_scenario(&dir);
    let summary = |races: &str| -> serde_json::Value {
        let out = dir.join(format!("r{races}"));
        ok(bin()
            .args(["batch", "--races", races, "--scenario"])
            .arg(&sc)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap());
        serde_json::from_str(&read(&out.join("summary.json"))).unwrap()
    };
    for races in ["1", "2", "9"] {
        let s = summary(races);
        assert!(
            s["intervals"].as_str().unwrap().contains("fewer than the 10"),
            "{races}: {}",
            s["intervals"]
        );
        for b in s["boxes"].as_array().unwrap() {
            for k in ["win_share", "mean_place"] {
                assert!(b[k]["value"].is_number(), "{races}: the estimate stays");
                assert!(b[k]["lo"].is_null() && b[k]["hi"].is_null(), "{races}: {k} {}", b[k]);
            }
        }
        assert!(s["winning_time_s"]["lo"].is_null() && s["interfered"]["share"]["hi"].is_null());
        assert!(s["sections"][0]["bumps_per_race"]["lo"].is_null());
    }
    let s = summary("12");
    assert!(
        s["intervals"].as_str().unwrap().contains("clipped"),
        "{}",
        s["intervals"]
    );
    for b in s["boxes"].as_array().unwrap() {
        let (lo, hi) = (
            b["mean_place"]["lo"].as_f64().unwrap(),
            b["mean_place"]["hi"].as_f64().unwrap(),
        );
        assert!(
            (1.0..=8.0).contains(&lo) && (1.0..=8.0).contains(&hi) && lo < hi,
            "{}",
            b["mean_place"]
        );
        let (lo, hi) = (
            b["win_share"]["lo"].as_f64().unwrap(),
            b["win_share"]["hi"].as_f64().unwrap(),
        );
        assert!((0.0..=1.0).contains(&lo) && (0.0..=1.0).contains(&hi) && lo < hi);
    }
    std::fs::remove_dir_all(dir).unwrap();
}
