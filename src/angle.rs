//! Plane-angle helpers for headings and tangents kept as unit vectors.
//!
//! A runner's heading is stored both as an unwrapped angle `ψ` (rad, for
//! yaw rates) and as its unit vector `ĥ = (cos ψ, sin ψ)`. The systems turn
//! headings by small angles every tick (at most `ω·dt`, ~0.02 rad), so they
//! rotate the vector instead of going back through `atan2` and `sin_cos`:
//! one `atan2` per turn measured, no trigonometry for a turn applied.

use glam::DVec2;
use std::f64::consts::{PI, TAU};

/// Returns `angle` shifted by whole turns to lie within π of `near`, rad.
pub fn unwrap_near(angle: f64, near: f64) -> f64 {
    angle - TAU * ((angle - near + PI) / TAU).floor()
}

/// Signed angle from unit vector `from` to vector `to`, rad in `(−π, π]`
/// (anticlockwise positive). Angles within ±45° of `from` (the usual
/// case: a tick's turn, the sight line) skip the library's `atan2`: with
/// `t = y/x`, under 0.05 the `atan` series; up to 1, a table of
/// `atan(k/16)` and the series of the remainder
/// `atan t = atan c + atan((t − c)/(1 + t·c))`, `c = k/16`, `|remainder|`
/// ≤ 1/32 (each within an ulp or two of the library).
pub fn signed_angle(from: DVec2, to: DVec2) -> f64 {
    let (y, x) = (from.perp_dot(to), from.dot(to));
    if x > 0.0 && y.abs() < 0.05 * x {
        atan_series(y / x)
    } else if x > 0.0 && y.abs() <= x {
        let t = (y / x).abs();
        let k = (t * 16.0).round();
        let c = k / 16.0;
        let a = ATAN_SIXTEENTHS[k as usize] + atan_series((t - c) / (1.0 + t * c));
        a.copysign(y)
    } else {
        y.atan2(x)
    }
}

/// `atan t` for `|t|` ≤ 0.05 by its series (truncation below 1e-18
/// relative, under an ulp).
fn atan_series(t: f64) -> f64 {
    // Estrin's scheme: the pairs are independent, so the chain of
    // dependent operations is half as long as Horner's.
    let u = t * t;
    let u2 = u * u;
    let a = 1.0 - u * (1.0 / 3.0);
    let b = 1.0 / 5.0 - u * (1.0 / 7.0);
    let c = 1.0 / 9.0 - u * (1.0 / 11.0);
    t * (a + u2 * (b + u2 * c))
}

/// `atan(k/16)`, k = 0..=16, rad (the library's values; a test checks them).
#[allow(clippy::excessive_precision)]
const ATAN_SIXTEENTHS: [f64; 17] = [
    0.0,
    0.06241880999595735,
    0.12435499454676144,
    0.18534794999569476,
    0.24497866312686414,
    0.3028848683749714,
    0.35877067027057225,
    0.4124104415973873,
    0.4636476090008061,
    0.5123894603107377,
    0.5585993153435624,
    0.6022873461349642,
    0.6435011087932844,
    0.6823165548747481,
    0.7188299996216245,
    0.7531512809621944,
    std::f64::consts::FRAC_PI_4,
];

/// `(cos a, sin a)` as a rotation: Taylor series for the small angles of one
/// tick's turn (|a| ≤ 0.05 rad: truncation below 1e-19, under an ulp), the
/// library's `sin_cos` otherwise.
pub fn rotation(a: f64) -> DVec2 {
    if a.abs() > 0.05 {
        let (sin, cos) = a.sin_cos();
        return DVec2::new(cos, sin);
    }
    // Estrin forms (independent pairs, a short dependency chain) with the
    // coefficients folded at compile time: no division on the path.
    let u = a * a;
    let u2 = u * u;
    let sin = a * ((1.0 - u * (1.0 / 6.0)) + u2 * (1.0 / 120.0 - u * (1.0 / 5040.0)));
    let cos = (1.0 - u * 0.5) + u2 * ((1.0 / 24.0 - u * (1.0 / 720.0)) + u2 * (1.0 / 40320.0));
    DVec2::new(cos, sin)
}

/// Unit vector `dir` turned anticlockwise by `a` rad.
pub fn turn(dir: DVec2, a: f64) -> DVec2 {
    rotation(a).rotate(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_angle_rotation_matches_the_library_to_an_ulp() {
        for i in -1000..=1000 {
            let a = f64::from(i) * 0.05 / 1000.0;
            let r = rotation(a);
            let (sin, cos) = a.sin_cos();
            assert!((r.x - cos).abs() <= 2.0 * f64::EPSILON, "cos at {a}");
            assert!(
                (r.y - sin).abs() <= 2.0 * f64::EPSILON * sin.abs().max(1e-3),
                "sin at {a}"
            );
        }
        let big = rotation(1.0);
        assert!((big.x - 1f64.cos()).abs() < 1e-15 && (big.y - 1f64.sin()).abs() < 1e-15);
    }

    #[test]
    fn small_signed_angles_match_the_library_to_an_ulp() {
        let from = DVec2::from_angle(-1.3);
        for i in -1000..=1000 {
            let a = f64::from(i) * 0.06 / 1000.0;
            let to = DVec2::from_angle(-1.3 + a) * 7.5;
            let exact = from.perp_dot(to).atan2(from.dot(to));
            assert!(
                (signed_angle(from, to) - exact).abs() <= 2.0 * f64::EPSILON * exact.abs().max(1e-3),
                "at {a}"
            );
        }
    }

    #[test]
    fn signed_angles_up_to_45_degrees_match_the_library_to_two_ulps() {
        for (k, a) in ATAN_SIXTEENTHS.iter().enumerate() {
            assert_eq!(*a, (k as f64 / 16.0).atan(), "atan({k}/16)");
        }
        let from = DVec2::from_angle(0.8);
        for i in -20_000..=20_000 {
            let a = f64::from(i) * 0.8 / 20_000.0;
            let to = DVec2::from_angle(0.8 + a) * 3.0;
            let exact = from.perp_dot(to).atan2(from.dot(to));
            let got = signed_angle(from, to);
            assert!(
                (got - exact).abs() <= 2.0 * f64::EPSILON * exact.abs().max(1e-3),
                "at {a}: {got} vs {exact}"
            );
        }
    }

    #[test]
    fn signed_angle_and_turn_are_inverse() {
        let from = DVec2::from_angle(2.9);
        for a in [-0.3, -0.01, 0.0, 0.004, 0.6, 3.0] {
            let to = turn(from, a);
            assert!((signed_angle(from, to) - a).abs() < 1e-12, "angle {a}");
            assert!((to.length() - 1.0).abs() < 1e-15);
        }
        assert!((unwrap_near(-3.1, 3.1) - (TAU - 3.1)).abs() < 1e-12);
    }
}
