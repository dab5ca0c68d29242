//! Confidence intervals.

use serde::{Deserialize, Serialize};

/// z for a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// An estimate with its 95 % confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Point estimate (NaN, written `null`, where there is none).
    #[serde(deserialize_with = "crate::json_number::nan_if_null")]
    pub value: f64,
    /// Lower end of the 95 % interval.
    #[serde(deserialize_with = "crate::json_number::nan_if_null")]
    pub lo: f64,
    /// Upper end of the 95 % interval.
    #[serde(deserialize_with = "crate::json_number::nan_if_null")]
    pub hi: f64,
}

impl Estimate {
    /// No estimate: NaN (written `null`) value and ends.
    pub fn unknown() -> Self {
        Self {
            value: f64::NAN,
            lo: f64::NAN,
            hi: f64::NAN,
        }
    }
}

/// Wilson score interval for `successes` out of `n` (a proportion).
pub fn wilson(successes: u64, n: u64) -> Estimate {
    if n == 0 {
        return Estimate::unknown();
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

/// A mean and its spread kept as running sums, so a batch of any size
/// needs no memory per race: the sum in arrival order (the mean is exactly
/// `Σx / n` of the values in that order) and Welford's running sum of
/// squared deviations for the variance.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunningMean {
    n: u64,
    sum: f64,
    welford_mean: f64,
    m2: f64,
}

impl RunningMean {
    /// Adds one value.
    pub fn add(&mut self, x: f64) {
        self.n += 1;
        self.sum += x;
        let d = x - self.welford_mean;
        self.welford_mean += d / self.n as f64;
        self.m2 += d * (x - self.welford_mean);
    }

    /// Values added.
    pub fn count(&self) -> u64 {
        self.n
    }

    /// Sum of the values added.
    pub fn sum(&self) -> f64 {
        self.sum
    }

    /// The mean with the normal-approximation 95 % interval
    /// `mean ± z·s/√n` (s the sample standard deviation); NaN for no
    /// values, a zero-width interval for one.
    pub fn estimate(&self) -> Estimate {
        if self.n == 0 {
            return Estimate::unknown();
        }
        let n = self.n as f64;
        let mean = self.sum / n;
        if self.n < 2 {
            return Estimate {
                value: mean,
                lo: mean,
                hi: mean,
            };
        }
        let half = Z95 * (self.m2.max(0.0) / (n - 1.0) / n).sqrt();
        Estimate {
            value: mean,
            lo: mean - half,
            hi: mean + half,
        }
    }
}

impl FromIterator<f64> for RunningMean {
    fn from_iter<I: IntoIterator<Item = f64>>(values: I) -> Self {
        let mut m = Self::default();
        values.into_iter().for_each(|x| m.add(x));
        m
    }
}

/// Mean of `values` with the normal-approximation 95 % interval
/// `mean ± z·s/√n` (s the sample standard deviation); see [`RunningMean`].
pub fn mean_ci(values: &[f64]) -> Estimate {
    values.iter().copied().collect::<RunningMean>().estimate()
}

/// Largest event count for which [`garwood`] bisects the exact Poisson tails.
const GARWOOD_EXACT_MAX: u64 = 100;

/// Mean events per race of per-race event counts (bumps, checks), with a
/// 95 % interval that suits counts: the wider of the normal interval (which
/// allows for races whose events cluster) and Garwood's exact Poisson
/// interval for the total (which stays honest for rare events: no events in
/// `n` races still bounds the rate by `3.69/n`), never below zero.
pub fn count_rate_ci(counts: &[f64]) -> Estimate {
    count_rate(&counts.iter().copied().collect())
}

/// [`count_rate_ci`] of counts kept as a [`RunningMean`].
pub fn count_rate(counts: &RunningMean) -> Estimate {
    let normal = counts.estimate();
    if counts.count() == 0 {
        return normal;
    }
    let n = counts.count() as f64;
    let total = counts.sum().round().max(0.0) as u64;
    let (lo, hi) = garwood(total);
    Estimate {
        value: normal.value,
        lo: normal.lo.min(lo / n).max(0.0),
        hi: normal.hi.max(hi / n),
    }
}

/// Garwood's exact two-sided 95 % interval for the mean of a Poisson
/// variable observed as `k`: `lo` with `P(X ≥ k | lo) = 2.5 %`, `hi` with
/// `P(X ≤ k | hi) = 2.5 %` (`lo = 0` for `k = 0`), found by bisection on the
/// Poisson distribution function; above 100 events by the
/// Wilson–Hilferty cube-root approximation of the same chi-square bounds
/// (within 0.01 % of them there).
pub fn garwood(k: u64) -> (f64, f64) {
    if k > GARWOOD_EXACT_MAX {
        garwood_approx(k)
    } else {
        garwood_exact(k)
    }
}

/// Wilson–Hilferty: the chi-square quantiles of Garwood's bounds by the cube
/// root of a normal.
fn garwood_approx(k: u64) -> (f64, f64) {
    let kf = k as f64;
    let cube = |m: f64, z: f64| m * (1.0 - 1.0 / (9.0 * m) + z / (3.0 * m.sqrt())).powi(3);
    (cube(kf, -Z95), cube(kf + 1.0, Z95))
}

/// Garwood's bounds by bisection on the Poisson tails.
fn garwood_exact(k: u64) -> (f64, f64) {
    let kf = k as f64;
    // Both tails move monotonically with μ: bisect for the 2.5 % crossings.
    let bisect = |too_high: &dyn Fn(f64) -> bool| -> f64 {
        let (mut a, mut b) = (0.0, kf + 20.0 * (kf + 1.0).sqrt() + 20.0);
        for _ in 0..100 {
            let mid = 0.5 * (a + b);
            if too_high(mid) {
                b = mid;
            } else {
                a = mid;
            }
        }
        0.5 * (a + b)
    };
    // lo: P(X ≥ k | μ) = 1 − P(X ≤ k − 1 | μ) rises with μ.
    let lo = if k == 0 {
        0.0
    } else {
        bisect(&|mu| 1.0 - poisson_cdf(mu, k - 1) > 0.025)
    };
    // hi: P(X ≤ k | μ) falls with μ.
    let hi = bisect(&|mu| poisson_cdf(mu, k) < 0.025);
    (lo, hi)
}

/// `P(X ≤ k | μ)` of a Poisson variable, summed in log space so a large `μ`
/// does not underflow.
fn poisson_cdf(mu: f64, k: u64) -> f64 {
    let mut term = -mu; // ln P(X = 0)
    let mut sum = term.exp();
    for i in 1..=k {
        term += mu.ln() - (i as f64).ln();
        sum += term.exp();
    }
    sum.min(1.0)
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
    fn running_mean_agrees_with_the_two_pass_formula() {
        // Values around a large offset, where a naive Σx² would lose the
        // variance: Welford keeps it to ~1e-10 relative.
        let values: Vec<f64> = (0..10_000u64)
            .map(|i| 1e6 + ((i * 7919) % 1000) as f64 / 100.0)
            .collect();
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        let half = Z95 * (var / n).sqrt();
        let e = mean_ci(&values);
        assert_eq!(e.value, mean, "the mean is Σx/n in the same order");
        assert!(
            ((e.hi - e.value) / half - 1.0).abs() < 1e-9,
            "{} vs {half}",
            e.hi - e.value
        );
        assert!(((e.value - e.lo) / half - 1.0).abs() < 1e-9);
        let one = mean_ci(&[3.5]);
        assert_eq!((one.value, one.lo, one.hi), (3.5, 3.5, 3.5));
        assert!(mean_ci(&[]).value.is_nan());
    }

    #[test]
    fn garwood_matches_the_published_table() {
        // Garwood (1936) / Ulm (1990): k = 0 -> [0, 3.689], 1 -> [0.0253, 5.572],
        // 5 -> [1.623, 11.668], 10 -> [4.795, 18.390], 30 -> [20.241, 42.827].
        for (k, lo, hi) in [
            (0, 0.0, 3.689),
            (1, 0.0253, 5.572),
            (5, 1.623, 11.668),
            (10, 4.795, 18.390),
            (30, 20.241, 42.827),
        ] {
            let (l, h) = garwood(k);
            assert!((l - lo).abs() < 2e-3 && (h - hi).abs() < 2e-3, "k = {k}: [{l}, {h}]");
        }
        // The approximation used above the exact range agrees with it there.
        for k in [GARWOOD_EXACT_MAX, 2 * GARWOOD_EXACT_MAX, 500] {
            let ((l, h), (la, ha)) = (garwood_exact(k), garwood_approx(k));
            assert!((la / l - 1.0).abs() < 1e-4 && (ha / h - 1.0).abs() < 1e-4, "k = {k}");
        }
    }

    #[test]
    fn count_rates_are_never_negative_and_rare_events_keep_an_upper_bound() {
        // 200 races, none with an event: [0, 3.689/200].
        let none = count_rate_ci(&[0.0; 200]);
        assert_eq!((none.value, none.lo), (0.0, 0.0));
        assert!((none.hi - 3.689 / 200.0).abs() < 1e-4, "{}", none.hi);
        // One event in 200: the normal interval would dip below zero.
        let mut one = vec![0.0; 200];
        one[17] = 1.0;
        let e = count_rate_ci(&one);
        assert!(mean_ci(&one).lo < 0.0 && e.lo == 0.0);
        assert!((e.hi - 5.572 / 200.0).abs() < 1e-4, "{}", e.hi);
        // Clustered events (0 or 6 per race): the normal interval is the wider.
        let clustered: Vec<f64> = (0..400).map(|i| if i % 4 == 0 { 6.0 } else { 0.0 }).collect();
        let c = count_rate_ci(&clustered);
        let normal = mean_ci(&clustered);
        assert_eq!((c.lo, c.hi), (normal.lo, normal.hi));
    }

    #[test]
    fn mean_interval() {
        let e = mean_ci(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(e.value, 2.5);
        // s = 1.291, s/sqrt(4) = 0.6455, half = 1.2652
        assert!((e.hi - e.value - 1.2652).abs() < 1e-3);
    }
}
