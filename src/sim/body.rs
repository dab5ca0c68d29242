//! A runner's body as a capsule: a segment along its heading with round
//! ends, `body_length` nose to tail and `body_width` wide (MODEL.md: about
//! 1 m by 0.25-0.3 m). Side-by-side runners can be centimetres apart,
//! nose-to-tail ones a length apart, which one circle cannot represent.
//! The avoidance factor measures predicted clearances with it; the contact
//! contacts use the same spine distance (`sim::contact`).

use glam::DVec2;

/// Half the length of a body's spine segment, m: the capsule's length
/// less its two round ends.
pub fn half_spine(length: f64, width: f64) -> f64 {
    0.5 * (length - width).max(0.0)
}

/// The closest points of segments `a0–a1` and `b0–b1` (m): `(pa, pb)`.
pub fn closest_points(a0: DVec2, a1: DVec2, b0: DVec2, b1: DVec2) -> (DVec2, DVec2) {
    let (d1, d2, r) = (a1 - a0, b1 - b0, a0 - b0);
    let (a, e, f) = (d1.length_squared(), d2.length_squared(), d2.dot(r));
    // Degenerate segments are points: the clamps below handle them.
    let (s, t) = if a <= f64::EPSILON && e <= f64::EPSILON {
        (0.0, 0.0)
    } else if a <= f64::EPSILON {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e <= f64::EPSILON {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s = if denom > f64::EPSILON {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    (a0 + d1 * s, b0 + d2 * t)
}

/// Distance between the spines of two bodies centred `offset` apart (m,
/// from the first to the second) along unit headings `ha`, `hb`, with spine
/// half-length `half` (m); and the unit direction from the first's closest
/// point to the second's (`fallback` when they coincide).
pub fn spine_gap(offset: DVec2, ha: DVec2, hb: DVec2, half: f64, fallback: DVec2) -> (f64, DVec2) {
    let (pa, pb) = closest_points(-ha * half, ha * half, offset - hb * half, offset + hb * half);
    let d = pb - pa;
    let len = d.length();
    (len, if len > 1e-9 { d / len } else { fallback })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn side_by_side_bodies_are_a_width_apart_and_nose_to_tail_a_length() {
        let h = DVec2::X;
        let half = half_spine(1.0, 0.3);
        // Abreast 0.75 m apart: the spines are 0.75 m apart, sideways.
        let (gap, dir) = spine_gap(DVec2::new(0.0, 0.75), h, h, half, h);
        assert!((gap - 0.75).abs() < 1e-12 && (dir - DVec2::Y).length() < 1e-12);
        // Nose to tail 1.2 m apart: the spines end 1.2 − 0.7 = 0.5 m apart.
        let (gap, dir) = spine_gap(DVec2::new(1.2, 0.0), h, h, half, h);
        assert!((gap - 0.5).abs() < 1e-12 && (dir - DVec2::X).length() < 1e-12);
        // Crossing at right angles through each other's centres: touching.
        let (gap, _) = spine_gap(DVec2::ZERO, h, DVec2::Y, half, h);
        assert!(gap < 1e-12);
        // A point against a segment's middle.
        let (pa, pb) = closest_points(DVec2::ZERO, DVec2::ZERO, DVec2::new(-1.0, 2.0), DVec2::new(1.0, 2.0));
        assert_eq!((pa, pb), (DVec2::ZERO, DVec2::new(0.0, 2.0)));
    }
}
