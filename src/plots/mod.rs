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
