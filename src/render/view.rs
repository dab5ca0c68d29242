//! [`View`]: the rectangle of the world (m) a frame shows, and the
//! conversions between world metres and frame pixels that every part of the
//! renderer draws with.

use glam::DVec2;

/// A view rectangle in world metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Centre, m.
    pub centre: DVec2,
    /// Half width and half height, m.
    pub half_extent: DVec2,
    /// Frame size, px.
    pub pixels: (u32, u32),
}

impl View {
    /// Size of one pixel, m.
    pub fn pixel_size(&self) -> f64 {
        2.0 * self.half_extent.x / f64::from(self.pixels.0)
    }
    /// Side of a text cell for text `scale` times the base size, m: whole
    /// pixels, growing with the frame height (1 px per cell at 240 px).
    pub fn text_cell(&self, scale: f64) -> f64 {
        (scale * f64::from(self.pixels.1) / 240.0).round().max(1.0) * self.pixel_size()
    }
    /// Screen right in world units.
    pub fn right(&self) -> DVec2 {
        DVec2::X
    }
    /// Screen up in world units.
    pub fn up(&self) -> DVec2 {
        DVec2::Y
    }
    /// Top-left corner, m.
    pub fn top_left(&self) -> DVec2 {
        self.centre + DVec2::new(-self.half_extent.x, self.half_extent.y)
    }
    /// The world point (m) at pixel `px` (x right, y down from the frame's
    /// top-left corner; pixel `(i, j)` covers `[i, i+1] × [j, j+1]`).
    pub fn world_of_px(&self, px: DVec2) -> DVec2 {
        let size = self.pixel_size();
        self.top_left() + self.right() * (px.x * size) - self.up() * (px.y * size)
    }
    /// The pixel position of world point `p` (m); the inverse of
    /// [`View::world_of_px`].
    pub fn px_of_world(&self, p: DVec2) -> DVec2 {
        let d = (p - self.top_left()) / self.pixel_size();
        DVec2::new(d.dot(self.right()), -d.dot(self.up()))
    }
    /// Frame width and height, px.
    pub fn frame_px(&self) -> DVec2 {
        DVec2::new(f64::from(self.pixels.0), f64::from(self.pixels.1))
    }
}
