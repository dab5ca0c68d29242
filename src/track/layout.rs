//! The oval layout: the segment chain of two straights and two bends (with
//! optional clothoid easements) and the named sections along it.
//!
//! The chain starts at the start of the home straight, heading +x, and runs
//! anticlockwise (inside rail on the left, as raced in Australia): home
//! straight, first bend, back straight, second bend. The loop closes by
//! symmetry (the second bend is the first turned by π), and is centred on the
//! origin. A bend with easements is clothoid (curvature 0 → 1/R over `Le`),
//! arc (`π·R − Le`), clothoid (1/R → 0): it still turns π, and it is `Le`
//! longer than a plain semicircle.

use super::section::*;
use super::segment::{Segment, SegmentKind};
use crate::scenario::TrackSpec;
use glam::DVec2;
use std::f64::consts::PI;

/// Lap length at the running line of the oval `track`, m: two straights and
/// two bends, each bend `π·R` of arc plus one easement length (two clothoids
/// of length `Le` turn `Le / R` together, replacing `Le` of arc).
pub fn oval_lap_length(track: &TrackSpec) -> f64 {
    2.0 * track.straight_length + 2.0 * (PI * track.bend_radius + track.easement_length)
}

/// The plan view of `t` from its `[track]` fields: the symmetric oval, or
/// the egg when the two bends differ in radius or easement.
pub fn plan(t: &TrackSpec) -> (Vec<Segment>, Vec<Section>) {
    if t.is_asymmetric() { super::egg::egg(t) } else { oval(t) }
}

/// Builds the segment chain and the sections of the oval described by `t`.
pub fn oval(t: &TrackSpec) -> (Vec<Segment>, Vec<Section>) {
    let r = t.bend_radius;
    let k = 1.0 / r;
    let le = t.easement_length;
    let mut segments: Vec<Segment> = Vec::new();
    let mut sections = Vec::new();
    let push = |segments: &mut Vec<Segment>, kind, length: f64, k0: f64, k1: f64| {
        let (s0, start, h0) = match segments.last() {
            Some(prev) => (prev.s0 + prev.length, prev.end(), prev.end_heading()),
            None => (0.0, DVec2::new(-0.5 * t.straight_length, 0.0), 0.0),
        };
        segments.push(Segment::new(kind, s0, length, start, h0, k0, k1));
    };
    for (i, name) in SECTION_NAMES.iter().enumerate() {
        let start = segments.last().map_or(0.0, |s: &Segment| s.s0 + s.length);
        if i % 2 == 0 {
            push(&mut segments, SegmentKind::Straight, t.straight_length, 0.0, 0.0);
        } else {
            if le > 0.0 {
                push(&mut segments, SegmentKind::Clothoid, le, 0.0, k);
            }
            push(&mut segments, SegmentKind::Arc, PI * r - le, k, k);
            if le > 0.0 {
                push(&mut segments, SegmentKind::Clothoid, le, k, 0.0);
            }
        }
        let end = segments.last().map_or(0.0, |s| s.s0 + s.length);
        sections.push(Section {
            name,
            kind: if i % 2 == 0 {
                SectionKind::Straight
            } else {
                SectionKind::Bend
            },
            start,
            length: end - start,
            radius: (i % 2 == 1).then_some(r),
        });
    }
    // Centre the loop: the back straight is as far above the origin as the
    // home straight is below it.
    let back = segments
        .iter()
        .find(|s| s.kind == SegmentKind::Straight && s.s0 > 0.0)
        .expect("back straight");
    let shift = DVec2::new(0.0, -0.5 * back.start.y);
    let segments = segments
        .into_iter()
        .map(|s| Segment::new(s.kind, s.s0, s.length, s.start + shift, s.heading0, s.kappa0, s.kappa1))
        .collect();
    (segments, sections)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{DEFAULT_SCENARIO_TOML, parse_str};

    #[test]
    fn the_chain_closes_with_and_without_easements() {
        let mut t = parse_str(DEFAULT_SCENARIO_TOML, "d").unwrap().track;
        for le in [0.0, 30.0] {
            t.easement_length = le;
            let (segs, sections) = oval(&t);
            let last = segs.last().unwrap();
            assert!((last.end() - segs[0].start).length() < 1e-9, "le = {le}");
            assert!((last.end_heading() - 2.0 * PI).abs() < 1e-12);
            assert_eq!(sections.len(), 4);
            let mid_y: f64 = segs[0].start.y
                + segs
                    .iter()
                    .find(|s| s.s0 > 0.0 && s.kind == SegmentKind::Straight)
                    .unwrap()
                    .start
                    .y;
            assert!(mid_y.abs() < 1e-9, "centred");
        }
    }
}
