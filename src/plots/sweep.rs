//! `sweep.png`: one response curve per metric over a sweep's points, the x
//! axis the first varied field with its unit, each point's mean with its
//! 95 % interval as a band (per point, not simultaneous); with more than
//! one axis, one curve per combination of the other axes' values.

use super::ensure_font;
use super::kinds::{Area, DrawResult, draw_legend_at, legend_line};
use crate::error::SimError;
use crate::output::OutputDir;
use plotters::prelude::*;

/// One curve: its label and its points `(x, mean, lo, hi)`.
pub type Curve = (String, Vec<(f64, f64, f64, f64)>);

/// One panel: the metric, its unit, its curves.
pub type Panel = (String, &'static str, Vec<Curve>);

/// Panels per row of the image.
const COLUMNS: u32 = 3;
/// One panel's size, px.
const PANEL: (u32, u32) = (560, 340);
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
    (COLUMNS * PANEL.0, rows * PANEL.1 + 50)
}

/// Writes `sweep.png` into `out`: `panels` under `title`, the x axis
/// described by `x_desc`.
pub fn write_sweep_plot(out: &OutputDir, title: &str, x_desc: &str, panels: &[Panel]) -> Result<(), SimError> {
    ensure_font();
    let size = sweep_plot_size(panels.len());
    let fail = |e: &dyn std::fmt::Display| SimError::Runtime(format!("plot sweep.png: {e}"));
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        let drawn: DrawResult = (|| {
            root.fill(&WHITE)?;
            let body = root.titled(title, ("sans-serif", 24))?;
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

/// The x and y extent of `curves` (intervals included), padded.
fn extent(curves: &[Curve]) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (_, pts) in curves {
        for &(x, m, lo, hi) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            for y in [m, lo, hi].into_iter().filter(|y| y.is_finite()) {
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    if x0 > x1 {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    if y0 > y1 {
        (y0, y1) = (0.0, 1.0);
    }
    let xpad = if x1 > x0 {
        0.04 * (x1 - x0)
    } else {
        0.5_f64.max(0.1 * x0.abs())
    };
    let ypad = 0.08 * (y1 - y0).max(1e-3);
    ((x0 - xpad, x1 + xpad), (y0 - ypad, y1 + ypad))
}

fn draw_panel(area: &Area, x_desc: &str, (metric, unit, curves): &Panel) -> DrawResult {
    let ((x0, x1), (y0, y1)) = extent(curves);
    let mut chart = ChartBuilder::on(area)
        .caption(metric, ("sans-serif", 17))
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(62)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(*unit)
        .x_labels(6)
        .y_labels(6)
        .label_style(("sans-serif", 13))
        .draw()?;
    for (i, (label, pts)) in curves.iter().enumerate() {
        let c = COLOURS[i % COLOURS.len()];
        let finite: Vec<_> = pts.iter().filter(|p| p.2.is_finite() && p.3.is_finite()).collect();
        // The interval band: the upper ends forward, the lower ends back.
        let band: Vec<(f64, f64)> = finite
            .iter()
            .map(|p| (p.0, p.3))
            .chain(finite.iter().rev().map(|p| (p.0, p.2)))
            .collect();
        if band.len() >= 4 {
            chart.draw_series([Polygon::new(band, c.mix(0.18).filled())])?;
        }
        for p in &finite {
            chart.draw_series([PathElement::new(vec![(p.0, p.2), (p.0, p.3)], c.stroke_width(1))])?;
        }
        let line = pts.iter().filter(|p| p.1.is_finite()).map(|p| (p.0, p.1));
        let s = chart.draw_series(LineSeries::new(line.clone(), c.stroke_width(2)))?;
        if !label.is_empty() {
            s.label(label.as_str()).legend(legend_line(c));
        }
        chart.draw_series(line.map(|p| Circle::new(p, 3, c.filled())))?;
    }
    if curves.len() > 1 {
        draw_legend_at(&mut chart, 12, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}
