//! `sweep.png`: one panel per metric over a sweep's points, the x axis the
//! first varied field with its unit. What a panel answers first is the
//! *paired* difference of each point from point 0 on common seeds, with its
//! 95 % interval as a band (per point, not simultaneous), against a dashed
//! zero line: two points whose own intervals overlap can still differ
//! clearly, and only the paired interval shows it (issue #39, point 1).
//! Each point's own mean is the secondary view: a grey dashed line on the
//! right-hand axis. With more than one axis, one curve per combination of
//! the other axes' values.

use super::ensure_font;
use super::kinds::{Area, DrawResult, draw_legend_at, legend_line};
use crate::error::SimError;
use crate::output::OutputDir;
use plotters::prelude::*;

/// One point of a curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// The first axis's value.
    pub x: f64,
    /// The paired difference from point 0: value, interval low and high.
    pub difference: (f64, f64, f64),
    /// The point's own mean.
    pub mean: f64,
}

/// One curve: its label and its points.
pub type Curve = (String, Vec<CurvePoint>);

/// One panel: the metric, its unit, its curves.
pub type Panel = (String, &'static str, Vec<Curve>);

/// Panels per row of the image.
const COLUMNS: u32 = 3;
/// One panel's size, px.
const PANEL: (u32, u32) = (560, 340);
/// The secondary view's colour: each point's own mean.
const GREY: RGBColor = RGBColor(120, 120, 120);
/// The curves' colours, in order.
const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// The image size for `panels` panels, px.
pub fn sweep_plot_size(panels: usize) -> (u32, u32) {
    let rows = (panels as u32).div_ceil(COLUMNS).max(1);
    (COLUMNS * PANEL.0, rows * PANEL.1 + 75)
}

/// Writes `sweep.png` into `out`: `panels` under `titles` (a title, then a
/// smaller line: every setting the sweep gave its points), the x axis
/// described by `x_desc`.
pub fn write_sweep_plot(out: &OutputDir, titles: (&str, &str), x_desc: &str, panels: &[Panel]) -> Result<(), SimError> {
    ensure_font();
    let size = sweep_plot_size(panels.len());
    let fail = |e: &dyn std::fmt::Display| SimError::Runtime(format!("plot sweep.png: {e}"));
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        let drawn: DrawResult = (|| {
            root.fill(&WHITE)?;
            let body = root.titled(titles.0, ("sans-serif", 24))?;
            let body = body.titled(titles.1, ("sans-serif", 15))?;
            let rows = (panels.len() as u32).div_ceil(COLUMNS).max(1) as usize;
            for (area, panel) in body.split_evenly((rows, COLUMNS as usize)).iter().zip(panels) {
                draw_panel(area, x_desc, panel)?;
            }
            root.present()?;
            Ok(())
        })();
        drawn.map_err(|e| fail(&e))?;
    }
    let mut file = out.create("sweep.png")?;
    let encoder = image::codecs::png::PngEncoder::new(file.writer());
    image::ImageEncoder::write_image(encoder, &buf, size.0, size.1, image::ExtendedColorType::Rgb8)
        .map_err(|e| fail(&e))?;
    file.commit()
}

/// The padded extent of `values` (finite ones), with `include` in it.
fn padded(values: impl Iterator<Item = f64>, include: Option<f64>) -> (f64, f64) {
    let (mut lo, mut hi) = include.map_or((f64::MAX, f64::MIN), |z| (z, z));
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    let pad = 0.08 * (hi - lo).max(1e-3);
    (lo - pad, hi + pad)
}

/// The x extent of `curves`, padded.
fn x_extent(curves: &[Curve]) -> (f64, f64) {
    let xs = || curves.iter().flat_map(|c| c.1.iter().map(|p| p.x));
    let (x0, x1) = (xs().fold(f64::MAX, f64::min), xs().fold(f64::MIN, f64::max));
    if x0 > x1 {
        return (0.0, 1.0);
    }
    let pad = if x1 > x0 {
        0.04 * (x1 - x0)
    } else {
        0.5_f64.max(0.1 * x0.abs())
    };
    (x0 - pad, x1 + pad)
}

/// A panel's ranges: x, the differences' (0 included) and the means'.
type Ranges = ((f64, f64), (f64, f64), (f64, f64));

fn ranges(curves: &[Curve]) -> Ranges {
    let points = || curves.iter().flat_map(|c| c.1.iter());
    let differences = padded(
        points().flat_map(|p| [p.difference.0, p.difference.1, p.difference.2]),
        Some(0.0),
    );
    (x_extent(curves), differences, padded(points().map(|p| p.mean), None))
}

fn draw_panel(area: &Area, x_desc: &str, (metric, unit, curves): &Panel) -> DrawResult {
    let ((x0, x1), (y0, y1), (m0, m1)) = ranges(curves);
    let mut chart = ChartBuilder::on(area)
        .caption(metric, ("sans-serif", 17))
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(62)
        .right_y_label_area_size(56)
        .build_cartesian_2d(x0..x1, y0..y1)?
        .set_secondary_coord(x0..x1, m0..m1);
    let y_desc = if unit.is_empty() {
        "minus point 0".to_string()
    } else {
        format!("minus point 0 ({unit})")
    };
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_labels(6)
        .y_labels(6)
        .max_light_lines(1)
        .label_style(("sans-serif", 13))
        .draw()?;
    chart
        .configure_secondary_axes()
        .y_desc("point mean (grey)")
        .y_labels(5)
        .label_style(("sans-serif", 12).into_font().color(&GREY))
        .draw()?;
    chart.draw_series(DashedLineSeries::new(
        [(x0, 0.0), (x1, 0.0)],
        6,
        4,
        BLACK.stroke_width(1),
    ))?;
    for (i, (label, pts)) in curves.iter().enumerate() {
        let c = COLOURS[i % COLOURS.len()];
        let means = pts.iter().filter(|p| p.mean.is_finite()).map(|p| (p.x, p.mean));
        chart.draw_secondary_series(DashedLineSeries::new(
            means.clone(),
            4,
            4,
            GREY.mix(0.8).stroke_width(1),
        ))?;
        chart.draw_secondary_series(means.map(|p| Cross::new(p, 3, GREY.stroke_width(1))))?;
        let finite: Vec<_> = pts
            .iter()
            .filter(|p| p.difference.1.is_finite() && p.difference.2.is_finite())
            .collect();
        // The interval band: the upper ends forward, the lower ends back.
        let band: Vec<(f64, f64)> = finite
            .iter()
            .map(|p| (p.x, p.difference.2))
            .chain(finite.iter().rev().map(|p| (p.x, p.difference.1)))
            .collect();
        if band.len() >= 4 {
            chart.draw_series([Polygon::new(band, c.mix(0.18).filled())])?;
        }
        for p in &finite {
            chart.draw_series([PathElement::new(
                vec![(p.x, p.difference.1), (p.x, p.difference.2)],
                c.stroke_width(1),
            )])?;
        }
        let line = pts
            .iter()
            .filter(|p| p.difference.0.is_finite())
            .map(|p| (p.x, p.difference.0));
        let s = chart.draw_series(LineSeries::new(line.clone(), c.stroke_width(2)))?;
        if !label.is_empty() {
            s.label(label.as_str()).legend(legend_line(c));
        }
        chart.draw_series(line.map(|p| Circle::new(p, 3, c.filled())))?;
    }
    if curves.len() > 1 {
        draw_legend_at(&mut *chart, 12, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}
