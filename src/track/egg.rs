//! The egg-shaped layout: two bends of different radii (or easements)
//! joined by their common tangents.
//!
//! With bend radii `R1`, `R2` at the running line and straights of length
//! `Ls`, the bend centres are `D = √(Ls² + (R1 − R2)²)` apart and the
//! straights, the outer common tangents, are equal in length and no longer
//! parallel: the first bend turns `π + 2α` and the second `π − 2α`, with
//! `sin α = (R1 − R2) / D` (rad). Two straights of different lengths cannot
//! close with two such bends, so both straights are `straight_length` long.
//! A bend with easement `Le` is clothoid (0 → 1/R over `Le`), arc
//! (`θ·R − Le`), clothoid (1/R → 0) for a turning angle `θ`; with easements
//! the turning angle that closes the loop has no closed form and is found by
//! bisection on the half chain from the middle of the first bend (where the
//! track's mirror axis crosses it, heading perpendicular to the axis) to the
//! middle of the second, which must end on that axis.
//!
//! The chain starts at the start of the home straight, heading +x, runs
//! anticlockwise, and is centred on the midpoint of the two bends' centres.

use super::section::{Section, SectionKind};
use super::segment::{Segment, SegmentKind};
use crate::scenario::TrackSpec;
use glam::DVec2;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// One bend's plan: radius (m) and easement length (m).
#[derive(Debug, Clone, Copy)]
struct Bend {
    radius: f64,
    easement: f64,
}

/// The turning angle of the first bend (rad) that closes an egg with
/// straights of `ls` m, or `None` when no angle does (an easement longer
/// than its bend can turn).
fn first_turning(ls: f64, b1: Bend, b2: Bend) -> Option<f64> {
    // f(θ1): distance of the half chain's end from the mirror axis, m.
    let f = |t1: f64| {
        let t2 = TAU - t1;
        let mut chain = Chain::new(DVec2::ZERO, FRAC_PI_2);
        chain.arc(0.5 * (t1 * b1.radius - b1.easement), 1.0 / b1.radius);
        chain.clothoid(b1.easement, 1.0 / b1.radius, 0.0);
        chain.straight(ls);
        chain.clothoid(b2.easement, 0.0, 1.0 / b2.radius);
        chain.arc(0.5 * (t2 * b2.radius - b2.easement), 1.0 / b2.radius);
        chain.end().y
    };
    let (mut lo, mut hi) = (b1.easement / b1.radius, TAU - b2.easement / b2.radius);
    if lo >= hi {
        return None;
    }
    let (flo, fhi) = (f(lo), f(hi));
    if flo.signum() == fhi.signum() {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid).signum() == flo.signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// The bends of `t` and the first bend's turning angle (rad), if the egg
/// closes.
fn solve(t: &TrackSpec) -> Option<(Bend, Bend, f64)> {
    let (r2, le2, _) = t.second_bend();
    let b1 = Bend {
        radius: t.bend_radius,
        easement: t.easement_length,
    };
    let b2 = Bend {
        radius: r2,
        easement: le2,
    };
    let t1 = if b1.easement == 0.0 && b2.easement == 0.0 {
        // The closed form: sin α = (R1 − R2) / D.
        let dr = b1.radius - b2.radius;
        PI + 2.0 * (dr / (t.straight_length.hypot(dr))).asin()
    } else {
        first_turning(t.straight_length, b1, b2)?
    };
    Some((b1, b2, t1))
}

/// Lap length at the running line of the egg `t`, m, or `None` when it
/// does not close: two straights plus each bend's `θ·R + Le`.
pub fn egg_lap_length(t: &TrackSpec) -> Option<f64> {
    let (b1, b2, t1) = solve(t)?;
    Some(2.0 * t.straight_length + t1 * b1.radius + b1.easement + (TAU - t1) * b2.radius + b2.easement)
}

/// Turning angles of the first and second bends of `t`, rad, if it closes.
pub fn egg_turnings(t: &TrackSpec) -> Option<(f64, f64)> {
    solve(t).map(|(_, _, t1)| (t1, TAU - t1))
}

/// The segment chain and sections of the egg `t` (validated: it closes).
pub fn egg(t: &TrackSpec) -> (Vec<Segment>, Vec<Section>) {
    let (b1, b2, t1) = solve(t).expect("a validated egg closes");
    let mut chain = Chain::new(DVec2::ZERO, 0.0);
    let mut sections = Vec::new();
    let names = super::section::SECTION_NAMES;
    for (i, name) in names.iter().enumerate() {
        let start = chain.s;
        let radius = match i {
            0 | 2 => {
                chain.straight(t.straight_length);
                None
            }
            _ => {
                let (b, turn) = if i == 1 { (b1, t1) } else { (b2, TAU - t1) };
                let k = 1.0 / b.radius;
                chain.clothoid(b.easement, 0.0, k);
                chain.arc(turn * b.radius - b.easement, k);
                chain.clothoid(b.easement, k, 0.0);
                Some(b.radius)
            }
        };
        sections.push(Section {
            name,
            kind: if radius.is_some() {
                SectionKind::Bend
            } else {
                SectionKind::Straight
            },
            start,
            length: chain.s - start,
            radius,
        });
    }
    // Centre on the midpoint of the two arcs' centres.
    let centres: Vec<DVec2> = chain
        .segments
        .iter()
        .filter(|s| s.kind == SegmentKind::Arc)
        .map(|s| s.start + DVec2::from_angle(s.heading0).perp() / s.kappa0)
        .collect();
    let shift = -0.5 * (centres[0] + centres[centres.len() - 1]);
    let segments = chain
        .segments
        .into_iter()
        .map(|s| Segment::new(s.kind, s.s0, s.length, s.start + shift, s.heading0, s.kappa0, s.kappa1))
        .collect();
    (segments, sections)
}

/// A segment chain under construction: each piece starts where the last
/// ended; zero-length pieces are skipped.
struct Chain {
    segments: Vec<Segment>,
    s: f64,
    at: DVec2,
    heading: f64,
}

impl Chain {
    fn new(at: DVec2, heading: f64) -> Self {
        Self {
            segments: Vec::new(),
            s: 0.0,
            at,
            heading,
        }
    }

    fn push(&mut self, kind: SegmentKind, length: f64, k0: f64, k1: f64) {
        if length <= 0.0 {
            return;
        }
        let seg = Segment::new(kind, self.s, length, self.at, self.heading, k0, k1);
        self.s += length;
        self.at = seg.end();
        self.heading = seg.end_heading();
        self.segments.push(seg);
    }

    fn straight(&mut self, length: f64) {
        self.push(SegmentKind::Straight, length, 0.0, 0.0);
    }

    fn arc(&mut self, length: f64, k: f64) {
        self.push(SegmentKind::Arc, length, k, k);
    }

    fn clothoid(&mut self, length: f64, k0: f64, k1: f64) {
        self.push(SegmentKind::Clothoid, length, k0, k1);
    }

    fn end(&self) -> DVec2 {
        self.at
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{BendSpec, DEFAULT_SCENARIO_TOML, parse_str};

    fn egg_spec(r2: f64, le: f64) -> TrackSpec {
        let mut t = parse_str(DEFAULT_SCENARIO_TOML, "d").unwrap().track;
        t.easement_length = le;
        t.second_bend = Some(BendSpec {
            radius: Some(r2),
            ..BendSpec::default()
        });
        t
    }

    #[test]
    fn the_egg_closes_with_the_tangent_angles() {
        for (r2, le) in [(40.0, 0.0), (40.0, 15.0), (30.0, 20.0), (70.0, 0.0)] {
            let t = egg_spec(r2, le);
            let (segs, sections) = egg(&t);
            let last = segs.last().unwrap();
            assert!((last.end() - segs[0].start).length() < 1e-9, "r2 {r2} le {le}");
            assert!((last.end_heading() - TAU).abs() < 1e-12);
            assert_eq!(sections.len(), 4);
            let lap = egg_lap_length(&t).unwrap();
            assert!((last.s0 + last.length - lap).abs() < 1e-9);
            // The straights are equal and the bends turn π ± 2α.
            assert!((sections[0].length - sections[2].length).abs() < 1e-9);
            let (t1, t2) = egg_turnings(&t).unwrap();
            assert!((t1 + t2 - TAU).abs() < 1e-12);
            if le == 0.0 {
                let alpha = ((52.0 - r2) / t.straight_length.hypot(52.0 - r2)).asin();
                assert!((t1 - (PI + 2.0 * alpha)).abs() < 1e-12);
            }
            // The back straight's heading is the first bend's turning.
            let back = segs.iter().filter(|s| s.kind == SegmentKind::Straight).nth(1).unwrap();
            assert!((back.heading0 - t1).abs() < 1e-12);
        }
    }

    #[test]
    fn bisection_agrees_with_the_closed_form_without_easements() {
        let b1 = Bend {
            radius: 52.0,
            easement: 0.0,
        };
        let b2 = Bend {
            radius: 38.0,
            easement: 0.0,
        };
        let t1 = first_turning(80.0, b1, b2).unwrap();
        let alpha = (14.0 / 80.0f64.hypot(14.0)).asin();
        assert!((t1 - (PI + 2.0 * alpha)).abs() < 1e-12, "{t1}");
    }

    #[test]
    fn an_easement_too_long_for_its_bend_does_not_close() {
        // 2·Le / R2 of turning is more than the small bend's π − 2α.
        let t = egg_spec(13.0, 40.0);
        assert!(egg_turnings(&t).is_none());
    }
}
