//! A full disk: `race`, `validate`, `render`, `track` and `merge` on a
//! small tmpfs fail with exit 1 and the ENOSPC message, and leave no
//! temporary file (`.NAME.tmp`, `.race.mp4.tmp`) and no hidden `.race-N/`
//! folder (each once left them); `track` and `merge` leave nothing new
//! (they once left a partial set of files, `merge` without a summary). The tmpfs needs root and `mount`; where it cannot be
//! mounted the test says so and passes without checking.
#![cfg(target_os = "linux")]

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{DEFAULT, bin, scratch};

/// A tmpfs of `size` mounted at a fresh folder, unmounted on drop.
struct SmallDisk(PathBuf);

impl SmallDisk {
    fn mount(root: &Path, name: &str, size: &str) -> Option<Self> {
        let dir = root.join(name);
        std::fs::create_dir_all(&dir).unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(&dir)
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then_some(Self(dir))
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// Every hidden entry left in `dir`, recursively.
fn hidden(dir: &Path) -> Vec<String> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let e = e.unwrap();
        let name = e.file_name().to_string_lossy().into_owned();
        // The manifest is a final file (the record of what was written).
        if name.starts_with('.') && name != ".greyhound-sim-manifest.csv" {
            v.push(name.clone());
        }
        if e.path().is_dir() {
            v.extend(hidden(&e.path()));
        }
    }
    v
}

fn assert_full(what: &str, out: &std::process::Output) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{what}: {stderr}");
    assert!(stderr.contains("No space left on device"), "{what}: {stderr}");
}

#[test]
fn a_full_disk_leaves_no_temporary_file() {
    let root = scratch("full");
    let Some(disk) = SmallDisk::mount(&root, "race", "2m") else {
        eprintln!("skipped: cannot mount a tmpfs here (not root?)");
        std::fs::remove_dir_all(root).unwrap();
        return;
    };
    // race: runners.csv alone is ~8 MB.
    let out = bin()
        .args(["race", "--no-plots", "--out"])
        .arg(disk.0.join("r"))
        .output()
        .unwrap();
    assert_full("race", &out);
    assert_eq!(hidden(&disk.0), Vec::<String>::new(), "race");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(disk.0.join("r/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["complete"], false, "a failed race is not complete");
    // validate: its hidden race folder goes too.
    let out = bin()
        .args(["validate", "--races", "2", "--out"])
        .arg(disk.0.join("v"))
        .output()
        .unwrap();
    assert_full("validate", &out);
    assert_eq!(hidden(&disk.0), Vec::<String>::new(), "validate");
    drop(disk);
    // render: a short race's folder on a disk with room for it and a few frames.
    let scenario = root.join("short.toml");
    std::fs::write(&scenario, DEFAULT.replacen("distance = 525.0 ", "distance = 100.0 ", 1)).unwrap();
    let good = root.join("good");
    common::race_scenario_into(&scenario, &good);
    let size: u64 = std::fs::read_dir(&good)
        .unwrap()
        .map(|e| e.unwrap().metadata().unwrap().len())
        .sum();
    let disk = SmallDisk::mount(&root, "render", &format!("{}k", size / 1024 + 1024)).unwrap();
    for e in std::fs::read_dir(&good).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), disk.0.join(e.file_name())).unwrap();
    }
    for extra in [&[][..], &["--video", "--frames"]] {
        let out = bin()
            .arg("render")
            .arg(&disk.0)
            .args(["--fps", "50", "--size", "512x512"])
            .args(extra)
            .output()
            .unwrap();
        if String::from_utf8_lossy(&out.stderr).contains("mesa-vulkan-drivers") {
            eprintln!("render skipped: no graphics adapter");
            break;
        }
        assert_full(&format!("render {extra:?}"), &out);
        assert_eq!(hidden(&disk.0), Vec::<String>::new(), "render {extra:?}");
        assert!(!disk.0.join("race.mp4").exists(), "a partial video put in place");
    }
    drop(disk);
    std::fs::remove_dir_all(root).unwrap();
}

/// The files (not the manifest) left in `dir`.
fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != ".greyhound-sim-manifest.csv")
        .collect();
    v.sort();
    v
}

#[test]
fn track_and_merge_on_a_full_disk_leave_nothing_new() {
    let root = scratch("full-track-merge");
    let Some(disk) = SmallDisk::mount(&root, "track", "48k") else {
        eprintln!("skipped: cannot mount a tmpfs here (not root?)");
        std::fs::remove_dir_all(root).unwrap();
        return;
    };
    let out = bin().args(["track", "--out"]).arg(disk.0.join("t")).output().unwrap();
    assert_full("track", &out);
    assert_eq!(
        files(&disk.0.join("t")),
        Vec::<String>::new(),
        "track left a partial set"
    );
    drop(disk);
    let scenario = root.join("short.toml");
    std::fs::write(&scenario, DEFAULT.replacen("distance = 525.0 ", "distance = 60.0 ", 1)).unwrap();
    for shard in ["1/2", "2/2"] {
        let o = bin()
            .args(["batch", "--races", "60", "--shard", shard, "--scenario"])
            .arg(&scenario)
            .arg("--out")
            .arg(root.join(shard.replace('/', "-")))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let disk = SmallDisk::mount(&root, "merge", "48k").unwrap();
    let out = bin()
        .arg("merge")
        .arg(root.join("1-2"))
        .arg(root.join("2-2"))
        .arg("--out")
        .arg(disk.0.join("m"))
        .output()
        .unwrap();
    assert_full("merge", &out);
    assert_eq!(
        files(&disk.0.join("m")),
        Vec::<String>::new(),
        "merge left files without a summary"
    );
    drop(disk);
    std::fs::remove_dir_all(root).unwrap();
}
