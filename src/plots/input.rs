//! What every plot draws from ([`PlotInput`]): the race folder read once,
//! its track and each runner's series in its rug colour; shared by the plot
//! functions of `charts` and `congestion`.

use super::kinds::Series;
use crate::race_folder::RaceFolder;
use crate::scenario::{Scenario, parse_colour};
use crate::track::Track;
use plotters::prelude::*;

/// A runner's series, as plotted.
pub(super) struct Runner {
    pub(super) box_number: usize,
    pub(super) colour: RGBColor,
    pub(super) t: Vec<f64>,
    pub(super) x: Vec<f64>,
    pub(super) y: Vec<f64>,
    pub(super) speed: Vec<f64>,
    pub(super) yaw: Vec<f64>,
    /// Lateral jerk, m/s³ (`None` in a folder written before the column).
    pub(super) jerk: Vec<Option<f64>>,
    pub(super) section: Vec<&'static str>,
}

pub(super) fn rug(scenario: &Scenario, box_number: usize) -> RGBColor {
    let rugs = &scenario.render.rugs;
    let c = parse_colour(&rugs[(box_number - 1) % rugs.len()].colour).unwrap_or([128, 128, 128]);
    // A white rug would vanish on a white plot: draw it light grey.
    if c.iter().all(|&v| v > 0xe0) {
        RGBColor(0xb0, 0xb0, 0xb0)
    } else {
        RGBColor(c[0], c[1], c[2])
    }
}

/// What every plot draws from: the race folder, read once, its track, the
/// runners' series and the runner the yaw-rate plot highlights.
pub(super) struct PlotInput {
    pub(super) folder: RaceFolder,
    pub(super) track: Track,
    pub(super) runners: Vec<Runner>,
    pub(super) focus: usize,
}

impl PlotInput {
    /// A plot's title: `what`, the scenario and the seed.
    pub(super) fn title(&self, what: &str) -> String {
        let s = &self.folder.scenario;
        format!("{what} - {}, seed {}", s.name, s.simulation.seed)
    }

    /// One line per runner in its rug colour, of the points `f` takes from it.
    pub(super) fn by_box(&self, f: &dyn Fn(&Runner) -> Vec<(f64, f64)>) -> Vec<Series> {
        self.runners
            .iter()
            .map(|r| (format!("box {}", r.box_number), r.colour, 2, f(r)))
            .collect()
    }

    /// The lure's times, s.
    pub(super) fn lure_t(&self) -> Vec<f64> {
        self.folder.lure.iter().map(|l| l.t).collect()
    }

    /// A lure series against time, in blue.
    pub(super) fn lure_line(&self, label: &str, value: fn(&crate::race_folder::LureRecord) -> f64) -> Vec<Series> {
        one(label, self.folder.lure.iter().map(|l| (l.t, value(l))).collect())
    }

    /// A `race.csv` series against time, in blue.
    pub(super) fn race_line(&self, label: &str, value: fn(&crate::race_folder::RaceRecord) -> f64) -> Vec<Series> {
        one(label, self.folder.race.iter().map(|r| (r.t, value(r))).collect())
    }

    /// The pairs `(a, b)` of the lure rows after `t0`, s.
    pub(super) fn after(&self, t0: f64, a: &[f64], b: &[f64]) -> Vec<(f64, f64)> {
        let lt = self.lure_t();
        (0..lt.len()).filter(|&i| lt[i] > t0).map(|i| (a[i], b[i])).collect()
    }
}

/// One blue line labelled `label`.
fn one(label: &str, y: Vec<(f64, f64)>) -> Vec<Series> {
    vec![(label.to_string(), BLUE, 2, y)]
}
