//! The checks a surveyed rail must pass before it is fitted, each failure
//! naming the file, the row and what is wrong.
//!
//! A rail is a closed loop of at least [`MIN_POINTS`] points: no two
//! consecutive points closer than [`DUPLICATE_GAP`]; the last point at most
//! [`CLOSE_FACTOR`] times the median spacing from the first (a last point
//! repeating the first closes the loop explicitly and is dropped); no turn
//! of more than [`SPIKE_DEG`] between the chords into and out of a point;
//! the loop does not cross itself; and it runs anticlockwise (the infield on
//! the left in the racing direction). Its extent (the larger side of its
//! bounding box) is at most [`MAX_EXTENT`] and its length at most
//! [`MAX_RAIL_LENGTH`], checked before anything grows with them: the fit
//! samples the rail every 0.25 m, and a circle of 1e9 m radius would ask
//! for hundreds of GB.

use crate::error::InputError;
use crate::track::UniformGrid;
use glam::DVec2;

/// Fewest points of a surveyed rail.
pub const MIN_POINTS: usize = 20;
/// Consecutive points closer than this are one point repeated, m.
pub const DUPLICATE_GAP: f64 = 1e-3;
/// The closing gap may be at most this many times the median spacing.
pub const CLOSE_FACTOR: f64 = 3.0;
/// Largest turn at one point, deg: a ±2 cm survey error on points 0.5 m
/// apart turns at most ~9°, a point 0.2 m off the rail ~40°.
pub const SPIKE_DEG: f64 = 30.0;

/// Largest extent of a surveyed rail (the larger side of its bounding
/// box), m: a greyhound track is 100 to 250 m across; 10 km is a margin no
/// survey reaches by mistake of scale short of a unit error (km for m).
pub const MAX_EXTENT: f64 = 10_000.0;
/// Longest surveyed rail (the loop's length), m: laps are 400 to 600 m.
pub const MAX_RAIL_LENGTH: f64 = 20_000.0;

/// A surveyed point and its file line.
pub(super) type Point = (usize, DVec2);

/// An error at the row on file line `line` of `label`.
fn row_error(label: &str, line: usize, message: String, allowed: String) -> InputError {
    let mut e = InputError::file(label, format!("row {line}: {message}")).at(line, 1);
    e.allowed = Some(allowed);
    e
}

/// An error about the whole rail of `label`.
fn rail_error(label: &str, message: String, allowed: String) -> InputError {
    let mut e = InputError::file(label, message);
    e.allowed = Some(allowed);
    e
}

/// Checks `points` (named `label`), dropping a last point that repeats
/// the first: enough of them, a rail of a track's size, distinct
/// neighbours, a closed loop without spikes or crossings, anticlockwise.
pub(super) fn check_rail(points: &mut Vec<Point>, label: &str) -> Result<(), InputError> {
    if points.len() >= 2 && points[0].1.distance(points[points.len() - 1].1) < DUPLICATE_GAP {
        points.pop();
    }
    let n = points.len();
    if n < MIN_POINTS {
        return Err(rail_error(
            label,
            format!("{n} rail points are too few to fit a track"),
            format!("at least {MIN_POINTS} points"),
        ));
    }
    check_size(points, label)?;
    check_spacing(points, label)?;
    check_shape(points, label)?;
    let area: f64 = (0..n).map(|i| points[i].1.perp_dot(points[(i + 1) % n].1)).sum::<f64>() / 2.0;
    if area < 0.0 {
        return Err(rail_error(
            label,
            format!(
                "the points run clockwise (signed area {area:.0} m^2): the racing direction must \
                 have the infield on the left; set `reverse = true` in [track.survey] if the \
                 survey runs against the racing direction"
            ),
            "points anticlockwise in the racing direction".to_string(),
        ));
    }
    Ok(())
}

/// The rail's extent and length within a track's.
fn check_size(points: &[Point], label: &str) -> Result<(), InputError> {
    let n = points.len();
    let (lo, hi) = points
        .iter()
        .fold((DVec2::splat(f64::MAX), DVec2::splat(f64::MIN)), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    let extent = (hi - lo).max_element();
    if extent > MAX_EXTENT {
        return Err(rail_error(
            label,
            format!(
                "the rail spans {extent:.0} m (x {:.0} to {:.0} m, y {:.0} to {:.0} m): no track is that big",
                lo.x, hi.x, lo.y, hi.y
            ),
            format!("a rail at most {MAX_EXTENT:.0} m across"),
        ));
    }
    let length: f64 = (0..n).map(|i| points[i].1.distance(points[(i + 1) % n].1)).sum();
    if length > MAX_RAIL_LENGTH {
        return Err(rail_error(
            label,
            format!("the rail is {length:.0} m long: no track is that long"),
            format!("a rail at most {MAX_RAIL_LENGTH:.0} m long"),
        ));
    }
    Ok(())
}

/// Neighbouring points apart, and the last near the first (a closed loop,
/// within [`CLOSE_FACTOR`] times the median spacing).
fn check_spacing(points: &[Point], label: &str) -> Result<(), InputError> {
    let n = points.len();
    for w in points.windows(2) {
        let d = w[0].1.distance(w[1].1);
        if d < DUPLICATE_GAP {
            return Err(row_error(
                label,
                w[1].0,
                format!("repeats row {} ({:.2} mm apart)", w[0].0, d * 1e3),
                format!("consecutive points at least {} mm apart", DUPLICATE_GAP * 1e3),
            ));
        }
    }
    let mut spacing: Vec<f64> = points.windows(2).map(|w| w[0].1.distance(w[1].1)).collect();
    spacing.sort_by(f64::total_cmp);
    let median = spacing[spacing.len() / 2];
    let gap = points[n - 1].1.distance(points[0].1);
    if gap > CLOSE_FACTOR * median {
        return Err(row_error(
            label,
            points[n - 1].0,
            format!(
                "the loop is open: the last point is {gap:.2} m from the first (row {})",
                points[0].0
            ),
            format!(
                "a closed loop: the last point at most {CLOSE_FACTOR} x the median spacing \
                 ({:.3} m) from the first",
                CLOSE_FACTOR * median
            ),
        ));
    }
    Ok(())
}

/// No spike (a turn over [`SPIKE_DEG`] at a point) and no crossing.
fn check_shape(points: &[Point], label: &str) -> Result<(), InputError> {
    let n = points.len();
    for i in 0..n {
        let (a, b, c) = (points[(i + n - 1) % n].1, points[i].1, points[(i + 1) % n].1);
        let (u, v) = (b - a, c - b);
        let turn = u.perp_dot(v).atan2(u.dot(v)).to_degrees();
        if turn.abs() > SPIKE_DEG {
            return Err(row_error(
                label,
                points[i].0,
                format!(
                    "a spike: the rail turns {turn:.1} deg at this point (between rows {} and {})",
                    points[(i + n - 1) % n].0,
                    points[(i + 1) % n].0
                ),
                format!("at most {SPIKE_DEG} deg between neighbouring points"),
            ));
        }
    }
    if let Some((i, j)) = crossing(points) {
        let row = |k: usize| points[k % n].0;
        return Err(row_error(
            label,
            row(j),
            format!(
                "the rail crosses itself: the stretch from row {} to row {} crosses the one from row {} to row {}",
                row(i),
                row(i + 1),
                row(j),
                row(j + 1)
            ),
            "a simple closed loop".to_string(),
        ));
    }
    Ok(())
}

/// The first pair of non-neighbouring chords `(i, j)` (chord `k` from point
/// `k` to point `k + 1`, the last back to the first) that meet, found
/// through a grid of the chords.
fn crossing(points: &[Point]) -> Option<(usize, usize)> {
    let n = points.len();
    let chord = |k: usize| (points[k].1, points[(k + 1) % n].1);
    let entries: Vec<(u32, DVec2, f64)> = (0..n)
        .map(|k| {
            let (a, b) = chord(k);
            (k as u32, 0.5 * (a + b), 0.5 * a.distance(b))
        })
        .collect();
    let (lo, hi) = points
        .iter()
        .fold((DVec2::splat(f64::MAX), DVec2::splat(f64::MIN)), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    let longest = entries.iter().map(|e| e.2).fold(0.0, f64::max);
    let cell = (4.0 * longest).max((hi - lo).max_element() / 512.0).max(1e-3);
    let grid = UniformGrid::build(lo - cell, hi + cell, cell, &entries);
    let mut found: Option<(usize, usize)> = None;
    for (i, entry) in entries.iter().enumerate() {
        let (a, b) = chord(i);
        grid.visit(entry.1, entry.2, |j| {
            let j = j as usize;
            let neighbours = j == i || j == (i + 1) % n || i == (j + 1) % n;
            if j > i && !neighbours && found.is_none_or(|f| (i, j) < f) {
                let (c, d) = chord(j);
                if segments_meet(a, b, c, d) {
                    found = Some((i, j));
                }
            }
        });
        if found.is_some() {
            break;
        }
    }
    found
}

/// Whether segments `ab` and `cd` share a point.
fn segments_meet(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let side = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    let (d1, d2) = (side(c, d, a), side(c, d, b));
    let (d3, d4) = (side(a, b, c), side(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    let on = |p: DVec2, q: DVec2, r: DVec2, s: f64| {
        s == 0.0 && r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    on(c, d, a, d1) || on(c, d, b, d2) || on(a, b, c, d3) || on(a, b, d, d4)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(n: usize) -> Vec<Point> {
        (0..n)
            .map(|i| {
                (
                    i + 2,
                    DVec2::from_angle(i as f64 / n as f64 * std::f64::consts::TAU) * 50.0,
                )
            })
            .collect()
    }

    #[test]
    fn a_circle_passes_and_a_figure_eight_crosses() {
        let mut c = circle(400);
        check_rail(&mut c, "c.csv").unwrap();
        // A figure eight: the second half of the circle mirrored.
        let mut eight: Vec<Point> = (0..400)
            .map(|i| {
                let t = i as f64 / 400.0 * std::f64::consts::TAU;
                (i + 2, DVec2::new((2.0 * t).sin() * 30.0, t.sin() * 60.0))
            })
            .collect();
        let e = check_rail(&mut eight, "e.csv").unwrap_err();
        assert!(e.message.contains("crosses itself"), "{e}");
    }

    #[test]
    fn a_repeated_first_point_closes_the_loop() {
        let mut c = circle(100);
        c.push((102, c[0].1));
        check_rail(&mut c, "c.csv").unwrap();
        assert_eq!(c.len(), 100);
    }
}
