//! The named sections of a surveyed track, found from its running line's
//! curvature.
//!
//! The rule: a bend candidate is a stretch where the curvature exceeds a
//! quarter of the lap's peak curvature; the two candidates that turn most
//! are the bends. Each bend is then the stretch around its own peak where
//! the curvature exceeds half of that peak (for a sharp step from straight to
//! arc, the step itself: the fit's symmetric smoothing puts the half-height
//! there; for an easement, its middle). The first bend is the first one
//! after `s = 0`, the start of the home straight; the second bend runs to the
//! end of the lap (when the surveyed start lies a little past the rule's end
//! of the second bend, that stretch counts as second bend). Its `radius` is
//! `1 / peak` (m).

use super::section::{BACK_STRAIGHT, FIRST_BEND, HOME_STRAIGHT, SECOND_BEND, Section, SectionKind};

/// Spacing of the curvature samples the rule reads, m.
const STEP: f64 = 0.01;
/// How far a bend may reach past `s = 0` (m) and still be taken as ending
/// (or starting) there: rounding at the step of a re-imported track.
const SEAM: f64 = 0.5;

/// The sections of a lap of `lap` m whose curvature is piecewise linear
/// through `knots` `(s, κ)` (m, 1/m; increasing `s` from 0 to `lap`).
pub fn sections(knots: &[(f64, f64)], lap: f64) -> Result<Vec<Section>, String> {
    let (k, ds) = sampled(knots, lap);
    let peak = k.iter().copied().fold(f64::MIN, f64::max);
    if peak <= 0.0 {
        return Err("the rail has no bend".to_string());
    }
    let candidates = candidate_bends(&k, ds, peak)?;
    let mut bends: Vec<(f64, f64, f64)> = candidates[..2]
        .iter()
        .map(|&(_, top)| half_peak_extent(&k, ds, top))
        .collect();
    for b in &mut bends {
        within_lap(b, lap)?;
    }
    bends.sort_by(|a, b| a.0.total_cmp(&b.0));
    let [(s1, e1, k1), (s2, _, k2)] = [bends[0], bends[1]];
    let straight = |name, start: f64, end: f64| Section {
        name,
        kind: SectionKind::Straight,
        start,
        length: end - start,
        radius: None,
    };
    let bend = |name, start: f64, end: f64, k: f64| Section {
        name,
        kind: SectionKind::Bend,
        start,
        length: end - start,
        radius: Some(1.0 / k),
    };
    if s1 <= 0.0 {
        return Err("the home straight has no length: s = 0 is where the first bend starts".to_string());
    }
    Ok(vec![
        straight(HOME_STRAIGHT, 0.0, s1),
        bend(FIRST_BEND, s1, e1, k1),
        straight(BACK_STRAIGHT, e1, s2),
        bend(SECOND_BEND, s2, lap, k2),
    ])
}

/// The curvature (1/m) sampled every `ds` ≈ [`STEP`] m round the lap from
/// `s = 0`, and `ds`.
fn sampled(knots: &[(f64, f64)], lap: f64) -> (Vec<f64>, f64) {
    let n = (lap / STEP).ceil() as usize;
    let ds = lap / n as f64;
    let mut k = Vec::with_capacity(n);
    let mut i = 0;
    for j in 0..n {
        let s = j as f64 * ds;
        while i + 2 < knots.len() && knots[i + 1].0 <= s {
            i += 1;
        }
        let ((s0, k0), (s1, k1)) = (knots[i], knots[i + 1]);
        k.push(if s1 > s0 {
            k0 + (k1 - k0) * (s - s0) / (s1 - s0)
        } else {
            k1
        });
    }
    (k, ds)
}

/// The candidate bends: the circular runs of samples above a quarter of
/// the `peak`, each as its turn (rad) and its highest sample, most turning
/// first; an error unless there are two at least.
fn candidate_bends(k: &[f64], ds: f64, peak: f64) -> Result<Vec<(f64, usize)>, String> {
    let n = k.len();
    let above: Vec<bool> = k.iter().map(|&v| v > 0.25 * peak).collect();
    let Some(origin) = (0..n).find(|&j| !above[j]) else {
        return Err("the rail curves all the way round: it has no straights".to_string());
    };
    let mut candidates: Vec<(f64, usize)> = Vec::new();
    let mut j = 0;
    while j < n {
        let at = (origin + j) % n;
        if above[at] {
            let (mut turn, mut top) = (0.0, at);
            while j < n && above[(origin + j) % n] {
                let q = (origin + j) % n;
                turn += k[q] * ds;
                if k[q] > k[top] {
                    top = q;
                }
                j += 1;
            }
            candidates.push((turn, top));
        }
        j += 1;
    }
    if candidates.len() < 2 {
        return Err(format!(
            "the rail has {} bend(s) (stretches where the curvature exceeds a quarter of its \
             peak); a track has two",
            candidates.len()
        ));
    }
    candidates.sort_by(|a, b| b.0.total_cmp(&a.0));
    Ok(candidates)
}

/// A bend as `(start, end, peak curvature)` (m, m, 1/m): out from its
/// highest sample `top` while above half of it, the crossings interpolated
/// between samples; `start` may be negative and `end` past the lap where
/// the bend holds s = 0.
fn half_peak_extent(k: &[f64], ds: f64, top: usize) -> (f64, f64, f64) {
    let n = k.len();
    let half = 0.5 * k[top];
    let at = |j: i64| k[j.rem_euclid(n as i64) as usize];
    let (mut a, mut b) = (top as i64, top as i64);
    while at(a - 1) > half && top as i64 - a < n as i64 {
        a -= 1;
    }
    while at(b + 1) > half && b - (top as i64) < n as i64 {
        b += 1;
    }
    let cross = |inside: i64, outside: i64| {
        let (ki, ko) = (at(inside), at(outside));
        let t = (ki - half) / (ki - ko);
        (inside as f64 + t * (outside - inside) as f64) * ds
    };
    (cross(a, a - 1), cross(b, b + 1), k[top])
}

/// A bend past `s = 0` by rounding ends (or starts) there; one that holds
/// `s = 0` is an error: the lap must start on the home straight.
fn within_lap(b: &mut (f64, f64, f64), lap: f64) -> Result<(), String> {
    if b.0 < 0.0 && b.0 > -SEAM {
        b.0 = 0.0;
    }
    if b.1 > lap && b.1 < lap + SEAM {
        b.1 = lap;
    }
    if b.0 < 0.0 || b.1 > lap {
        return Err(format!(
            "the start of the home straight (s = 0) lies inside a bend (from {:.1} m before it \
             to {:.1} m after it): name a point on the home straight with home_straight_start",
            -b.0.min(b.1 - lap),
            b.1.rem_euclid(lap).max(0.0)
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bends_end_at_half_their_own_peak() {
        // Straight 0..80, ramp 80..100 up to 1/50, arc, ramp down over
        // 250..260, straight, a sharp-edged bend of 1/30 from 340 to 420.
        let knots = [
            (0.0, 0.0),
            (80.0, 0.0),
            (100.0, 0.02),
            (240.0, 0.02),
            (260.0, 0.0),
            (340.0, 0.0),
            (340.0, 1.0 / 30.0),
            (420.0, 1.0 / 30.0),
            (420.0, 0.0),
            (450.0, 0.0),
        ];
        let secs = sections(&knots, 450.0).unwrap();
        let names: Vec<_> = secs.iter().map(|s| s.name).collect();
        assert_eq!(names, [HOME_STRAIGHT, FIRST_BEND, BACK_STRAIGHT, SECOND_BEND]);
        assert!((secs[1].start - 90.0).abs() < 0.02, "{:?}", secs[1]);
        assert!((secs[1].end() - 250.0).abs() < 0.02, "{:?}", secs[1]);
        assert!((secs[1].radius.unwrap() - 50.0).abs() < 1e-9);
        assert!((secs[3].start - 340.0).abs() < 0.02, "{:?}", secs[3]);
        assert_eq!(secs[3].end(), 450.0);
    }

    #[test]
    fn one_bend_is_not_a_track() {
        let knots = [(0.0, 0.0), (100.0, 0.0), (110.0, 0.05), (200.0, 0.0), (300.0, 0.0)];
        let e = sections(&knots, 300.0).unwrap_err();
        assert!(e.contains("1 bend"), "{e}");
    }
}
