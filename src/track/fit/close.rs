//! The fitted curvature profile closed into a loop, and built into its
//! segment chain.
//!
//! Five parameters (see [`apply`]) are changed as little as possible until
//! the chain from the origin at heading 0 ends on the origin at heading 2π.
//! Gauss–Newton steps, each shortened (halved) until every piece keeps a
//! positive length and the closing error shrinks: on a shape far from a
//! track (an egg with no real straights, a rail of a few dozen points) the
//! full step can lengthen one piece by less than minus its length, and a
//! chain with a piece of negative length is no curve at all.

use super::super::segment::{Segment, SegmentKind};
use glam::{DMat3, DVec2, DVec3};
use std::f64::consts::TAU;

/// Gauss–Newton steps before the closure gives up (a track closes in 3 to
/// 6 full steps; shortened steps converge more slowly).
const STEPS: usize = 60;
/// Halvings of one step before the closure gives up: 2⁻³⁰ of a step is
/// below the Jacobian's own finite-difference step.
const HALVINGS: usize = 30;
/// The closing error accepted: end point (m) and end heading (rad).
const CLOSED: f64 = 1e-10;

/// The piecewise-linear curvature profile: knot `j` has value `values[j]`
/// (1/m); piece `p` runs from knot `p` to knot `p + 1` over `lengths[p]`
/// (m). The last knot is the first one a lap on. `knot_run[j]` is the
/// constant run knot `j` belongs to, and `runs[r]` that run's mid-heading
/// (rad).
#[derive(Debug, Clone)]
pub(super) struct Profile {
    pub(super) lengths: Vec<f64>,
    pub(super) values: Vec<f64>,
    pub(super) knot_run: Vec<Option<usize>>,
    pub(super) piece_run: Vec<Option<usize>>,
    pub(super) runs: Vec<f64>,
    /// Mid-heading of each piece, rad.
    pub(super) headings: Vec<f64>,
}

impl Profile {
    /// Every piece of positive, finite length and every curvature finite:
    /// a profile [`build`] can turn into a chain.
    fn is_buildable(&self) -> bool {
        self.lengths.iter().all(|l| l.is_finite() && *l > 0.0) && self.values.iter().all(|v| v.is_finite())
    }
}

fn kind_of(k0: f64, k1: f64) -> SegmentKind {
    if k0 == 0.0 && k1 == 0.0 {
        SegmentKind::Straight
    } else if k0 == k1 && k0 > 0.0 {
        // Only left-hand arcs: the arc projection assumes the infield on
        // the centre's side; a right-hand run stays a clothoid.
        SegmentKind::Arc
    } else {
        SegmentKind::Clothoid
    }
}

/// The chain of profile `p` from `start` at `heading` (m, rad). Every
/// piece of `p` has a positive length ([`Profile::is_buildable`]).
pub(super) fn build(p: &Profile, start: DVec2, heading: f64) -> Vec<Segment> {
    let mut segments: Vec<Segment> = Vec::with_capacity(p.lengths.len());
    let (mut at, mut h, mut s0) = (start, heading, 0.0);
    for (i, &length) in p.lengths.iter().enumerate() {
        let (k0, k1) = (p.values[i], p.values[i + 1]);
        let seg = Segment::new(kind_of(k0, k1), s0, length, at, h, k0, k1);
        (at, h, s0) = (seg.end(), seg.end_heading(), s0 + length);
        segments.push(seg);
    }
    segments
}

/// The chain's closing error from the origin at heading 0: end point (m)
/// and end heading less 2π (rad); `None` for a profile that is no chain
/// (a piece of zero or negative length, a value not finite).
fn residual(p: &Profile) -> Option<DVec3> {
    if !p.is_buildable() {
        return None;
    }
    let last = build(p, DVec2::ZERO, 0.0).pop()?;
    let end = last.end();
    let r = DVec3::new(end.x, end.y, last.end_heading() - TAU);
    r.is_finite().then_some(r)
}

/// `base` with the five closing parameters `q` applied (see the module
/// header): `q[0]` scales every curvature, `q[1]`, `q[2]` change each
/// constant run's curvature by `(q1·cos ψ̄ + q2·sin ψ̄)·κ` (zero on a
/// straight), `q[3]`, `q[4]` lengthen pieces `long` by `q·lap` m.
fn apply(base: &Profile, long: [usize; 2], lap: f64, q: &[f64; 5]) -> Profile {
    let mut out = base.clone();
    for (v, run) in out.values.iter_mut().zip(&base.knot_run) {
        let mut f = 1.0 + q[0];
        if let Some(r) = run {
            f += q[1] * base.runs[*r].cos() + q[2] * base.runs[*r].sin();
        }
        *v *= f;
    }
    out.lengths[long[0]] += q[3] * lap;
    out.lengths[long[1]] += q[4] * lap;
    out
}

/// The profile `base` closed: end point on the start point, end heading 2π
/// on, by the least-change Gauss–Newton steps of [`apply`]'s parameters,
/// each shortened until the chain stays a chain and closes better. The two
/// lengthened pieces are the longest constant ones (straights and arcs keep
/// their shape) and, when those are too short to take up the gap (a rail
/// whose curvature changes everywhere has only short constant runs), the
/// longest of all.
pub(super) fn close(base: &Profile) -> Result<Profile, String> {
    let count = base.lengths.len();
    let constant: Vec<usize> = (0..count).filter(|&i| base.piece_run[i].is_some()).collect();
    if constant.len() >= 2
        && let Some(closed) = close_with(base, &constant)
    {
        return Ok(closed);
    }
    let all: Vec<usize> = (0..count).collect();
    close_with(base, &all)
        .ok_or_else(|| "the fitted rail does not close: the survey's shape is not a track".to_string())
}

/// [`close`] lengthening two pieces of `pool` (the longest, and the one
/// farthest across it); `None` when the steps stop short of closing.
fn close_with(base: &Profile, pool: &[usize]) -> Option<Profile> {
    let lap: f64 = base.lengths.iter().sum();
    let len = |i: usize| base.lengths[i];
    let l1 = *pool.iter().max_by(|&&a, &&b| len(a).total_cmp(&len(b)))?;
    let across = |i: usize| len(i) * (base.headings[i] - base.headings[l1]).sin().abs();
    let l2 = pool
        .iter()
        .copied()
        .filter(|&i| i != l1)
        .max_by(|&a, &b| across(a).total_cmp(&across(b)))
        .unwrap_or(l1);
    let mut q = [0.0; 5];
    let mut current = apply(base, [l1, l2], lap, &q);
    let mut r = residual(&current)?;
    for _ in 0..STEPS {
        if r.abs().max_element() < CLOSED {
            return Some(current);
        }
        // Jacobian by forward differences; minimum-norm step.
        let step = 1e-7;
        let mut cols = [DVec3::ZERO; 5];
        for (c, col) in cols.iter_mut().enumerate() {
            let mut qc = q;
            qc[c] += step;
            *col = (residual(&apply(base, [l1, l2], lap, &qc))? - r) / step;
        }
        let jjt = cols.iter().fold(DMat3::ZERO, |acc, c| {
            acc + DMat3::from_cols(*c * c.x, *c * c.y, *c * c.z)
        });
        if jjt.determinant().abs() < 1e-30 {
            return None;
        }
        let y = jjt.inverse() * (-r);
        let dq: [f64; 5] = std::array::from_fn(|c| cols[c].dot(y));
        let mut t = 1.0;
        let mut accepted = None;
        for _ in 0..=HALVINGS {
            let qt: [f64; 5] = std::array::from_fn(|c| q[c] + t * dq[c]);
            let trial = apply(base, [l1, l2], lap, &qt);
            if let Some(rt) = residual(&trial).filter(|rt| rt.length() < r.length()) {
                accepted = Some((qt, trial, rt));
                break;
            }
            t *= 0.5;
        }
        (q, current, r) = accepted?;
    }
    None
}
