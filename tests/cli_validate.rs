//! `greyhound-sim validate`: passes on the default scenario, fails (exit 1,
//! rows named) on runners far faster than the paper's.

mod common;
use common::{DEFAULT, bin, scratch};

#[test]
fn validate_passes_the_default_and_fails_a_25_mps_field() {
    let dir = scratch("validate");
    let o = bin()
        .args(["validate", "--races", "5", "--out"])
        .arg(dir.join("ok"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("ok/validation.json")).unwrap()).unwrap();
    assert_eq!(json["all_pass"], true);
    assert_eq!(json["rows"].as_array().unwrap().len(), 12);
    assert!(
        std::fs::read_to_string(dir.join("ok/validation.md"))
            .unwrap()
            .contains("| pass |")
    );
    // No scratch race folders are left behind.
    assert_eq!(std::fs::read_dir(dir.join("ok")).unwrap().count(), 2);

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
