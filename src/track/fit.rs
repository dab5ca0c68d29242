//! A smooth running line fitted to a surveyed inside rail.
//!
//! The rail is a closed polygon `P₀ … P_{N−1}` in the racing direction
//! (anticlockwise), `P₀` at the start of the home straight. Its curvature is
//! concentrated at the vertices: the turning angle `τᵢ` (rad) between the
//! chords into and out of `Pᵢ`, at rail arc length `xᵢ` (m). The fitted rail
//! curvature is that distribution smoothed with a periodic Gaussian of
//! standard deviation `σ` (`smoothing`, m):
//! `κ(x) = Σᵢ τᵢ·G_σ(x − xᵢ)` (1/m), evaluated on a grid of
//! [`GRID_STEP`]; it is continuous, keeps the total turning (2π), and puts the
//! half-height of a step in curvature where the step was (the kernel is
//! symmetric). A smoothed step deviates from the sharp corner by about
//! `σ² / (2R)` (0.09 m for σ = 3 m, R = 52 m).
//!
//! The running line is the parallel curve `d` (running-line offset, m)
//! outside the rail: arc length `s = x + d·(ψ(x) − ψ(0))` and curvature
//! `κ / (1 + d·κ)`, exactly. Its curvature profile is then cut into pieces
//! with curvature linear in `s` (Douglas–Peucker to within [`KNOT_TOLERANCE`]);
//! runs of pieces whose ends differ by at most that tolerance become
//! constant, at the run's mean curvature `Δψ / Δs` (so they keep their
//! turning), and zero when that mean is below it: straights and arcs, which
//! project in closed form, with clothoids only where the curvature changes.
//! The chain is closed exactly (end point on the start point, end heading
//! 2π on) by a least-change Gauss–Newton correction of five parameters: a
//! scale of every curvature, two curvature changes of the constant curved
//! runs (proportional to the cosine and sine of their heading), and the
//! lengths of the two longest constant pieces whose directions differ most
//! (of all pieces, when those are too short to take up the gap), each step
//! shortened until every piece keeps a positive length and the error
//! shrinks (`fit/close.rs`). Last, the closed chain is placed by the rigid motion that best fits its
//! rail to the surveyed points (least squares, weighted by chord length).

use super::line::{RunningLine, TrackCoord};
use super::section::Section;
use super::segment::Segment;
use close::{Profile, build, close};
use glam::DVec2;
use std::f64::consts::TAU;

mod close;

/// Rail arc length between the samples of the smoothed curvature, m.
pub const GRID_STEP: f64 = 0.25;
/// The Gaussian is cut at this many standard deviations.
const KERNEL_REACH: f64 = 4.0;
/// Largest curvature error of the piecewise-linear profile, 1/m (a radius
/// of 5 km): over a 20 m easement it moves the line by under 1 cm.
pub const KNOT_TOLERANCE: f64 = 2e-4;

/// The fitted running line of a survey.
#[derive(Debug, Clone)]
pub struct SurveyFit {
    /// The closed segment chain along the running line, from `s = 0`.
    pub segments: Vec<Segment>,
    /// The named sections found from the curvature.
    pub sections: Vec<Section>,
    /// Largest distance of a surveyed point from the fitted rail, m.
    pub deviation_max: f64,
    /// Root mean square of those distances, m.
    pub deviation_rms: f64,
}

impl SurveyFit {
    /// Lap length at the running line, m.
    pub fn lap(&self) -> f64 {
        let last = &self.segments[self.segments.len() - 1];
        last.s0 + last.length
    }
}

/// Fits the running line `offset` m outside the closed, anticlockwise rail
/// polygon `rail` (m), smoothing its curvature over `smoothing` m. Errors say
/// what about the rail's shape prevents a track.
pub fn fit_rail(rail: &[DVec2], offset: f64, smoothing: f64) -> Result<SurveyFit, String> {
    let polygon = Polygon::of(rail)?;
    let (kappa, h) = polygon.smoothed_curvature(smoothing);
    let m = kappa.len();
    // Heading (trapezoid: exact for κ linear between samples), then the
    // running line's arc length and curvature at each sample.
    let mut psi = vec![0.0; m + 1];
    for j in 0..m {
        psi[j + 1] = psi[j] + 0.5 * h * (kappa[j] + kappa[(j + 1) % m]);
    }
    if let Some(j) = (0..m).find(|&j| 1.0 + offset * kappa[j] <= 0.1) {
        return Err(format!(
            "the rail turns right on a radius of {:.2} m at {:.1} m along it, tighter than the \
             running line's {offset} m offset allows",
            -1.0 / kappa[j],
            j as f64 * h
        ));
    }
    let s: Vec<f64> = (0..=m).map(|j| j as f64 * h + offset * psi[j]).collect();
    let k: Vec<f64> = (0..=m).map(|j| kappa[j % m] / (1.0 + offset * kappa[j % m])).collect();
    let profile = profile(&s, &k, &psi);
    let closed = close(&profile)?;
    let lap_fit: f64 = closed.lengths.iter().sum();
    let at_origin = build(&closed, DVec2::ZERO, 0.0);
    let line = RunningLine::new(at_origin, offset, offset + 1.0);
    // Where each rail point falls on the fitted line at the origin.
    let stretch = lap_fit / s[m];
    let on_line: Vec<DVec2> = polygon
        .x
        .iter()
        .take(rail.len())
        .map(|&xi| {
            let g = xi / h;
            let j = (g.floor() as usize).min(m - 1);
            let psi_i = psi[j] + (psi[j + 1] - psi[j]) * (g - j as f64);
            let si = (xi + offset * psi_i) * stretch;
            line.to_world(TrackCoord { s: si, n: 0.0 })
        })
        .collect();
    let (start, theta) = polygon.placement(&on_line);
    let segments = build(&closed, start, theta);
    let line = RunningLine::new(segments.clone(), offset, offset + 1.0);
    let (worst, rms) = deviation(&line, rail)?;
    let knots: Vec<(f64, f64)> = segments
        .iter()
        .flat_map(|seg| [(seg.s0, seg.kappa0), (seg.s0 + seg.length, seg.kappa1)])
        .collect();
    let sections = super::bends::sections(&knots, lap_fit)?;
    Ok(SurveyFit {
        segments,
        sections,
        deviation_max: worst,
        deviation_rms: rms,
    })
}

/// The rail as a closed polygon: its points, chords, the distance along
/// it of each point and the turn at each (rad).
struct Polygon<'r> {
    rail: &'r [DVec2],
    chords: Vec<DVec2>,
    /// Distance along the rail of each point, m; the last entry is the
    /// rail's length.
    x: Vec<f64>,
    turn: Vec<f64>,
}

impl<'r> Polygon<'r> {
    /// The polygon of `rail`, which must turn once round anticlockwise.
    fn of(rail: &'r [DVec2]) -> Result<Self, String> {
        let n = rail.len();
        let chords: Vec<DVec2> = (0..n).map(|i| rail[(i + 1) % n] - rail[i]).collect();
        let mut x = vec![0.0; n + 1];
        for i in 0..n {
            x[i + 1] = x[i] + chords[i].length();
        }
        let turn: Vec<f64> = (0..n)
            .map(|i| {
                let (a, b) = (chords[(i + n - 1) % n], chords[i]);
                a.perp_dot(b).atan2(a.dot(b))
            })
            .collect();
        let turning: f64 = turn.iter().sum();
        if (turning - TAU).abs() > 1e-6 {
            return Err(format!(
                "the rail turns {:.3} times round, not once anticlockwise",
                turning / TAU
            ));
        }
        Ok(Self { rail, chords, x, turn })
    }

    /// The rail's curvature (1/m) on a grid of step `h` ≈ [`GRID_STEP`] m,
    /// each point's turn spread over a Gaussian of `smoothing` m, scaled to
    /// turn exactly 2π; and `h`.
    fn smoothed_curvature(&self, smoothing: f64) -> (Vec<f64>, f64) {
        let total = self.x[self.rail.len()];
        let m = (total / GRID_STEP).ceil() as usize;
        let h = total / m as f64;
        let mut kappa = vec![0.0; m];
        let reach = (KERNEL_REACH * smoothing / h).ceil() as i64;
        let norm = 1.0 / (smoothing * TAU.sqrt());
        for (xi, ti) in self.x.iter().zip(&self.turn) {
            let c = xi / h;
            let j0 = c.round() as i64;
            for j in j0 - reach..=j0 + reach {
                let u = (j as f64 - c) * h / smoothing;
                kappa[j.rem_euclid(m as i64) as usize] += ti * norm * (-0.5 * u * u).exp();
            }
        }
        let scale = TAU / (h * kappa.iter().sum::<f64>());
        kappa.iter_mut().for_each(|k| *k *= scale);
        (kappa, h)
    }

    /// The rigid motion `(start, θ)` that puts the fitted points `on_line`
    /// (one per rail point, fitted at the origin) best onto the rail: the
    /// weighted centroids matched and the rotation of least squares, each
    /// point weighted by half its two chords.
    fn placement(&self, on_line: &[DVec2]) -> (DVec2, f64) {
        let n = self.rail.len();
        let mut sums = (0.0, DVec2::ZERO, DVec2::ZERO);
        let mut pairs = Vec::with_capacity(n);
        for (i, f) in on_line.iter().enumerate() {
            let w = 0.5 * (self.chords[i].length() + self.chords[(i + n - 1) % n].length());
            sums.0 += w;
            sums.1 += w * *f;
            sums.2 += w * self.rail[i];
            pairs.push((w, *f));
        }
        let (cf, cr) = (sums.1 / sums.0, sums.2 / sums.0);
        let (mut dot, mut cross) = (0.0, 0.0);
        for ((w, f), r) in pairs.iter().zip(self.rail) {
            let (a, b) = (*f - cf, *r - cr);
            dot += w * a.dot(b);
            cross += w * a.perp_dot(b);
        }
        let theta = cross.atan2(dot);
        (cr - DVec2::from_angle(theta).rotate(cf), theta)
    }
}

/// The largest and the root-mean-square distance (m) of the rail's points
/// from the fitted running line's rail.
fn deviation(line: &RunningLine, rail: &[DVec2]) -> Result<(f64, f64), String> {
    let (mut worst, mut sq) = (0.0f64, 0.0);
    for (i, p) in rail.iter().enumerate() {
        let c = line
            .to_track(*p)
            .ok_or_else(|| format!("the fitted rail passes more than 5 m from point {}", i + 1))?;
        worst = worst.max(c.n.abs());
        sq += c.n * c.n;
    }
    Ok((worst, (sq / rail.len() as f64).sqrt()))
}

/// The piecewise-linear profile of the samples `(s, k)` (m, 1/m; the last
/// sample is the first one a lap on) with headings `psi` (rad).
fn profile(s: &[f64], k: &[f64], psi: &[f64]) -> Profile {
    let last = s.len() - 1;
    // Douglas–Peucker on the curvature.
    let mut knots = vec![0, last];
    let mut stack = vec![(0, last)];
    while let Some((a, b)) = stack.pop() {
        let (mut worst, mut at) = (0.0, a);
        for j in a + 1..b {
            let t = (s[j] - s[a]) / (s[b] - s[a]);
            let d = (k[j] - (k[a] + t * (k[b] - k[a]))).abs();
            if d > worst {
                (worst, at) = (d, j);
            }
        }
        if worst > KNOT_TOLERANCE {
            knots.push(at);
            stack.push((a, at));
            stack.push((at, b));
        }
    }
    knots.sort_unstable();
    let count = knots.len() - 1;
    let mut values: Vec<f64> = knots.iter().map(|&j| k[j]).collect();
    let flat: Vec<bool> = (0..count)
        .map(|p| (values[p + 1] - values[p]).abs() <= KNOT_TOLERANCE)
        .collect();
    // Runs of flat pieces, circular: a run through s = 0 is one run. Start
    // after a sloped piece so no run is cut in two.
    let mut piece_run = vec![None; count];
    let mut knot_run = vec![None; count + 1];
    let mut runs = Vec::new();
    let first = (0..count).find(|&p| !flat[p]).map_or(0, |p| p + 1);
    for step in 0..count {
        let q = (first + step) % count;
        if !flat[q] || piece_run[q].is_some() {
            continue;
        }
        let mut members = vec![q];
        let mut r = (q + 1) % count;
        while flat[r] && members.len() < count {
            members.push(r);
            r = (r + 1) % count;
        }
        let (a, b) = (knots[members[0]], knots[members[members.len() - 1] + 1]);
        let wrap = b <= a;
        let dpsi = psi[b] - psi[a] + if wrap { TAU } else { 0.0 };
        let ds = s[b] - s[a] + if wrap { s[last] } else { 0.0 };
        let mut mean = dpsi / ds;
        if mean.abs() < KNOT_TOLERANCE {
            mean = 0.0;
        }
        let id = runs.len();
        for &p in &members {
            piece_run[p] = Some(id);
            for j in [p, p + 1] {
                values[j] = mean;
                knot_run[j] = Some(id);
            }
        }
        runs.push(0.5 * (psi[a] + psi[b] + if wrap { TAU } else { 0.0 }));
    }
    // The first and last knots are one point.
    if knot_run[0].is_some() {
        (values[count], knot_run[count]) = (values[0], knot_run[0]);
    } else {
        (values[0], knot_run[0]) = (values[count], knot_run[count]);
    }
    Profile {
        lengths: (0..count).map(|p| s[knots[p + 1]] - s[knots[p]]).collect(),
        values,
        knot_run,
        piece_run,
        runs,
        headings: (0..count).map(|p| 0.5 * (psi[knots[p]] + psi[knots[p + 1]])).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::SegmentKind;
    use std::f64::consts::PI;

    /// The rail of an oval of `r` (running line) and straights `ls`, from
    /// the start of the home straight, every `step` m.
    fn oval_rail(ls: f64, r: f64, d: f64, step: f64) -> Vec<DVec2> {
        let rr = r - d;
        let lap = 2.0 * ls + TAU * rr;
        let count = (lap / step).round() as usize;
        (0..count)
            .map(|i| {
                let u = i as f64 * lap / count as f64;
                let (c1, c2) = (DVec2::new(0.5 * ls, rr), DVec2::new(-0.5 * ls, rr));
                if u < ls {
                    DVec2::new(-0.5 * ls + u, 0.0)
                } else if u < ls + PI * rr {
                    c1 + DVec2::from_angle((u - ls) / rr - 0.5 * PI) * rr
                } else if u < 2.0 * ls + PI * rr {
                    DVec2::new(0.5 * ls - (u - ls - PI * rr), 2.0 * rr)
                } else {
                    c2 + DVec2::from_angle((u - 2.0 * ls - PI * rr) / rr + 0.5 * PI) * rr
                }
            })
            .collect()
    }

    #[test]
    fn an_oval_rail_fits_its_own_running_line() {
        let rail = oval_rail(80.0, 52.0, 1.0, 0.5);
        let fit = fit_rail(&rail, 1.0, 3.0).unwrap();
        let lap = 160.0 + TAU * 52.0;
        assert!((fit.lap() - lap).abs() < 0.05 * lap / 100.0, "lap {}", fit.lap());
        eprintln!(
            "lap {} vs {lap}, {} segments, max deviation {} m",
            fit.lap(),
            fit.segments.len(),
            fit.deviation_max
        );
        let last = fit.segments.last().unwrap();
        assert!((last.end() - fit.segments[0].start).length() < 1e-8);
        assert!((last.end_heading() - fit.segments[0].heading0 - TAU).abs() < 1e-9);
        // The smoothed corners move the rail by about σ²/(2R) = 0.09 m.
        assert!(fit.deviation_max < 0.15, "max deviation {}", fit.deviation_max);
        // Mostly straights and arcs.
        let clothoids = fit.segments.iter().filter(|s| s.kind == SegmentKind::Clothoid).count();
        assert!(clothoids <= 40, "{clothoids} clothoids of {}", fit.segments.len());
        let arcs: Vec<_> = fit.segments.iter().filter(|s| s.kind == SegmentKind::Arc).collect();
        assert_eq!(arcs.len(), 2);
        for a in arcs {
            assert!((1.0 / a.kappa0 - 52.0).abs() < 0.05, "arc radius {}", 1.0 / a.kappa0);
        }
    }

    /// An egg `a` by `b` m (x = a/2·cos t, y = b/2·sin t·(1 + 0.1·cos t)),
    /// `n` points from `t0`, anticlockwise.
    fn egg_rail(a: f64, b: f64, n: usize, t0: f64) -> Vec<DVec2> {
        (0..n)
            .map(|i| {
                let t = t0 + TAU * i as f64 / n as f64;
                DVec2::new(0.5 * a * t.cos(), 0.5 * b * t.sin() * (1.0 + 0.1 * t.cos()))
            })
            .collect()
    }

    /// Issue #24 point 5: on these eggs the longest constant pieces are a
    /// few metres long, the closing step lengthened one by less than minus
    /// its length, and building that chain panicked (`clamp` with min >
    /// max). Now the steps are shortened and the closure falls back to the
    /// longest pieces of all.
    #[test]
    fn an_egg_whose_full_closing_step_overshoots_still_closes() {
        let fit = fit_rail(&egg_rail(100.0, 60.0, 50, 4.712), 1.0, 3.0).unwrap();
        assert!(fit.segments.iter().all(|s| s.length > 0.0));
        let last = fit.segments.last().unwrap();
        assert!((last.end() - fit.segments[0].start).length() < 1e-8);
        assert!((last.end_heading() - fit.segments[0].heading0 - TAU).abs() < 1e-9);
        // The polygon's perimeter is 255.28 m and the running line 1 m out
        // 2π m longer: 261.56 m (measured 261.72 m, 0.20 m off the points
        // at most, the 5 m chords' corners rounded off).
        assert!((fit.lap() - 261.56).abs() < 0.5, "lap {}", fit.lap());
        assert!(fit.deviation_max < 0.25, "max deviation {}", fit.deviation_max);
        assert_eq!(fit.sections.len(), 4);
        // The issue's own egg (600 points from t = 0.5, σ = 0.5 m) closes
        // too, and is refused for what it is: it starts in a bend.
        let e = fit_rail(&egg_rail(100.0, 60.0, 600, 0.5), 1.0, 0.5).unwrap_err();
        assert!(e.contains("lies inside a bend"), "{e}");
    }

    #[test]
    fn a_clockwise_rail_is_refused() {
        let mut rail = oval_rail(80.0, 52.0, 1.0, 0.5);
        rail.reverse();
        let e = fit_rail(&rail, 1.0, 3.0).unwrap_err();
        assert!(e.contains("-1.000 times"), "{e}");
    }
}
