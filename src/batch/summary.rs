//! `summary.json` of a batch, accumulated row by row from the rows as
//! written (so a merge of shards reproduces it exactly), in running sums:
//! its memory does not grow with the number of races.

use super::stats::{Estimate, RunningMean, count_rate, wilson};
use crate::error::SimError;
use crate::output::OutputDir;
use serde::Serialize;

/// Running sums over the races.
#[derive(Debug, Clone)]
pub struct Accumulator {
    wins: Vec<u64>,
    places: Vec<RunningMean>,
    winning_times: RunningMean,
    /// Seed of the last winning time taken (a dead heat counts once).
    last_winner_seed: Option<u64>,
    sections: Vec<String>,
    by_section: Vec<(RunningMean, RunningMean)>,
    races: u64,
}

/// Per box: win share and mean place.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoxSummary {
    /// Box number.
    #[serde(rename = "box")]
    pub box_number: usize,
    /// Share of races won (Wilson 95 % interval).
    pub win_share: Estimate,
    /// Mean place (normal 95 % interval).
    pub mean_place: Estimate,
}

/// Per section: bumps and checks per race.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SectionSummary {
    /// Section name.
    pub section: String,
    /// Bumps per race (count interval, [`super::count_rate_ci`]).
    pub bumps_per_race: Estimate,
    /// Checks per race (count interval, [`super::count_rate_ci`]).
    pub checks_per_race: Estimate,
}

/// The batch summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BatchSummary {
    /// Scenario name.
    pub scenario: String,
    /// Races in the summary.
    pub races: u64,
    /// First seed of the batch.
    pub first_seed: u64,
    /// Shard `[i, k]`, if one.
    pub shard: Option<(u64, u64)>,
    /// False when stopped early (Ctrl-C); `races` says how many ran.
    pub complete: bool,
    /// Per box.
    pub boxes: Vec<BoxSummary>,
    /// Mean winning time, s.
    pub winning_time_s: Estimate,
    /// Per section, in track order.
    pub sections: Vec<SectionSummary>,
}

impl Accumulator {
    /// An empty accumulator for `runners` boxes and the named sections.
    pub fn new(runners: usize, sections: &[impl AsRef<str>]) -> Self {
        Self {
            wins: vec![0; runners],
            places: vec![RunningMean::default(); runners],
            winning_times: RunningMean::default(),
            last_winner_seed: None,
            sections: sections.iter().map(|s| s.as_ref().to_string()).collect(),
            by_section: vec![(RunningMean::default(), RunningMean::default()); sections.len()],
            races: 0,
        }
    }

    /// Adds `results.csv` rows (one race or more), in seed order.
    pub fn add_results(&mut self, rows: &str) {
        for line in rows.lines() {
            let f: Vec<&str> = line.split(',').collect();
            if f.len() < 4 {
                continue;
            }
            let (seed, b): (u64, usize) = (f[0].parse().unwrap_or(0), f[1].parse().unwrap_or(0));
            if b == 0 || b > self.places.len() {
                continue;
            }
            if let Ok(place) = f[2].parse::<u64>() {
                self.places[b - 1].add(place as f64);
                if place == 1 {
                    self.wins[b - 1] += 1;
                    if let Ok(t) = f[3].parse::<f64>()
                        && self.last_winner_seed != Some(seed)
                    {
                        self.winning_times.add(t);
                        self.last_winner_seed = Some(seed);
                    }
                }
            }
        }
    }

    /// Adds `sections.csv` rows; each race's rows count it once.
    pub fn add_sections(&mut self, rows: &str) {
        for line in rows.lines() {
            let f: Vec<&str> = line.split(',').collect();
            if f.len() < 4 {
                continue;
            }
            if let Some(i) = self.sections.iter().position(|s| *s == f[1]) {
                self.by_section[i].0.add(f[2].parse().unwrap_or(0.0));
                self.by_section[i].1.add(f[3].parse().unwrap_or(0.0));
                if i == 0 {
                    self.races += 1;
                }
            }
        }
    }

    /// The summary so far.
    pub fn summary(&self, scenario: &str, first_seed: u64, shard: Option<(u64, u64)>, complete: bool) -> BatchSummary {
        BatchSummary {
            scenario: scenario.to_string(),
            races: self.races,
            first_seed,
            shard,
            complete,
            boxes: (0..self.wins.len())
                .map(|i| BoxSummary {
                    box_number: i + 1,
                    win_share: wilson(self.wins[i], self.races),
                    mean_place: self.places[i].estimate(),
                })
                .collect(),
            winning_time_s: self.winning_times.estimate(),
            sections: self
                .sections
                .iter()
                .zip(&self.by_section)
                .map(|(name, (b, c))| SectionSummary {
                    section: name.clone(),
                    bumps_per_race: count_rate(b),
                    checks_per_race: count_rate(c),
                })
                .collect(),
        }
    }
}

impl BatchSummary {
    /// Writes `summary.json` into `out`.
    pub fn write(&self, out: &OutputDir) -> Result<(), SimError> {
        out.write_with("summary.json", |w| {
            serde_json::to_writer_pretty(&mut *w, self)?;
            writeln!(w)
        })
    }
}
