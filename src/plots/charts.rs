//! One function per plot, and [`write_plots`] that writes them all.

use super::ensure_font;
use crate::error::SimError;
use crate::figures::Table;
use crate::output::OutputDir;
use crate::scenario::{Scenario, parse_colour};
use crate::track::{RailKind, Track};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// Size of every plot, px.
pub const PLOT_SIZE: (u32, u32) = (1200, 800);

/// The files [`write_plots`] writes into `DIR/plots/`.
pub const PLOT_FILES: [&str; 10] = [
    "paths.png",
    "speed.png",
    "yaw_rate.png",
    "lure_speed.png",
    "lure_separation.png",
    "centroid_distance.png",
    "lure_mean_distance.png",
    "lure_speed_vs_separation.png",
    "separation_vs_mean_distance.png",
    "congestion.png",
];

use super::kinds::{
    Area, DrawResult, Series, draw_legend, draw_legend_at, draw_name, legend_line, line_chart, scatter,
};

fn err(name: &str, e: impl std::fmt::Display) -> SimError {
    SimError::Runtime(format!("plot {name}: {e}"))
}

/// A runner's series.
struct Runner {
    box_number: usize,
    colour: RGBColor,
    t: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    speed: Vec<f64>,
    yaw: Vec<f64>,
    section: Vec<String>,
}

fn rug(scenario: &Scenario, box_number: usize) -> RGBColor {
    let rugs = &scenario.render.rugs;
    let c = parse_colour(&rugs[(box_number - 1) % rugs.len()].colour).unwrap_or([128, 128, 128]);
    // A white rug would vanish on a white plot: draw it light grey.
    if c.iter().all(|&v| v > 0xe0) {
        RGBColor(0xb0, 0xb0, 0xb0)
    } else {
        RGBColor(c[0], c[1], c[2])
    }
}

/// Writes every plot of the race in `dir` into `dir/plots/`; `focus_box`
/// is the runner highlighted in the yaw-rate plot (default: the winner).
pub fn write_plots(dir: &Path, focus_box: Option<usize>) -> Result<(), SimError> {
    ensure_font();
    let scenario = crate::scenario::load_file(&dir.join("scenario.toml"))?;
    let runners_t = Table::read(&dir.join("runners.csv"), &["section"])?;
    let race = Table::read(&dir.join("race.csv"), &[])?;
    let lure = Table::read(&dir.join("lure.csv"), &[])?;
    let events = Table::read(&dir.join("events.csv"), &["kind", "section", "box_b"])?;
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("summary.json")).map_err(|e| SimError::io(&dir.join("summary.json"), e))?,
    )
    .map_err(|e| SimError::Runtime(format!("summary.json: {e}")))?;
    let winner = summary["runners"]
        .as_array()
        .and_then(|rs| rs.iter().find(|r| r["place"] == 1))
        .and_then(|r| r["box"].as_u64())
        .unwrap_or(1) as usize;
    let count = scenario.runners.count;
    let focus = focus_box.unwrap_or(winner);
    if !(1..=count).contains(&focus) {
        return Err(crate::error::InputError::field(
            "command line",
            "--focus-box",
            format!("box {focus} is not in the race"),
            format!("1..={count}"),
        )
        .into());
    }
    let mut runners: Vec<Runner> = (1..=count)
        .map(|b| Runner {
            box_number: b,
            colour: rug(&scenario, b),
            t: vec![],
            x: vec![],
            y: vec![],
            speed: vec![],
            yaw: vec![],
            section: vec![],
        })
        .collect();
    let sections = runners_t.text("section");
    for (i, b) in runners_t.col("box").iter().enumerate() {
        let r = &mut runners[*b as usize - 1];
        r.t.push(runners_t.col("t")[i]);
        r.x.push(runners_t.col("x")[i]);
        r.y.push(runners_t.col("y")[i]);
        r.speed.push(runners_t.col("speed")[i]);
        r.yaw.push(runners_t.col("yaw_rate")[i]);
        r.section.push(sections[i].clone());
    }
    let out = OutputDir::prepare(&dir.join("plots"), true)?;
    let title = |what: &str| format!("{what} - {}, seed {}", scenario.name, scenario.simulation.seed);
    let by_box = |f: &dyn Fn(&Runner) -> Vec<(f64, f64)>| -> Vec<Series> {
        runners
            .iter()
            .map(|r| (format!("box {}", r.box_number), r.colour, 2, f(r)))
            .collect()
    };
    let lt = lure.col("t");
    let rt = race.col("t");
    let zip = |a: &[f64], b: &[f64]| a.iter().copied().zip(b.iter().copied()).collect::<Vec<_>>();
    let track = Track::new(&scenario.track);
    let draw = |name: &str, f: &dyn Fn(&Area) -> DrawResult| -> Result<(), SimError> {
        let mut buf = vec![0u8; (PLOT_SIZE.0 * PLOT_SIZE.1 * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, PLOT_SIZE).into_drawing_area();
            root.fill(&WHITE).map_err(|e| err(name, e))?;
            f(&root).map_err(|e| err(name, e))?;
            root.present().map_err(|e| err(name, e))?;
        }
        let mut file = out.create(name)?;
        let encoder = image::codecs::png::PngEncoder::new(file.writer());
        image::ImageEncoder::write_image(encoder, &buf, PLOT_SIZE.0, PLOT_SIZE.1, image::ExtendedColorType::Rgb8)
            .map_err(|e| err(name, e))?;
        file.commit()
    };
    draw("paths.png", &|area| {
        let (lo, hi) = track.rails().bounds();
        let (x0, x1, y0, y1) = (lo.x, hi.x, lo.y, hi.y);
        let mut chart = ChartBuilder::on(area)
            .caption(title("Paths (Fig. 1)"), ("sans-serif", 26))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d((x0 - 5.0)..(x1 + 5.0), (y0 - 5.0)..(y1 + 5.0))?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(("sans-serif", 16))
            .draw()?;
        for rail in [RailKind::Inside, RailKind::Fence] {
            let mut line: Vec<(f64, f64)> = track
                .rails()
                .points()
                .iter()
                .filter(|p| p.rail == rail)
                .map(|p| (p.position.x, p.position.y))
                .collect();
            line.push(line[0]);
            chart.draw_series(LineSeries::new(line, BLACK.stroke_width(2)))?;
        }
        for r in &runners {
            let c = r.colour;
            chart
                .draw_series(LineSeries::new(zip(&r.x, &r.y), c.stroke_width(2)))?
                .label(format!("box {}", r.box_number))
                .legend(legend_line(c));
        }
        draw_legend_at(&mut chart, 16, SeriesLabelPosition::MiddleMiddle)?;
        Ok(())
    })?;
    draw("speed.png", &|a| {
        line_chart(
            a,
            &title("Speed (Figs. 2-3)"),
            "speed (m/s)",
            &by_box(&|r| zip(&r.t, &r.speed)),
            &[],
        )
    })?;
    let f = &runners[focus - 1];
    let mut bends = Vec::new();
    let mut start = None;
    for (i, s) in f.section.iter().enumerate() {
        let on = s.ends_with("bend");
        match (on, start) {
            (true, None) => start = Some(f.t[i]),
            (false, Some(t0)) => {
                bends.push((t0, f.t[i]));
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(t0), Some(&t1)) = (start, f.t.last()) {
        bends.push((t0, t1));
    }
    draw("yaw_rate.png", &|a| {
        let mut series: Vec<_> = runners
            .iter()
            .filter(|r| r.box_number != focus)
            .map(|r| (String::new(), RGBColor(0xc8, 0xc8, 0xc8), 1, zip(&r.t, &r.yaw)))
            .collect();
        series.push((format!("box {focus}"), f.colour, 3, zip(&f.t, &f.yaw)));
        line_chart(
            a,
            &title("Yaw rate, bends shaded (Figs. 4-5)"),
            "yaw rate (rad/s)",
            &series,
            &bends,
        )
    })?;
    let one = |label: &str, y: Vec<(f64, f64)>| vec![(label.to_string(), BLUE, 2, y)];
    draw("lure_speed.png", &|a| {
        line_chart(
            a,
            &title("Lure speed (Figs. 6-7)"),
            "speed (m/s)",
            &one("lure", zip(lt, lure.col("speed"))),
            &[],
        )
    })?;
    draw("lure_separation.png", &|a| {
        line_chart(
            a,
            &title("Lure separation from the leader (Figs. 8-9)"),
            "separation (m)",
            &one("lure", zip(lt, lure.col("separation"))),
            &[],
        )
    })?;
    draw("centroid_distance.png", &|a| {
        line_chart(
            a,
            &title("Mean distance from the pack centroid (Figs. 10-11)"),
            "distance (m)",
            &one("pack", zip(rt, race.col("centroid_mean_dist"))),
            &[],
        )
    })?;
    draw("lure_mean_distance.png", &|a| {
        line_chart(
            a,
            &title("Mean distance from the lure (Figs. 12-13)"),
            "distance (m)",
            &one("pack", zip(rt, race.col("lure_mean_dist"))),
            &[],
        )
    })?;
    let after = |t0: f64, a: &[f64], b: &[f64]| -> Vec<(f64, f64)> {
        (0..lt.len()).filter(|&i| lt[i] > t0).map(|i| (a[i], b[i])).collect()
    };
    draw("lure_speed_vs_separation.png", &|a| {
        scatter(
            a,
            &title("Lure speed vs separation, t > 3 s (Figs. 14-15)"),
            "separation (m)",
            "lure speed (m/s)",
            &after(3.0, lure.col("separation"), lure.col("speed")),
        )
    })?;
    draw("separation_vs_mean_distance.png", &|a| {
        scatter(
            a,
            &title("Separation vs mean distance from lure, t > 2 s (Figs. 16-17)"),
            "separation (m)",
            "mean distance from lure (m)",
            &after(2.0, lure.col("separation"), race.col("lure_mean_dist")),
        )
    })?;
    draw("congestion.png", &|area| {
        // One title over both panels: a half-width caption would be cut.
        let area = area.titled(&title("Congestion"), ("sans-serif", 22))?;
        let (left, right) = area.split_horizontally(600);
        let kinds = events.text("kind");
        let secs = events.text("section");
        let names = ["home_straight", "first_bend", "back_straight", "second_bend"];
        let count = |kind: &str, sec: &str| kinds.iter().zip(secs).filter(|(k, s)| *k == kind && *s == sec).count();
        let max = names
            .iter()
            .map(|s| count("bump", s).max(count("check", s)))
            .max()
            .unwrap_or(0)
            .max(1);
        let mut chart = ChartBuilder::on(&left)
            .caption("By section", ("sans-serif", 18))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..4.0, 0.0..(max as f64 * 1.2))?;
        // The mesh would label round x values (two of the four sections):
        // each section is named under its own pair of bars.
        chart
            .configure_mesh()
            .x_labels(0)
            .disable_x_mesh()
            .y_desc("events")
            .label_style(("sans-serif", 14))
            .draw()?;
        for (i, s) in names.iter().enumerate() {
            let (b, c) = (count("bump", s) as f64, count("check", s) as f64);
            let x = i as f64;
            chart.draw_series([Rectangle::new([(x + 0.1, 0.0), (x + 0.45, b)], RED.filled())])?;
            chart.draw_series([Rectangle::new([(x + 0.55, 0.0), (x + 0.9, c)], BLUE.filled())])?;
            let (px, py) = chart.backend_coord(&(x + 0.5, 0.0));
            draw_name(
                &left,
                &s.replace('_', " "),
                (px, py + 8),
                Pos::new(HPos::Center, VPos::Top),
            )?;
        }
        chart
            .draw_series([Rectangle::new([(0.0, 0.0), (0.0, 0.0)], RED.filled())])?
            .label("bumps")
            .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], RED.filled()));
        chart
            .draw_series([Rectangle::new([(0.0, 0.0), (0.0, 0.0)], BLUE.filled())])?
            .label("checks")
            .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], BLUE.filled()));
        draw_legend(&mut chart, 14)?;
        let et = events.col("t");
        let end = rt.last().copied().unwrap_or(1.0).max(1.0);
        let bins = (end / 2.0).ceil() as usize;
        let mut hist = vec![(0usize, 0usize); bins.max(1)];
        for (i, k) in kinds.iter().enumerate() {
            let bin = ((et[i] / 2.0) as usize).min(hist.len() - 1);
            if k == "bump" {
                hist[bin].0 += 1
            } else {
                hist[bin].1 += 1
            }
        }
        let hmax = hist.iter().map(|h| h.0.max(h.1)).max().unwrap_or(0).max(1);
        let mut chart = ChartBuilder::on(&right)
            .caption("By time (2 s bins)", ("sans-serif", 18))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..(bins as f64 * 2.0), 0.0..(hmax as f64 * 1.2))?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("events")
            .label_style(("sans-serif", 14))
            .draw()?;
        for (i, (b, c)) in hist.iter().enumerate() {
            let x = i as f64 * 2.0;
            chart.draw_series([Rectangle::new([(x + 0.1, 0.0), (x + 0.95, *b as f64)], RED.filled())])?;
            chart.draw_series([Rectangle::new([(x + 1.05, 0.0), (x + 1.9, *c as f64)], BLUE.filled())])?;
        }
        Ok(())
    })?;
    Ok(())
}
