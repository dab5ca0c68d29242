//! The rows of a batch's files, one typed row per file ([`ResultRow`],
//! [`SectionRow`], [`EventRow`]): their headers, one race's rows as
//! [`run_batch`](super::run_batch) writes them, and how each is written.
//! [`rows_read`](super::rows_read) reads them back, for the summary and
//! for [`merge`](super::merge).
//!
//! Numbers are written with fixed decimals (6 for metres and m/s, 4 for the
//! race time, as in a race folder), so the same seeds give the same bytes on
//! every machine. A row built from a race holds its numbers as written
//! (`written`), so the summary of a run, made from its rows, is the
//! summary read back from its files, and the same after a merge.

use crate::scenario::RunningStyle;
use crate::sim::RaceOutcome;
use crate::sim::components::{EventCounts, EventKind};
use std::fmt::Write as _;

/// Header of `results.csv` (one row per race per runner; s, m/s, rad/s, m,
/// m/s³; `place` and `finish_time_s` empty for a runner that did not
/// finish, e.g. one that fell; `fell` `true`/`false`; `style` `railer`,
/// `middle` or `wide`; `peak_jerk` the runner's largest |lateral jerk|
/// before its finish and `peak_entry_jerk` its largest in the first bend's
/// entry window, `sim::jerk`; `first_split_s` its time at the finish post
/// on the first pass, empty for a race of at most one lap or a runner that
/// never got there; `fences` its meetings with the outside fence).
pub const RESULTS_HEADER: &str = "seed,box,place,finish_time_s,top_speed_mps,bumps,checks,max_abs_yaw_rate,\
first_bend_bumps,first_bend_checks,crowds,fell,path_length_m,first_bend_crowds,style,peak_jerk,peak_entry_jerk,first_split_s,fences";
/// Header of `sections.csv` (one row per race per section, in track order:
/// the race's events there, a bump once per pair of runners; and
/// `jerk_peak_mean`, m/s³, the mean over the race's runners that entered
/// the section of each one's peak |lateral jerk| there, empty when none
/// did; `fences`, the runners' meetings with the outside fence there).
pub const SECTIONS_HEADER: &str = "seed,section,bumps,checks,crowds,falls,jerk_peak_mean,fences,runners_interfered";
/// Header of `events.csv` (one row per event of every race, in seed order
/// and then as the race logged them; `t` s; `box_b` empty for a check or a
/// fall; `severity`: a bump's relative normal speed m/s, a check's speed
/// lost m/s or forced yaw rate rad/s, a crowd's lateral room lacking m, a
/// fall's speed m/s).
pub const EVENTS_HEADER: &str = "seed,tick,t,kind,box_a,box_b,section,severity";

/// `x` as a file holds it written with `decimals` decimals (a NaN or
/// infinity, which a faulty race may write, as it is).
pub(super) fn written(x: f64, decimals: usize) -> f64 {
    format!("{x:.decimals$}").parse().unwrap_or(x)
}

/// One runner of one race: a row of `results.csv` (units as in
/// [`RESULTS_HEADER`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ResultRow {
    /// The race's seed.
    pub seed: u64,
    /// Box number, 1-based.
    pub box_number: usize,
    /// Finishing place, 1-based; `None` for a runner that did not finish.
    pub place: Option<usize>,
    /// Finish time, s.
    pub finish_time_s: Option<f64>,
    /// Top speed, m/s.
    pub top_speed_mps: f64,
    /// Bumps the runner was in.
    pub bumps: u64,
    /// Checks it suffered.
    pub checks: u64,
    /// Largest |yaw rate|, rad/s.
    pub max_abs_yaw_rate: f64,
    /// Its bumps, checks and crowds in the first bend.
    pub first_bend: FirstBend,
    /// Crowds it was in.
    pub crowds: u64,
    /// Whether it fell.
    pub fell: bool,
    /// Distance it covered, m.
    pub path_length_m: f64,
    /// Its running style.
    pub style: RunningStyle,
    /// Its largest |lateral jerk| before the finish, m/s³.
    pub peak_jerk: f64,
    /// Its largest |lateral jerk| in the first bend's entry window, m/s³.
    pub peak_entry_jerk: f64,
    /// Its time at the finish post on the first pass, s (`None`: a race of
    /// at most one lap, or it never got there).
    pub first_split_s: Option<f64>,
    /// Its meetings with the outside fence.
    pub fences: u64,
}

/// A runner's events in the first bend (the columns `first_bend_bumps`,
/// `first_bend_checks`, `first_bend_crowds`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FirstBend {
    /// Bumps.
    pub bumps: u64,
    /// Checks.
    pub checks: u64,
    /// Crowds.
    pub crowds: u64,
}

/// One section of one race: a row of `sections.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionRow {
    /// The race's seed.
    pub seed: u64,
    /// The section's name.
    pub section: String,
    /// Bumps, checks, crowds and falls there (a bump once per pair).
    pub events: [u64; 4],
    /// Mean over the runners that entered it of each one's peak |lateral
    /// jerk| there, m/s³; `None` when none did.
    pub jerk_peak_mean: Option<f64>,
    /// The runners' meetings with the outside fence there.
    pub fences: u64,
    /// The runners with anything there: a bump, check, crowd, fence
    /// meeting or fall (each runner once).
    pub interfered: u64,
}

/// One event of one race: a row of `events.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct EventRow {
    /// The race's seed.
    pub seed: u64,
    /// The tick it was logged at.
    pub tick: u64,
    /// Race time, s.
    pub t: f64,
    /// What happened.
    pub kind: EventKind,
    /// The runner's box (the first of a bump's pair).
    pub box_a: usize,
    /// The other runner of a bump.
    pub box_b: Option<usize>,
    /// The section it happened in.
    pub section: String,
    /// How bad it was (units by kind, [`EVENTS_HEADER`]).
    pub severity: f64,
}

/// One race's rows of the three files.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RaceRows {
    /// `results.csv`: one per runner, in box order.
    pub results: Vec<ResultRow>,
    /// `sections.csv`: one per section, in track order.
    pub sections: Vec<SectionRow>,
    /// `events.csv`: as the race logged them.
    pub events: Vec<EventRow>,
}

impl ResultRow {
    /// Appends the row's line to `out`.
    pub fn write(&self, out: &mut String) {
        let fb = self.first_bend;
        let _ = writeln!(
            out,
            "{},{},{},{},{:.6},{},{},{:.6},{},{},{},{},{:.6},{},{},{:.6},{:.6},{},{}",
            self.seed,
            self.box_number,
            self.place.map_or(String::new(), |p| p.to_string()),
            self.finish_time_s.map_or(String::new(), |t| format!("{t:.6}")),
            self.top_speed_mps,
            self.bumps,
            self.checks,
            self.max_abs_yaw_rate,
            fb.bumps,
            fb.checks,
            self.crowds,
            self.fell,
            self.path_length_m,
            fb.crowds,
            self.style.name(),
            self.peak_jerk,
            self.peak_entry_jerk,
            self.first_split_s.map_or(String::new(), |t| format!("{t:.6}")),
            self.fences,
        );
    }

    /// Whether anything happened to the runner: a bump, check or crowd, a
    /// meeting with the fence, or a fall.
    pub fn interfered(&self) -> bool {
        self.bumps + self.checks + self.crowds + self.fences > 0 || self.fell
    }
}

impl SectionRow {
    /// Appends the row's line to `out`.
    pub fn write(&self, out: &mut String) {
        let [bumps, checks, crowds, falls] = self.events;
        let _ = writeln!(
            out,
            "{},{},{bumps},{checks},{crowds},{falls},{},{},{}",
            self.seed,
            self.section,
            self.jerk_peak_mean.map_or(String::new(), |j| format!("{j:.6}")),
            self.fences,
            self.interfered
        );
    }
}

impl EventRow {
    /// Appends the row's line to `out`.
    pub fn write(&self, out: &mut String) {
        let _ = writeln!(
            out,
            "{},{},{:.4},{},{},{},{},{:.6}",
            self.seed,
            self.tick,
            self.t,
            self.kind.name(),
            self.box_a,
            self.box_b.map_or(String::new(), |b| b.to_string()),
            self.section,
            self.severity
        );
    }
}

impl RaceRows {
    /// The rows of the race `o` run with `seed`; `sections` are the
    /// track's section names in order (a runner's `by_section` has one
    /// entry per section). Reals hold what the files will (see
    /// `written`).
    pub fn of(seed: u64, o: &RaceOutcome, sections: &[&'static str]) -> Self {
        let first_bend = sections.iter().position(|s| *s == crate::track::FIRST_BEND);
        let results = o
            .runners
            .iter()
            .map(|r| {
                let fb = first_bend.map_or(EventCounts::default(), |i| r.by_section[i]);
                ResultRow {
                    seed,
                    box_number: r.box_number,
                    place: r.place,
                    finish_time_s: r.finish_time_s.map(|t| written(t, 6)),
                    top_speed_mps: written(r.top_speed_mps, 6),
                    bumps: r.bumps.into(),
                    checks: r.checks.into(),
                    max_abs_yaw_rate: written(r.max_abs_yaw_rate, 6),
                    first_bend: FirstBend {
                        bumps: fb.bumps.into(),
                        checks: fb.checks.into(),
                        crowds: fb.crowds.into(),
                    },
                    crowds: r.crowds.into(),
                    fell: r.fell,
                    path_length_m: written(r.path_length_m, 6),
                    style: r.style,
                    peak_jerk: written(r.peak_jerk, 6),
                    peak_entry_jerk: written(r.peak_entry_jerk, 6),
                    first_split_s: r.first_split_s.map(|t| written(t, 6)),
                    fences: r.fences.into(),
                }
            })
            .collect();
        let sections = sections
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let total = |k: EventKind| o.runners.iter().map(|r| u64::from(r.by_section[i].of(k))).sum::<u64>();
                SectionRow {
                    seed,
                    section: (*name).to_string(),
                    // A bump is in both runners' counts: once per race here.
                    events: [
                        total(EventKind::Bump) / 2,
                        total(EventKind::Check),
                        total(EventKind::Crowd),
                        total(EventKind::Fall),
                    ],
                    jerk_peak_mean: o.jerk_peak_mean(i).map(|j| written(j, 6)),
                    fences: total(EventKind::Fence),
                    interfered: o
                        .runners
                        .iter()
                        .filter(|r| EventKind::EVERY.iter().any(|&k| r.by_section[i].of(k) > 0))
                        .count() as u64,
                }
            })
            .collect();
        let events = o
            .events
            .iter()
            .map(|e| EventRow {
                seed,
                tick: e.tick,
                t: written(e.time, 4),
                kind: e.kind,
                box_a: e.box_a,
                box_b: e.box_b,
                section: e.section.to_string(),
                severity: written(e.severity, 6),
            })
            .collect();
        Self {
            results,
            sections,
            events,
        }
    }

    /// The three files' lines: `results.csv`, `sections.csv`, `events.csv`.
    pub fn lines(&self) -> [String; 3] {
        let mut out = [String::new(), String::new(), String::new()];
        self.results.iter().for_each(|r| r.write(&mut out[0]));
        self.sections.iter().for_each(|r| r.write(&mut out[1]));
        self.events.iter().for_each(|r| r.write(&mut out[2]));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::race_folder::Rows;

    #[test]
    fn a_crowded_race_writes_rows_that_read_back_as_written_and_agree_with_each_other() {
        let s = crate::scenario::crowded_start();
        let track = std::sync::Arc::new(crate::track::Track::new(&s.track));
        let sections: Vec<&'static str> = track.sections().iter().map(|x| x.name).collect();
        let o = &crate::sim::Race::run_heats(&s, track, &[3]).unwrap()[0];
        let rows = RaceRows::of(3, o, &sections);
        let [results, by_section, events] = rows.lines();
        // Written and read back, each file gives the rows it was written from.
        let dir = std::env::temp_dir().join(format!("greyhound-sim-batch-rows-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, header, lines) in [
            ("results.csv", RESULTS_HEADER, &results),
            ("sections.csv", SECTIONS_HEADER, &by_section),
            ("events.csv", EVENTS_HEADER, &events),
        ] {
            std::fs::write(dir.join(name), format!("{header}\n{lines}")).unwrap();
        }
        let read = RaceRows {
            results: Rows::<ResultRow>::open(&dir).unwrap().map(Result::unwrap).collect(),
            sections: Rows::<SectionRow>::open(&dir).unwrap().map(Result::unwrap).collect(),
            events: Rows::<EventRow>::open(&dir).unwrap().map(Result::unwrap).collect(),
        };
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(read, rows);
        assert_eq!(rows.results.len(), s.runners.count);
        assert_eq!(rows.sections.len(), sections.len());
        assert_eq!(rows.events.len(), o.events.len());
        // The header names the columns in the writer's order.
        let first: Vec<&str> = results.lines().next().unwrap().split(',').collect();
        let header: Vec<&str> = RESULTS_HEADER.split(',').collect();
        assert_eq!(first.len(), header.len());
        let cell = |name: &str| first[header.iter().position(|h| *h == name).unwrap()];
        assert_eq!(cell("style"), o.runners[0].style.name());
        assert_eq!(cell("peak_jerk"), format!("{:.6}", o.runners[0].peak_jerk));
        assert_eq!(cell("peak_entry_jerk"), format!("{:.6}", o.runners[0].peak_entry_jerk));
        assert_eq!(cell("box"), o.runners[0].box_number.to_string());
        // Each file counts the same bumps: a runner row per runner in the
        // bump, a section row once per bump, an event row once per bump.
        let bump_events = rows.events.iter().filter(|e| e.kind == EventKind::Bump).count() as u64;
        assert!(bump_events > 0, "the crowded start bumps");
        assert_eq!(rows.results.iter().map(|r| r.bumps).sum::<u64>(), 2 * bump_events);
        assert_eq!(rows.sections.iter().map(|r| r.events[0]).sum::<u64>(), bump_events);
        // The jerk columns: each runner's peaks, and per section the mean
        // of the peaks of the runners that entered it.
        for r in &o.runners {
            assert!(r.peak_jerk > 0.1 && r.peak_entry_jerk <= r.peak_jerk, "{r:?}");
            let sections_peak = r.jerk_by_section.iter().flatten().fold(0.0, |a: f64, b| a.max(*b));
            assert_eq!(sections_peak, r.peak_jerk, "box {}", r.box_number);
        }
        for (i, row) in rows.sections.iter().enumerate() {
            assert_eq!(row.section, sections[i]);
            let peaks: Vec<f64> = o.runners.iter().filter_map(|r| r.jerk_by_section[i]).collect();
            if peaks.is_empty() {
                assert_eq!(row.jerk_peak_mean, None, "{}", row.section);
            } else {
                let mean = peaks.iter().sum::<f64>() / peaks.len() as f64;
                assert_eq!(row.jerk_peak_mean, Some(written(mean, 6)), "{}", row.section);
            }
        }
        // The 525 m race, more than a lap, runs every section.
        let standing = o.runners.iter().filter(|r| !r.fell).count();
        for (i, name) in sections.iter().enumerate() {
            let entered = o.runners.iter().filter(|r| r.jerk_by_section[i].is_some()).count();
            assert!(entered >= standing, "{name}");
        }
    }

    #[test]
    fn a_number_holds_what_its_file_will() {
        assert_eq!(written(19.123_456_789, 6), 19.123_457);
        assert_eq!(written(3.04449, 4), 3.0445);
        assert!(written(f64::NAN, 6).is_nan());
        for x in [0.1, 19.67, 1_234.567_890_1, 0.000_000_4] {
            let once = written(x, 6);
            assert_eq!(written(once, 6), once, "{x}: written twice, the same");
        }
    }
}
