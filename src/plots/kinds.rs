//! The two kinds of chart the plots use: time series and scatter with a
//! fitted line.

use crate::figures::{pearson, slope};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A drawing area of the bitmap backend.
pub type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
/// What drawing a chart returns.
pub type DrawResult = Result<(), Box<dyn std::error::Error>>;
/// One line: legend label (empty: no legend entry), colour, width (px), points.
pub type Series = (String, RGBColor, u32, Vec<(f64, f64)>);

/// A time-series chart of `series`, with the time intervals `shade` shaded.
pub fn line_chart(area: &Area, title: &str, y_label: &str, series: &[Series], shade: &[(f64, f64)]) -> DrawResult {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (_, _, _, pts) in series {
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let pad = 0.05 * (y1 - y0).max(1e-6);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 26))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(y_label)
        .label_style(("sans-serif", 16))
        .draw()?;
    for &(a, b) in shade {
        chart.draw_series(std::iter::once(Rectangle::new(
            [(a, y0 - pad), (b, y1 + pad)],
            RGBColor(255, 200, 120).mix(0.25).filled(),
        )))?;
    }
    for (label, colour, width, pts) in series {
        let c = *colour;
        let s = chart.draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(*width)))?;
        if !label.is_empty() {
            s.label(label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3)));
        }
    }
    if series.iter().any(|s| !s.0.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()?;
    }
    Ok(())
}

/// A scatter of `pts` with its least-squares line and Pearson r.
pub fn scatter(area: &Area, title: &str, x_label: &str, y_label: &str, pts: &[(f64, f64)]) -> DrawResult {
    let xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
    let ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
    let (x0, x1) = xs.iter().fold((f64::MAX, f64::MIN), |a, &v| (a.0.min(v), a.1.max(v)));
    let (y0, y1) = ys.iter().fold((f64::MAX, f64::MIN), |a, &v| (a.0.min(v), a.1.max(v)));
    let (b, r) = (slope(&xs, &ys), pearson(&xs, &ys));
    let (mx, my) = (
        xs.iter().sum::<f64>() / xs.len() as f64,
        ys.iter().sum::<f64>() / ys.len() as f64,
    );
    let a = my - b * mx;
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{title} (r = {r:.2})"), ("sans-serif", 26))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1.max(x0 + 1e-6), y0..y1.max(y0 + 1e-6))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 16))
        .draw()?;
    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 2, BLUE.mix(0.4).filled())))?;
    chart
        .draw_series(LineSeries::new(
            [(x0, a + b * x0), (x1, a + b * x1)],
            RED.stroke_width(3),
        ))?
        .label(format!("fit: y = {a:.2} + {b:.3} x"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(3)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()?;
    Ok(())
}
