//! Validation of a scenario against published figures: the seed paper's
//! (`../shared/MODEL.md`) and those of real race records, stewards' reports
//! and tracking (`../shared/REAL-RACES.md`). One row per figure with the
//! published value and its source, the estimate from N races with its 95 %
//! interval, the spread of the per-race values (standard deviation, 5-95 %
//! range), the accepted range and pass/fail (the estimate inside the
//! range). "Seed paper" in a row's source is Hossain, Eager and Walker,
//! SIMULTECH 2019, with its section. `greyhound-sim validate` and the calibration tests both use
//! [`validate`], so the two never disagree.
//!
//! A figure that is one number per race (a speed, a yaw rate, a distance)
//! is estimated by the mean over the races, with the normal interval
//! `mean ± z·s/√n`. A share (of runners interfered with, of incidents in a
//! section, of races with a fall, of finishers short, of runner-ticks) is
//! pooled: `Σ numerator / Σ denominator` over the races. Its interval
//! treats the races as the independent units (the delta method for a ratio
//! of per-race sums), since one race's runners share its crowding and its
//! incidents come in runs; that is widened to the Wilson interval of the
//! pooled counts where the latter is wider (a share near 0 or 1, or few
//! races), and kept in `[0, 1]`. A share with no denominator (no incidents
//! at all) is undefined: `n/a`, and the row fails.

use crate::batch::{Z95, mean_ci, wilson};
use crate::figures::{RaceFigures, SHORT_PATH, YAW_EVENT_WINDOW, YAW_LIMIT, YAW_MIN_SPEED};
use rows::{paper_rows, real_race_rows};
use serde::Serialize;

mod rows;

/// The stewards' tally behind the interference and section figures.
const QRIC: &str = "QRIC stewards' reports 2019-20 (8 races, 64 runners, tallied)";

/// One validated figure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ValidationRow {
    /// What is measured.
    pub figure: &'static str,
    /// Unit of the values.
    pub unit: &'static str,
    /// The published value, as text (some are relations).
    pub published: &'static str,
    /// Where the published value comes from (the seed paper's section, or
    /// the race records of `REAL-RACES.md`).
    pub source: &'static str,
    /// The estimate the row is judged on: the mean of the per-race values,
    /// or for a pooled figure (a share of runners, incidents, races or
    /// runner-ticks; the path excess of all finishers) the pooled ratio
    /// `Σ numerator / Σ denominator` over the races.
    pub mean: f64,
    /// The estimate's 95 % interval `(lo, hi)`: `mean ± z·s/√n` over the
    /// races for a mean; for a pooled ratio the race-clustered (delta
    /// method) interval, for a share of counts widened to the Wilson
    /// interval of the pooled counts where that is wider and kept in
    /// `[0, 1]` (module doc).
    pub interval: (f64, f64),
    /// Standard deviation of the per-race values (races where the figure is
    /// defined).
    pub sd: f64,
    /// 5th percentile of the per-race values.
    pub p5: f64,
    /// 95th percentile of the per-race values.
    pub p95: f64,
    /// Accepted range of the estimate, `[lo, hi]`.
    pub tolerance: (f64, f64),
    /// Whether the estimate is in the accepted range.
    pub pass: bool,
    /// An estimate outside the accepted range whose 95 % interval still
    /// reaches into it: too few races to tell (e.g. no fall in 20 races
    /// when 5 % of races have one). Not a failure; named on stderr.
    pub inconclusive: bool,
}

impl ValidationRow {
    /// The row's verdict: `pass`, `inconclusive` or `FAIL`.
    pub fn verdict(&self) -> &'static str {
        if self.pass {
            "pass"
        } else if self.inconclusive {
            "inconclusive"
        } else {
            "FAIL"
        }
    }

    /// Whether the row fails: outside the range, its interval too.
    pub fn failed(&self) -> bool {
        !self.pass && !self.inconclusive
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn percentile(v: &[f64], q: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    if s.is_empty() {
        return f64::NAN;
    }
    let pos = q * (s.len() - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos.fract());
    if i + 1 < s.len() {
        s[i] + frac * (s[i + 1] - s[i])
    } else {
        s[i]
    }
}

/// Sample standard deviation (NaN for fewer than two values).
fn sd(v: &[f64]) -> f64 {
    let m = mean(v);
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len().max(2) - 1) as f64).sqrt()
}

/// What a row states about its figure, beside the numbers.
struct Figure {
    figure: &'static str,
    unit: &'static str,
    published: &'static str,
    source: &'static str,
    tolerance: (f64, f64),
}

impl Figure {
    fn row(self, estimate: f64, interval: (f64, f64), per_race: &[f64]) -> ValidationRow {
        let defined: Vec<f64> = per_race.iter().copied().filter(|x| x.is_finite()).collect();
        ValidationRow {
            figure: self.figure,
            unit: self.unit,
            published: self.published,
            source: self.source,
            mean: estimate,
            interval,
            sd: if defined.len() < 2 { f64::NAN } else { sd(&defined) },
            p5: percentile(&defined, 0.05),
            p95: percentile(&defined, 0.95),
            tolerance: self.tolerance,
            pass: estimate.is_finite() && (self.tolerance.0..=self.tolerance.1).contains(&estimate),
            inconclusive: estimate.is_finite()
                && !(self.tolerance.0..=self.tolerance.1).contains(&estimate)
                && interval.0 <= self.tolerance.1
                && interval.1 >= self.tolerance.0,
        }
    }

    /// A row judged on the mean of one value per race.
    fn mean_of(self, values: Vec<f64>) -> ValidationRow {
        let e = mean_ci(&values);
        self.row(e.value, (e.lo, e.hi), &values)
    }

    /// A row judged on the pooled ratio `Σ num / Σ den` of per-race
    /// `(num, den)`; `counts` when both are counts of the same units (a
    /// share), so the Wilson interval of the pooled counts applies too.
    fn pooled(self, parts: Vec<(f64, f64)>, counts: bool) -> ValidationRow {
        let per_race: Vec<f64> = parts.iter().map(|&(y, x)| y / x).collect();
        let (ratio, mut interval) = pooled_ratio(&parts);
        if counts {
            let (y, x) = parts.iter().fold((0.0, 0.0), |a, &(y, x)| (a.0 + y, a.1 + x));
            let w = wilson(y.round() as u64, x.round() as u64);
            if ratio.is_finite() {
                interval = (interval.0.min(w.lo).max(0.0), interval.1.max(w.hi).min(1.0));
            }
        }
        self.row(ratio, interval, &per_race)
    }
}

/// The pooled ratio `R = Σy / Σx` of per-race `(y, x)` with its
/// race-clustered 95 % interval by the delta method,
/// `R ± z·√(Σ(y − R·x)² / (n(n − 1)·x̄²))`: races, not runners or events,
/// are the independent units (one race's runners share its crowding, and a
/// bump is often followed by a check in the same section). NaN when
/// `Σx = 0`; a zero-width interval for one race.
fn pooled_ratio(parts: &[(f64, f64)]) -> (f64, (f64, f64)) {
    let n = parts.len() as f64;
    let (sy, sx) = parts.iter().fold((0.0, 0.0), |a, &(y, x)| (a.0 + y, a.1 + x));
    if sx <= 0.0 {
        return (f64::NAN, (f64::NAN, f64::NAN));
    }
    let r = sy / sx;
    if parts.len() < 2 {
        return (r, (r, r));
    }
    let xbar = sx / n;
    let ss: f64 = parts.iter().map(|&(y, x)| (y - r * x).powi(2)).sum();
    let half = Z95 * (ss / (n * (n - 1.0) * xbar * xbar)).sqrt();
    (r, (r - half, r + half))
}

/// The validation rows for the races `races` (each race's figures): the
/// paper's figures first, then the real-race figures of `REAL-RACES.md`.
pub fn validate(races: &[RaceFigures]) -> Vec<ValidationRow> {
    let mut rows = paper_rows(races);
    rows.extend(real_race_rows(races));
    rows
}

/// The row of finishers short of the distance (by more than
/// [`SHORT_PATH`], 0.5 %).
const SHORT_FIGURE: &str = "finishers more than 0.5 % short of the race distance";

/// The yaw-rate row: |yaw rate| above [`YAW_LIMIT`] (0.6 rad/s) at
/// [`YAW_MIN_SPEED`] (3 m/s) or faster, before finishing, more than
/// [`YAW_EVENT_WINDOW`] (0.5 s) from any of the runner's own events.
const YAW_FIGURE: &str = "yaw rate > 0.6 rad/s at >= 3 m/s, not within 0.5 s of its own event";

/// Accepted share of moving runner-ticks breaking the yaw rule: 0.1 %. The
/// rule itself allows none, but a default race has ~24,000 moving
/// runner-ticks (8 runners, ~30 s at 0.01 s), so 0.1 % is ~24 ticks, a
/// quarter of a second of one runner in one race: a single swerve that
/// outlasts its event's half-second window, or a sharp turn off a box
/// angled hard at the rail, passes; a runner that turns faster than
/// 0.6 rad/s on its own for any length of a race does not.
pub const YAW_TOLERANCE: f64 = 0.001;

const _: () = assert!(YAW_LIMIT == 0.6 && YAW_MIN_SPEED == 3.0 && YAW_EVENT_WINDOW == 0.5 && SHORT_PATH == 0.005);

/// A number for the table: three decimals (more for small shares), `n/a`
/// when undefined.
fn num(x: f64) -> String {
    if !x.is_finite() {
        "n/a".into()
    } else if x != 0.0 && x.abs() < 0.01 {
        format!("{x:.5}")
    } else {
        format!("{x:.3}")
    }
}

/// A row's accepted range as text (`> lo` when open above, the value when
/// the range is a single value).
pub fn tolerance_text(tolerance: (f64, f64)) -> String {
    match tolerance {
        (lo, hi) if hi.is_infinite() => format!("> {lo}"),
        (lo, hi) if lo == hi => format!("{lo}"),
        (lo, hi) => format!("{lo} to {hi}"),
    }
}

/// The rows as a Markdown table: each row's estimate with its 95 %
/// interval, the spread of the per-race values (sd, 5-95 %), the accepted
/// range and the result.
pub fn markdown(title: &str, rows: &[ValidationRow]) -> String {
    let mut s = format!(
        "# Validation: {title}\n\n| figure | published | source | estimate | 95 % interval | sd (per race) | 5-95 % (per race) | accepted | result |\n|---|---|---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        s.push_str(&format!(
            "| {} ({}) | {} | {} | {} | {} to {} | {} | {} to {} | {} | {} |\n",
            r.figure,
            if r.unit.is_empty() { "-" } else { r.unit },
            r.published,
            r.source,
            num(r.mean),
            num(r.interval.0),
            num(r.interval.1),
            num(r.sd),
            num(r.p5),
            num(r.p95),
            tolerance_text(r.tolerance),
            r.verdict()
        ));
    }
    s
}

/// Runs `races` races of `scenario` (seeds `seed, seed + 1, …`), each
/// written to a scratch folder under `work` and measured from its files by
/// [`RaceFigures::from_dir`] (the folder is removed afterwards).
pub fn simulate(
    scenario: &crate::scenario::Scenario,
    races: u64,
    work: &std::path::Path,
) -> Result<Vec<RaceFigures>, crate::error::SimError> {
    simulate_until(scenario, races, work, &std::sync::atomic::AtomicBool::new(false))
}

/// [`simulate`], stopped between races once `stop` is set (SIGINT,
/// SIGTERM): an error saying how many ran. Each race's hidden folder is
/// removed on every way out, an error or a stop included.
pub fn simulate_until(
    scenario: &crate::scenario::Scenario,
    races: u64,
    work: &std::path::Path,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<Vec<RaceFigures>, crate::error::SimError> {
    use crate::output::ScratchDir;
    use crate::race_files::{run_with_files, write_scenario};
    use crate::sim::Race;
    let mut out = Vec::new();
    for k in 0..races {
        if stop.load(std::sync::atomic::Ordering::SeqCst) {
            return Err(crate::error::SimError::Runtime(format!(
                "stopped by a signal after {k} of {races} races: nothing written"
            )));
        }
        let mut s = scenario.clone();
        s.simulation.seed = scenario.simulation.seed.wrapping_add(k);
        let folder = ScratchDir::create(&work.join(format!(".race-{}", s.simulation.seed)))?;
        write_scenario(folder.out(), &s)?;
        run_with_files(Race::new(&s), &s, folder.out(), 1)?;
        out.push(RaceFigures::from_dir(folder.out().path())?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(got: f64, want: f64, tol: f64) {
        assert!((got - want).abs() <= tol, "{got} vs {want} (± {tol})");
    }

    #[test]
    fn a_pooled_share_has_the_race_clustered_interval_or_wilson_where_wider() {
        // Races with 1, 3, 0, 4 of 8 runners: R = 8/32 = 0.25; residuals
        // -1, 1, -2, 2, Σ² = 10; var = 10 / (4·3·8²) = 0.0130208, so the
        // half-width is 1.959964·0.1141089 = 0.2236493.
        let spread = fig_test().pooled(vec![(1.0, 8.0), (3.0, 8.0), (0.0, 8.0), (4.0, 8.0)], true);
        close(spread.mean, 0.25, 1e-15);
        close(spread.interval.0, 0.25 - 0.223_649_3, 1e-7);
        close(spread.interval.1, 0.25 + 0.223_649_3, 1e-7);
        // Per-race shares 0.125, 0.375, 0, 0.5: sd 0.2282177.
        close(spread.sd, 0.228_217_7, 1e-7);
        // The same 8 of 32 spread evenly: no spread between races, so the
        // Wilson interval of 8/32 (0.1325, 0.4211 to 4 decimals) applies.
        let even = fig_test().pooled(vec![(2.0, 8.0); 4], true);
        close(even.interval.0, 0.132_5, 5e-5);
        close(even.interval.1, 0.421_1, 5e-5);
        assert!(even.pass && spread.pass, "0.25 is inside 0.2-0.3");
        // A path excess is not a share of counts: the clustered interval only.
        let excess = fig_test().pooled(vec![(0.02, 2.0), (0.06, 2.0)], false);
        close(excess.mean, 0.02, 1e-15);
        // Residuals -0.02, +0.02: var = 0.0008 / (2·1·4) = 1e-4, half 0.0196.
        close(excess.interval.1 - excess.mean, 0.019_599_64, 1e-8);
        // No denominator at all: undefined, and the row fails.
        let none = fig_test().pooled(vec![(0.0, 0.0); 3], true);
        assert!(none.mean.is_nan() && none.interval.0.is_nan() && !none.pass);
    }

    fn fig_test() -> Figure {
        Figure {
            figure: "test",
            unit: "",
            published: "",
            source: "",
            tolerance: (0.2, 0.3),
        }
    }

    #[test]
    fn the_real_race_rows_pool_the_races() {
        let race = |interfered, incidents, first_bend, home, fall, excess: Vec<f64>, violations| RaceFigures {
            runners: 8,
            interfered,
            incidents,
            incidents_first_bend: first_bend,
            incidents_home_straight: home,
            fall,
            centroid_7s: 2.0,
            path_excess: excess,
            moving_ticks: 20_000,
            yaw_violations: violations,
            ..RaceFigures::default()
        };
        let races = [
            race(4, 6, 4, 1, false, vec![0.01; 8], 0),
            race(3, 2, 1, 1, true, vec![0.02; 7], 10),
            race(
                5,
                2,
                1,
                0,
                false,
                vec![0.02, 0.03, -0.006, 0.01, 0.01, 0.01, 0.01, 0.01],
                30,
            ),
        ];
        let mut races = races;
        // The outcome rows: field medians 5.2, 5.3, 5.4 s to 75 m; one race
        // without a wide finisher (NaN, left out); one run-up fence meeting;
        // one early spike out of range.
        // Winners at the first post: 1st, 3rd, and one race without a timed
        // winner (left out).
        for (r, (t75, wide, fence, spike, post)) in races.iter_mut().zip([
            (vec![5.1, 5.2, 5.3], 9.0, false, 0.42, Some(1)),
            (vec![5.3, 5.3], f64::NAN, true, 0.45, Some(3)),
            (vec![5.0, 5.4, 5.9], 7.0, false, 0.65, None),
        ]) {
            r.time_to_75 = t75;
            r.extra_ground = [4.0, wide];
            r.runup_fence = fence;
            r.early_spike = spike;
            r.winner_at_first_post = post;
        }
        let rows = validate(&races);
        assert_eq!(rows.len(), 27);
        let by = |name: &str| rows.iter().find(|r| r.figure.starts_with(name)).unwrap();
        // 12 of 24 runners; 6 of 10 incidents in the first bend, 2 of 10 on
        // the home straight; 1 of 3 races with a fall.
        close(by("runners interfered").mean, 0.5, 1e-15);
        close(by("incidents in the first bend").mean, 0.6, 1e-15);
        close(by("incidents in the home straight").mean, 0.2, 1e-15);
        close(by("races with a fall").mean, 1.0 / 3.0, 1e-15);
        assert!(by("runners interfered").pass && by("incidents in the first bend").pass);
        assert!(!by("races with a fall").pass, "1 in 3 is above 0.10");
        close(by("mean distance from the pack centroid").mean, 2.0, 1e-15);
        // 23 finishers: (0.08 + 0.14 + 0.094) / 23.
        close(by("path length").mean, 0.314 / 23.0, 1e-15);
        // One finisher 0.6 % short: 1 of 23, and the row's band is 0.
        close(by("finishers more than").mean, 1.0 / 23.0, 1e-15);
        assert!(!by("finishers more than").pass);
        // 40 of 60,000 moving runner-ticks = 0.067 %: inside 0.1 %.
        close(by("yaw rate >").mean, 40.0 / 60_000.0, 1e-15);
        assert!(by("yaw rate >").pass);
        close(by("time from the boxes to 75 m").mean, 5.3, 1e-12);
        close(by("extra ground, middle").mean, 4.0, 1e-15);
        close(by("extra ground, wide").mean, 8.0, 1e-15);
        close(by("races with an outside-fence").mean, 1.0 / 3.0, 1e-15);
        close(by("races whose early yaw spike").mean, 1.0 / 3.0, 1e-15);
        assert!(by("time from the boxes to 75 m").pass && by("extra ground, wide").pass);
        assert!(!by("races with an outside-fence").pass);
        // 1 of 2 timed winners led, 1 of 2 was in the first two.
        close(by("winners that led").mean, 0.5, 1e-15);
        close(by("winners in the first two").mean, 0.5, 1e-15);
        assert!(by("winners that led").pass && !by("winners in the first two").pass);
        // Interfered: the races' spread (4, 3, 5 of 8) gives ±0.141, narrower
        // than the Wilson interval of 12 of 24, 0.314-0.686, which is shown.
        let table = markdown("made up", &rows);
        assert_eq!(table.lines().count(), 4 + 27);
        assert!(table.contains("| 0.500 | 0.314 to 0.686 |"), "{table}");
        assert!(table.contains("| QRIC stewards' reports 2019-20"), "{table}");
        assert!(table.contains("| 0 to 0.001 | pass |"), "{table}");
    }
}
