//! The HUD's bitmap font: 5×7 pixel glyphs read from
//! `assets/fonts/font5x7.txt` (embedded), drawn as small quads, so text
//! needs no system font and renders the same everywhere.

use super::mesh::{Mesh, Rgba};
use glam::DVec2;
use std::collections::HashMap;
use std::sync::OnceLock;

const FONT: &str = include_str!("../../assets/fonts/font5x7.txt");

/// Glyph width and height in cells.
pub const GLYPH: (usize, usize) = (5, 7);

fn glyphs() -> &'static HashMap<char, [u8; 7]> {
    static GLYPHS: OnceLock<HashMap<char, [u8; 7]>> = OnceLock::new();
    GLYPHS.get_or_init(|| {
        let mut map = HashMap::new();
        let mut lines = FONT.lines().filter(|l| !l.starts_with('#') || l.len() == 5);
        while let Some(line) = lines.next() {
            let Some(c) = line.strip_prefix("glyph ").and_then(|r| r.chars().next()) else {
                continue;
            };
            let mut rows = [0u8; 7];
            for row in &mut rows {
                let bits = lines.next().unwrap_or(".....");
                *row = bits.chars().fold(0, |acc, ch| (acc << 1) | u8::from(ch == '#'));
            }
            map.insert(c, rows);
        }
        map
    })
}

/// Draws `text` with its top-left corner at `origin`, one cell `cell` m
/// wide (cells are square), in `colour`. `up` is the screen's up direction
/// in world units and `right` its right direction, so text stays upright
/// whatever the camera.
pub fn draw_text(mesh: &mut Mesh, text: &str, origin: DVec2, cell: f64, right: DVec2, up: DVec2, colour: Rgba) {
    let mut pen = origin;
    for ch in text.chars() {
        if let Some(rows) = glyphs().get(&ch.to_ascii_uppercase()) {
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..GLYPH.0 {
                    if bits & (1 << (GLYPH.0 - 1 - col)) != 0 {
                        let p = pen + right * (col as f64 * cell) - up * (r as f64 * cell);
                        mesh.quad(p, p + right * cell, p + right * cell - up * cell, p - up * cell, colour);
                    }
                }
            }
        }
        pen += right * ((GLYPH.0 + 1) as f64 * cell);
    }
}

/// Width of `text` in cells.
pub fn text_cells(text: &str) -> usize {
    text.chars().count() * (GLYPH.0 + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_font_has_digits_and_the_hud_letters() {
        for c in "0123456789.:/-+ ABCDEFGHIKLMNOPRSTUVWXY".chars() {
            assert!(glyphs().contains_key(&c), "glyph `{c}` missing");
        }
        // `1` has 7 lit rows and 10 cells in all.
        let one = glyphs()[&'1'];
        assert_eq!(one.iter().map(|r| r.count_ones()).sum::<u32>(), 10);
    }
}
