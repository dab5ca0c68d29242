//! What each combination of the replay flags writes: `race --frames` the
//! PNGs, `race --video` only `race.mp4` (H.264, yuv420p, `+faststart`),
//! both flags both, and the same for `render DIR` (PNGs by default); the
//! message when ffmpeg is missing or fails (what was and was not written);
//! `--png-compression`; bad flag values; a 1920×1080 frame.
//!
//! These tests need a graphics adapter (Mesa's llvmpipe is enough) and
//! ffmpeg with ffprobe (`cargo xtask test` installs both).

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{bin, failing_ffmpeg, scratch};

/// A small, quick render: 64×36 at 2 frames per second.
const SMALL: [&str; 4] = ["--fps", "2", "--size", "64x36"];

fn ok(o: &Output) -> String {
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{stderr}");
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn race(out: &Path, extra: &[&str]) -> Output {
    bin()
        .args(["race", "--no-plots", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

fn render(dir: &Path, extra: &[&str]) -> Output {
    bin().arg("render").arg(dir).args(extra).output().unwrap()
}

/// The PNG files in `dir/frames/` (none when the folder is absent).
fn pngs(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir.join("frames")) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    v.sort();
    v
}

/// Frames of a race of `dir` at `fps`: floor(T · fps) + 1.
fn expected_frames(dir: &Path, fps: u64) -> usize {
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    (summary["ticks"].as_u64().unwrap() * fps / 100 + 1) as usize
}

/// Checks `dir/race.mp4`: H.264, yuv420p, `frames` frames, the `moov`
/// atom before `mdat` (`+faststart`).
fn assert_video(dir: &Path, frames: usize) {
    let path = dir.join("race.mp4");
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let at = |atom: &[u8]| bytes.windows(4).position(|w| w == atom).unwrap();
    assert!(at(b"moov") < at(b"mdat"), "moov after mdat: not +faststart");
    let probe = std::process::Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-count_frames"])
        .args([
            "-show_entries",
            "stream=codec_name,pix_fmt,nb_read_frames",
            "-of",
            "csv=p=0",
        ])
        .arg(&path)
        .output()
        .unwrap();
    let line = String::from_utf8_lossy(&probe.stdout).trim().to_string();
    assert_eq!(line, format!("h264,yuv420p,{frames}"), "{}", path.display());
}

#[test]
fn each_flag_combination_writes_what_it_names() {
    let root = scratch("combos");
    let plain = root.join("plain");
    ok(&race(&plain, &[]));
    let n = expected_frames(&plain, 2);
    for (name, flags, want_pngs, want_video) in [
        ("frames", &["--frames"][..], true, false),
        ("video", &["--video"], false, true),
        ("both", &["--frames", "--video"], true, true),
    ] {
        let out = root.join(name);
        ok(&race(&out, &[flags, &SMALL[..]].concat()));
        assert_eq!(pngs(&out).len(), if want_pngs { n } else { 0 }, "race {flags:?}");
        assert_eq!(out.join("race.mp4").exists(), want_video, "race {flags:?}");
        if want_video {
            assert_video(&out, n);
        }
        // Rendering never changes the race's own files.
        for file in ["runners.csv", "lure.csv", "race.csv", "events.csv", "summary.json"] {
            let same = std::fs::read(plain.join(file)).unwrap() == std::fs::read(out.join(file)).unwrap();
            assert!(same, "{file} differs with race {flags:?}");
        }
    }
    // `render DIR` on one folder, one combination after the other: each
    // render replaces only what it writes, and leaves the rest as it was
    // (issue #24: `--frames` keeps race.mp4, `--video` keeps frames/).
    let (mut have_pngs, mut have_video) = (false, false);
    for (flags, want_pngs, want_video) in [
        (&[][..], true, false),
        (&["--video"], false, true),
        (&["--video", "--frames"], true, true),
        (&["--frames"], true, false),
        (&["--video"], false, true),
    ] {
        let video_before = std::fs::read(plain.join("race.mp4")).ok();
        let stdout = ok(&render(&plain, &[flags, &SMALL[..]].concat()));
        have_pngs |= want_pngs;
        have_video |= want_video;
        assert_eq!(pngs(&plain).len(), if have_pngs { n } else { 0 }, "render {flags:?}");
        assert_eq!(plain.join("race.mp4").exists(), have_video, "render {flags:?}");
        assert_eq!(stdout.contains("race.mp4"), want_video, "{stdout}");
        if want_video {
            assert_video(&plain, n);
        } else {
            assert_eq!(
                std::fs::read(plain.join("race.mp4")).ok(),
                video_before,
                "render {flags:?}"
            );
        }
    }
    std::fs::remove_dir_all(root).unwrap();
}

#[test]
fn a_missing_or_failing_ffmpeg_says_what_was_and_was_not_written() {
    let root = scratch("ffmpeg");
    let dir = root.join("race");
    ok(&race(&dir, &[]));
    let n = expected_frames(&dir, 2);
    let empty = root.join("empty-path");
    std::fs::create_dir_all(&empty).unwrap();
    let fake = failing_ffmpeg(&root);
    for (path, code, why) in [(&empty, 2, "not on the PATH"), (&fake, 1, "ffmpeg failed")] {
        // --video alone: neither the video nor any frame.
        let o = bin()
            .arg("render")
            .arg(&dir)
            .args(["--video"])
            .args(SMALL)
            .env("PATH", path)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{stderr}");
        assert!(
            stderr.contains(why) && stderr.contains("race.mp4 was not written"),
            "{stderr}"
        );
        assert!(stderr.contains("no frames were"), "{stderr}");
        // Nothing replaced: the frames of the render before (none the
        // first time) stay, and no video appears.
        assert_eq!(pngs(&dir).len(), if path == &empty { 0 } else { n }, "{stderr}");
        assert!(!dir.join("race.mp4").exists());
        assert!(!dir.join(".race.mp4.tmp").exists(), "the temporary video left");
        // --video --frames: every PNG, no video, and the message says so.
        let o = bin()
            .arg("render")
            .arg(&dir)
            .args(["--video", "--frames"])
            .args(SMALL)
            .env("PATH", path)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{stderr}");
        assert!(
            stderr.contains("race.mp4 was not written") && stderr.contains("PNG frames were"),
            "{stderr}"
        );
        assert_eq!(pngs(&dir).len(), n, "{stderr}");
        assert!(!dir.join("race.mp4").exists() && !dir.join(".race.mp4.tmp").exists());
    }
    // race --video without ffmpeg: the race's files, then the error.
    let out = root.join("race-video");
    let o = bin()
        .args(["race", "--no-plots", "--video", "--out"])
        .arg(&out)
        .args(SMALL)
        .env("PATH", &empty)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("Debian package `ffmpeg`") && stderr.contains("no frames were"),
        "{stderr}"
    );
    assert!(out.join("runners.csv").exists() && pngs(&out).is_empty());
    std::fs::remove_dir_all(root).unwrap();
}

#[test]
fn png_compression_best_is_smaller_and_bad_values_name_the_flag() {
    let root = scratch("compression");
    let dir = root.join("race");
    ok(&race(&dir, &[]));
    let size_with = |level: &str| -> (u64, Vec<Vec<u8>>) {
        ok(&render(
            &dir,
            &["--fps", "1", "--size", "320x180", "--png-compression", level],
        ));
        let files = pngs(&dir);
        let bytes = files.iter().map(|p| std::fs::metadata(p).unwrap().len()).sum();
        let pixels = [0, files.len() / 2]
            .iter()
            .map(|&k| image::open(&files[k]).unwrap().to_rgba8().into_raw())
            .collect();
        (bytes, pixels)
    };
    let (fast, fast_px) = size_with("fast");
    let (best, best_px) = size_with("best");
    assert!(best < fast, "best {best} B, fast {fast} B");
    assert!(fast_px == best_px, "lossless either way: the same pixels");
    for (flags, flag, range) in [
        (&["--png-compression", "medium"][..], "--png-compression", "fast, best"),
        (&["--camera", "sideways"], "--camera", "overview, follow, pack"),
        (&["--size", "8x8"], "--size", "16..=8192"),
        (&["--size", "1280x9000"], "--size", "16..=8192"),
        (&["--fps", "1001"], "--fps", "1..=1000"),
    ] {
        for o in [
            render(&dir, flags),
            race(&root.join("x"), &[&["--video"][..], flags].concat()),
        ] {
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{flags:?}: {stderr}");
            assert!(stderr.contains(flag) && stderr.contains(range), "{flags:?}: {stderr}");
        }
    }
    assert!(!root.join("x").exists(), "a refused flag wrote nothing");
    std::fs::remove_dir_all(root).unwrap();
}

#[test]
fn full_hd_frames_render() {
    let root = scratch("fullhd");
    let dir = root.join("race");
    ok(&race(&dir, &[]));
    ok(&render(
        &dir,
        &["--fps", "1", "--size", "1920x1080", "--frames", "--video"],
    ));
    let files = pngs(&dir);
    assert_eq!(files.len(), expected_frames(&dir, 1));
    let img = image::open(&files[files.len() / 2]).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (1920, 1080));
    assert_video(&dir, files.len());
    std::fs::remove_dir_all(root).unwrap();
}

/// Pixels of frame `index` of `dir` within 8 of `rgb` in every channel,
/// counted over the frame and over its bottom-right fifth.
fn colour_pixels(dir: &Path, index: usize, rgb: [u8; 3]) -> (usize, usize) {
    let img = image::open(&pngs(dir)[index]).unwrap().to_rgba8();
    let (w, h) = img.dimensions();
    let mut all = 0;
    let mut corner = 0;
    for (x, y, p) in img.enumerate_pixels() {
        if (0..3).all(|c| p[c].abs_diff(rgb[c]) <= 8) {
            all += 1;
            if x > 4 * w / 5 && y > 4 * h / 5 {
                corner += 1;
            }
        }
    }
    (all, corner)
}

#[test]
fn the_moving_cameras_zoom_on_the_field_and_show_the_map() {
    // One race, rendered through each camera at 640×360, 2 frames/s; frame
    // 10 is 5 s in, the field on the first bend.
    let dir = scratch("render-cameras");
    ok(&race(&dir, &["--seed", "3"]));
    let size = ["--fps", "2", "--size", "640x360"];
    let mut bodies = Vec::new();
    let mut panel = Vec::new();
    for camera in ["overview", "follow", "pack"] {
        let o = render(&dir, &[&size[..], &["--camera", camera]].concat());
        assert!(ok(&o).starts_with(&format!("{} frames", pngs(&dir).len())));
        // The runners' brown bodies (no other shape is that colour), and
        // the panels' near-black.
        // Over frames 8-12 (4-6 s): in one frame the overview's pixel or
        // two of a body may all be under a rug or a tag.
        bodies.push((8..=12).map(|f| colour_pixels(&dir, f, [115, 84, 64]).0).sum::<usize>());
        panel.push(colour_pixels(&dir, 10, [0x1c, 0x28, 0x1e]).1);
    }
    // Overview: a pixel or two of each body (0.34 m is under a pixel);
    // follow (60 m across) and pack (the field with its margin, 36 m at
    // the least) several times more.
    assert!(bodies[0] > 0, "{bodies:?}");
    assert!(bodies[1] > 4 * bodies[0] && bodies[2] > 4 * bodies[0], "{bodies:?}");
    // The map's dark panel fills the moving cameras' bottom-right corner;
    // the overview has the track there.
    assert!(
        panel[1] > 1000 && panel[2] > 1000 && panel[0] < 100,
        "{panel:?} (bodies {bodies:?})"
    );
}

/// A successful render prints no error: the graphics stack's "error:
/// XDG_RUNTIME_DIR is invalid or not set" (Mesa's Vulkan device-select
/// layer looking for a Wayland display) once came with every render on a
/// machine without a session (issue #24, point 15).
#[test]
fn a_successful_render_prints_no_error() {
    let root = scratch("quiet");
    let dir = root.join("race");
    let o = bin()
        .args(["race", "--no-plots", "--frames"])
        .args(SMALL)
        .arg("--out")
        .arg(&dir)
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(!stderr.contains("error"), "race --frames: {stderr}");
    let o = bin()
        .arg("render")
        .arg(&dir)
        .args(["--video"])
        .args(SMALL)
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(!stderr.contains("error"), "render --video: {stderr}");
    assert!(String::from_utf8_lossy(&o.stdout).contains("race.mp4"));
    std::fs::remove_dir_all(root).unwrap();
}
