//! Validation of a scenario against the paper's published figures: one row
//! per figure with the paper's value, the simulated distribution over N
//! races (mean, standard deviation, 5-95 % range), the tolerance and
//! pass/fail. `greyhound-sim validate` and the calibration tests both use
//! [`validate`], so the two never disagree.

use crate::figures::RaceFigures;
use serde::Serialize;

/// One validated figure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ValidationRow {
    /// What is measured.
    pub figure: &'static str,
    /// Unit of the values.
    pub unit: &'static str,
    /// The paper's value, as text (some are relations).
    pub paper: &'static str,
    /// Mean over the races.
    pub mean: f64,
    /// Standard deviation over the races.
    pub sd: f64,
    /// 5th percentile.
    pub p5: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Accepted range of the mean, `[lo, hi]`.
    pub tolerance: (f64, f64),
    /// Whether the mean is in the accepted range.
    pub pass: bool,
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

fn row(
    figure: &'static str,
    unit: &'static str,
    paper: &'static str,
    values: Vec<f64>,
    tolerance: (f64, f64),
) -> ValidationRow {
    let m = mean(&values);
    let sd = (values.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (values.len().max(2) - 1) as f64).sqrt();
    ValidationRow {
        figure,
        unit,
        paper,
        mean: m,
        sd,
        p5: percentile(&values, 0.05),
        p95: percentile(&values, 0.95),
        tolerance,
        pass: m.is_finite() && (tolerance.0..=tolerance.1).contains(&m),
    }
}

/// The validation rows for the races `races` (each race's figures).
pub fn validate(races: &[RaceFigures]) -> Vec<ValidationRow> {
    let per = |f: fn(&RaceFigures) -> f64| races.iter().map(f).collect::<Vec<f64>>();
    vec![
        row(
            "top speed (field mean)",
            "m/s",
            "19.4-19.5",
            per(|r| mean(&r.top_speed)),
            (19.0, 20.0),
        ),
        row(
            "time to 95 % of top speed",
            "s",
            "~5",
            per(|r| mean(&r.time_to_95)),
            (3.0, 5.5),
        ),
        row(
            "mean acceleration over the first 5 s",
            "m/s^2",
            ">= 3.9",
            per(|r| mean(&r.accel_5s)),
            (3.6, 5.0),
        ),
        row(
            "loss of speed after top speed",
            "m/s^2",
            "0.13",
            per(|r| mean(&r.decel)),
            (0.07, 0.20),
        ),
        row(
            "yaw rate mid first bend",
            "rad/s",
            "0.37",
            per(|r| r.bend_yaw[0]),
            (0.32, 0.42),
        ),
        row(
            "yaw rate mid second bend",
            "rad/s",
            "0.37",
            per(|r| r.bend_yaw[1]),
            (0.32, 0.42),
        ),
        row("early yaw spike", "rad/s", "~0.4", per(|r| r.early_spike), (0.3, 0.6)),
        row(
            "early yaw spike time",
            "s",
            "2.84",
            per(|r| r.early_spike_time),
            (1.0, 4.0),
        ),
        row(
            "centroid distance at the finish minus at 3 s",
            "m",
            "> 0 (pack spreads)",
            per(|r| r.centroid_at_win - r.centroid_3s),
            (0.0, f64::INFINITY),
        ),
        row(
            "r(lure speed, separation) after 3 s",
            "",
            "< 0 (inverse)",
            per(|r| r.lure_speed_separation_r),
            (-1.0, 0.0),
        ),
        row(
            "r(separation, mean distance from lure) after 2 s",
            "",
            "> 0 (proportional)",
            per(|r| r.separation_mean_distance_r),
            (0.0, 1.0),
        ),
        row(
            "min(mean distance from lure - separation) after 2 s",
            "m",
            "> 0 (always greater)",
            per(|r| r.lure_margin_min),
            (0.0, f64::INFINITY),
        ),
    ]
}

/// The rows as a Markdown table.
pub fn markdown(title: &str, rows: &[ValidationRow]) -> String {
    let mut s = format!(
        "# Validation: {title}\n\n| figure | paper | mean | sd | 5-95 % | tolerance | result |\n|---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        let tol = match r.tolerance {
            (lo, hi) if hi.is_infinite() => format!("> {lo}"),
            (lo, hi) => format!("{lo} to {hi}"),
        };
        s.push_str(&format!(
            "| {} ({}) | {} | {:.3} | {:.3} | {:.3} to {:.3} | {} | {} |\n",
            r.figure,
            if r.unit.is_empty() { "-" } else { r.unit },
            r.paper,
            r.mean,
            r.sd,
            r.p5,
            r.p95,
            tol,
            if r.pass { "pass" } else { "FAIL" }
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
    use crate::output::OutputDir;
    use crate::race_files::{run_with_files, write_scenario};
    use crate::sim::Race;
    let mut out = Vec::new();
    for k in 0..races {
        let mut s = scenario.clone();
        s.simulation.seed = scenario.simulation.seed.wrapping_add(k);
        let dir = work.join(format!(".race-{}", s.simulation.seed));
        let folder = OutputDir::prepare(&dir, true)?;
        write_scenario(&folder, &s)?;
        run_with_files(Race::new(&s), &s, &folder, 1)?;
        out.push(RaceFigures::from_dir(&dir)?);
        std::fs::remove_dir_all(&dir).map_err(|e| crate::error::SimError::io(&dir, e))?;
    }
    Ok(out)
}
