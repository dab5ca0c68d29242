//! One function per plot, listed in `PLOTS`, and [`write_plots`] that
//! reads the race folder once and writes every plot of the table.

use super::congestion::congestion;
use super::input::{PlotInput, Runner, rug};
use super::kinds::{Area, DrawResult, draw_legend_at, legend_line, line_chart, scatter};
use super::{ensure_font, write_png};
use crate::error::SimError;
use crate::output::OutputDir;
use crate::race_folder::RaceFolder;
use crate::track::{RailKind, SectionKind, Track};
use plotters::prelude::*;
use std::path::Path;

/// Size of every plot, px.
pub const PLOT_SIZE: (u32, u32) = (1200, 800);

/// Draws one plot of the race onto a white area of [`PLOT_SIZE`].
pub(super) type PlotFn = fn(&PlotInput, &Area) -> DrawResult;

/// Every plot: its file name in `DIR/plots/` and the function that draws
/// it, in the order they are written (and shown in `report.html`).
pub(super) const PLOTS: [(&str, PlotFn); 11] = [
    ("paths.png", paths),
    ("speed.png", speed),
    ("yaw_rate.png", yaw_rate),
    ("lateral_jerk.png", lateral_jerk),
    ("lure_speed.png", lure_speed),
    ("lure_separation.png", lure_separation),
    ("centroid_distance.png", centroid_distance),
    ("lure_mean_distance.png", lure_mean_distance),
    ("lure_speed_vs_separation.png", lure_speed_vs_separation),
    ("separation_vs_mean_distance.png", separation_vs_mean_distance),
    ("congestion.png", congestion),
];

/// The files [`write_plots`] writes into `DIR/plots/` (the names in `PLOTS`).
pub const PLOT_FILES: [&str; PLOTS.len()] = {
    let mut names = [""; PLOTS.len()];
    let mut i = 0;
    while i < PLOTS.len() {
        names[i] = PLOTS[i].0;
        i += 1;
    }
    names
};

fn zip(a: &[f64], b: &[f64]) -> Vec<(f64, f64)> {
    a.iter().copied().zip(b.iter().copied()).collect()
}

/// Writes every plot of the race in `dir` into `dir/plots/`; `focus_box`
/// is the runner highlighted in the yaw-rate plot (default: the winner).
pub fn write_plots(dir: &Path, focus_box: Option<usize>) -> Result<(), SimError> {
    ensure_font();
    let folder = RaceFolder::read(dir)?;
    let count = folder.scenario.runners.count;
    let focus = focus_box.unwrap_or(folder.winner_box().unwrap_or(1));
    if !(1..=count).contains(&focus) {
        return Err(crate::error::InputError::field(
            "command line",
            "--focus-box",
            format!("box {focus} is not in the race"),
            format!("1..={count}"),
        )
        .into());
    }
    let runners = folder
        .runners
        .iter()
        .map(|r| Runner {
            box_number: r.box_number,
            colour: rug(&folder.scenario, r.box_number),
            t: r.series(|row| row.t),
            x: r.series(|row| row.position.x),
            y: r.series(|row| row.position.y),
            speed: r.series(|row| row.speed),
            yaw: r.series(|row| row.yaw_rate),
            jerk: r.series(|row| row.lateral_jerk),
            section: r.series(|row| row.section),
        })
        .collect();
    let input = PlotInput {
        track: Track::new(&folder.scenario.track),
        folder,
        runners,
        focus,
    };
    let out = OutputDir::prepare(dir, true)?.subdir("plots")?;
    for (name, plot) in PLOTS {
        write_png(&out, name, |area| plot(&input, area))?;
    }
    Ok(())
}

/// `paths.png` (Fig. 1): every runner's path inside the rail and fence.
fn paths(p: &PlotInput, area: &Area) -> DrawResult {
    let (lo, hi) = p.track.rails().bounds();
    let (x0, x1, y0, y1) = (lo.x, hi.x, lo.y, hi.y);
    let mut chart = ChartBuilder::on(area)
        .caption(p.title("Paths (Fig. 1)"), ("sans-serif", 26))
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
        let mut line: Vec<(f64, f64)> = p
            .track
            .rails()
            .points()
            .iter()
            .filter(|pt| pt.rail == rail)
            .map(|pt| (pt.position.x, pt.position.y))
            .collect();
        line.push(line[0]);
        chart.draw_series(LineSeries::new(line, BLACK.stroke_width(2)))?;
    }
    for r in &p.runners {
        let c = r.colour;
        chart
            .draw_series(LineSeries::new(zip(&r.x, &r.y), c.stroke_width(2)))?
            .label(format!("box {}", r.box_number))
            .legend(legend_line(c));
    }
    draw_legend_at(&mut chart, 16, SeriesLabelPosition::MiddleMiddle)?;
    Ok(())
}

/// `speed.png` (Figs. 2-3): every runner's speed.
fn speed(p: &PlotInput, area: &Area) -> DrawResult {
    line_chart(
        area,
        &p.title("Speed (Figs. 2-3)"),
        "speed (m/s)",
        &p.by_box(&|r| zip(&r.t, &r.speed)),
        &[],
    )
}

/// `yaw_rate.png` (Figs. 4-5): the focus runner's yaw rate over the
/// others' in grey, its time on the bends shaded.
fn yaw_rate(p: &PlotInput, area: &Area) -> DrawResult {
    let f = &p.runners[p.focus - 1];
    let on_bend = |name: &str| {
        p.track
            .sections()
            .iter()
            .any(|s| s.name == name && s.kind == SectionKind::Bend)
    };
    let mut bends = Vec::new();
    let mut start = None;
    for (i, s) in f.section.iter().enumerate() {
        match (on_bend(s), start) {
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
    let mut series: Vec<_> = p
        .runners
        .iter()
        .filter(|r| r.box_number != p.focus)
        .map(|r| (String::new(), RGBColor(0xc8, 0xc8, 0xc8), 1, zip(&r.t, &r.yaw)))
        .collect();
    series.push((format!("box {}", p.focus), f.colour, 3, zip(&f.t, &f.yaw)));
    line_chart(
        area,
        &p.title("Yaw rate, bends shaded (Figs. 4-5)"),
        "yaw rate (rad/s)",
        &series,
        &bends,
    )
}

/// `lateral_jerk.png`: every runner's lateral jerk (`sim::jerk`) against
/// the moment it belongs to, half a stride before the tick that recorded
/// it; a folder written before the column has an empty chart that says so.
fn lateral_jerk(p: &PlotInput, area: &Area) -> DrawResult {
    let s = &p.folder.scenario;
    let max_ticks = (s.simulation.time_limit / s.simulation.dt).ceil() as u64;
    let n = crate::sim::jerk::stride_ticks(s.model.stride_frequency, s.simulation.dt, max_ticks);
    let shift = 0.5 * n as f64 * s.simulation.dt;
    let series = p.by_box(&|r| {
        (r.t.iter().zip(&r.jerk))
            .filter_map(|(&t, j)| j.map(|j| (t - shift, j)))
            .filter(|&(t, _)| t >= 0.0)
            .collect()
    });
    let recorded = series.iter().any(|s| !s.3.is_empty());
    let what = if recorded {
        "Lateral jerk d(v·ω)/dt, centred over one stride"
    } else {
        "Lateral jerk (not recorded in this race folder)"
    };
    line_chart(area, &p.title(what), "lateral jerk (m/s³)", &series, &[])
}

/// `lure_speed.png` (Figs. 6-7).
fn lure_speed(p: &PlotInput, area: &Area) -> DrawResult {
    let title = p.title("Lure speed (Figs. 6-7)");
    line_chart(area, &title, "speed (m/s)", &p.lure_line("lure", |l| l.speed), &[])
}

/// `lure_separation.png` (Figs. 8-9).
fn lure_separation(p: &PlotInput, area: &Area) -> DrawResult {
    let title = p.title("Lure separation from the leader (Figs. 8-9)");
    line_chart(
        area,
        &title,
        "separation (m)",
        &p.lure_line("lure", |l| l.separation),
        &[],
    )
}

/// `centroid_distance.png` (Figs. 10-11).
fn centroid_distance(p: &PlotInput, area: &Area) -> DrawResult {
    let title = p.title("Mean distance from the pack centroid (Figs. 10-11)");
    line_chart(
        area,
        &title,
        "distance (m)",
        &p.race_line("pack", |r| r.centroid_mean_dist),
        &[],
    )
}

/// `lure_mean_distance.png` (Figs. 12-13).
fn lure_mean_distance(p: &PlotInput, area: &Area) -> DrawResult {
    let title = p.title("Mean distance from the lure (Figs. 12-13)");
    line_chart(
        area,
        &title,
        "distance (m)",
        &p.race_line("pack", |r| r.lure_mean_dist),
        &[],
    )
}

/// `lure_speed_vs_separation.png` (Figs. 14-15).
fn lure_speed_vs_separation(p: &PlotInput, area: &Area) -> DrawResult {
    let lure = &p.folder.lure;
    let sep: Vec<f64> = lure.iter().map(|l| l.separation).collect();
    let speed: Vec<f64> = lure.iter().map(|l| l.speed).collect();
    scatter(
        area,
        &p.title("Lure speed vs separation, t > 3 s (Figs. 14-15)"),
        "separation (m)",
        "lure speed (m/s)",
        &p.after(3.0, &sep, &speed),
    )
}

/// `separation_vs_mean_distance.png` (Figs. 16-17).
fn separation_vs_mean_distance(p: &PlotInput, area: &Area) -> DrawResult {
    let sep: Vec<f64> = p.folder.lure.iter().map(|l| l.separation).collect();
    let mean: Vec<f64> = p.folder.race.iter().map(|r| r.lure_mean_dist).collect();
    scatter(
        area,
        &p.title("Separation vs mean distance from lure, t > 2 s (Figs. 16-17)"),
        "separation (m)",
        "mean distance from lure (m)",
        &p.after(2.0, &sep, &mean),
    )
}
