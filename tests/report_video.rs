//! The replay in the race report: `race --video` writes `report.html`
//! after `race.mp4` and embeds it as a `<video controls src="race.mp4">`
//! (relative, no network); `render DIR` rewrites a folder's report to
//! match what it leaves (the new video, or none: `--frames` alone and a
//! failed video remove `race.mp4`). Headless Chromium loads the video
//! (`readyState >= 2`, the H.264 yuv420p decoded) and its duration is the
//! race's frames at the frame rate, within one frame of the race time.
//!
//! Needs a graphics adapter (Mesa's llvmpipe is enough), ffmpeg and
//! Chromium (`cargo xtask test` installs them).

use std::path::Path;
use std::process::{Command, Output};

mod common;
use common::{bin, failing_ffmpeg, scratch};

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Frames of the race in `dir` at `fps`, floor(T · fps) + 1, and its
/// time T (s).
fn frames_and_time(dir: &Path, fps: u64) -> (u64, f64) {
    let s = summary(dir);
    let ticks = s["ticks"].as_u64().unwrap();
    let per_s = 1.0 / s["dt"].as_f64().unwrap();
    let ticks_per_s = per_s.round() as u64;
    assert!((per_s - ticks_per_s as f64).abs() < 1e-9, "dt {} is not 1/N s", s["dt"]);
    let time = s["time_s"].as_f64().unwrap();
    assert!(
        (time - ticks as f64 / per_s).abs() < 1e-9,
        "time_s {time}, {ticks} ticks"
    );
    (ticks * fps / ticks_per_s + 1, time)
}

/// The value of `data-NAME` on the dumped `<body>`.
fn attribute<'a>(dom: &'a str, name: &str) -> Option<&'a str> {
    let key = format!("data-{name}=\"");
    let at = dom.find(&key)? + key.len();
    dom[at..].split('"').next()
}

/// The `<video>` elements of the report in `dir`.
fn videos(dir: &Path) -> Vec<String> {
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(!html.contains("http://") && !html.contains("https://"), "no network");
    html.match_indices("<video")
        .map(|(at, _)| html[at..at + html[at..].find('>').unwrap() + 1].to_string())
        .collect()
}

/// Opens the report of `dir` in headless Chromium and checks its one
/// video: decoded to at least its first frame (readyState >= 2,
/// HAVE_CURRENT_DATA), `frames / fps` long (within 1 ms), the race time
/// within one frame of that. Returns the duration (s).
fn assert_plays(dir: &Path, fps: u64) -> f64 {
    let tag = videos(dir);
    assert_eq!(tag.len(), 1, "{tag:?}");
    assert!(
        tag[0].contains(" controls") && tag[0].contains(" src=\"race.mp4\""),
        "{}",
        tag[0]
    );
    let dom = common::chromium_dom(&dir.join("report.html"), &dir.join("profile"));
    let body = &dom[dom.find("<body").unwrap()..];
    let body = &body[..body.find('>').unwrap() + 1];
    assert_eq!(attribute(body, "video-error"), None, "{body}");
    let ready: u32 = attribute(body, "video-ready-state")
        .unwrap_or_else(|| panic!("no video state: {body}"))
        .parse()
        .unwrap();
    assert!(ready >= 2, "readyState {ready}: {body}");
    let duration: f64 = attribute(body, "video-duration").unwrap().parse().unwrap();
    let (frames, time) = frames_and_time(dir, fps);
    let want = frames as f64 / fps as f64;
    assert!(
        (duration - want).abs() < 1e-3,
        "duration {duration} s, {frames} frames at {fps}/s are {want} s"
    );
    let frame = 1.0 / fps as f64;
    assert!(
        time <= duration + 1e-9 && duration - time <= frame + 1e-9,
        "race {time} s, video {duration} s, a frame {frame} s"
    );
    assert_eq!(attribute(body, "errors"), Some("0"), "script errors: {body}");
    assert_eq!(attribute(body, "images-loaded"), Some("11"), "{body}");
    std::fs::remove_dir_all(dir.join("profile")).unwrap();
    duration
}

#[test]
fn the_report_embeds_the_replay_and_chromium_plays_it() {
    assert!(
        Command::new("ffmpeg")
            .arg("-version")
            .output()
            .is_ok_and(|o| o.status.success()),
        "ffmpeg is needed for this test: Debian package `ffmpeg` (installed by `cargo xtask test` as root)"
    );
    let root = scratch("replay");
    let dir = root.join("race");
    // race --video: the report, written after race.mp4, embeds it. Seed 3
    // runs 32.74 s: 164 frames at 5/s (32.8 s), 66 at 2/s (33.0 s).
    ok(&bin()
        .args([
            "race", "--seed", "3", "--video", "--fps", "5", "--size", "320x180", "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap());
    assert!(dir.join("race.mp4").is_file());
    let at_5 = assert_plays(&dir, 5);
    // Issue #39 point 6: a deep link opens scrolled to the Inspector, below
    // the video; the page without one opens at its top.
    let scroll_y = |fragment: &str, profile: &str| -> f64 {
        let url = format!("file://{}{fragment}", dir.join("report.html").display());
        let dom = common::chromium_dom_url(&url, &root.join(profile));
        let body = &dom[dom.find("<body").unwrap()..];
        let body = &body[..body.find('>').unwrap() + 1];
        attribute(body, "scroll")
            .unwrap_or_else(|| panic!("no scroll: {body}"))
            .split(' ')
            .nth(1)
            .unwrap()
            .parse()
            .unwrap()
    };
    assert!(
        scroll_y("#t=5.00&runner=3", "profile-link") > 0.0,
        "a deep link left at the video"
    );
    assert_eq!(scroll_y("", "profile-top"), 0.0);
    let render = |flags: &[&str], path: Option<&Path>| {
        let mut cmd = bin();
        cmd.arg("render").arg(&dir).args(flags);
        if let Some(p) = path {
            cmd.env("PATH", p);
        }
        cmd.output().unwrap()
    };
    // render --frames replaces only the frames: race.mp4 stays, and the
    // rewritten report still embeds it (issue #24).
    ok(&render(&["--frames", "--fps", "2", "--size", "64x36"], None));
    assert!(dir.join("race.mp4").is_file());
    assert_eq!(assert_plays(&dir, 5), at_5, "the report lost the video");
    // render --video on a folder with a report: the report embeds the new
    // video, of its own frame rate.
    ok(&render(&["--video", "--fps", "2", "--size", "320x180"], None));
    let at_2 = assert_plays(&dir, 2);
    // The two videos' lengths differ, so Chromium played the new one.
    assert!((at_5 - at_2).abs() > 1e-3, "{at_5} s at 5/s, {at_2} s at 2/s");
    // A failed video (ffmpeg exits at once): the old race.mp4 is kept (a
    // video is replaced only by a complete one), and the report, rewritten,
    // still embeds and plays it.
    let video = std::fs::read(dir.join("race.mp4")).unwrap();
    let o = render(
        &["--video", "--fps", "2", "--size", "64x36"],
        Some(&failing_ffmpeg(&root)),
    );
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(dir.join("race.mp4")).unwrap(),
        video,
        "a failed render replaced the video"
    );
    assert_eq!(assert_plays(&dir, 2), at_2);
    // No temporary report (`.report.html.<run tag>.tmp`) left.
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".report.html.") && n.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    std::fs::remove_dir_all(root).unwrap();
}
