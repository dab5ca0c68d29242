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

    /// The one view of a camera that does not move (the overview), so the
    /// renderer can draw the static track once.
    pub fn fixed_view(&self) -> Option<View> {
        (self.kind == CameraKind::Overview).then(|| self.overview())
    }

    fn overview(&self) -> View {
        let aspect = self.aspect();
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

    /// The view for the next frame, `dt` s after the previous one, looking
    /// at the pack centroid `target` (m).
    pub fn view(&mut self, target: DVec2, dt: f64) -> View {
        let aspect = self.aspect();
        match self.kind {
            CameraKind::Overview => self.overview(),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn follow_is_smooth_and_catches_up() {
        // The pack jumps 20 m sideways (e.g. the leader changes): the view
        // moves there without a jump and settles within a few seconds.
        let mut cam = Camera::new(
            CameraKind::Follow,
            (1280, 720),
            (DVec2::splat(-100.0), DVec2::splat(100.0)),
        );
        let dt = 0.02;
        let first = cam.view(DVec2::ZERO, dt);
        assert_eq!(first.centre, DVec2::ZERO);
        assert!((2.0 * first.half_extent.x - FOLLOW_WIDTH).abs() < 1e-9);
        let target = DVec2::new(20.0, 0.0);
        let mut last = first.centre;
        let mut max_step: f64 = 0.0;
        for _ in 0..250 {
            let v = cam.view(target, dt);
            max_step = max_step.max(v.centre.distance(last));
            last = v.centre;
        }
        // Never more than 1 m per frame (50 m/s), no overshoot, settled after 5 s.
        assert!(max_step < 1.0, "step {max_step}");
        assert!(last.x <= 20.0 + 1e-6 && (last.x - 20.0).abs() < 0.05, "{last}");
    }

    #[test]
    fn overview_fits_the_track() {
        let mut cam = Camera::new(
            CameraKind::Overview,
            (1280, 720),
            (DVec2::new(-100.0, -60.0), DVec2::new(100.0, 60.0)),
        );
        let v = cam.view(DVec2::ZERO, 0.02);
        assert!(v.half_extent.x >= 100.0 && v.half_extent.y >= 60.0);
        assert!((v.half_extent.x / v.half_extent.y - 1280.0 / 720.0).abs() < 1e-9);
    }
}
