//! `compare.png`: the paired differences B − A of a `compare`, one panel
//! per kind of metric (shares: win shares and runners interfered with;
//! times, s; events per race; lateral jerks, m/s³), each on its own scale, so a difference of 0.3 bumps per race and one of 0.02 in a
//! win share are both readable. A kind whose rows differ more than
//! [`SCALE_SPREAD`]-fold in size (falls −0.016 per race beside checks +1.7)
//! is split into panels of like size, each on its own scale.

use super::kinds::{Area, DrawResult, draw_name};
use super::{ensure_font, write_png_sized};
use crate::batch::{CompareRow, MetricKind};
use crate::error::SimError;
use crate::output::OutputDir;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One bar: label, difference, interval low and high ends.
type Bar = (String, f64, f64, f64);

/// The panels in order: the kinds each shows, caption, x-axis description.
const PANELS: [(&[MetricKind], &str, &str); 4] = [
    (
        &[MetricKind::WinShare, MetricKind::Share, MetricKind::Ratio],
        "shares: of races won by each box, of runners interfered with; box fairness",
        "B - A, share (95 % interval)",
    ),
    (&[MetricKind::Time], "times", "B - A, s (95 % interval)"),
    (
        &[MetricKind::Events],
        "events per race: whole race, then first bend",
        "B - A, events per race (95 % interval)",
    ),
    (
        &[MetricKind::Jerk],
        "lateral jerk: mean of the runners' peaks",
        "B - A, m/s^3 (95 % interval)",
    ),
];
/// The most one row's extent (the largest of its difference and interval
/// ends, in size) may be below the largest in its panel: a row smaller
/// than 1/8 of it would be under 13 % of the panel's width, too short to
/// read its interval, so it starts a panel of its own scale.
const SCALE_SPREAD: f64 = 8.0;
/// A panel: caption, x-axis description and its bars.
type Panel = (String, &'static str, Vec<Bar>);
/// Height of a panel's caption, margins and x axis, px.
const PANEL_OVERHEAD: f64 = 90.0;
/// Width of the label column left of each panel's bars, px.
const LABELS: u32 = 260;

/// Writes `dir/compare.png`: each metric's paired difference B − A with its
/// 95 % interval, one bar per metric, in one panel per [`MetricKind`] (and
/// size), under `titles`: the sides compared, then a smaller line (what
/// else the two sides' fields moved).
pub fn write_compare_plot(dir: &Path, titles: (&str, &str), rows: &[CompareRow]) -> Result<(), SimError> {
    ensure_font();
    let out = OutputDir::prepare(dir, true)?;
    let panels = panels(rows);
    write_png_sized(&out, "compare.png", compare_size(&panels), |root| {
        draw(root, titles, &panels)
    })
}

/// Least height of a row of `compare.png`, px: a label line and room apart.
const ROW_HEIGHT: f64 = 30.0;
/// Height of the title and its second line above the panels, px.
const TITLE_HEIGHT: f64 = 65.0;

/// The size of `compare.png`: [`PLOT_SIZE`](super::PLOT_SIZE)'s, taller when
/// its rows need more than that for a label each.
fn compare_size(panels: &[Panel]) -> (u32, u32) {
    let rows: usize = panels.iter().map(|p| p.2.len()).sum();
    let need = TITLE_HEIGHT + PANEL_OVERHEAD * panels.len() as f64 + ROW_HEIGHT * rows as f64;
    (super::PLOT_SIZE.0, super::PLOT_SIZE.1.max(need.ceil() as u32))
}

/// The rows of each kind that has any, with its caption and x description,
/// split into panels of like size ([`SCALE_SPREAD`]).
fn panels(rows: &[CompareRow]) -> Vec<Panel> {
    let mut out = Vec::new();
    for &(kinds, caption, x_desc) in &PANELS {
        let bars: Vec<Bar> = rows
            .iter()
            .filter(|r| kinds.contains(&r.kind))
            .map(|r| (r.metric.clone(), r.difference.value, r.difference.lo, r.difference.hi))
            .collect();
        let groups = by_scale(&bars);
        let n = groups.len();
        for (k, group) in groups.into_iter().enumerate() {
            let caption = if n == 1 {
                caption.to_string()
            } else {
                format!("{caption} ({} of {n}: changes up to {})", k + 1, round_up(group.0))
            };
            out.push((caption, x_desc, group.1));
        }
    }
    out
}

/// The size of a bar: the largest of its difference and interval ends, in
/// size (non-finite ends count as 0).
fn extent(bar: &Bar) -> f64 {
    [bar.1, bar.2, bar.3]
        .into_iter()
        .filter(|x| x.is_finite())
        .fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// `bars` grouped so that no bar's extent is under 1/[`SCALE_SPREAD`] of its
/// group's largest, largest group first, each group's bars in their order;
/// with each group its largest extent.
fn by_scale(bars: &[Bar]) -> Vec<(f64, Vec<Bar>)> {
    let mut sizes: Vec<f64> = bars.iter().map(extent).collect();
    sizes.sort_by(|a, b| b.total_cmp(a));
    // Each group's largest extent, from the top down.
    let mut tops: Vec<f64> = Vec::new();
    for s in sizes {
        if tops.last().is_none_or(|&t| s < t / SCALE_SPREAD && s > 0.0) {
            tops.push(s);
        }
    }
    let group_of = |e: f64| tops.iter().rposition(|&t| e <= t).unwrap_or(0);
    let mut groups: Vec<(f64, Vec<Bar>)> = tops.iter().map(|&t| (t, Vec::new())).collect();
    for bar in bars {
        groups[group_of(extent(bar))].1.push(bar.clone());
    }
    groups.retain(|g| !g.1.is_empty());
    groups
}

/// `x` rounded up to two significant figures, as text.
fn round_up(x: f64) -> String {
    if x <= 0.0 || !x.is_finite() {
        return "0".into();
    }
    let step = 10f64.powf(x.log10().floor() - 1.0);
    let v = (x / step).ceil() * step;
    format!("{}", (v * 1e6).round() / 1e6)
}

/// The title, then the panels stacked, each as tall as its overhead plus
/// an equal height per row.
fn draw(root: &Area, titles: (&str, &str), panels: &[Panel]) -> DrawResult {
    let body = root.titled(titles.0, ("sans-serif", 24))?;
    let body = if titles.1.is_empty() {
        body
    } else {
        body.titled(titles.1, ("sans-serif", 15))?
    };
    let height = f64::from(body.dim_in_pixel().1);
    let rows: usize = panels.iter().map(|p| p.2.len()).sum();
    let per_row = (height - PANEL_OVERHEAD * panels.len() as f64) / rows.max(1) as f64;
    let mut breaks = Vec::new();
    let mut y = 0.0;
    for p in &panels[..panels.len().saturating_sub(1)] {
        y += PANEL_OVERHEAD + per_row * p.2.len() as f64;
        breaks.push(y.round() as i32);
    }
    for (area, (caption, x_desc, bars)) in body
        .split_by_breakpoints::<i32, i32, _, _>([], breaks)
        .iter()
        .zip(panels)
    {
        panel(root, area, caption, x_desc, bars)?;
    }
    Ok(())
}

/// Horizontal bars of `bars` with their interval whiskers on `area`, on a
/// scale of their own that always includes 0; each row's name is written
/// on `root` level with its bar.
fn panel(root: &Area, area: &Area, caption: &str, x_desc: &str, bars: &[Bar]) -> DrawResult {
    let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
    let lo = bars
        .iter()
        .map(|r| finite(r.2).min(finite(r.1)))
        .fold(0.0_f64, f64::min);
    let hi = bars
        .iter()
        .map(|r| finite(r.3).max(finite(r.1)))
        .fold(0.0_f64, f64::max);
    let pad = 0.1 * (hi - lo).max(1e-3);
    let n = bars.len();
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(8)
        .margin_left(20)
        .x_label_area_size(40)
        .y_label_area_size(LABELS)
        .build_cartesian_2d((lo - pad)..(hi + pad), 0.0..n as f64)?;
    // The mesh would put its y labels at round numbers, between rows and
    // only every other one: each row's name is drawn level with its bar.
    chart
        .configure_mesh()
        .y_labels(0)
        .disable_y_mesh()
        .x_labels(8)
        .x_desc(x_desc)
        .label_style(("sans-serif", 14))
        .draw()?;
    chart.draw_series(LineSeries::new([(0.0, 0.0), (0.0, n as f64)], BLACK.stroke_width(1)))?;
    for (i, r) in bars.iter().enumerate() {
        // The first row at the top.
        let y = (n - 1 - i) as f64 + 0.5;
        chart.draw_series([Rectangle::new([(0.0, y - 0.3), (r.1, y + 0.3)], BLUE.mix(0.6).filled())])?;
        chart.draw_series(LineSeries::new([(r.2, y), (r.3, y)], BLACK.stroke_width(2)))?;
        let (x, y) = chart.backend_coord(&(lo - pad, y));
        draw_name(root, &r.0, (x - 10, y), Pos::new(HPos::Right, VPos::Center))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::Estimate;

    fn row(metric: &str, kind: MetricKind, d: f64) -> CompareRow {
        CompareRow {
            metric: metric.into(),
            kind,
            a: 0.0,
            b: d,
            difference: Estimate {
                value: d,
                lo: d - 0.1 * d.abs(),
                hi: d + 0.1 * d.abs(),
            },
        }
    }

    #[test]
    fn rows_of_unlike_size_get_panels_of_their_own_scale() {
        // Issue #39 point 3: falls −0.016 per race beside checks +1.7 on
        // one axis leaves the falls' bar invisible.
        let rows = vec![
            row("checks per race", MetricKind::Events, 1.7),
            row("falls per race", MetricKind::Events, -0.016),
            row("bumps per race", MetricKind::Events, 0.9),
            row("first-bend falls per race", MetricKind::Events, 0.01),
            row("winning time (s)", MetricKind::Time, -0.3),
        ];
        let panels = panels(&rows);
        let names: Vec<Vec<&str>> = panels
            .iter()
            .map(|p| p.2.iter().map(|b| b.0.as_str()).collect())
            .collect();
        assert_eq!(
            names,
            [
                vec!["winning time (s)"],
                vec!["checks per race", "bumps per race"],
                vec!["falls per race", "first-bend falls per race"],
            ]
        );
        assert!(panels[1].0.contains("1 of 2: changes up to 1.9"), "{}", panels[1].0);
        assert!(panels[2].0.contains("2 of 2: changes up to 0.018"), "{}", panels[2].0);
        // Within a panel no bar is under 1/8 of the largest.
        for p in &panels {
            let top = p.2.iter().map(extent).fold(0.0, f64::max);
            assert!(p.2.iter().all(|b| extent(b) >= top / SCALE_SPREAD), "{}", p.0);
        }
    }

    #[test]
    fn every_panel_has_its_own_scale() {
        // Win shares differing by 0.02, a time by 0.3 s, events by 4 per
        // race, jerks by 1.5 m/s³: on one axis the win-share bars would be 0.5 % of the
        // events' and invisible. Each panel's bars fill its own width.
        let mut rows: Vec<CompareRow> = (1..=8)
            .map(|b| row(&format!("win share box {b}"), MetricKind::WinShare, 0.02))
            .collect();
        rows.push(row("winning time (s)", MetricKind::Time, -0.3));
        rows.extend((0..8).map(|i| row(&format!("events {i}"), MetricKind::Events, 4.0)));
        rows.extend((0..2).map(|i| row(&format!("jerk {i}"), MetricKind::Jerk, -1.5)));
        let panels = panels(&rows);
        assert_eq!(panels.iter().map(|p| p.2.len()).collect::<Vec<_>>(), [8, 1, 8, 2]);
        ensure_font();
        let buf = super::super::render(super::super::PLOT_SIZE, |root| {
            draw(root, ("test", "derived geometry B - A: none"), &panels)
        })
        .unwrap();
        let (w, h) = (super::super::PLOT_SIZE.0 as usize, super::super::PLOT_SIZE.1 as usize);
        // The bars' fill (blue at 60 % on white): the longest blue run of
        // each pixel row, and the bars as groups of rows with a long run.
        let blue_run = |y: usize| {
            let (mut best, mut run) = (0, 0);
            for x in 0..w {
                let p = &buf[3 * (y * w + x)..3 * (y * w + x) + 3];
                run = if p[2] > 200 && p[0] < 160 && p[1] < 160 {
                    run + 1
                } else {
                    0
                };
                best = usize::max(best, run);
            }
            best
        };
        let runs: Vec<usize> = (0..h).map(blue_run).collect();
        let bars = (1..h).filter(|&y| runs[y] >= 400 && runs[y - 1] < 400).count();
        assert_eq!(bars, rows.len(), "bars at least 400 px long");
    }
}
