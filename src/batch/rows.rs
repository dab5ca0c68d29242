//! The rows of a batch's files: their headers, the type of every column
//! (which [`merge`](super::merge) checks each row against), and one race's
//! rows as [`run_batch`](super::run_batch) writes them.
//!
//! Numbers are written with fixed decimals (6 for metres and m/s, 4 for the
//! race time, as in a race folder), so the same seeds give the same bytes on
//! every machine and the summary, read back from these rows, is the same
//! after a merge.

use crate::sim::RaceOutcome;
use crate::sim::components::{EventCounts, EventKind};

/// Header of `results.csv` (one row per race per runner; s, m/s, rad/s, m;
/// `place` and `finish_time_s` empty for a runner that did not finish, e.g.
/// one that fell; `fell` `true`/`false`; `style` `railer`, `middle` or
/// `wide`).
pub const RESULTS_HEADER: &str = "seed,box,place,finish_time_s,top_speed_mps,bumps,checks,max_abs_yaw_rate,\
first_bend_bumps,first_bend_checks,crowds,fell,path_length_m,first_bend_crowds,style";
/// Header of `sections.csv` (one row per race per section, in track order:
/// the race's events there; a bump once per pair of runners).
pub const SECTIONS_HEADER: &str = "seed,section,bumps,checks,crowds,falls";
/// Header of `events.csv` (one row per event of every race, in seed order
/// and then as the race logged them; `t` s; `box_b` empty for a check or a
/// fall; `severity`: a bump's relative normal speed m/s, a check's speed
/// lost m/s or forced yaw rate rad/s, a crowd's lateral room lacking m, a
/// fall's speed m/s).
pub const EVENTS_HEADER: &str = "seed,tick,t,kind,box_a,box_b,section,severity";

/// What a column holds, for checking a row read back.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Field {
    /// A whole number ≥ 0.
    Whole,
    /// A whole number, or empty.
    OptWhole,
    /// A finite real number >= 0 (every real column of these files is a
    /// time, a speed, a length or a severity).
    Real,
    /// A finite real number >= 0, or empty.
    OptReal,
    /// `true` or `false`.
    Bool,
    /// A running style name.
    Style,
    /// An event kind name.
    Kind,
    /// Any non-empty text without a comma (a section name).
    Name,
}

/// Column types of `results.csv`, in header order.
pub(super) const RESULTS_FIELDS: [Field; 15] = {
    use Field::*;
    [
        Whole, Whole, OptWhole, OptReal, Real, Whole, Whole, Real, Whole, Whole, Whole, Bool, Real, Whole, Style,
    ]
};
/// Column types of `sections.csv`, in header order.
pub(super) const SECTIONS_FIELDS: [Field; 6] = {
    use Field::*;
    [Whole, Name, Whole, Whole, Whole, Whole]
};
/// Column types of `events.csv`, in header order.
pub(super) const EVENTS_FIELDS: [Field; 8] = {
    use Field::*;
    [Whole, Whole, Real, Kind, Whole, OptWhole, Name, Real]
};

impl Field {
    /// Why `text` is not a value of this column, if it is not.
    pub(super) fn check(self, text: &str) -> Result<(), String> {
        let real = |t: &str| t.parse::<f64>().is_ok_and(|v| v.is_finite() && v >= 0.0);
        let ok = match self {
            Self::Whole => text.parse::<u64>().is_ok(),
            Self::OptWhole => text.is_empty() || text.parse::<u64>().is_ok(),
            Self::Real => real(text),
            Self::OptReal => text.is_empty() || real(text),
            Self::Bool => matches!(text, "true" | "false"),
            Self::Style => crate::scenario::RunningStyle::ALL.iter().any(|s| s.name() == text),
            Self::Kind => EventKind::ALL.iter().any(|k| k.name() == text),
            Self::Name => !text.is_empty(),
        };
        if ok { Ok(()) } else { Err(self.expected().to_string()) }
    }

    /// The values allowed, in words.
    fn expected(self) -> &'static str {
        match self {
            Self::Whole => "a whole number >= 0",
            Self::OptWhole => "a whole number >= 0, or empty",
            Self::Real => "a finite number >= 0",
            Self::OptReal => "a finite number >= 0, or empty",
            Self::Bool => "true or false",
            Self::Style => "railer, middle or wide",
            Self::Kind => "bump, check, crowd or fall",
            Self::Name => "a section name",
        }
    }
}

/// One race's rows of `results.csv`, `sections.csv` and `events.csv`;
/// `sections` are the track's section names in order (a runner's
/// `by_section` has one entry per section).
pub(super) fn race_rows(seed: u64, o: &RaceOutcome, sections: &[&'static str]) -> [String; 3] {
    let first_bend = sections.iter().position(|s| *s == crate::track::FIRST_BEND);
    let mut results = String::new();
    for r in &o.runners {
        let fb = first_bend.map_or(EventCounts::default(), |i| r.by_section[i]);
        results.push_str(&format!(
            "{seed},{},{},{},{:.6},{},{},{:.6},{},{},{},{},{:.6},{},{}\n",
            r.box_number,
            r.place.map_or(String::new(), |p| p.to_string()),
            r.finish_time_s.map_or(String::new(), |t| format!("{t:.6}")),
            r.top_speed_mps,
            r.bumps,
            r.checks,
            r.max_abs_yaw_rate,
            fb.bumps,
            fb.checks,
            r.crowds,
            r.fell,
            r.path_length_m,
            fb.crowds,
            r.style.name(),
        ));
    }
    let mut by_section = String::new();
    for (i, name) in sections.iter().enumerate() {
        let total = |k: EventKind| o.runners.iter().map(|r| r.by_section[i].of(k)).sum::<u32>();
        // A bump is in both runners' counts: once per race here.
        by_section.push_str(&format!(
            "{seed},{name},{},{},{},{}\n",
            total(EventKind::Bump) / 2,
            total(EventKind::Check),
            total(EventKind::Crowd),
            total(EventKind::Fall)
        ));
    }
    let mut events = String::new();
    for e in &o.events {
        events.push_str(&format!(
            "{seed},{},{:.4},{},{},{},{},{:.6}\n",
            e.tick,
            e.time,
            e.kind.name(),
            e.box_a,
            e.box_b.map_or(String::new(), |b| b.to_string()),
            e.section,
            e.severity
        ));
    }
    [results, by_section, events]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_header_has_one_type_per_column() {
        assert_eq!(RESULTS_HEADER.split(',').count(), RESULTS_FIELDS.len());
        assert_eq!(SECTIONS_HEADER.split(',').count(), SECTIONS_FIELDS.len());
        assert_eq!(EVENTS_HEADER.split(',').count(), EVENTS_FIELDS.len());
    }

    #[test]
    fn a_crowded_race_writes_rows_that_check_and_agree_with_each_other() {
        let s = crate::scenario::crowded_start();
        let track = std::sync::Arc::new(crate::track::Track::new(&s.track));
        let sections: Vec<&'static str> = track.sections().iter().map(|x| x.name).collect();
        let o = &crate::sim::Race::run_heats(&s, track, &[3]).unwrap()[0];
        let [results, by_section, events] = race_rows(3, o, &sections);
        for (rows, fields) in [
            (&results, &RESULTS_FIELDS[..]),
            (&by_section, &SECTIONS_FIELDS[..]),
            (&events, &EVENTS_FIELDS[..]),
        ] {
            for line in rows.lines() {
                let f: Vec<&str> = line.split(',').collect();
                assert_eq!(f.len(), fields.len(), "{line}");
                for (text, field) in f.iter().zip(fields) {
                    assert_eq!(field.check(text), Ok(()), "{line}");
                }
            }
        }
        assert_eq!(results.lines().count(), s.runners.count);
        assert_eq!(by_section.lines().count(), sections.len());
        // Each file counts the same bumps: a runner row per runner in the
        // bump, a section row once per bump, an event row once per bump.
        let column = |rows: &str, i: usize| -> u64 {
            rows.lines()
                .map(|l| l.split(',').nth(i).unwrap().parse::<u64>().unwrap())
                .sum()
        };
        let bump_events = events.lines().filter(|l| l.split(',').nth(3) == Some("bump")).count() as u64;
        assert!(bump_events > 0, "the crowded start bumps");
        assert_eq!(column(&results, 5), 2 * bump_events);
        assert_eq!(column(&by_section, 2), bump_events);
        assert_eq!(o.events.len(), events.lines().count());
        let style = results.lines().next().unwrap().rsplit(',').next().unwrap();
        assert_eq!(style, o.runners[0].style.name());
    }
}
