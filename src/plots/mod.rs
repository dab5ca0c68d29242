//! The paper's figures as plots of one race (paper section 4, Figs. 1-17),
//! drawn with plotters into PNG files of 1200×800 px from the race folder's
//! own files. Text uses the DejaVu Sans TTF kept in `assets/fonts/` (through
//! ab_glyph), so plots render the same on a bare machine.

mod charts;
mod kinds;

pub use charts::{PLOT_FILES, PLOT_SIZE, write_plots};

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

/// Writes `dir/compare.png`: each metric's paired difference B − A with its
/// 95 % interval, one bar per metric.
pub fn write_compare_plot(
    dir: &std::path::Path,
    title: &str,
    rows: &[crate::batch::CompareRow],
) -> Result<(), crate::error::SimError> {
    use plotters::prelude::*;
    ensure_font();
    let bars: Vec<(String, f64, f64, f64)> = rows
        .iter()
        .map(|r| (r.metric.clone(), r.difference.value, r.difference.lo, r.difference.hi))
        .collect();
    let size = charts::PLOT_SIZE;
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        let fail = |e: &dyn std::fmt::Display| crate::error::SimError::Runtime(format!("plot compare.png: {e}"));
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        kinds::interval_bars(&root, title, &bars).map_err(|e| fail(&e))?;
        root.present().map_err(|e| fail(&e))?;
    }
    let out = crate::output::OutputDir::prepare(dir, true)?;
    let mut file = out.create("compare.png")?;
    let encoder = image::codecs::png::PngEncoder::new(file.writer());
    image::ImageEncoder::write_image(encoder, &buf, size.0, size.1, image::ExtendedColorType::Rgb8)
        .map_err(|e| crate::error::SimError::Runtime(format!("compare.png: {e}")))?;
    file.commit()
}
