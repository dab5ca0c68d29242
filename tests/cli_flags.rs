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
