//! Quantiles of a batch's event severities (m/s) with distribution-free
//! 95 % intervals, from a fixed histogram, so memory stays flat however
//! many events a batch has and a merge of shards reproduces them exactly.
//!
//! The histogram's bins are the floating-point values' own binades split in
//! [`MANTISSA_BITS`] steps (bins of 1/1024 of their lower edge), taken from
//! the bits of the value, so binning is exact and the same on every
//! machine. A quantile is reported as the midpoint of its bin: within
//! 0.05 % of the order statistic itself. Values below 2^−20 (≈ 9.5e-7, under
//! the 1e-6 resolution of the files) count as 0; values from 2^10 = 1024 on
//! share one last bin reported as the largest value seen.

use super::stats::{Estimate, Z95};

/// Mantissa bits kept per bin: 1024 bins per binade.
const MANTISSA_BITS: u32 = 10;
/// Exponent of the smallest binned value, 2^−20.
const MIN_EXP: i32 = -20;
/// Exponent of the first value in the overflow bin, 2^10.
const MAX_EXP: i32 = 10;
/// Bins between 2^MIN_EXP and 2^MAX_EXP.
const BINNED: usize = ((MAX_EXP - MIN_EXP) as usize) << MANTISSA_BITS;
/// Largest sample for which the order-statistic ranks come from the exact
/// binomial distribution (above it, from its normal approximation, off by
/// at most one rank there).
const EXACT_RANKS_MAX: u64 = 100_000;

/// Counts of values in fixed bins (bin 0: below 2^−20; bins 1..=BINNED;
/// the last: 2^10 and above).
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    counts: Vec<u64>,
    n: u64,
    max: f64,
}

impl Default for Histogram {
    fn default() -> Self {
        Self {
            counts: vec![0; BINNED + 2],
            n: 0,
            max: 0.0,
        }
    }
}

/// The bin of `x` (not NaN; a negative goes to bin 0).
fn bin_of(x: f64) -> usize {
    if x < f64::powi(2.0, MIN_EXP) {
        return 0;
    }
    if x >= f64::powi(2.0, MAX_EXP) {
        return BINNED + 1;
    }
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32 - 1023;
    let mantissa = ((bits >> (52 - MANTISSA_BITS)) & ((1 << MANTISSA_BITS) - 1)) as usize;
    1 + (((exp - MIN_EXP) as usize) << MANTISSA_BITS) + mantissa
}

impl Histogram {
    /// Adds one value (a NaN is ignored; a negative counts as 0).
    pub fn add(&mut self, x: f64) {
        if x.is_nan() {
            return;
        }
        self.counts[bin_of(x)] += 1;
        self.n += 1;
        self.max = self.max.max(x);
    }

    /// Values added.
    pub fn count(&self) -> u64 {
        self.n
    }

    /// The value reported for the `k`-th smallest value (1-based): its
    /// bin's midpoint.
    fn at_rank(&self, k: u64) -> f64 {
        let mut seen = 0;
        let bin = self
            .counts
            .iter()
            .position(|&c| {
                seen += c;
                seen >= k
            })
            .unwrap_or(BINNED + 1);
        match bin {
            0 => 0.0,
            b if b > BINNED => self.max,
            b => {
                let j = b - 1;
                let base = f64::powi(2.0, MIN_EXP + (j >> MANTISSA_BITS) as i32);
                let step = base / f64::from(1u32 << MANTISSA_BITS);
                base + step * ((j & ((1 << MANTISSA_BITS) - 1)) as f64 + 0.5)
            }
        }
    }

    /// The `p`-quantile (0 < p < 1): the value of rank `max(1, ⌈p·n⌉)`,
    /// with the distribution-free 95 % interval between two order
    /// statistics ([`order_statistic_ranks`]); NaN for no values, and an end
    /// NaN where the sample is too small to bound that side at 95 %.
    pub fn quantile(&self, p: f64) -> Estimate {
        let n = self.n;
        if n == 0 {
            return Estimate::unknown();
        }
        let k = ((p * n as f64).ceil() as u64).clamp(1, n);
        let (l, u) = order_statistic_ranks(n, p);
        let end = |r: Option<u64>| r.map_or(f64::NAN, |r| self.at_rank(r));
        Estimate {
            value: self.at_rank(k),
            lo: end(l),
            hi: end(u),
        }
    }
}

/// Ranks `(l, u)` (1-based) of the order statistics `X(l) ≤ ξ_p ≤ X(u)`
/// that cover the `p`-quantile `ξ_p` of any continuous distribution with
/// probability ≥ 95 % from `n` values, each tail ≤ 2.5 %: with `F` the
/// Binomial(n, p) distribution function, `l = 1 + max{j : F(j) ≤ 0.025}`
/// and `u = 1 + min{j : F(j) ≥ 0.975}` (coverage `F(u−1) − F(l−1)`).
/// `None` for a side no rank can bound (too few values).
pub fn order_statistic_ranks(n: u64, p: f64) -> (Option<u64>, Option<u64>) {
    let (l, u) = if n <= EXACT_RANKS_MAX {
        exact_ranks(n, p)
    } else {
        let (mean, sd) = (n as f64 * p, (n as f64 * p * (1.0 - p)).sqrt());
        (
            (mean - Z95 * sd).floor().max(0.0) as u64,
            (mean + Z95 * sd).ceil() as u64 + 1,
        )
    };
    ((l >= 1).then_some(l), (u <= n).then_some(u))
}

/// [`order_statistic_ranks`] from the binomial distribution, its terms
/// summed from `j = 0` in log space (no underflow for large `n`); `l = 0`
/// and `u = n + 1` stand for no bound.
fn exact_ranks(n: u64, p: f64) -> (u64, u64) {
    let (nf, odds) = (n as f64, (p / (1.0 - p)).ln());
    let mut ln_pmf = nf * (1.0 - p).ln();
    let mut cdf = 0.0;
    let mut l = 0;
    for j in 0..=n {
        cdf += ln_pmf.exp();
        if cdf <= 0.025 {
            l = j + 1;
        }
        if cdf >= 0.975 {
            return (l, j + 1);
        }
        let jf = j as f64;
        ln_pmf += ((nf - jf) / (jf + 1.0)).ln() + odds;
    }
    (l, n + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_ranks_match_the_published_tables() {
        // Conover, Practical Nonparametric Statistics, and the usual tables:
        // n = 10 -> X(2), X(9); n = 100 -> X(40), X(61).
        assert_eq!(order_statistic_ranks(10, 0.5), (Some(2), Some(9)));
        assert_eq!(order_statistic_ranks(100, 0.5), (Some(40), Some(61)));
        // Five values cannot bound a median at 95 % (0.5^5 = 3.1 % > 2.5 %).
        assert_eq!(order_statistic_ranks(5, 0.5), (None, None));
        // The lower quartile of 100: X(17), X(35).
        assert_eq!(order_statistic_ranks(100, 0.25), (Some(17), Some(35)));
        // The normal ranks used above the exact range agree with it there.
        let n = EXACT_RANKS_MAX;
        for p in [0.25, 0.5, 0.75] {
            let (l, u) = exact_ranks(n, p);
            let (mean, sd) = (n as f64 * p, (n as f64 * p * (1.0 - p)).sqrt());
            let (la, ua) = ((mean - Z95 * sd).floor() as u64, (mean + Z95 * sd).ceil() as u64 + 1);
            assert!(
                l.abs_diff(la) <= 1 && u.abs_diff(ua) <= 1,
                "p = {p}: {l} {u} vs {la} {ua}"
            );
        }
    }

    #[test]
    fn quartiles_of_known_values_are_within_a_bin_of_the_order_statistics() {
        // 1000 values 0.001, 0.002, ..., 1.000 m/s: the lower quartile is the
        // 250th (0.250), its interval X(223)..X(278) from the binomial.
        let mut h = Histogram::default();
        (1..=1000).for_each(|i| h.add(f64::from(i) / 1000.0));
        let (l, u) = order_statistic_ranks(1000, 0.25);
        assert_eq!((l, u), (Some(223), Some(278)));
        let q = h.quantile(0.25);
        for (got, want) in [(q.value, 0.250), (q.lo, 0.223), (q.hi, 0.278)] {
            assert!((got / want - 1.0).abs() < 5e-4, "{got} vs {want}");
        }
        let m = h.quantile(0.5);
        assert!((m.value / 0.5 - 1.0).abs() < 5e-4, "{}", m.value);
        // Zero, tiny and huge values go to the end bins.
        let mut e = Histogram::default();
        [0.0, 1e-9, 5000.0].into_iter().for_each(|x| e.add(x));
        assert_eq!((e.at_rank(1), e.at_rank(2), e.at_rank(3)), (0.0, 0.0, 5000.0));
        assert!(Histogram::default().quantile(0.5).value.is_nan());
    }
}
