//! The Inspector of `report.html` (issue #27) in headless Chromium: at a
//! deep link (`#t=..&runner=..`) its panel shows the numbers of
//! `runners.csv` for that tick to 2 decimals, every factor's among them, a
//! time between ticks snaps to the nearest and says so; a click on a
//! runner's drawn position selects it, the arrow keys step, an incident
//! mark jumps to its tick with its runner chosen, the slider scrubs; a
//! screenshot has each runner's pixels where `runners.csv` puts it; the
//! page has no script errors and the report stays under 6 MB;
//! `race --no-inspector` leaves it out.

use std::collections::HashMap;
use std::path::Path;

mod common;
use common::{bin, chromium_dom_url, chromium_screenshot, ok, scratch};

/// `runners.csv` of `dir`: its header's columns and its rows by (tick, box).
struct Runners {
    columns: HashMap<String, usize>,
    rows: HashMap<(u64, u64), Vec<String>>,
    names: Vec<String>,
}

impl Runners {
    fn read(dir: &Path) -> Self {
        let text = std::fs::read_to_string(dir.join("runners.csv")).unwrap();
        let mut lines = text.lines();
        let names: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
        let columns = names.iter().enumerate().map(|(i, n)| (n.clone(), i)).collect();
        let rows = lines
            .map(|l| {
                let cells: Vec<String> = l.split(',').map(str::to_string).collect();
                ((cells[0].parse().unwrap(), cells[2].parse().unwrap()), cells)
            })
            .collect();
        Self { columns, rows, names }
    }

    fn cell(&self, tick: u64, runner: u64, column: &str) -> &str {
        &self.rows[&(tick, runner)][self.columns[column]]
    }

    /// The factor columns' names (`stride`, ...), from the header.
    fn factors(&self) -> Vec<String> {
        self.names
            .iter()
            .filter_map(|n| n.strip_suffix("_x"))
            .filter(|n| self.columns.contains_key(&format!("{n}_y")))
            .map(str::to_string)
            .collect()
    }
}

/// Whether `shown` is the 6-decimal `csv` text to 2 decimals (either way at
/// an exact tie, which JavaScript and Rust round differently).
/// A negative that rounds to zero is shown as 0.00.
fn same_to_2(shown: &str, csv: &str) -> bool {
    let v: f64 = csv.parse().unwrap();
    let tie = csv.ends_with("5000");
    let two = |x: f64| {
        let s = format!("{x:.2}");
        if s == "-0.00" { "0.00".to_string() } else { s }
    };
    shown == two(v) || (tie && (shown == two(v + 1e-9) || shown == two(v - 1e-9)))
}

/// The page at `fragment`: its DOM and the panel's `data-field` cells.
fn page(dir: &Path, fragment: &str) -> (String, HashMap<String, String>) {
    let url = format!("file://{}#{fragment}", dir.join("report.html").display());
    let dom = chromium_dom_url(&url, &dir.join("profile"));
    assert!(
        dom.contains("data-inspector-ready=\"1\""),
        "{fragment}: not ready: {}",
        &dom[..dom.len().min(500)]
    );
    assert!(
        dom.contains("data-errors=\"0\"") && !dom.contains("data-inspector-error=\""),
        "{fragment}: script errors"
    );
    let start = dom.find("id=\"gi-panel\"").expect("the panel");
    let panel = &dom[start..start + dom[start..].find("</div>").unwrap()];
    let mut cells = HashMap::new();
    for part in panel.split("<td data-").skip(1) {
        let (key, rest) = part.split_once("=\"").unwrap();
        let (name, rest) = rest.split_once("\">").unwrap();
        let value = rest.split('<').next().unwrap();
        cells.insert(format!("{key}:{name}"), value.to_string());
    }
    (dom, cells)
}

fn race(dir: &Path, extra: &[&str]) {
    ok(bin().args(["race", "--out"]).arg(dir).args(extra).output().unwrap());
}

#[test]
fn a_deep_link_shows_runners_csv_for_that_tick_and_a_time_between_ticks_snaps() {
    let dir = scratch("deep");
    race(&dir, &[]);
    let size = std::fs::metadata(dir.join("report.html")).unwrap().len();
    assert!(size < 6_000_000, "report.html is {size} bytes");
    let csv = Runners::read(&dir);
    let factors = csv.factors();
    assert!(factors.len() >= 9, "{factors:?}");
    for (t, runner) in [("5.00", 3), ("12.34", 1), ("20.00", 8), ("27.50", 5)] {
        let (_, cells) = page(&dir, &format!("t={t}&runner={runner}"));
        let tick = (t.parse::<f64>().unwrap() * 100.0).round() as u64;
        assert_eq!(cells["field:tick"], tick.to_string(), "t={t}");
        assert_eq!(cells["field:t"], t);
        assert!(cells["field:box"].starts_with(&runner.to_string()));
        for (field, column) in [
            ("x", "x"),
            ("y", "y"),
            ("speed", "speed"),
            ("heading", "heading"),
            ("yaw_rate", "yaw_rate"),
            ("lateral_jerk", "lateral_jerk"),
            ("distance", "distance"),
            ("rail_offset", "rail_offset"),
        ] {
            let (shown, file) = (&cells[&format!("field:{field}")], csv.cell(tick, runner, column));
            assert!(
                same_to_2(shown, file),
                "t={t} runner {runner} {field}: shown {shown}, runners.csv {file}"
            );
        }
        assert_eq!(cells["field:section"], csv.cell(tick, runner, "section"));
        // Whom it perceives: runners.csv's bit mask, bit b - 1 for box b.
        let mask: u64 = csv.cell(tick, runner, "perceived").parse().unwrap();
        let seen: Vec<String> = (1..=8)
            .filter(|b| mask & (1 << (b - 1)) != 0)
            .map(|b| format!("box {b}"))
            .collect();
        let want = if seen.is_empty() {
            "none".to_string()
        } else {
            seen.join(", ")
        };
        assert_eq!(cells["field:perceived"], want, "t={t} runner {runner}");
        let (mut sx, mut sy) = (0.0, 0.0);
        for f in &factors {
            for axis in ["x", "y"] {
                let file = csv.cell(tick, runner, &format!("{f}_{axis}"));
                let shown = &cells[&format!("factor-{axis}:{f}")];
                assert!(
                    same_to_2(shown, file),
                    "t={t} runner {runner} {f}_{axis}: {shown} vs {file}"
                );
            }
            sx += csv.cell(tick, runner, &format!("{f}_x")).parse::<f64>().unwrap();
            sy += csv.cell(tick, runner, &format!("{f}_y")).parse::<f64>().unwrap();
        }
        let sum: (f64, f64) = (
            cells["field:sum_x"].parse().unwrap(),
            cells["field:sum_y"].parse().unwrap(),
        );
        assert!(
            (sum.0 - sx).abs() <= 0.0051 && (sum.1 - sy).abs() <= 0.0051,
            "sum {sum:?} vs {sx}, {sy}"
        );
    }
    // Between recorded ticks: the nearest, and the panel says which.
    let (dom, cells) = page(&dir, "t=5.003&runner=2");
    assert_eq!(cells["field:tick"], "500");
    assert!(
        dom.contains("t = 5.003 s is not a recorded tick: showing the nearest, tick 500"),
        "no snap note"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn do_perceived_draws_whom_a_runner_perceives_where_it_sees_them() {
    // Issue #39 point 6: who a runner perceives, on the page. At 5 s (the
    // field entering the first bend) the runner perceiving the most others.
    let dir = scratch("perceived");
    race(&dir, &[]);
    let csv = Runners::read(&dir);
    let mask = |r: u64| csv.cell(500, r, "perceived").parse::<u64>().unwrap();
    let runner = (1..=8)
        .max_by_key(|&r| (mask(r).count_ones(), std::cmp::Reverse(r)))
        .unwrap();
    assert!(mask(runner) != 0, "someone perceives someone at 5 s");
    let (dom, cells) = page(&dir, &format!("t=5.00&runner={runner}&do=perceived"));
    assert!(
        cells["field:perceived"].starts_with("box "),
        "{:?}",
        cells["field:perceived"]
    );
    let drawn: Vec<(u64, f64, f64)> = attr(&dom, "data-perceived")
        .split(' ')
        .map(|d| {
            let p: Vec<&str> = d.split(':').collect();
            (p[0].parse().unwrap(), p[1].parse().unwrap(), p[2].parse().unwrap())
        })
        .collect();
    let boxes: Vec<u64> = drawn.iter().map(|d| d.0).collect();
    let want: Vec<u64> = (1..=8).filter(|b| mask(runner) & (1 << (b - 1)) != 0).collect();
    assert_eq!(boxes, want);
    let cell = |tick: u64, r: u64, c: &str| csv.cell(tick, r, c).parse::<f64>().unwrap();
    for (b, x, y) in drawn {
        // Where box b was 0.2 s (the default perception delay, 20 ticks)
        // before, carried forward at its velocity then (to the 3 decimals
        // drawn).
        let (ex, ey) = (
            cell(480, b, "x") + cell(480, b, "vx") * 0.2,
            cell(480, b, "y") + cell(480, b, "vy") * 0.2,
        );
        assert!(
            (x - ex).abs() < 2e-3 && (y - ey).abs() < 2e-3,
            "box {b}: drawn ({x}, {y}), want ({ex}, {ey})"
        );
        // A runner perceives only the others within its avoidance radius
        // (4 m; the estimate is of the tick's start, the row of its end:
        // a tick's run, ~0.2 m, more).
        let d = (x - cell(500, runner, "x")).hypot(y - cell(500, runner, "y"));
        assert!(d < 4.3, "box {b} perceived {d:.2} m away");
    }
    // Off by default: nothing drawn.
    let (dom, _) = page(&dir, &format!("t=5.00&runner={runner}"));
    assert!(!dom.contains("data-perceived="), "drawn without being asked");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_click_on_a_runner_keys_an_incident_mark_and_the_slider_drive_the_page() {
    let dir = scratch("drive");
    race(&dir, &[]);
    let csv = Runners::read(&dir);
    let (dom, _) = page(&dir, "t=5.00");
    let view: Vec<f64> = attr(&dom, "data-view").split(' ').map(|v| v.parse().unwrap()).collect();
    let at = |runner: u64| {
        let x: f64 = csv.cell(500, runner, "x").parse().unwrap();
        let y: f64 = csv.cell(500, runner, "y").parse().unwrap();
        (view[1] + x * view[0], view[2] - y * view[0])
    };
    // The runner furthest from the others, so the click is unambiguous.
    let lonely = (1..=8)
        .max_by(|&a, &b| {
            let gap = |r: u64| {
                (1..=8)
                    .filter(|&q| q != r)
                    .map(|q| ((at(q).0 - at(r).0).powi(2) + (at(q).1 - at(r).1).powi(2)).sqrt())
                    .fold(f64::MAX, f64::min)
            };
            gap(a).total_cmp(&gap(b))
        })
        .unwrap();
    let (x, y) = at(lonely);
    let (_, cells) = page(&dir, &format!("t=5.00&do=click:{x:.1}:{y:.1}"));
    assert!(
        cells["field:box"].starts_with(&lonely.to_string()),
        "clicked box {lonely}: {:?}",
        cells["field:box"]
    );
    let (_, cells) = page(
        &dir,
        "t=5.00&runner=2&do=key:ArrowRight,key:ArrowRight,key:ArrowRight,key:ArrowLeft",
    );
    assert_eq!(cells["field:tick"], "502");
    let (_, cells) = page(&dir, "runner=2&do=slider:1234");
    assert_eq!(cells["field:tick"], "1234");
    // Issue #39 point 6: several do= run in order; a `;` is said on the
    // page, not taken for a separator; zoom centres on the chosen runner.
    let (_, cells) = page(&dir, "t=5.00&runner=2&do=key:ArrowRight&do=key:ArrowRight");
    assert_eq!(cells["field:tick"], "502");
    let (dom, _) = page(&dir, "t=5.00&runner=2&do=key:ArrowRight;key:ArrowRight");
    assert!(dom.contains("separated by commas"), "the `;` said on the page");
    let (dom, _) = page(&dir, "t=5.00&runner=2&do=zoom:6");
    let zoomed: Vec<f64> = attr(&dom, "data-view").split(' ').map(|v| v.parse().unwrap()).collect();
    assert!(zoomed[0] > 3.0 * view[0], "zoomed in: {zoomed:?} vs {view:?}");
    let (x2, y2): (f64, f64) = (
        csv.cell(500, 2, "x").parse().unwrap(),
        csv.cell(500, 2, "y").parse().unwrap(),
    );
    let (cx, cy) = (zoomed[1] + x2 * zoomed[0], zoomed[2] - y2 * zoomed[0]);
    assert!(
        (cx - 480.0).abs() < 1.0 && (cy - 270.0).abs() < 1.0,
        "box 2 at ({cx:.1}, {cy:.1}), not the centre"
    );
    // The first incident of events.csv: its tick, its first runner chosen.
    let events = std::fs::read_to_string(dir.join("events.csv")).unwrap();
    let header: Vec<&str> = events.lines().next().unwrap().split(',').collect();
    let first: Vec<&str> = events
        .lines()
        .nth(1)
        .expect("the default race has incidents")
        .split(',')
        .collect();
    let get = |name: &str| first[header.iter().position(|h| *h == name).unwrap()];
    let (_, cells) = page(&dir, "t=1.00&do=mark:0");
    assert_eq!(cells["field:tick"], get("tick"));
    assert!(cells["field:box"].starts_with(get("box_a")), "{:?}", cells["field:box"]);
    std::fs::remove_dir_all(dir).unwrap();
}

/// The value of the first `name="..."` attribute in `dom`.
fn attr<'a>(dom: &'a str, name: &str) -> &'a str {
    let start = dom.find(&format!("{name}=\"")).unwrap_or_else(|| panic!("no {name}")) + name.len() + 2;
    &dom[start..start + dom[start..].find('"').unwrap()]
}

#[test]
fn a_screenshot_at_a_deep_link_has_each_runner_where_runners_csv_puts_it() {
    let dir = scratch("shot");
    race(&dir, &[]);
    let csv = Runners::read(&dir);
    let xy = |tick: u64, runner: u64| -> (f64, f64) {
        (
            csv.cell(tick, runner, "x").parse().unwrap(),
            csv.cell(tick, runner, "y").parse().unwrap(),
        )
    };
    // The overview's scale (px per m) and the rugs' radius there, px (as
    // the page draws them: at least 5 px).
    let (dom12, _) = page(&dir, "t=12.00");
    let scale: f64 = attr(&dom12, "data-view").split(' ').next().unwrap().parse().unwrap();
    let radius_px = (0.35 * scale).max(5.0);
    // Red (box 1), blue (box 4), green (box 6): rugs unlike the track's
    // colours. Each is looked for at a moment from 3 s on, in tenths of a
    // second, when no rug drawn after its own (the higher boxes) covers its
    // centre.
    let rugs = [
        (1u64, [0xd3, 0x2f, 0x2f]),
        (4, [0x1e, 0x40, 0xc8]),
        (5, [0xfd, 0xd8, 0x35]),
        (6, [0x2e, 0x7d, 0x32]),
        (8, [0xf0, 0x62, 0x92]),
    ];
    let uncovered_at = |runner: u64| {
        (300..3200).step_by(10).find(|&tick| {
            let (x, y) = xy(tick, runner);
            (runner + 1..=8u64).all(|o| (xy(tick, o).0 - x).hypot(xy(tick, o).1 - y) * scale > radius_px + 4.0)
        })
    };
    let looked: Vec<_> = rugs
        .iter()
        .filter_map(|&(runner, rug)| uncovered_at(runner).map(|tick| (runner, rug, tick)))
        .collect();
    // In a tight pack a runner may be under a higher box's rug all race;
    // three of the five are looked for at least.
    assert!(looked.len() >= 3, "{looked:?}");
    for (runner, rug, tick) in looked {
        let at = format!("t={:.2}", tick as f64 / 100.0);
        let (dom, _) = page(&dir, &at);
        let view: Vec<f64> = attr(&dom, "data-view").split(' ').map(|v| v.parse().unwrap()).collect();
        let rect: Vec<f64> = attr(&dom, "data-canvas-rect")
            .split(' ')
            .map(|v| v.parse().unwrap())
            .collect();
        let url = format!("file://{}#{at}", dir.join("report.html").display());
        let png = dir.join(format!("shot-{runner}.png"));
        chromium_screenshot(&url, &png, (1400, 1000), &dir.join(format!("profile-{runner}")));
        let img = image::open(&png).unwrap().to_rgb8();
        let (x, y) = xy(tick, runner);
        let (px, py) = (rect[0] + view[1] + x * view[0], rect[1] + view[2] - y * view[0]);
        let near = |p: &image::Rgb<u8>| p.0.iter().zip(rug).all(|(&a, b)| (i32::from(a) - b).abs() < 24);
        let found = (-2i32..=2).any(|dx| {
            (-2i32..=2).any(|dy| {
                let (qx, qy) = ((px.round() as i32 + dx) as u32, (py.round() as i32 + dy) as u32);
                qx < img.width() && qy < img.height() && near(img.get_pixel(qx, qy))
            })
        });
        assert!(
            found,
            "box {runner} at {at}: no rug pixel within 2 px of ({px:.1}, {py:.1})"
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn no_inspector_leaves_it_out_and_the_default_page_is_self_contained() {
    let dir = scratch("none");
    race(&dir, &["--no-inspector"]);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(!html.contains("id=\"gi-meta\"") && !html.contains("Inspector"));
    let with = scratch("with");
    race(&with, &[]);
    let html = std::fs::read_to_string(with.join("report.html")).unwrap();
    assert!(html.contains("id=\"gi-meta\"") && !html.contains("http://") && !html.contains("https://"));
    std::fs::remove_dir_all(dir).unwrap();
    std::fs::remove_dir_all(with).unwrap();
}

#[test]
fn a_race_too_long_to_embed_keeps_every_kth_row_and_says_so() {
    let dir = scratch("thin");
    race(&dir, &["--no-plots"]);
    let folder = greyhound_sim::race_folder::RaceFolder::read(&dir).unwrap();
    let all = greyhound_sim::inspector::data::pack(&folder);
    assert_eq!((all.meta.every, all.meta.rows), (1, folder.runners[0].rows.len()));
    let budget = (all.meta.rows * all.meta.columns.len() * all.meta.boxes.len()).div_ceil(3);
    let thin = greyhound_sim::inspector::data::pack_within(&folder, budget);
    assert_eq!(thin.meta.every, 3);
    assert_eq!(thin.meta.rows, all.meta.rows.div_ceil(3));
    assert_eq!(thin.meta.ticks[1], all.meta.ticks[3]);
    let html = greyhound_sim::inspector::section_of(&thin);
    assert!(
        html.contains("1 recorded row in 3 is shown (one every 3 ticks)"),
        "no note"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn rows_ticks_apart_say_the_sum_is_one_ticks_and_the_page_works_from_a_web_server() {
    let dir = scratch("served");
    race(&dir, &["--set", "outputs.record_every=5"]);
    let (dom, cells) = page(&dir, "t=5.00&runner=4");
    assert_eq!(cells["field:tick"], "500");
    assert!(
        dom.contains("Rows are 5 ticks apart: the sum is the velocity change of one tick"),
        "no note"
    );
    // The same page from a plain static web server.
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let root = dir.clone();
    std::thread::spawn(move || {
        use std::io::{Read, Write};
        for stream in listener.incoming().flatten() {
            let mut stream = stream;
            let mut buf = [0u8; 4096];
            let n = stream.read(&mut buf).unwrap_or(0);
            let request = String::from_utf8_lossy(&buf[..n]);
            let path = request
                .split_whitespace()
                .nth(1)
                .unwrap_or("/")
                .trim_start_matches('/')
                .to_string();
            let reply = match std::fs::read(root.join(&path)) {
                Ok(body) => {
                    let mut r = format!(
                        "HTTP/1.1 200 OK\r\nContent-Type: text/html; charset=utf-8\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                        body.len()
                    )
                    .into_bytes();
                    r.extend(body);
                    r
                }
                Err(_) => b"HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n".to_vec(),
            };
            let _ = stream.write_all(&reply);
        }
    });
    let url = format!("http://127.0.0.1:{port}/report.html#t=10.00&runner=6");
    let served = chromium_dom_url(&url, &dir.join("profile-http"));
    assert!(
        served.contains("data-inspector-ready=\"1\"") && served.contains("data-errors=\"0\""),
        "served page"
    );
    assert!(
        served.contains("<td data-field=\"tick\">1000</td>"),
        "served page's panel"
    );
    std::fs::remove_dir_all(dir).unwrap();
}
