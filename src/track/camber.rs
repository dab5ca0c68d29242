//! Camber (cross-fall) along the track: a lap-periodic, piecewise-linear
//! function of `s`.
//!
//! Camber is stored as a fraction (rise over run across the track; 8 % =
//! 0.08), outside higher than the rail. The banking angle is `atan(camber)`:
//! 8 % → 4.574°, 4 % → 2.291°. On the oval, a bend's arc carries the bend
//! camber. A bend with clothoid easements rises to it along them, linearly
//! from the straight camber at the easement's start to the bend camber where
//! the arc begins (the published layout of The Meadows: 4 % on the straights
//! rising to 8 % over each 20 m transition); a bend without easements
//! carries its camber to its ends. Each straight carries the straight camber
//! in its middle and blends linearly over `camber_transition_length` at each
//! end to the camber the bend next to it has there (the straight camber
//! itself beside an easement, so the blend is then flat). A surveyed camber
//! file gives the samples directly.

use super::section::{Section, SectionKind};
use crate::scenario::TrackSpec;

/// Camber as a function of running-line arc length.
#[derive(Debug, Clone)]
pub struct CamberProfile {
    /// `(s, camber)` knots, increasing in `s`, from 0 to the lap length.
    knots: Vec<(f64, f64)>,
}

impl CamberProfile {
    /// The oval's profile from its sections: each bend's arc at its own
    /// camber (the second bend's from `second_bend`, else `camber_bend`),
    /// rising to it from `camber_straight` along the bend's easements
    /// (`easements`, m, of the first and the second bend; 0 = none), each
    /// straight at `camber_straight` in its middle, blending linearly over
    /// `camber_transition_length` to the camber at the adjacent end of the
    /// bend before it and of the bend after it.
    pub fn oval(t: &TrackSpec, sections: &[Section], easements: [f64; 2]) -> Self {
        let straight = t.camber_straight / 100.0;
        let bends = [t.camber_bend / 100.0, t.second_bend().2 / 100.0];
        // The bend before section `i` and after it, in chain order (the
        // home straight follows the second bend).
        let bend_index = |i: usize| {
            sections[..i]
                .iter()
                .filter(|s| s.kind == SectionKind::Bend)
                .count()
                .min(1)
        };
        // The camber at a bend's two ends: the straight's beside an easement.
        let edge_of = |k: usize| if easements[k] > 0.0 { straight } else { bends[k] };
        let lt = t.camber_transition_length;
        let mut knots = Vec::new();
        for (i, sec) in sections.iter().enumerate() {
            match sec.kind {
                SectionKind::Bend => {
                    let k = bend_index(i);
                    let (c, le) = (bends[k], easements[k].min(0.5 * sec.length));
                    knots.push((sec.start, edge_of(k)));
                    if le > 0.0 {
                        knots.push((sec.start + le, c));
                        knots.push((sec.end() - le, c));
                    }
                    knots.push((sec.end(), edge_of(k)));
                }
                SectionKind::Straight => {
                    let before = if i == 0 { edge_of(1) } else { edge_of(bend_index(i - 1)) };
                    let after = edge_of(bend_index(i));
                    knots.push((sec.start, before));
                    knots.push((sec.start + lt, straight));
                    knots.push((sec.end() - lt, straight));
                    knots.push((sec.end(), after));
                }
            }
        }
        Self { knots }
    }

    /// A profile from `(s, camber)` samples (m, fraction) with `s`
    /// increasing in `[0, lap)`: linear between samples, and across the
    /// lap's start from the last sample to the first.
    pub fn from_samples(samples: &[(f64, f64)], lap: f64) -> Self {
        let (first, last) = (samples[0], samples[samples.len() - 1]);
        let span = first.0 + lap - last.0;
        let at_zero = if span > 0.0 {
            last.1 + (first.1 - last.1) * (lap - last.0) / span
        } else {
            first.1
        };
        let mut knots = Vec::with_capacity(samples.len() + 2);
        if first.0 > 0.0 {
            knots.push((0.0, at_zero));
        }
        knots.extend_from_slice(samples);
        knots.push((lap, at_zero));
        Self { knots }
    }

    /// The knots `(s, camber)` (m, fraction), increasing in `s` from 0 to
    /// the lap; two knots may share an `s` where sections meet.
    pub fn knots(&self) -> &[(f64, f64)] {
        &self.knots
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
