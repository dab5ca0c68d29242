//! The paper's figures as plots of one race (paper section 4, Figs. 1-17),
//! drawn with plotters into PNG files of 1200×800 px from the race folder's
//! own files. Text uses the DejaVu Sans TTF kept in `assets/fonts/` (through
//! ab_glyph), so plots render the same on a bare machine. The race's plots
//! are listed in one table (`charts::PLOTS`), one function each.

mod charts;
mod compare;
mod congestion;
mod input;
mod kinds;
mod sweep;

pub use charts::{PLOT_FILES, PLOT_SIZE, write_plots};
pub use compare::write_compare_plot;
pub use sweep::{Curve, CurvePoint, Panel, sweep_plot_size, write_sweep_plot};

use crate::error::SimError;
use crate::output::OutputDir;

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
    write_png_sized(out, name, PLOT_SIZE, draw)
}

/// [`write_png`] for a plot of `size` (width, height) px.
fn write_png_sized(
    out: &OutputDir,
    name: &str,
    size: (u32, u32),
    draw: impl FnOnce(&kinds::Area) -> kinds::DrawResult,
) -> Result<(), SimError> {
    let fail = |e: &dyn std::fmt::Display| SimError::Runtime(format!("plot {name}: {e}"));
    let buf = render(size, draw).map_err(|e| fail(&e))?;
    let mut file = out.create(name)?;
    let encoder = image::codecs::png::PngEncoder::new(file.writer());
    image::ImageEncoder::write_image(encoder, &buf, size.0, size.1, image::ExtendedColorType::Rgb8)
        .map_err(|e| fail(&e))?;
    file.commit()
}

/// Draws one plot of `size` on white with `draw`: its RGB pixels, row by
/// row.
fn render(
    size: (u32, u32),
    draw: impl FnOnce(&kinds::Area) -> kinds::DrawResult,
) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    Ok(buf)
}
