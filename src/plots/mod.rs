//! The paper's figures as plots of one race (paper section 4, Figs. 1-17),
//! drawn with plotters into PNG files of 1200×800 px from the race folder's
//! own files. Text uses the DejaVu Sans TTF kept in `assets/fonts/` (through
//! ab_glyph), so plots render the same on a bare machine. The race's plots
//! are listed in one table (`charts::PLOTS`), one function each.

mod charts;
mod congestion;
mod kinds;

pub use charts::{PLOT_FILES, PLOT_SIZE, write_plots};

use crate::error::SimError;
use crate::output::OutputDir;
use std::path::Path;

use plotters::style::{FontStyle, register_font};
use std::sync::Once;

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the embedded font as `sans-serif` (once per process).
fn ensure_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is embedded and known to parse; a failure would show as
        // missing text, caught by the plot tests.
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Draws one plot of [`PLOT_SIZE`] on white with `draw` and writes it into
/// `out` as the PNG `name`.
fn write_png(
    out: &OutputDir,
    name: &str,
    draw: impl FnOnce(&kinds::Area) -> kinds::DrawResult,
) -> Result<(), SimError> {
    use plotters::prelude::*;
    let fail = |e: &dyn std::fmt::Display| SimError::Runtime(format!("plot {name}: {e}"));
    let mut buf = vec![0u8; (PLOT_SIZE.0 * PLOT_SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, PLOT_SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        draw(&root).map_err(|e| fail(&e))?;
        root.present().map_err(|e| fail(&e))?;
    }
    let mut file = out.create(name)?;
    let encoder = image::codecs::png::PngEncoder::new(file.writer());
    image::ImageEncoder::write_image(encoder, &buf, PLOT_SIZE.0, PLOT_SIZE.1, image::ExtendedColorType::Rgb8)
        .map_err(|e| fail(&e))?;
    file.commit()
}

/// Writes `dir/compare.png`: each metric's paired difference B − A with its
/// 95 % interval, one bar per metric.
pub fn write_compare_plot(dir: &Path, title: &str, rows: &[crate::batch::CompareRow]) -> Result<(), SimError> {
    ensure_font();
    let bars: Vec<(String, f64, f64, f64)> = rows
        .iter()
        .map(|r| (r.metric.clone(), r.difference.value, r.difference.lo, r.difference.hi))
        .collect();
    let out = OutputDir::prepare(dir, true)?;
    write_png(&out, "compare.png", |root| kinds::interval_bars(root, title, &bars))
}
