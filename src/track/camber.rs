//! Camber (cross-fall) along the track: a lap-periodic, piecewise-linear
//! function of `s`.
//!
//! Camber is stored as a fraction (rise over run across the track; 8 % =
//! 0.08), outside higher than the rail. The banking angle is `atan(camber)`:
//! 8 % → 4.574°, 4 % → 2.291°. On the oval, bends (with their easements) carry
//! the bend camber; each straight carries the straight camber in its middle
//! and blends linearly to the bend camber over the transition length at each
//! end.

use super::layout::{Section, SectionKind};
use crate::scenario::TrackSpec;

/// Camber as a function of running-line arc length.
#[derive(Debug, Clone)]
pub struct CamberProfile {
    /// `(s, camber)` knots, increasing in `s`, from 0 to the lap length.
    knots: Vec<(f64, f64)>,
}

impl CamberProfile {
    /// The oval's profile from its sections.
    pub fn oval(t: &TrackSpec, sections: &[Section]) -> Self {
        let (bend, straight) = (t.camber_bend / 100.0, t.camber_straight / 100.0);
        let lt = t.camber_transition_length;
        let mut knots = Vec::new();
        for sec in sections {
            match sec.kind {
                SectionKind::Bend => {
                    knots.push((sec.start, bend));
                    knots.push((sec.end(), bend));
                }
                SectionKind::Straight => {
                    knots.push((sec.start, bend));
                    knots.push((sec.start + lt, straight));
                    knots.push((sec.end() - lt, straight));
                    knots.push((sec.end(), bend));
                }
            }
        }
        Self { knots }
    }

    /// Camber at `s` (m, within one lap), as a fraction.
    pub fn at(&self, s: f64) -> f64 {
        let i = self.knots.partition_point(|k| k.0 <= s);
        if i == 0 {
            return self.knots[0].1;
        }
        if i >= self.knots.len() {
            return self.knots[self.knots.len() - 1].1;
        }
        let (s0, c0) = self.knots[i - 1];
        let (s1, c1) = self.knots[i];
        if s1 - s0 <= 0.0 {
            return c1;
        }
        c0 + (c1 - c0) * (s - s0) / (s1 - s0)
    }
}
