//! [`RaceSummary`]: a race folder's `summary.json`, one owned type that
//! `race_files` writes and `race_folder` reads back, so a field renamed in
//! the writer is a compile error in every reader (the report, the figures,
//! the replay's checks, `render`'s note).
//!
//! A folder written by an older version may lack a field added since (the
//! jerk means and peaks, the sections, the files' hashes): those read as
//! NaN, empty or `None`. A number serde_json wrote as `null` (a NaN: a mean
//! over no runners) reads back as NaN (`json_number`).

use crate::sim::RunnerResult;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// `summary.json` of a race folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RaceSummary {
    /// Scenario name.
    pub scenario: String,
    /// Seed used.
    pub seed: u64,
    /// Time step, s.
    pub dt: f64,
    /// Race distance, m.
    pub race_distance_m: f64,
    /// Ticks simulated.
    pub ticks: u64,
    /// Race time simulated, s.
    pub time_s: f64,
    /// Winning time, s.
    pub winner_time_s: Option<f64>,
    /// False when a runtime fault stopped the race early.
    pub complete: bool,
    /// The fault, when incomplete.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Whether every runner finished.
    pub all_finished: bool,
    /// Bumps in the race.
    pub bumps: u32,
    /// Checks in the race.
    pub checks: u32,
    /// Crowding episodes in the race.
    pub crowds: u32,
    /// Falls in the race.
    pub falls: u32,
    /// Mean over the runners of their `peak_jerk`, m/s³.
    #[serde(
        default = "crate::json_number::nan",
        deserialize_with = "crate::json_number::nan_if_null"
    )]
    pub peak_jerk_mean: f64,
    /// Mean over the runners of their `peak_entry_jerk`, m/s³.
    #[serde(
        default = "crate::json_number::nan",
        deserialize_with = "crate::json_number::nan_if_null"
    )]
    pub peak_entry_jerk_mean: f64,
    /// Per section, in track order.
    #[serde(default)]
    pub sections: Vec<SectionSummary>,
    /// The SHA-256 (hex) of each file of the race as written
    /// ([`RACE_DATA_FILES`](crate::race_files::RACE_DATA_FILES)): a reader
    /// refuses a folder whose files do not match (edited, or from another
    /// race). `None` in a folder written before the hashes (always written
    /// now).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub files: Option<BTreeMap<String, String>>,
    /// Per-runner results in box order.
    pub runners: Vec<RunnerResult>,
}

/// One section of a race's `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SectionSummary {
    /// Section name.
    pub section: String,
    /// Mean over the runners that entered it (finished or not) of each
    /// one's peak |lateral jerk| there, m/s³; `null` when none did.
    pub jerk_peak_mean: Option<f64>,
}

impl RaceSummary {
    /// The winner's box, if any runner finished.
    pub fn winner(&self) -> Option<usize> {
        self.runners.iter().find(|r| r.place == Some(1)).map(|r| r.box_number)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The summary of an older folder: no jerk, no sections, no hashes.
    const OLD: &str = r#"{"scenario":"s","seed":1,"dt":0.01,"race_distance_m":525.0,"ticks":3000,
        "time_s":30.0,"winner_time_s":29.9,"complete":true,"all_finished":true,"bumps":1,
        "checks":2,"crowds":0,"falls":0,"runners":[{"box":1,"name":"a","place":1,
        "finish_time_s":29.9,"top_speed_mps":19.5,"bumps":1,"checks":2,"crowds":0,"fell":false,
        "path_length_m":530.0,"style":"railer","max_abs_yaw_rate":0.4}]}"#;

    #[test]
    fn an_older_summary_reads_with_its_new_fields_empty_and_a_round_trip_is_exact() {
        let s: RaceSummary = serde_json::from_str(OLD).unwrap();
        assert!(s.peak_jerk_mean.is_nan() && s.runners[0].peak_jerk.is_nan());
        assert!(s.sections.is_empty() && s.files.is_none());
        assert_eq!(s.winner(), Some(1));
        let again: RaceSummary = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        assert_eq!(again.runners[0].box_number, 1);
        assert_eq!(again.winner_time_s, Some(29.9));
    }
}
