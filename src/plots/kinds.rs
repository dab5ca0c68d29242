//! The two kinds of chart the plots use: time series and scatter with a
//! fitted line.

use crate::figures::{pearson, slope};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::Pos;

/// A drawing area of the bitmap backend.
pub type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
/// What drawing a chart returns.
pub type DrawResult = Result<(), Box<dyn std::error::Error>>;
/// One line: legend label (empty: no legend entry), colour, width (px), points.
pub type Series = (String, RGBColor, u32, Vec<(f64, f64)>);

/// A legend entry's mark: a short thick line in `colour`.
pub fn legend_line(colour: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3))
}

/// Draws the legend box every chart uses (translucent white, black border)
/// with labels of `font_px` px.
pub fn draw_legend<'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, CT>,
    font_px: u32,
) -> DrawResult {
    draw_legend_at(chart, font_px, SeriesLabelPosition::MiddleRight)
}

/// [`draw_legend`] at `position` (the track map puts it in the infield,
/// clear of the paths).
pub fn draw_legend_at<'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, CT>,
    font_px: u32,
    position: SeriesLabelPosition,
) -> DrawResult {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", font_px))
        .draw()?;
    Ok(())
}

/// Draws `text` (14 px) at pixel `at` of `area`, anchored at `anchor`:
/// category names placed by hand, level with their bars, where the mesh
/// would put its labels at round values.
pub fn draw_name(area: &Area, text: &str, at: (i32, i32), anchor: Pos) -> DrawResult {
    let style = TextStyle::from(("sans-serif", 14).into_font()).pos(anchor);
    area.draw(&Text::new(text.to_string(), at, style))?;
    Ok(())
}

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
            s.label(label.as_str()).legend(legend_line(c));
        }
    }
    if series.iter().any(|s| !s.0.is_empty()) {
        draw_legend(&mut chart, 16)?;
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
        .legend(legend_line(RED));
    draw_legend(&mut chart, 16)?;
    Ok(())
}
