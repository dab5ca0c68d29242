//! `summary.json` of a batch, accumulated row by row from the rows as
//! written (so a merge of shards reproduces it exactly), in running sums:
//! its memory does not grow with the number of races (the bump severities
//! go into a fixed histogram, [`Histogram`]).

use super::outcomes::{OutcomeAccumulator, OutcomeSummary};
use super::quantile::Histogram;
use super::rows::{EventRow, RaceRows, ResultRow, SectionRow};
use super::stats::{Estimate, RunningMean, count_rate, wilson};
use crate::error::SimError;
use crate::output::OutputDir;
use crate::scenario::RunningStyle;
use crate::sim::components::EventKind;
use serde::{Deserialize, Serialize};

/// Hits out of trials, for a share.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Tally {
    hits: u64,
    n: u64,
}

impl Tally {
    fn add(&mut self, hit: bool) {
        self.hits += u64::from(hit);
        self.n += 1;
    }

    fn add_counts(&mut self, hits: u64, n: u64) {
        self.hits += hits;
        self.n += n;
    }
}

/// Running sums over the races.
#[derive(Debug, Clone)]
pub struct Accumulator {
    wins: Vec<u64>,
    places: Vec<RunningMean>,
    winning_times: RunningMean,
    /// Seed of the last winning time taken (a dead heat counts once).
    last_winner_seed: Option<u64>,
    sections: Vec<String>,
    /// Per section: bumps, checks, crowds, falls per race.
    by_section: Vec<[RunningMean; 4]>,
    races: u64,
    /// Runners interfered with: all, per box, per style (in
    /// [`RunningStyle::ALL`] order).
    interfered: Tally,
    interfered_by_box: Vec<Tally>,
    interfered_by_style: [Tally; 3],
    bump_severities: Histogram,
    /// Per race: the mean over its runners of `peak_jerk`, and of
    /// `peak_entry_jerk`, m/s³.
    peak_jerk: RunningMean,
    peak_entry_jerk: RunningMean,
    /// The race whose `results.csv` rows are being read (rows come in seed
    /// order): its seed, the sums of its runners' `peak_jerk` and
    /// `peak_entry_jerk`, and its runners so far.
    open_race: Option<(u64, f64, f64, u64)>,
    /// Per section: the race's `jerk_peak_mean`, over the races with one.
    jerk_by_section: Vec<RunningMean>,
    /// Per section: its runners interfered with, of every race's runners.
    interfered_by_section: Vec<Tally>,
    /// Margins and first splits (`batch::outcomes`).
    outcomes: OutcomeAccumulator,
}

/// Per box: win share and mean place.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoxSummary {
    /// Box number.
    #[serde(rename = "box")]
    pub box_number: usize,
    /// Share of races won (Wilson 95 % interval).
    pub win_share: Estimate,
    /// Mean place (normal 95 % interval).
    pub mean_place: Estimate,
}

/// Per section: events of each kind per race.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SectionSummary {
    /// Section name.
    pub section: String,
    /// Bumps per race, once per pair (count interval, [`super::count_rate_ci`]).
    pub bumps_per_race: Estimate,
    /// Checks per race (count interval).
    pub checks_per_race: Estimate,
    /// Crowding episodes per race (count interval).
    pub crowds_per_race: Estimate,
    /// Falls per race (count interval).
    pub falls_per_race: Estimate,
    /// The race's `jerk_peak_mean` (the mean over its runners that entered
    /// the section of each one's peak |lateral jerk| there), m/s³, over the
    /// races where a runner entered it (normal 95 % interval).
    pub jerk_peak_mean: Estimate,
    /// Share of the runners with anything there (a bump, check, crowd,
    /// fence meeting or fall; Wilson 95 % interval). A folder written
    /// before it was counted reads as none.
    #[serde(default = "Estimate::unknown")]
    pub interfered_share: Estimate,
}

/// The share of one box's runners interfered with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoxShare {
    /// Box number.
    #[serde(rename = "box")]
    pub box_number: usize,
    /// Share of its runners (Wilson 95 % interval).
    pub share: Estimate,
}

/// The share of one running style's runners interfered with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StyleShare {
    /// `railer`, `middle` or `wide`.
    pub style: String,
    /// Runners of this style in the batch.
    pub runners: u64,
    /// Share of them (Wilson 95 % interval; NaN, written `null`, for none).
    pub share: Estimate,
}

/// Runners interfered with: at least one bump, check or crowd, or a fall.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Interference {
    /// Share of all runners (Wilson 95 % interval).
    pub share: Estimate,
    /// Per box, in box order.
    pub by_box: Vec<BoxShare>,
    /// Per running style: railer, middle, wide.
    pub by_style: Vec<StyleShare>,
}

/// Quartiles of the bumps' severity (relative normal speed, m/s), each
/// with its distribution-free 95 % interval between two order statistics
/// (`null` ends where too few bumps bound it); from a histogram, within
/// 0.05 % of the order statistics ([`Histogram`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeveritySummary {
    /// Bumps in the batch (once per pair).
    pub bumps: u64,
    /// Lower quartile, m/s.
    pub q1: Estimate,
    /// Median, m/s.
    pub median: Estimate,
    /// Upper quartile, m/s.
    pub q3: Estimate,
}

/// The program that ran a batch's races: shards of one study must come
/// from one build (cluster nodes differ), which `merge` checks.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Build {
    /// `greyhound-sim`'s version (`Cargo.toml`).
    pub version: String,
    /// The git commit it was built from (`git rev-parse HEAD` at build
    /// time), or `unknown` when built outside a git checkout.
    pub commit: String,
    /// The target triple.
    pub target: String,
    /// The target CPU features it was compiled for, comma-separated
    /// (`CARGO_CFG_TARGET_FEATURE`: `-C target-cpu` and `-C target-feature`).
    pub target_features: String,
}

impl Build {
    /// This program's build (recorded by `build.rs`).
    pub fn current() -> Self {
        Self {
            version: env!("CARGO_PKG_VERSION").to_string(),
            commit: env!("GREYHOUND_BUILD_COMMIT").to_string(),
            target: env!("GREYHOUND_BUILD_TARGET").to_string(),
            target_features: env!("GREYHOUND_BUILD_FEATURES").to_string(),
        }
    }

    /// The fields, named, in the order written.
    pub fn fields(&self) -> [(&'static str, &str); 4] {
        [
            ("version", &self.version),
            ("commit", &self.commit),
            ("target", &self.target),
            ("target_features", &self.target_features),
        ]
    }
}

/// The batch summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BatchSummary {
    /// Scenario name.
    pub scenario: String,
    /// Races in the summary.
    pub races: u64,
    /// Races of the whole batch this folder belongs to (`--races`, every
    /// shard together): with `first_seed` and `shard` it says which seeds
    /// the folder should hold, which `merge` checks.
    pub races_requested: u64,
    /// First seed of the batch.
    pub first_seed: u64,
    /// Shard `[i, k]`, if one. Written `null` for none, and required: a
    /// summary without the key is not taken for an unsharded batch.
    #[serde(deserialize_with = "crate::json_number::present")]
    pub shard: Option<(u64, u64)>,
    /// False when stopped early (Ctrl-C); `races` says how many ran.
    pub complete: bool,
    /// Why a merge is not the whole batch (a shard not given, a shard
    /// stopped early); left out when there is nothing to say (every batch,
    /// and a complete merge).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub missing: Vec<String>,
    /// The program that ran the races (a merge: the shards' build).
    pub build: Build,
    /// Per box.
    pub boxes: Vec<BoxSummary>,
    /// Box fairness, margins and the first split (`batch::outcomes`).
    pub outcomes: OutcomeSummary,
    /// Mean winning time, s.
    pub winning_time_s: Estimate,
    /// Mean of the runners' `peak_jerk` (largest |lateral jerk| before the
    /// finish), m/s³: each race's mean over its runners, averaged over the
    /// races (normal 95 % interval).
    pub peak_jerk_mean: Estimate,
    /// Mean of the runners' `peak_entry_jerk` (in the first bend's entry
    /// window), m/s³, as `peak_jerk_mean`.
    pub peak_entry_jerk_mean: Estimate,
    /// Per section, in track order.
    pub sections: Vec<SectionSummary>,
    /// Runners interfered with.
    pub interfered: Interference,
    /// Bump severity, m/s.
    pub bump_severity_mps: SeveritySummary,
    /// How the intervals were made: none (`null` ends) below
    /// [`MIN_RACES_FOR_INTERVALS`] races, and the mean places' clipped to
    /// the places possible.
    pub intervals: String,
}

/// Fewer races than this give no interval: a normal interval of 1 race
/// has zero width, of 2 it runs past the places possible.
pub const MIN_RACES_FOR_INTERVALS: u64 = 10;

impl BatchSummary {
    /// Every interval to `null` (NaN ends) below
    /// [`MIN_RACES_FOR_INTERVALS`] races; otherwise the mean places'
    /// clipped to `1..=runners`. Says which in [`BatchSummary::intervals`].
    fn bound_intervals(mut self) -> Self {
        let runners = self.boxes.len().max(1) as f64;
        if self.races < MIN_RACES_FOR_INTERVALS {
            let none = |e: &mut Estimate| {
                e.lo = f64::NAN;
                e.hi = f64::NAN;
            };
            for b in &mut self.boxes {
                none(&mut b.win_share);
                none(&mut b.mean_place);
            }
            none(&mut self.winning_time_s);
            let o = &mut self.outcomes;
            for e in [
                &mut o.margin_first_second_s.median,
                &mut o.margin_first_second_s.mean,
                &mut o.margin_first_last_s.median,
                &mut o.margin_first_last_s.mean,
                &mut o.first_split_median_s,
            ] {
                none(e);
            }
            none(&mut self.peak_jerk_mean);
            none(&mut self.peak_entry_jerk_mean);
            for s in &mut self.sections {
                for e in [
                    &mut s.bumps_per_race,
                    &mut s.checks_per_race,
                    &mut s.crowds_per_race,
                    &mut s.falls_per_race,
                    &mut s.jerk_peak_mean,
                    &mut s.interfered_share,
                ] {
                    none(e);
                }
            }
            none(&mut self.interfered.share);
            self.interfered.by_box.iter_mut().for_each(|b| none(&mut b.share));
            self.interfered.by_style.iter_mut().for_each(|s| none(&mut s.share));
            let q = &mut self.bump_severity_mps;
            for e in [&mut q.q1, &mut q.median, &mut q.q3] {
                none(e);
            }
            self.intervals = format!(
                "none (null): {} races, fewer than the {MIN_RACES_FOR_INTERVALS} a 95 % interval needs here",
                self.races
            );
        } else {
            for b in &mut self.boxes {
                let m = &mut b.mean_place;
                m.lo = m.lo.clamp(1.0, runners);
                m.hi = m.hi.clamp(1.0, runners);
            }
            self.intervals = format!("95 %; mean places clipped to the places possible, 1 to {runners}");
        }
        self
    }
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
            by_section: vec![[RunningMean::default(); 4]; sections.len()],
            races: 0,
            interfered: Tally::default(),
            interfered_by_box: vec![Tally::default(); runners],
            interfered_by_style: [Tally::default(); 3],
            bump_severities: Histogram::default(),
            peak_jerk: RunningMean::default(),
            peak_entry_jerk: RunningMean::default(),
            open_race: None,
            jerk_by_section: vec![RunningMean::default(); sections.len()],
            interfered_by_section: vec![Tally::default(); sections.len()],
            outcomes: OutcomeAccumulator::default(),
        }
    }

    /// The per-race jerk means with the race being read closed.
    fn jerk_means(&self) -> (RunningMean, RunningMean) {
        let (mut peak, mut entry) = (self.peak_jerk, self.peak_entry_jerk);
        if let Some((_, p, e, n)) = self.open_race {
            peak.add(p / n as f64);
            entry.add(e / n as f64);
        }
        (peak, entry)
    }

    /// Adds a `results.csv` row; rows come in seed order.
    pub fn add_result(&mut self, r: &ResultRow) {
        let (seed, b) = (r.seed, r.box_number);
        if b == 0 || b > self.places.len() {
            return;
        }
        if let Some(place) = r.place {
            self.places[b - 1].add(place as f64);
            if place == 1 {
                if let Some(t) = r.finish_time_s
                    && self.last_winner_seed != Some(seed)
                {
                    self.winning_times.add(t);
                    self.last_winner_seed = Some(seed);
                }
                self.wins[b - 1] += 1;
            }
        }
        self.outcomes.add(r);
        let hit = r.interfered();
        self.interfered.add(hit);
        self.interfered_by_box[b - 1].add(hit);
        if let Some(s) = RunningStyle::ALL.iter().position(|s| *s == r.style) {
            self.interfered_by_style[s].add(hit);
        }
        let (peak, entry) = (r.peak_jerk, r.peak_entry_jerk);
        match &mut self.open_race {
            Some((s, p, e, n)) if *s == seed => {
                *p += peak;
                *e += entry;
                *n += 1;
            }
            open => {
                if let Some((_, p, e, n)) = open.replace((seed, peak, entry, 1)) {
                    self.peak_jerk.add(p / n as f64);
                    self.peak_entry_jerk.add(e / n as f64);
                }
            }
        }
    }

    /// Adds a `sections.csv` row; each race's rows count it once.
    pub fn add_section(&mut self, row: &SectionRow) {
        if let Some(i) = self.sections.iter().position(|s| *s == row.section) {
            for (sum, n) in self.by_section[i].iter_mut().zip(row.events) {
                sum.add(n as f64);
            }
            if let Some(j) = row.jerk_peak_mean {
                self.jerk_by_section[i].add(j);
            }
            self.interfered_by_section[i].add_counts(row.interfered, self.wins.len() as u64);
            if i == 0 {
                self.races += 1;
            }
        }
    }

    /// Adds an `events.csv` row: a bump's severity.
    pub fn add_event(&mut self, row: &EventRow) {
        if row.kind == EventKind::Bump {
            self.bump_severities.add(row.severity);
        }
    }

    /// Adds one race's rows.
    pub fn add_race(&mut self, rows: &RaceRows) {
        rows.results.iter().for_each(|r| self.add_result(r));
        rows.sections.iter().for_each(|r| self.add_section(r));
        rows.events.iter().for_each(|r| self.add_event(r));
    }

    /// The summary so far, of the batch of `seeds` (all its races, every
    /// shard together, before `seeds.shard` picks this folder's).
    pub fn summary(&self, scenario: &str, seeds: super::Seeds, complete: bool) -> BatchSummary {
        let super::Seeds {
            races: races_requested,
            first: first_seed,
            shard,
        } = seeds;
        let share = |t: &Tally| wilson(t.hits, t.n);
        let h = &self.bump_severities;
        let (peak_jerk, peak_entry_jerk) = self.jerk_means();
        BatchSummary {
            scenario: scenario.to_string(),
            races: self.races,
            races_requested,
            first_seed,
            shard,
            complete,
            missing: Vec::new(),
            build: Build::current(),
            boxes: (0..self.wins.len())
                .map(|i| BoxSummary {
                    box_number: i + 1,
                    win_share: wilson(self.wins[i], self.races),
                    mean_place: self.places[i].estimate(),
                })
                .collect(),
            outcomes: self.outcomes.summary(&self.wins, self.races >= MIN_RACES_FOR_INTERVALS),
            winning_time_s: self.winning_times.estimate(),
            peak_jerk_mean: peak_jerk.estimate(),
            peak_entry_jerk_mean: peak_entry_jerk.estimate(),
            sections: self
                .sections
                .iter()
                .zip(&self.by_section)
                .zip(&self.jerk_by_section)
                .zip(&self.interfered_by_section)
                .map(|(((name, [b, c, cr, f]), j), hit)| SectionSummary {
                    section: name.clone(),
                    interfered_share: share(hit),
                    bumps_per_race: count_rate(b),
                    checks_per_race: count_rate(c),
                    crowds_per_race: count_rate(cr),
                    falls_per_race: count_rate(f),
                    jerk_peak_mean: j.estimate(),
                })
                .collect(),
            interfered: Interference {
                share: share(&self.interfered),
                by_box: self
                    .interfered_by_box
                    .iter()
                    .enumerate()
                    .map(|(i, t)| BoxShare {
                        box_number: i + 1,
                        share: share(t),
                    })
                    .collect(),
                by_style: RunningStyle::ALL
                    .iter()
                    .zip(&self.interfered_by_style)
                    .map(|(s, t)| StyleShare {
                        style: s.name().to_string(),
                        runners: t.n,
                        share: share(t),
                    })
                    .collect(),
            },
            bump_severity_mps: SeveritySummary {
                bumps: h.count(),
                q1: h.quantile(0.25),
                median: h.quantile(0.5),
                q3: h.quantile(0.75),
            },
            intervals: String::new(),
        }
        .bound_intervals()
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
