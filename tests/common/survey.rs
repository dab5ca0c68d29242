//! Survey files for the tests: the legacy track exported with `track
//! --out`, its inside rail, and scenarios that import a rail file.

use super::{LEGACY as DEFAULT, bin};
use std::path::{Path, PathBuf};

/// `track --out` of the (legacy) scenario into `dir/export`.
pub fn export(dir: &Path) -> PathBuf {
    let out = dir.join("export");
    std::fs::create_dir_all(dir).unwrap();
    let scenario = dir.join("legacy.toml");
    std::fs::write(&scenario, DEFAULT).unwrap();
    let o = bin()
        .arg("track")
        .arg("--scenario")
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// The default scenario with `[track.survey]` set to `survey` (TOML keys),
/// written to `dir/name`.
pub fn survey_scenario(dir: &Path, name: &str, survey: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, format!("{DEFAULT}\n[track.survey]\n{survey}\n")).unwrap();
    path
}

/// The inside rail's rows `x,y` of an exported `rails.csv`.
pub fn inside_rail(export: &Path) -> Vec<(String, String)> {
    std::fs::read_to_string(export.join("rails.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .filter(|l| l.starts_with("inside,"))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[2].to_string(), f[3].to_string())
        })
        .collect()
}

pub fn write_rail(path: &Path, rows: &[(String, String)]) {
    let mut text = String::from("x,y\n");
    for (x, y) in rows {
        text.push_str(&format!("{x},{y}\n"));
    }
    std::fs::write(path, text).unwrap();
}
