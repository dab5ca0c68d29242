//! The examples run and show what they claim; `inspect` agrees with the
//! race's own files.

#[path = "../examples/custom_behaviour.rs"]
mod custom_behaviour;
#[path = "../examples/step_and_inspect.rs"]
mod step_and_inspect;

use std::process::Command;

#[test]
fn the_startle_changes_the_paths_near_it_and_only_after_it() {
    let gaps = custom_behaviour::run(5.2);
    assert_eq!(gaps.len(), 8);
    // At 5.2 s the field is ~70 m into the race, within 15 m of the
    // disturbance: every runner is pushed off its path.
    assert!(gaps.iter().all(|&g| g > 0.05), "{gaps:?}");
    assert!(gaps.iter().any(|&g| g > 0.3), "{gaps:?}");
    // A startle long after the race changes nothing: the factor alone does
    // not alter the race (its contribution is exactly zero).
    let late = custom_behaviour::run(500.0);
    assert!(late.iter().all(|&g| g == 0.0), "{late:?}");
}

#[test]
fn step_and_inspect_shows_every_component() {
    let v = step_and_inspect::run(10.0, 3);
    assert_eq!(v["tick"], 1000);
    assert_eq!(v["box"], 3);
    for key in [
        "kinematics",
        "progress",
        "senses",
        "character",
        "congestion",
        "section",
        "stride",
        "lure_sight",
        "steering",
        "avoidance",
        "camber",
        "rail_avoidance",
        "surface",
        "rail_offset_habit",
        "velocity_sum",
    ] {
        assert!(!v[key].is_null(), "{key} missing");
    }
    let speed = v["kinematics"]["speed"].as_f64().unwrap();
    assert!((15.0..21.0).contains(&speed), "speed {speed}");
    assert!(v["senses"]["bank_angle"].as_f64().unwrap() > 0.0);
}

#[test]
fn inspect_agrees_with_runners_csv() {
    let bin = env!("CARGO_BIN_EXE_greyhound-sim");
    let dir = std::env::temp_dir().join(format!("greyhound-sim-inspect-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = Command::new(bin)
        .args(["race", "--seed", "11", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success());
    let csv = std::fs::read_to_string(dir.join("runners.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for tick in [0u64, 1, 777, 2500] {
        let o = Command::new(bin)
            .args([
                "inspect",
                "--seed",
                "11",
                "--tick",
                &tick.to_string(),
                "--entity",
                "box:4",
                "--json",
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let r = &v["box:4"];
        let row: Vec<&str> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .find(|f| f[0] == tick.to_string() && f[2] == "4")
            .unwrap()
            .clone();
        let col = |name: &str| row[header.iter().position(|h| *h == name).unwrap()].to_string();
        let f6 = |x: &serde_json::Value| format!("{:.6}", x.as_f64().unwrap());
        assert_eq!(f6(&r["kinematics"]["position"][0]), col("x"), "tick {tick}");
        assert_eq!(f6(&r["kinematics"]["position"][1]), col("y"));
        assert_eq!(f6(&r["kinematics"]["speed"]), col("speed"));
        assert_eq!(f6(&r["kinematics"]["yaw_rate"]), col("yaw_rate"));
        assert_eq!(f6(&r["progress"]["distance"]), col("distance"));
        assert_eq!(f6(&r["progress"]["rail_offset"]), col("rail_offset"));
        assert_eq!(r["section"].as_str().unwrap(), col("section"));
        assert_eq!(f6(&r["avoidance"]["x"]), col("avoidance_x"));
        assert_eq!(f6(&r["stride"]["y"]), col("stride_y"));
    }
    // Bad input: past the end, an unknown entity, a tick that is not an integer.
    for args in [
        vec!["--tick", "999999"],
        vec!["--tick", "10", "--entity", "box:9"],
        vec!["--tick", "10", "--entity", "dog"],
        vec!["--tick", "1.5"],
        vec!["--time", "-3"],
    ] {
        let o = Command::new(bin).arg("inspect").args(&args).output().unwrap();
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    // --watch prints one line per tick of the window.
    let o = Command::new(bin)
        .args(["inspect", "--watch", "box:3", "--from", "2", "--to", "2.5"])
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 1 + 51);
    std::fs::remove_dir_all(dir).unwrap();
}
