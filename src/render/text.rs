//! The replay's text: glyphs of the embedded DejaVu Sans TTF
//! (`assets/fonts/DejaVuSans.ttf`, as the plots use) rasterised once per
//! renderer with `ab_glyph` into an atlas, antialiased (each texel's alpha
//! is the glyph's coverage of that pixel), and drawn as textured quads on
//! whole pixels, so a glyph's pixels are exactly its rasterised coverage.
//!
//! Three sizes, scaled with the frame height (sizes at 720 px):
//! [`TextSize::Title`] 22 px (the race clock), [`TextSize::Body`] 17 px
//! (the board and the splits), [`TextSize::Label`] 14 px (runner numbers
//! and incident labels).

use super::atlas_layout::{ATLAS_SIDE, SOLID_BLOCK};
use super::mesh::{Mesh, Rgba};
use super::view::View;
use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use glam::DVec2;

/// The font, embedded.
const TTF: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Empty texels between glyphs, so linear sampling never bleeds.
const GAP: u32 = 2;

/// The characters in the atlas: printable ASCII and a few more.
fn charset() -> impl Iterator<Item = char> {
    (' '..='~').chain(['·', '–', '×', '°', '…'])
}

/// One of the replay's text sizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TextSize {
    /// The race clock.
    Title = 0,
    /// The board, the splits, the distance to go.
    Body = 1,
    /// Runner numbers and incident labels.
    Label = 2,
}

/// Pixel size of each [`TextSize`] at a 720 px frame, and the smallest used
/// on small frames.
const SIZES_720: [(f64, f64); 3] = [(22.0, 10.0), (17.0, 9.0), (14.0, 8.0)];

/// One rasterised glyph.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlyphBox {
    /// The character.
    pub ch: char,
    /// Top-left of its bitmap in the atlas, px.
    pub atlas: (u32, u32),
    /// Bitmap width and height, px (0 for a space).
    pub size: (u32, u32),
    /// Offset of the bitmap's top-left from the pen (on the baseline), px,
    /// y down.
    pub offset: (i32, i32),
    /// Advance of the pen, px.
    pub advance: f64,
}

/// Metrics and glyphs of one size.
#[derive(Debug, Clone)]
struct SizeGlyphs {
    px: f64,
    ascent: f64,
    descent: f64,
    glyphs: Vec<GlyphBox>,
}

/// The glyphs of every text size for one frame height, and the atlas
/// texture they are in (RGBA8, white, alpha = coverage).
#[derive(Debug, Clone)]
pub struct Atlas {
    sizes: Vec<SizeGlyphs>,
    /// `ATLAS_SIDE²` RGBA8 texels, top row first.
    pub pixels: Vec<u8>,
}

impl Atlas {
    /// Rasterises the font at the text sizes for frames `frame_height` px
    /// high.
    pub fn new(frame_height: u32) -> Self {
        let font = FontRef::try_from_slice(TTF).expect("the embedded DejaVu Sans parses");
        let side = ATLAS_SIDE as usize;
        let mut pixels = vec![0u8; side * side * 4];
        for y in 0..SOLID_BLOCK as usize {
            for x in 0..SOLID_BLOCK as usize {
                pixels[(y * side + x) * 4..][..4].copy_from_slice(&[255; 4]);
            }
        }
        // Shelf packing, left to right, below the solid block.
        let (mut x, mut y, mut shelf) = (SOLID_BLOCK + GAP, 0u32, SOLID_BLOCK);
        let mut sizes = Vec::new();
        for (at_720, least) in SIZES_720 {
            let px = (at_720 * f64::from(frame_height) / 720.0).round().max(least);
            let scale = PxScale::from(px as f32);
            let scaled = font.as_scaled(scale);
            let mut glyphs = Vec::new();
            for ch in charset() {
                let id = font.glyph_id(ch);
                let advance = f64::from(scaled.h_advance(id));
                let mut g = GlyphBox {
                    ch,
                    atlas: (0, 0),
                    size: (0, 0),
                    offset: (0, 0),
                    advance,
                };
                if let Some(outline) = font.outline_glyph(id.with_scale_and_position(scale, point(0.0, 0.0))) {
                    let b = outline.px_bounds();
                    let (w, h) = ((b.max.x - b.min.x) as u32, (b.max.y - b.min.y) as u32);
                    if x + w + GAP > ATLAS_SIDE {
                        (x, y, shelf) = (0, y + shelf + GAP, 0);
                    }
                    assert!(y + h < ATLAS_SIDE, "the text atlas is full");
                    outline.draw(|gx, gy, coverage| {
                        let at = ((y + gy) as usize * side + (x + gx) as usize) * 4;
                        pixels[at..at + 3].copy_from_slice(&[255; 3]);
                        pixels[at + 3] = (coverage.clamp(0.0, 1.0) * 255.0).round() as u8;
                    });
                    g.atlas = (x, y);
                    g.size = (w, h);
                    g.offset = (b.min.x as i32, b.min.y as i32);
                    x += w + GAP;
                    shelf = shelf.max(h);
                }
                glyphs.push(g);
            }
            sizes.push(SizeGlyphs {
                px,
                ascent: f64::from(scaled.ascent()),
                descent: f64::from(-scaled.descent()),
                glyphs,
            });
        }
        Self { sizes, pixels }
    }

    fn size(&self, size: TextSize) -> &SizeGlyphs {
        &self.sizes[size as usize]
    }

    /// The glyph of `ch` at `size` (a missing character draws as `?`).
    pub fn glyph(&self, size: TextSize, ch: char) -> &GlyphBox {
        let s = self.size(size);
        s.glyphs
            .iter()
            .find(|g| g.ch == ch)
            .or_else(|| s.glyphs.iter().find(|g| g.ch == '?'))
            .expect("`?` is in the atlas")
    }

    /// The font size, px.
    pub fn px(&self, size: TextSize) -> f64 {
        self.size(size).px
    }

    /// Height above the baseline of the tallest glyphs, px.
    pub fn ascent(&self, size: TextSize) -> f64 {
        self.size(size).ascent
    }

    /// Height of a line (ascent + descent), px.
    pub fn line_height(&self, size: TextSize) -> f64 {
        let s = self.size(size);
        (s.ascent + s.descent).ceil()
    }

    /// Width of `text` at `size`, px.
    pub fn width(&self, size: TextSize, text: &str) -> f64 {
        text.chars().map(|c| self.glyph(size, c).advance.round()).sum()
    }

    /// Draws `text` with its pen starting at pixel `pen` (left end of the
    /// baseline; x right, y down from the frame's top-left) seen through
    /// `view`, in `colour`. Glyphs land on whole pixels.
    pub fn draw(&self, mesh: &mut Mesh, view: &View, text: &str, pen: DVec2, size: TextSize, colour: Rgba) {
        let side = f64::from(ATLAS_SIDE);
        let mut x = pen.x.round();
        let baseline = pen.y.round();
        for ch in text.chars() {
            let g = self.glyph(size, ch);
            if g.size.0 > 0 {
                let left = x + f64::from(g.offset.0);
                let top = baseline + f64::from(g.offset.1);
                let (w, h) = (f64::from(g.size.0), f64::from(g.size.1));
                let lo = view.world_of_px(DVec2::new(left, top + h));
                let hi = view.world_of_px(DVec2::new(left + w, top));
                let u0 = [
                    (f64::from(g.atlas.0) / side) as f32,
                    (f64::from(g.atlas.1) / side) as f32,
                ];
                let u1 = [
                    ((f64::from(g.atlas.0) + w) / side) as f32,
                    ((f64::from(g.atlas.1) + h) / side) as f32,
                ];
                mesh.textured_rect(lo, hi, u0, u1, colour);
            }
            x += g.advance.round();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyphs_are_antialiased_coverage_and_sizes_scale_with_the_frame() {
        let atlas = Atlas::new(720);
        assert_eq!(atlas.px(TextSize::Title), 22.0);
        assert_eq!(Atlas::new(1080).px(TextSize::Body), 26.0);
        // Small frames keep a legible floor.
        assert_eq!(Atlas::new(170).px(TextSize::Label), 8.0);
        // `g` descends below the baseline, `T` sits on it, `.` is small.
        let g = atlas.glyph(TextSize::Body, 'g');
        assert!(g.offset.1 < 0 && g.offset.1 + g.size.1 as i32 > 2, "{g:?}");
        let t = atlas.glyph(TextSize::Body, 'T');
        assert!((t.offset.1 + t.size.1 as i32).abs() <= 1 && t.size.1 >= 11, "{t:?}");
        // Coverage has edge values between 0 and 255 (antialiased).
        let side = ATLAS_SIDE as usize;
        let alpha = |x: u32, y: u32| atlas.pixels[(y as usize * side + x as usize) * 4 + 3];
        let (mut full, mut partial) = (0, 0);
        for yy in 0..g.size.1 {
            for xx in 0..g.size.0 {
                match alpha(g.atlas.0 + xx, g.atlas.1 + yy) {
                    200..=255 => full += 1,
                    0 => {}
                    _ => partial += 1,
                }
            }
        }
        assert!(full > 5 && partial > 10, "full {full}, partial {partial}");
        // The solid block is opaque white.
        assert_eq!(&atlas.pixels[..4], &[255; 4]);
        // Proportional widths: `W` wider than `i`; a missing character is `?`.
        assert!(atlas.width(TextSize::Body, "W") > 2.0 * atlas.width(TextSize::Body, "i"));
        assert_eq!(atlas.glyph(TextSize::Body, '€').ch, '?');
    }
}
