//! Cameras: `overview` fits the whole track in the frame; `follow` tracks
//! the pack's centroid with a view about 60 m across, smoothed by a
//! critically damped spring so it never jumps.

use glam::DVec2;

/// Which camera.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraKind {
    /// The whole track.
    Overview,
    /// The pack, ~60 m across.
    Follow,
}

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
}

/// Width of the follow view, m.
pub const FOLLOW_WIDTH: f64 = 60.0;
/// Natural period of the follow spring, s.
const FOLLOW_PERIOD: f64 = 1.5;

/// A camera that produces one view per frame.
#[derive(Debug, Clone)]
pub struct Camera {
    kind: CameraKind,
    pixels: (u32, u32),
    bounds: (DVec2, DVec2),
    centre: Option<DVec2>,
    velocity: DVec2,
}

impl Camera {
    /// A camera of `kind` for frames of `pixels` over a track within
    /// `bounds` (min, max corners, m).
    pub fn new(kind: CameraKind, pixels: (u32, u32), bounds: (DVec2, DVec2)) -> Self {
        Self {
            kind,
            pixels,
            bounds,
            centre: None,
            velocity: DVec2::ZERO,
        }
    }

    fn aspect(&self) -> f64 {
        f64::from(self.pixels.0) / f64::from(self.pixels.1)
    }

    /// The view for the next frame, `dt` s after the previous one, looking
    /// at the pack centroid `target` (m).
    pub fn view(&mut self, target: DVec2, dt: f64) -> View {
        let aspect = self.aspect();
        match self.kind {
            CameraKind::Overview => {
                let (lo, hi) = self.bounds;
                // A band above the track for the heads-up text.
                let mut centre = 0.5 * (lo + hi);
                let mut half = 0.5 * (hi - lo) * 1.04;
                half.y *= 1.12;
                centre.y += 0.08 * half.y;
                if half.x / half.y < aspect {
                    half.x = half.y * aspect;
                } else {
                    half.y = half.x / aspect;
                }
                View {
                    centre,
                    half_extent: half,
                    pixels: self.pixels,
                }
            }
            CameraKind::Follow => {
                let centre = match self.centre {
                    None => target,
                    Some(c) => {
                        // Critically damped spring toward the target.
                        let w = std::f64::consts::TAU / FOLLOW_PERIOD;
                        let accel = w * w * (target - c) - 2.0 * w * self.velocity;
                        self.velocity += accel * dt;
                        c + self.velocity * dt
                    }
                };
                self.centre = Some(centre);
                let half = DVec2::new(0.5 * FOLLOW_WIDTH, 0.5 * FOLLOW_WIDTH / aspect);
                View {
                    centre,
                    half_extent: half,
                    pixels: self.pixels,
                }
            }
        }
    }
}
