//! One piece of the running line: a straight, a circular arc or a clothoid,
//! all described as a curve whose curvature is linear in arc length.
//!
//! With `u` the arc length from the segment start (m), curvature
//! `κ(u) = κ0 + (κ1 − κ0)·u / L` (1/m, positive turning left, toward the
//! infield of an anticlockwise track), heading `ψ(u) = ψ0 + κ0·u + (κ1 − κ0)·u² / (2L)`
//! (rad), and position `P(u) = P0 + ∫ (cos ψ, sin ψ) du`. Straights and arcs
//! have closed forms. A clothoid keeps its positions and tangents at nodes
//! every [`NODE_STEP`] (integrated with 8-point Gauss–Legendre); a lookup
//! turns the nearest node's tangent by the heading change `Δψ(t) = κᵢ·t +
//! κ′·t²/2` with [`rotation`]'s short series and integrates those tangents
//! over the ≤ 1/16 m from the node with 3-point Gauss–Legendre (exact to
//! rounding for the smooth integrand), so a lookup needs no `sin_cos`.

use crate::angle::{rotation, signed_angle};
use glam::DVec2;

/// Spacing of the precomputed positions along a clothoid, m.
const NODE_STEP: f64 = 0.125;

/// 3-point Gauss–Legendre on `[-1, 1]`: nodes and weights.
const GL3: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

/// Angle between an arc's precomputed tangents, rad: a lookup turns the
/// nearest one by at most half of it with [`rotation`]'s short series
/// instead of calling `sin_cos` (and projects with [`signed_angle`]'s
/// short series instead of `atan2`), exact to an ulp or two.
const ARC_STEP: f64 = 1.0 / 32.0;

/// What a segment is in plan view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentKind {
    /// Zero curvature.
    Straight,
    /// Constant curvature.
    Arc,
    /// Curvature linear in arc length (an easement or transition curve).
    Clothoid,
}

/// A segment of the running line.
#[derive(Debug, Clone)]
pub struct Segment {
    /// What it is.
    pub kind: SegmentKind,
    /// Running-line arc length at the segment start, m.
    pub s0: f64,
    /// Length, m.
    pub length: f64,
    /// Position at the start, m.
    pub start: DVec2,
    /// Heading at the start, rad (unwrapped along the lap).
    pub heading0: f64,
    /// Curvature at the start, 1/m.
    pub kappa0: f64,
    /// Curvature at the end, 1/m.
    pub kappa1: f64,
    /// Clothoid only: positions every [`NODE_STEP`] from the start.
    nodes: Vec<DVec2>,
    /// Clothoid only: unit tangents at the nodes.
    node_dirs: Vec<DVec2>,
    /// `(cos ψ0, sin ψ0)`, cached: position lookups are on every tick's path.
    dir0: DVec2,
    /// Arc only: unit tangents at swept angles `k·ARC_STEP` from the start.
    tangents: Vec<DVec2>,
    /// `dκ/du = (κ1 − κ0) / length`, 1/m² (0 for a zero length).
    slope: f64,
}

#[allow(clippy::excessive_precision)] // the published 16-digit values
const GL8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_8, 0.362_683_783_378_362_0),
    (0.525_532_409_916_329_0, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
];

impl Segment {
    /// A segment starting at `start` with heading `heading0`.
    pub fn new(kind: SegmentKind, s0: f64, length: f64, start: DVec2, heading0: f64, kappa0: f64, kappa1: f64) -> Self {
        let mut seg = Self {
            kind,
            s0,
            length,
            start,
            heading0,
            kappa0,
            kappa1,
            nodes: Vec::new(),
            node_dirs: Vec::new(),
            dir0: DVec2::from_angle(heading0),
            tangents: Vec::new(),
            slope: if length > 0.0 { (kappa1 - kappa0) / length } else { 0.0 },
        };
        if kind == SegmentKind::Arc {
            let count = (kappa0.abs() * length / ARC_STEP).ceil() as usize + 1;
            seg.tangents = (0..=count)
                .map(|k| DVec2::from_angle(heading0 + (k as f64 * ARC_STEP).copysign(kappa0)))
                .collect();
        }
        if kind == SegmentKind::Clothoid {
            let n = (length / NODE_STEP).ceil() as usize;
            let mut p = start;
            seg.nodes.push(p);
            seg.node_dirs.push(seg.dir0);
            for i in 0..n {
                let a = i as f64 * NODE_STEP;
                let b = ((i + 1) as f64 * NODE_STEP).min(length);
                p += seg.integrate(a, b);
                seg.nodes.push(p);
                seg.node_dirs.push(DVec2::from_angle(seg.heading(b)));
            }
        }
        seg
    }

    /// Curvature at local arc length `u`, 1/m.
    pub fn curvature(&self, u: f64) -> f64 {
        self.kappa0 + (self.kappa1 - self.kappa0) * u / self.length
    }

    /// Rate of change of the curvature, `dκ/du`, 1/m² (zero on a straight
    /// or an arc).
    pub fn slope(&self) -> f64 {
        self.slope
    }

    /// Heading at local arc length `u`, rad.
    pub fn heading(&self, u: f64) -> f64 {
        self.heading0 + self.kappa0 * u + 0.5 * (self.kappa1 - self.kappa0) / self.length * u * u
    }

    /// Position at local arc length `u`, m.
    pub fn position(&self, u: f64) -> DVec2 {
        self.position_and_direction(u).0
    }

    /// Position (m) and unit tangent at local arc length `u`, with one
    /// `sin_cos` for an arc and none for a straight.
    pub fn position_and_direction(&self, u: f64) -> (DVec2, DVec2) {
        let u = u.clamp(0.0, self.length);
        match self.kind {
            SegmentKind::Straight => (self.start + u * self.dir0, self.dir0),
            SegmentKind::Arc => {
                let k = self.kappa0;
                let (i, rest) = self.tangent_index(k * u);
                let DVec2 { x: cos, y: sin } = rotation(rest).rotate(self.tangents[i]);
                let p = self.start + DVec2::new(sin - self.dir0.y, self.dir0.x - cos) / k;
                (p, DVec2::new(cos, sin))
            }
            SegmentKind::Clothoid => {
                let i = ((u / NODE_STEP).round() as usize).min(self.nodes.len() - 1);
                let a = (i as f64 * NODE_STEP).min(self.length);
                let (k, dk) = (self.curvature(a), (self.kappa1 - self.kappa0) / self.length);
                let dir = self.node_dirs[i];
                let turned = |t: f64| rotation(t * (k + 0.5 * dk * t)).rotate(dir);
                let d = u - a;
                let mut sum = DVec2::ZERO;
                for (x, w) in GL3 {
                    sum += w * turned(0.5 * d * (1.0 + x));
                }
                (self.nodes[i] + 0.5 * d * sum, turned(d))
            }
        }
    }

    /// Arc only: the precomputed tangent nearest to swept angle `a` (rad,
    /// signed like κ) and the signed angle left over.
    fn tangent_index(&self, a: f64) -> (usize, f64) {
        let k = ((a.abs() / ARC_STEP).round() as usize).min(self.tangents.len() - 1);
        (k, a - (k as f64 * ARC_STEP).copysign(a))
    }

    /// `∫ₐᵇ (cos ψ, sin ψ) du` by 8-point Gauss–Legendre.
    fn integrate(&self, a: f64, b: f64) -> DVec2 {
        let half = 0.5 * (b - a);
        let mid = 0.5 * (a + b);
        let mut sum = DVec2::ZERO;
        for (x, w) in GL8 {
            for u in [mid - half * x, mid + half * x] {
                sum += w * DVec2::from_angle(self.heading(u));
            }
        }
        sum * half
    }

    /// Closed-form projection of `p` onto a straight or an arc: the local
    /// arc length `u` of the foot point (unclamped, so it may fall outside
    /// `[0, length]`), the signed distance of `p` toward the infield (left
    /// of the direction of travel), m, and the unit tangent at the foot
    /// point. `None` for a clothoid, which needs an iterative projection.
    pub fn project(&self, p: DVec2) -> Option<(f64, f64, DVec2)> {
        self.project_from(p, 0.0)
    }

    /// [`Self::project`] for a point whose foot is expected near local arc
    /// length `u_hint` (m): on an arc the angle is then measured from the
    /// precomputed radius nearest the hint, a short series instead of an
    /// `atan2` (the result is the same to an ulp or two whatever the hint).
    pub fn project_from(&self, p: DVec2, u_hint: f64) -> Option<(f64, f64, DVec2)> {
        match self.kind {
            SegmentKind::Straight => {
                let d = p - self.start;
                Some((d.dot(self.dir0), d.dot(self.dir0.perp()), self.dir0))
            }
            SegmentKind::Arc => {
                // Centre on the left of the start, at radius 1/κ.
                let r = 1.0 / self.kappa0;
                let centre = self.start + self.dir0.perp() * r;
                let from = p - centre;
                // Angle swept from the start point: from the radius at the
                // precomputed tangent nearest the hint, plus the rest. The
                // radius points away from the centre: to the right of the
                // tangent on a left-hand arc, to the left on a right-hand one.
                let (i, _) = self.tangent_index(self.kappa0 * u_hint.clamp(0.0, self.length));
                let base = (i as f64 * ARC_STEP).copysign(self.kappa0);
                let swept = base + signed_angle(-self.tangents[i].perp() * self.kappa0.signum(), from);
                let dist = from.length();
                // Anticlockwise about the centre: the tangent is the radial
                // direction turned left.
                let tangent = (from / dist).perp();
                Some((swept * r, r - dist, tangent))
            }
            SegmentKind::Clothoid => None,
        }
    }

    /// Position at the end, m.
    pub fn end(&self) -> DVec2 {
        self.position(self.length)
    }

    /// Heading at the end, rad.
    pub fn end_heading(&self) -> f64 {
        self.heading(self.length)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn arc_lookups_match_the_trigonometric_forms() {
        // The running line only turns left (anticlockwise tracks).
        for kappa in [1.0 / 52.0, 1.0 / 30.0] {
            let (h0, start) = (0.7, DVec2::new(3.0, -2.0));
            let seg = Segment::new(SegmentKind::Arc, 0.0, 80.0, start, h0, kappa, kappa);
            let centre = start + DVec2::from_angle(h0).perp() / kappa;
            for i in 0..=320 {
                let u = f64::from(i) * 0.25;
                let (p, d) = seg.position_and_direction(u);
                let (sin, cos) = (h0 + kappa * u).sin_cos();
                let exact = start + DVec2::new(sin - h0.sin(), h0.cos() - cos) / kappa;
                assert!((p - exact).length() < 1e-12 && (d - DVec2::new(cos, sin)).length() < 1e-15);
                // Off the line by 1.5 m either side, from a good hint and a bad one.
                for off in [-1.5, 1.5] {
                    let q = p + d.perp() * off;
                    for hint in [u + 0.3, 0.0] {
                        let (pu, left, _) = seg.project_from(q, hint).expect("an arc projects");
                        let from = q - centre;
                        let start_from = start - centre;
                        let swept = start_from.perp_dot(from).atan2(start_from.dot(from));
                        assert!((pu - swept / kappa).abs() < 1e-9, "u {u} hint {hint}: {pu}");
                        assert!((left - off).abs() < 1e-9, "left {left} vs {off}");
                    }
                }
            }
        }
    }

    #[test]
    fn arc_closes_a_circle() {
        let r = 52.0;
        let seg = Segment::new(SegmentKind::Arc, 0.0, 2.0 * PI * r, DVec2::ZERO, 0.0, 1.0 / r, 1.0 / r);
        assert!(seg.end().length() < 1e-9);
        assert!((seg.position(PI * r) - DVec2::new(0.0, 2.0 * r)).length() < 1e-9);
    }

    #[test]
    fn clothoid_with_equal_curvatures_matches_the_arc() {
        let r = 40.0;
        let arc = Segment::new(SegmentKind::Arc, 0.0, 30.0, DVec2::ONE, 0.3, 1.0 / r, 1.0 / r);
        let clo = Segment::new(SegmentKind::Clothoid, 0.0, 30.0, DVec2::ONE, 0.3, 1.0 / r, 1.0 / r);
        for u in [0.0, 0.37, 7.5, 29.99, 30.0] {
            assert!((arc.position(u) - clo.position(u)).length() < 1e-12, "u = {u}");
        }
    }

    #[test]
    fn clothoid_matches_fine_trapezoid_integration() {
        let seg = Segment::new(SegmentKind::Clothoid, 0.0, 30.0, DVec2::ZERO, 0.0, 0.0, 1.0 / 52.0);
        let n = 300_000;
        let h = 30.0 / n as f64;
        let mut p = DVec2::ZERO;
        for i in 0..n {
            let a = seg.heading(i as f64 * h);
            let b = seg.heading((i + 1) as f64 * h);
            p += 0.5 * h * (DVec2::from_angle(a) + DVec2::from_angle(b));
        }
        assert!((seg.end() - p).length() < 1e-8, "{:?} vs {p:?}", seg.end());
        assert!((seg.end_heading() - 30.0 / (2.0 * 52.0)).abs() < 1e-15);
    }
}
