//! Plots and the race report: valid, non-blank PNGs of the stated size,
//! identical bytes when drawn twice, and a report that opens in headless
//! Chromium with all its images and no script errors.

use std::path::Path;

mod common;
use common::{bin, scratch};

fn race(dir: &Path, extra: &[&str]) {
    let o = bin()
        .args(["race", "--seed", "4", "--out"])
        .arg(dir)
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn every_plot_is_a_varied_png_and_drawn_identically_twice() {
    let (a, b) = (scratch("a"), scratch("b"));
    race(&a, &[]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("summary.json")).unwrap()).unwrap();
    let winner = common::winner_box(&summary);
    let other = if winner == 1 { "2" } else { "1" };
    race(&b, &["--focus-box", other]);
    for name in greyhound_sim::plots::PLOT_FILES {
        let path = a.join("plots").join(name);
        let img = image::open(&path).unwrap_or_else(|e| panic!("{name}: {e}")).to_rgb8();
        assert_eq!((img.width(), img.height()), greyhound_sim::plots::PLOT_SIZE, "{name}");
        // Not blank: the variance of the grey level is well above a flat image's 0.
        let grey: Vec<f64> = img
            .pixels()
            .map(|p| f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2]))
            .collect();
        let mean = grey.iter().sum::<f64>() / grey.len() as f64;
        let var = grey.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / grey.len() as f64;
        assert!(var > 500.0, "{name}: variance {var:.1}");
        if name != "yaw_rate.png" {
            let same = std::fs::read(&path).unwrap() == std::fs::read(b.join("plots").join(name)).unwrap();
            assert!(same, "{name} differs between two drawings of the same race");
        }
    }
    // The focus box changes the yaw-rate plot.
    let same =
        std::fs::read(a.join("plots/yaw_rate.png")).unwrap() == std::fs::read(b.join("plots/yaw_rate.png")).unwrap();
    assert!(!same, "--focus-box changes the highlighted runner");
    // --no-plots skips them, and the report.
    let c = scratch("c");
    race(&c, &["--no-plots"]);
    assert!(!c.join("plots").exists() && !c.join("report.html").exists());
    // A focus box outside the race is an input error.
    let o = bin()
        .args(["race", "--focus-box", "9", "--out"])
        .arg(scratch("d"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    for d in [a, b, c] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn the_report_opens_in_headless_chromium_with_every_image() {
    let dir = scratch("report");
    race(&dir, &[]);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "self-contained: no network"
    );
    let plots = greyhound_sim::plots::PLOT_FILES.len();
    assert_eq!(plots, 11, "the plots of PLOTS, lateral_jerk.png among them");
    assert_eq!(html.matches("data:image/png;base64,").count(), plots);
    // One race beside the published bands: where it falls, never a pass or
    // fail of the model (issue #39, point 7).
    assert!(html.contains("This race beside the published figures"));
    let placed = html.matches("inside the band</td>").count() + html.matches("outside the band</td>").count();
    assert!(placed >= 5, "every published figure placed against its band: {placed}");
    assert!(
        !html.contains(">fail<") && !html.contains(">pass<"),
        "a band judged on one race"
    );
    // No race.mp4 in the folder: no video element (tests/report_video.rs
    // has the report with one).
    assert!(!html.contains("<video"), "a video element without race.mp4");
    let dom = common::chromium_dom(&dir.join("report.html"), &dir.join("profile"));
    assert!(
        dom.contains(&format!("data-images=\"{plots}\"")),
        "{}",
        &dom[..dom.len().min(400)]
    );
    assert!(
        dom.contains(&format!("data-images-loaded=\"{plots}\"")),
        "all images decoded"
    );
    assert!(dom.contains("data-errors=\"0\""), "no script errors");
    assert!(
        !dom.contains("data-video-ready-state=\""),
        "no video state without a video"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// Pixels of `img` of exactly `colour` (bars are filled flat).
fn pixels_of(img: &image::RgbImage, colour: [u8; 3]) -> usize {
    img.pixels().filter(|p| p.0 == colour).count()
}

#[test]
fn every_kind_is_plotted_and_reported_with_its_severity_and_the_fallen_runner() {
    use greyhound_sim::render::event_colour;
    use greyhound_sim::sim::components::EventKind;
    let dir = scratch("kinds");
    common::race_with_every_kind(&dir);
    greyhound_sim::plots::write_plots(&dir, None).unwrap();
    greyhound_sim::report::write_report(&dir, true).unwrap();
    // congestion.png: each kind's bars in its own colour, well beyond
    // its legend patch (192 px), even the kinds of one or two events.
    let img = image::open(dir.join("plots/congestion.png")).unwrap().to_rgb8();
    let area: Vec<usize> = EventKind::ALL
        .iter()
        .map(|&k| pixels_of(&img, event_colour(k)))
        .collect();
    assert!(area.iter().all(|&a| a > 1000), "pixels per kind {area:?}");
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    // Result table: style, crowds and the fallen runner (no place, last).
    for head in [
        "<th>style</th>",
        "<th>crowds</th>",
        "<th>fell</th>",
        "<th>severity</th>",
    ] {
        assert!(html.contains(head), "{head}");
    }
    let result = &html[html.find("<h2>Result").unwrap()..html.find("<h2>This race beside").unwrap()];
    let rows: Vec<&str> = result.lines().filter(|l| l.starts_with("<tr")).collect();
    assert_eq!(rows.len(), 8);
    assert!(
        rows[7].starts_with("<tr class=\"fell\"><td>-</td><td>6</td>"),
        "{}",
        rows[7]
    );
    assert!(rows[7].contains("<td>fell</td>") && rows.iter().filter(|r| r.contains("fell")).count() == 1);
    assert!(
        rows.iter()
            .all(|r| ["railer", "middle", "wide"].iter().any(|s| r.contains(s)))
    );
    // Events table: every kind, with its severity, and the totals.
    let events = &html[html.find("<h2>Congestion events").unwrap()..html.find("<h2>Plots").unwrap()];
    assert!(events.contains("checks 1, crowds 2, falls 1"), "{events}");
    for (kind, severity) in [
        ("check", "1.200"),
        ("crowd", "0.150"),
        ("crowd", "0.080"),
        ("fall", "17.500"),
    ] {
        assert!(
            events
                .lines()
                .any(|l| l.contains(&format!(">{kind}</td>")) && l.ends_with(&format!("<td>{severity}</td></tr>"))),
            "{kind} {severity}"
        );
    }
    assert_eq!(events.matches(">bump</td>").count(), {
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
        s["bumps"].as_u64().unwrap() as usize
    });
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_race_folder_written_before_lateral_jerk_still_reads_plots_and_replays() {
    use greyhound_sim::race_folder::{RaceFolder, check_replay};
    let dir = scratch("before-jerk");
    race(&dir, &["--no-plots"]);
    // What a folder of an earlier version holds: runners.csv without its
    // lateral_jerk column, summary.json without the jerk fields.
    let path = dir.join("runners.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let column = text
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "lateral_jerk")
        .unwrap();
    let stripped: Vec<String> = text
        .lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split(',').collect();
            f.remove(column);
            f.join(",")
        })
        .collect();
    std::fs::write(&path, stripped.join("\n") + "\n").unwrap();
    let path = dir.join("summary.json");
    let mut summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let top = summary.as_object_mut().unwrap();
    // Written before lateral jerk, so before content records too: no
    // `files` in its summary and no manifest.
    for key in ["peak_jerk_mean", "peak_entry_jerk_mean", "sections", "files"] {
        assert!(top.remove(key).is_some(), "{key}");
    }
    std::fs::remove_file(dir.join(".greyhound-sim-manifest.csv")).unwrap();
    for r in summary["runners"].as_array_mut().unwrap() {
        let r = r.as_object_mut().unwrap();
        assert!(r.remove("peak_jerk").is_some() && r.remove("peak_entry_jerk").is_some());
    }
    std::fs::write(&path, serde_json::to_string_pretty(&summary).unwrap()).unwrap();
    // It reads (no jerk in its rows), passes the replay's checks, plots and
    // reports.
    let folder = RaceFolder::read(&dir).unwrap();
    assert!(folder.factor_names.iter().all(|f| f != "lateral_jerk"));
    assert!(
        folder
            .runners
            .iter()
            .all(|r| r.rows.iter().all(|x| x.lateral_jerk.is_none()))
    );
    check_replay(&dir, &folder.scenario).unwrap();
    greyhound_sim::plots::write_plots(&dir, None).unwrap();
    greyhound_sim::report::write_report(&dir, true).unwrap();
    for name in greyhound_sim::plots::PLOT_FILES {
        assert!(dir.join("plots").join(name).is_file(), "{name}");
    }
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.contains("<th>peak jerk (m/s³)</th>"));
    let result = &html[html.find("<h2>Result").unwrap()..html.find("<h2>This race beside").unwrap()];
    // One row per runner (a fallen one's with its class), after the header.
    let rows: Vec<&str> = result
        .lines()
        .filter(|l| l.starts_with("<tr") && !l.starts_with("<tr><th>"))
        .collect();
    assert_eq!(rows.len(), 8);
    // No jerk in the summary: `-` in both jerk cells.
    assert!(rows.iter().all(|r| r.contains("<td>-</td><td>-</td>")), "{}", rows[0]);
    std::fs::remove_dir_all(dir).unwrap();
}
