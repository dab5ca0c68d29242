//! Cameras: `overview` fits the whole track in the frame; `follow` tracks
//! the field's centroid with a view 60 m across; `pack` frames the field's
//! bounding box with a margin ([`PACK_MARGIN`]), between
//! [`PACK_MIN_WIDTH`] and [`PACK_MAX_WIDTH`] across. The moving cameras'
//! centre (and the pack's width) follow critically damped springs, so the
//! view never jumps.

use super::backdrop::Backdrop;
use super::view::View;
use glam::DVec2;

/// Which camera.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraKind {
    /// The whole track.
    Overview,
    /// The field's centroid, 60 m across.
    Follow,
    /// The field's bounding box with a margin.
    Pack,
}

/// Width of the follow view, m: 40 m puts 32 px on a metre of a 1280 px
/// broadcast frame, so a greyhound's 0.3 m wide body is ~10 px, not the 6 px
/// of a 60 m view (issue #39, point 10), and still holds a leader and the
/// 12 m the camera aims ahead of it with the pack behind (the whole field:
/// `--camera pack`).
pub const FOLLOW_WIDTH: f64 = 40.0;
/// Natural period of the cameras' springs, s.
const FOLLOW_PERIOD: f64 = 1.5;
/// Farthest the moving cameras aim ahead of the field, m (a field at
/// 20 m/s needs 9.5 m).
const LEAD_MAX: f64 = 12.0;
/// A target moving faster than this jumped (m/s): no runner is as fast.
const FIELD_SPEED_MAX: f64 = 30.0;
/// Margin round the field's bounding box in the pack view, m.
pub const PACK_MARGIN: f64 = 8.0;
/// Narrowest pack view, m (a field of one runner, or a tight bunch).
pub const PACK_MIN_WIDTH: f64 = 36.0;
/// Widest pack view, m (beyond it the overview shows more).
pub const PACK_MAX_WIDTH: f64 = 160.0;

/// A critically damped spring of natural period [`FOLLOW_PERIOD`]: `value`
/// toward `target` over `dt` s, stepped exactly (with `e = x − target`,
/// `e(t) = (e₀ + (v₀ + ω e₀) t) e^{−ωt}`), so it stays stable at any frame
/// rate, 1 fps included.
fn spring<T>(value: T, velocity: &mut T, target: T, dt: f64) -> T
where
    T: Copy + std::ops::Sub<Output = T> + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
{
    let w = std::f64::consts::TAU / FOLLOW_PERIOD;
    let e0 = value - target;
    let b = *velocity + e0 * w;
    let decay = (-w * dt).exp();
    *velocity = (*velocity + b * (-w * dt)) * decay;
    target + (e0 + b * dt) * decay
}

/// A camera that produces one view per frame.
#[derive(Debug, Clone)]
pub struct Camera {
    kind: CameraKind,
    pixels: (u32, u32),
    bounds: (DVec2, DVec2),
    centre: Option<DVec2>,
    velocity: DVec2,
    /// The pack view's width, m, and its rate, m/s.
    width: f64,
    width_rate: f64,
    /// The previous frame's target, m.
    last_target: Option<DVec2>,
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
            width: FOLLOW_WIDTH,
            width_rate: 0.0,
            last_target: None,
        }
    }

    fn aspect(&self) -> f64 {
        f64::from(self.pixels.0) / f64::from(self.pixels.1)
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

    /// The view for the next frame, `dt` s after the previous one, of the
    /// runners still standing at `field` (m; the whole field when none is).
    pub fn view(&mut self, field: &[DVec2], dt: f64) -> View {
        let aspect = self.aspect();
        let (target, width) = match self.kind {
            CameraKind::Overview => return self.overview(),
            CameraKind::Follow => {
                let centroid = field.iter().sum::<DVec2>() / field.len().max(1) as f64;
                (centroid, FOLLOW_WIDTH)
            }
            CameraKind::Pack => {
                let lo = field.iter().copied().reduce(DVec2::min).unwrap_or(DVec2::ZERO);
                let hi = field.iter().copied().reduce(DVec2::max).unwrap_or(DVec2::ZERO);
                let span = hi - lo + DVec2::splat(2.0 * PACK_MARGIN);
                // Wide enough for the box's width and, at the frame's
                // aspect, its height.
                let width = span.x.max(span.y * aspect).clamp(PACK_MIN_WIDTH, PACK_MAX_WIDTH);
                (0.5 * (lo + hi), width)
            }
        };
        // A spring chasing a target that moves at `v` trails it by
        // `2v/ω`: aim that far ahead (the target's own velocity from the
        // last frame, the lead at most LEAD_MAX, so a jump of the target,
        // e.g. a runner falling out of the field, is not thrown forward).
        let lead = match self.last_target {
            Some(last) if dt > 0.0 => {
                let w = std::f64::consts::TAU / FOLLOW_PERIOD;
                let v = (target - last) / dt;
                // Faster than any runner: the target jumped, no lead.
                if v.length() > FIELD_SPEED_MAX {
                    DVec2::ZERO
                } else {
                    (v * (2.0 / w)).clamp_length_max(LEAD_MAX)
                }
            }
            _ => DVec2::ZERO,
        };
        self.last_target = Some(target);
        let centre = match self.centre {
            None => {
                self.width = width;
                target
            }
            Some(c) => {
                self.width = spring(self.width, &mut self.width_rate, width, dt);
                spring(c, &mut self.velocity, target + lead, dt)
            }
        };
        self.centre = Some(centre);
        View {
            centre,
            half_extent: DVec2::new(0.5 * self.width, 0.5 * self.width / aspect),
            pixels: self.pixels,
        }
    }

    /// What the renderer draws the track as: one fixed view, or a picture
    /// of the whole track (its bounds with a 2 m margin) at the follow
    /// view's scale. The pack view, which zooms in closer, magnifies it
    /// (up to 40/36 = 1.1× at its narrowest) rather than hold a picture
    /// 2.8 times the size.
    pub fn backdrop(&self) -> Backdrop {
        let (lo, hi) = self.bounds;
        let margin = DVec2::splat(2.0);
        let bounds = (lo - margin, hi + margin);
        let px_per_m = f64::from(self.pixels.0) / FOLLOW_WIDTH;
        match self.kind {
            CameraKind::Overview => Backdrop::Fixed(self.overview()),
            CameraKind::Follow => Backdrop::Moving {
                bounds,
                px_per_m,
                same_scale: true,
            },
            CameraKind::Pack => Backdrop::Moving {
                bounds,
                px_per_m,
                same_scale: false,
            },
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
        let first = cam.view(&[DVec2::ZERO], dt);
        assert_eq!(first.centre, DVec2::ZERO);
        assert!((2.0 * first.half_extent.x - FOLLOW_WIDTH).abs() < 1e-9);
        let target = DVec2::new(20.0, 0.0);
        let mut last = first.centre;
        let mut max_step: f64 = 0.0;
        for _ in 0..250 {
            let v = cam.view(&[target], dt);
            max_step = max_step.max(v.centre.distance(last));
            last = v.centre;
        }
        // Never more than 1 m per frame (50 m/s), no overshoot, settled after 5 s.
        assert!(max_step < 1.0, "step {max_step}");
        assert!(last.x <= 20.0 + 1e-6 && (last.x - 20.0).abs() < 0.05, "{last}");
        // At 1 frame a second (ω·dt = 4.2, where Euler steps diverge) the
        // spring, stepped exactly, stays with a field running 18 m/s.
        let mut slow = Camera::new(
            CameraKind::Follow,
            (1280, 720),
            (DVec2::splat(-1000.0), DVec2::splat(1000.0)),
        );
        let gaps: Vec<f64> = (0..30)
            .map(|i| {
                let target = DVec2::new(18.0 * i as f64, 0.0);
                slow.view(&[target], 1.0).centre.distance(target)
            })
            .collect();
        assert!(gaps[5..].iter().all(|g| *g < 10.0), "{gaps:?}");
    }

    #[test]
    fn follow_keeps_up_with_a_field_running_at_race_speed() {
        let mut cam = Camera::new(
            CameraKind::Follow,
            (1280, 720),
            (DVec2::splat(-500.0), DVec2::splat(500.0)),
        );
        let (dt, v) = (0.02, DVec2::new(18.0, 4.0));
        let mut worst: f64 = 0.0;
        for i in 0..400 {
            let target = v * (i as f64 * dt);
            let c = cam.view(&[target], dt).centre;
            if i > 150 {
                worst = worst.max(c.distance(target));
            }
        }
        // Without the lead it would trail by 2v/ω = 8.8 m.
        assert!(worst < 0.5, "{worst} m behind");
    }

    #[test]
    fn overview_fits_the_track() {
        let mut cam = Camera::new(
            CameraKind::Overview,
            (1280, 720),
            (DVec2::new(-100.0, -60.0), DVec2::new(100.0, 60.0)),
        );
        let v = cam.view(&[DVec2::ZERO], 0.02);
        assert!(v.half_extent.x >= 100.0 && v.half_extent.y >= 60.0);
        assert!((v.half_extent.x / v.half_extent.y - 1280.0 / 720.0).abs() < 1e-9);
    }

    #[test]
    fn pack_frames_the_field_with_its_margin_and_eases_its_zoom() {
        let mut cam = Camera::new(
            CameraKind::Pack,
            (1280, 720),
            (DVec2::splat(-200.0), DVec2::splat(200.0)),
        );
        // A field strung out over 40 m along x, 6 m across.
        let field: Vec<DVec2> = (0..8)
            .map(|i| DVec2::new(5.0 * i as f64, (i % 3) as f64 * 3.0))
            .collect();
        let v = cam.view(&field, 0.02);
        assert_eq!(v.centre, DVec2::new(17.5, 3.0));
        assert!((2.0 * v.half_extent.x - (35.0 + 2.0 * PACK_MARGIN)).abs() < 1e-9);
        // Every runner inside, at least the margin from the frame's edge.
        for p in &field {
            let d = (*p - v.centre).abs();
            assert!(d.x <= v.half_extent.x - PACK_MARGIN + 1e-9 && d.y <= v.half_extent.y - 1.0);
        }
        // The field closes up to one point: the view narrows smoothly to
        // the narrowest width, never by more than 2 % a frame.
        let bunch = [DVec2::new(17.5, 3.0)];
        let mut last = 2.0 * v.half_extent.x;
        for _ in 0..400 {
            let w = 2.0 * cam.view(&bunch, 0.02).half_extent.x;
            assert!(w <= last + 1e-9 && last - w < 0.02 * last, "{last} -> {w}");
            last = w;
        }
        assert!((last - PACK_MIN_WIDTH).abs() < 0.05, "{last}");
        // A strung-out field wider than the widest view is cut to it.
        let spread = [DVec2::new(-150.0, 0.0), DVec2::new(150.0, 0.0)];
        let mut wide = Camera::new(
            CameraKind::Pack,
            (1280, 720),
            (DVec2::splat(-200.0), DVec2::splat(200.0)),
        );
        assert_eq!(2.0 * wide.view(&spread, 0.02).half_extent.x, PACK_MAX_WIDTH);
    }
}
