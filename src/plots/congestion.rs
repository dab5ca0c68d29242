//! `congestion.png`: the race's bumps and checks by track section (one
//! pair of bars per section of the track, in chain order) and by race time
//! (2 s bins).

use super::charts::PlotInput;
use super::kinds::{Area, DrawResult, draw_legend, draw_name};
use crate::sim::components::EventKind;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Width of one time bin, s.
const BIN: f64 = 2.0;

/// Draws `congestion.png`.
pub(super) fn congestion(p: &PlotInput, area: &Area) -> DrawResult {
    // One title over both panels: a half-width caption would be cut.
    let area = area.titled(&p.title("Congestion"), ("sans-serif", 22))?;
    let (left, right) = area.split_horizontally(600);
    by_section(p, &left)?;
    by_time(p, &right)
}

/// The left panel: bumps and checks per section.
fn by_section(p: &PlotInput, left: &Area) -> DrawResult {
    let events = &p.folder.events;
    let names: Vec<&str> = p.track.sections().iter().map(|s| s.name).collect();
    let count = |kind: EventKind, sec: &str| events.iter().filter(|e| e.kind == kind && e.section == sec).count();
    let max = names
        .iter()
        .map(|s| count(EventKind::Bump, s).max(count(EventKind::Check, s)))
        .max()
        .unwrap_or(0)
        .max(1);
    let mut chart = ChartBuilder::on(left)
        .caption("By section", ("sans-serif", 18))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..names.len() as f64, 0.0..(max as f64 * 1.2))?;
    // The mesh would label round x values (only some of the sections):
    // each section is named under its own pair of bars.
    chart
        .configure_mesh()
        .x_labels(0)
        .disable_x_mesh()
        .y_desc("events")
        .label_style(("sans-serif", 14))
        .draw()?;
    for (i, s) in names.iter().enumerate() {
        let (b, c) = (count(EventKind::Bump, s) as f64, count(EventKind::Check, s) as f64);
        let x = i as f64;
        chart.draw_series([Rectangle::new([(x + 0.1, 0.0), (x + 0.45, b)], RED.filled())])?;
        chart.draw_series([Rectangle::new([(x + 0.55, 0.0), (x + 0.9, c)], BLUE.filled())])?;
        let (px, py) = chart.backend_coord(&(x + 0.5, 0.0));
        draw_name(
            left,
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
    Ok(())
}

/// The right panel: bumps and checks per 2 s of race time.
fn by_time(p: &PlotInput, right: &Area) -> DrawResult {
    let end = p.folder.race.last().map_or(1.0, |r| r.t).max(1.0);
    let bins = (end / BIN).ceil() as usize;
    let mut hist = vec![(0usize, 0usize); bins.max(1)];
    for e in &p.folder.events {
        let bin = ((e.time / BIN) as usize).min(hist.len() - 1);
        match e.kind {
            EventKind::Bump => hist[bin].0 += 1,
            // The congestion plot's other kinds come with the contact model.
            EventKind::Check | EventKind::Crowd | EventKind::Fall => hist[bin].1 += 1,
        }
    }
    let hmax = hist.iter().map(|h| h.0.max(h.1)).max().unwrap_or(0).max(1);
    let mut chart = ChartBuilder::on(right)
        .caption("By time (2 s bins)", ("sans-serif", 18))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..(bins as f64 * BIN), 0.0..(hmax as f64 * 1.2))?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("events")
        .label_style(("sans-serif", 14))
        .draw()?;
    for (i, (b, c)) in hist.iter().enumerate() {
        let x = i as f64 * BIN;
        chart.draw_series([Rectangle::new([(x + 0.1, 0.0), (x + 0.95, *b as f64)], RED.filled())])?;
        chart.draw_series([Rectangle::new([(x + 1.05, 0.0), (x + 1.9, *c as f64)], BLUE.filled())])?;
    }
    Ok(())
}
