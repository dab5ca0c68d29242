//! CPU tessellation of flat 2D shapes into coloured triangles (world
//! metres, straight-alpha RGBA), for the shape shader. Every vertex also
//! carries a texture coordinate: flat shapes point at the atlas's solid
//! white block ([`SOLID_UV`]), text glyphs at their coverage, and a moving
//! view's track picture at its own texture.

use super::atlas_layout::SOLID_UV;
use bytemuck::{Pod, Zeroable};
use glam::DVec2;

/// One vertex of the shape shader.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// World position, m.
    pub position: [f32; 2],
    /// RGBA, 0-1.
    pub colour: [f32; 4],
    /// Texture coordinate (0-1 across the bound texture); the colour is
    /// multiplied by the texel there.
    pub uv: [f32; 2],
}

/// RGBA colour, 0-1.
pub type Rgba = [f32; 4];

/// An sRGB `#rrggbb` colour as RGBA with alpha `a`.
pub fn rgb(c: [u8; 3], a: f32) -> Rgba {
    [
        f32::from(c[0]) / 255.0,
        f32::from(c[1]) / 255.0,
        f32::from(c[2]) / 255.0,
        a,
    ]
}

/// A growing list of triangles.
#[derive(Debug, Clone, Default)]
pub struct Mesh {
    /// Three vertices per triangle.
    pub vertices: Vec<Vertex>,
}

fn v(p: DVec2, colour: Rgba) -> Vertex {
    Vertex {
        position: [p.x as f32, p.y as f32],
        colour,
        uv: SOLID_UV,
    }
}

impl Mesh {
    /// Removes every triangle, keeping the allocation.
    pub fn clear(&mut self) {
        self.vertices.clear();
    }

    /// One triangle.
    pub fn triangle(&mut self, a: DVec2, b: DVec2, c: DVec2, colour: Rgba) {
        self.vertices.extend([v(a, colour), v(b, colour), v(c, colour)]);
    }

    /// A quadrilateral `a b c d` (in order round it).
    pub fn quad(&mut self, a: DVec2, b: DVec2, c: DVec2, d: DVec2, colour: Rgba) {
        self.triangle(a, b, c, colour);
        self.triangle(a, c, d, colour);
    }

    /// A quadrilateral with one colour per corner.
    pub fn quad_shaded(&mut self, p: [DVec2; 4], c: [Rgba; 4]) {
        self.vertices.extend([v(p[0], c[0]), v(p[1], c[1]), v(p[2], c[2])]);
        self.vertices.extend([v(p[0], c[0]), v(p[2], c[2]), v(p[3], c[3])]);
    }

    /// An axis-aligned textured rectangle: world corners `lo` (bottom
    /// left) and `hi` (top right), texture corners `uv_lo` (at `lo`'s top
    /// left in texture space, v down) to `uv_hi`, tinted `colour`.
    pub fn textured_rect(&mut self, lo: DVec2, hi: DVec2, uv_lo: [f32; 2], uv_hi: [f32; 2], colour: Rgba) {
        let corner = |x: f64, y: f64, u: f32, w: f32| Vertex {
            position: [x as f32, y as f32],
            colour,
            uv: [u, w],
        };
        // Texture v runs down the screen, world y up.
        let tl = corner(lo.x, hi.y, uv_lo[0], uv_lo[1]);
        let tr = corner(hi.x, hi.y, uv_hi[0], uv_lo[1]);
        let br = corner(hi.x, lo.y, uv_hi[0], uv_hi[1]);
        let bl = corner(lo.x, lo.y, uv_lo[0], uv_hi[1]);
        self.vertices.extend([tl, tr, br, tl, br, bl]);
    }

    /// A line segment of width `w` (m).
    pub fn segment(&mut self, a: DVec2, b: DVec2, w: f64, colour: Rgba) {
        let d = (b - a).normalize_or_zero().perp() * (0.5 * w);
        self.quad(a + d, b + d, b - d, a - d, colour);
    }

    /// A polyline of width `w` (m).
    pub fn polyline(&mut self, points: &[DVec2], w: f64, colour: Rgba) {
        for pair in points.windows(2) {
            self.segment(pair[0], pair[1], w, colour);
        }
    }

    /// A filled ellipse centred at `c`, semi-axes `a` along `dir` and `b`
    /// across it (m), as a fan of `n` triangles.
    pub fn ellipse(&mut self, c: DVec2, dir: DVec2, a: f64, b: f64, n: usize, colour: Rgba) {
        let across = dir.perp();
        let at = |i: usize| {
            let t = std::f64::consts::TAU * i as f64 / n as f64;
            c + dir * (a * t.cos()) + across * (b * t.sin())
        };
        for i in 0..n {
            self.triangle(c, at(i), at(i + 1), colour);
        }
    }

    /// A ring (circle outline) of radius `r` and width `w` (m).
    pub fn ring(&mut self, c: DVec2, r: f64, w: f64, n: usize, colour: Rgba) {
        let at = |i: usize, rr: f64| {
            let t = std::f64::consts::TAU * i as f64 / n as f64;
            c + DVec2::new(t.cos(), t.sin()) * rr
        };
        for i in 0..n {
            let (r0, r1) = (r - 0.5 * w, r + 0.5 * w);
            self.quad(at(i, r0), at(i, r1), at(i + 1, r1), at(i + 1, r0), colour);
        }
    }
}
