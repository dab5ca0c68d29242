//! Allowed ranges of scenario fields and the problem a value outside one
//! reports: the field's dotted path, what is wrong, and the range with its
//! unit (`(0, 0.1] s`), so every error message has the same shape.

use std::fmt;

/// A problem with one field, before it is tied to a file and location.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Dotted path, e.g. `simulation.dt` or `runners.overrides[1].box`.
    pub field: String,
    /// What is wrong.
    pub message: String,
    /// The allowed range or values.
    pub allowed: String,
}

/// An interval of allowed values with its unit.
#[derive(Debug, Clone, Copy)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    lo_open: bool,
    /// Upper end.
    pub hi: f64,
    hi_open: bool,
    /// Unit shown after the interval (`m`, `s`; empty for none).
    pub unit: &'static str,
}

impl Interval {
    /// `(lo, hi]`
    pub(crate) const fn open_closed(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self {
            lo,
            lo_open: true,
            hi,
            hi_open: false,
            unit,
        }
    }
    /// `[lo, hi]`
    pub(crate) const fn closed(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self {
            lo,
            lo_open: false,
            hi,
            hi_open: false,
            unit,
        }
    }
    /// `[lo, hi)`
    pub(crate) const fn closed_open(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self {
            lo,
            lo_open: false,
            hi,
            hi_open: true,
            unit,
        }
    }
    /// `(lo, hi)`
    pub(crate) const fn open(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self {
            lo,
            lo_open: true,
            hi,
            hi_open: true,
            unit,
        }
    }

    /// Whether `v` is inside.
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.lo_open { v > self.lo } else { v >= self.lo };
        let below = if self.hi_open { v < self.hi } else { v <= self.hi };
        above && below
    }
}

impl fmt::Display for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let l = if self.lo_open { '(' } else { '[' };
        let r = if self.hi_open { ')' } else { ']' };
        write!(f, "{l}{}, {}{r}", fmt_num(self.lo), fmt_num(self.hi))?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// `v` as an error message shows it: whole numbers without a decimal point,
/// others to at most three decimals (six below 0.1).
pub(crate) fn fmt_num(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e9 {
        format!("{v:.0}")
    } else {
        // Small values (a time step of 0.0005 s) keep their digits.
        let s = if v.abs() < 0.1 {
            format!("{v:.6}")
        } else {
            format!("{v:.3}")
        };
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// The outcome of one check: the first problem found, if any.
pub(crate) type Check = Result<(), Problem>;

/// A problem with `field`: what is wrong and what is allowed.
pub(crate) fn problem(field: &str, message: impl Into<String>, allowed: impl fmt::Display) -> Problem {
    Problem {
        field: field.to_string(),
        message: message.into(),
        allowed: allowed.to_string(),
    }
}

/// Checks that `v` is finite and inside `range`.
pub(crate) fn in_range(field: &str, v: f64, range: Interval) -> Check {
    if !v.is_finite() {
        return Err(problem(field, format!("{v} is not a finite number"), range));
    }
    if !range.contains(v) {
        return Err(problem(field, format!("{} is out of range", fmt_num(v)), range));
    }
    Ok(())
}

/// Checks that count `v` of `what` is in `lo..=hi`.
pub(crate) fn count_in(field: &str, v: usize, lo: usize, hi: usize, what: &str) -> Check {
    if v < lo || v > hi {
        return Err(problem(
            field,
            format!("{v} {what} is out of range"),
            format!("{lo}..={hi}"),
        ));
    }
    Ok(())
}

/// The longest text a scenario's names and paths may be, in characters:
/// a name shows in titles, plots and tables, and a 2 MB name once made a
/// race take a minute to plot.
pub const TEXT_LIMIT: usize = 200;

/// Checks that text field `field` is at most [`TEXT_LIMIT`] characters.
pub(crate) fn text_in(field: &str, v: &str) -> Check {
    let n = v.chars().count();
    if n > TEXT_LIMIT {
        return Err(problem(
            field,
            format!("{n} characters is too long"),
            format!("at most {TEXT_LIMIT} characters"),
        ));
    }
    Ok(())
}
