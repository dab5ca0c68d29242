//! Number flags given a negative or out-of-range value: exit 2 with a
//! message naming the flag and its allowed range (a negative number once
//! gave `unexpected argument '-1' found`, naming no flag). Nothing runs.

mod common;
use common::bin;

#[test]
fn negative_and_out_of_range_numbers_name_the_flag_and_range() {
    for (args, flag, range) in [
        (&["race", "--seed", "-1"][..], "--seed <N>", "0..=18446744073709551615"),
        (&["batch", "--races", "-1"], "--races <N>", "1..=100000000"),
        (&["batch", "--races", "0"], "--races <N>", "1..=100000000"),
        (
            &["batch", "--races", "5", "--threads", "-2"],
            "--threads <T>",
            "1..=1024",
        ),
        (
            &["batch", "--races", "5", "--seed", "-7"],
            "--seed <S>",
            "0..=18446744073709551615",
        ),
        (&["race", "--frames", "--fps", "-5"], "--fps <N>", "1..=1000"),
        (&["render", "somewhere", "--fps", "-5"], "--fps <N>", "1..=1000"),
        (&["inspect", "--tick", "-1"], "--tick <N>", "0..=18446744073709551615"),
        (&["validate", "--races", "-3"], "--races <N>", "1..=100000"),
        (
            &["compare", "a.toml", "b.toml", "--races", "-1"],
            "--races <N>",
            "1..=10000000",
        ),
        (&["race", "--focus-box", "0"], "--focus-box <N>", "1..=12"),
        (&["race", "--seed", "1e3"], "--seed <N>", "not a whole number"),
    ] {
        let out = bin().args(args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(&format!("for '{flag}'")),
            "{args:?}: flag not named: {stderr}"
        );
        assert!(stderr.contains(range), "{args:?}: range not given: {stderr}");
        assert!(!stderr.contains("unexpected argument"), "{args:?}: {stderr}");
    }
}

/// `inspect` at a time or tick past the race is refused before anything is
/// simulated, naming the flag and the range: `--time 1e308` once ran the
/// whole race and then reported tick 18446744073709551615.
#[test]
fn inspect_times_past_the_race_are_refused_naming_the_flag_and_range() {
    // The default scenario: time_limit 60 s, dt 0.01 s.
    for (args, expect) in [
        (
            &["--time", "1e308"][..],
            "field `--time`: 1e308 s is after the scenario's time limit (allowed: 0 to 60 s",
        ),
        (
            &["--time", "60.5"],
            "field `--time`: 60.5 s is after the scenario's time limit",
        ),
        (
            &["--time", "NaN"],
            "field `--time`: NaN s is not a race time (allowed: 0 to 60 s",
        ),
        (&["--time", "-0.5"], "field `--time`: -0.5 s is not a race time"),
        (
            &["--time", "inf"],
            "field `--time`: inf s is after the scenario's time limit",
        ),
        (
            &["--tick", "18446744073709551615"],
            "field `--tick`: tick 18446744073709551615 is after the scenario's time limit (allowed: 0..=6000",
        ),
        (
            &["--tick", "6001"],
            "(allowed: 0..=6000 (simulation.time_limit 60 s / dt 0.01 s))",
        ),
        (
            &["--watch", "box:1", "--from", "0", "--to", "1e308"],
            "field `--to`: 1e308 s is after the scenario's time limit",
        ),
    ] {
        let out = common::run_bounded(bin().arg("inspect").args(args), 10.0);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expect), "{args:?}: `{expect}` not in: {stderr}");
    }
}
