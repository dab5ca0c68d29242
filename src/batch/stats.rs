//! Confidence intervals.

use serde::Serialize;

/// z for a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// An estimate with its 95 % confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// Point estimate.
    pub value: f64,
    /// Lower end of the 95 % interval.
    pub lo: f64,
    /// Upper end of the 95 % interval.
    pub hi: f64,
}

/// Wilson score interval for `successes` out of `n` (a proportion).
pub fn wilson(successes: u64, n: u64) -> Estimate {
    if n == 0 {
        return Estimate {
            value: f64::NAN,
            lo: f64::NAN,
            hi: f64::NAN,
        };
    }
    let (k, n) = (successes as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    Estimate {
        value: p,
        lo: centre - half,
        hi: centre + half,
    }
}

/// Mean of `values` with the normal-approximation 95 % interval
/// `mean ± z·s/√n` (s the sample standard deviation).
pub fn mean_ci(values: &[f64]) -> Estimate {
    let n = values.len() as f64;
    if values.is_empty() {
        return Estimate {
            value: f64::NAN,
            lo: f64::NAN,
            hi: f64::NAN,
        };
    }
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return Estimate {
            value: mean,
            lo: mean,
            hi: mean,
        };
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let half = Z95 * (var / n).sqrt();
    Estimate {
        value: mean,
        lo: mean - half,
        hi: mean + half,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_the_published_example() {
        // Wilson (1927) / Newcombe (1998) table: 81 of 263 -> 0.3080, [0.2553, 0.3662].
        let e = wilson(81, 263);
        assert!((e.value - 0.30798).abs() < 1e-4);
        assert!((e.lo - 0.2553).abs() < 5e-4, "{}", e.lo);
        assert!((e.hi - 0.3662).abs() < 5e-4, "{}", e.hi);
        // 0 of 10 still gives a non-degenerate upper bound (0.2775).
        let z = wilson(0, 10);
        assert!(z.lo.abs() < 1e-12 && (z.hi - 0.2775).abs() < 5e-4);
    }

    #[test]
    fn coverage_of_a_known_binomial_is_near_95_percent() {
        // Many samples of Binomial(n = 200, p = 0.125) from a fixed
        // generator: the interval covers p in 93-97 % of them.
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(7);
        let (p, n, trials) = (0.125, 200u64, 4000);
        let mut covered = 0;
        for _ in 0..trials {
            let k = (0..n).filter(|_| rng.random_range(0.0..1.0) < p).count() as u64;
            let e = wilson(k, n);
            if e.lo <= p && p <= e.hi {
                covered += 1;
            }
        }
        let rate = f64::from(covered) / f64::from(trials);
        assert!((0.93..=0.97).contains(&rate), "coverage {rate}");
    }

    #[test]
    fn mean_interval() {
        let e = mean_ci(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(e.value, 2.5);
        // s = 1.291, s/sqrt(4) = 0.6455, half = 1.2652
        assert!((e.hi - e.value - 1.2652).abs() < 1e-3);
    }
}
