//! The batch files read back into their typed rows ([`ResultRow`],
//! [`SectionRow`], [`EventRow`]) on the race folder's CSV reader, streamed:
//! the header must be the batch's own, every row has one cell per column,
//! and every cell is of its column's type. A refusal names the file,
//! line:column (1-based, in characters), the field, what it holds and what
//! is allowed (exit 2).

use super::rows::{EVENTS_HEADER, EventRow, FirstBend, RESULTS_HEADER, ResultRow, SECTIONS_HEADER, SectionRow};
use crate::error::{InputError, SimError};
use crate::race_folder::{Cells, Header, Row};
use crate::scenario::RunningStyle;
use crate::sim::components::EventKind;
use std::str::FromStr;

/// The header must be `expected`, and each row as wide.
fn batch_header(header: &Header, expected: &'static str) -> Result<usize, SimError> {
    if header.names().join(",") != expected {
        return Err(InputError::field(
            header.path().display().to_string(),
            "header",
            "is not a batch file's header",
            expected,
        )
        .into());
    }
    Ok(header.names().len())
}

/// A batch row's cells, each read as its column's type.
struct Typed<'c, 'a>(&'c Cells<'a>);

impl Typed<'_, '_> {
    /// The row, which must have `width` cells.
    fn of<'c, 'a>(cells: &'c Cells<'a>, width: usize) -> Result<Typed<'c, 'a>, SimError> {
        if cells.len() != width {
            return Err(InputError::file(
                cells.path().display().to_string(),
                format!("{} fields, not {width}", cells.len()),
            )
            .at(cells.line(), 1)
            .into());
        }
        Ok(Typed(cells))
    }

    /// The cell in `column` read by `read`, or an error saying it is not
    /// `allowed`.
    fn cell<T>(&self, column: usize, allowed: &str, read: impl FnOnce(&str) -> Option<T>) -> Result<T, SimError> {
        let text = self.0.text(column)?;
        read(text).ok_or_else(|| {
            let quoted = crate::output::names::excerpt(text);
            self.0
                .field_error(column, &format!("`{quoted}` does not parse"), allowed)
        })
    }

    /// A whole number >= 0.
    fn whole<T: FromStr>(&self, column: usize) -> Result<T, SimError> {
        self.cell(column, "a whole number >= 0", |t| t.parse().ok())
    }

    /// A whole number >= 0, or empty.
    fn optional_whole<T: FromStr>(&self, column: usize) -> Result<Option<T>, SimError> {
        self.cell(column, "a whole number >= 0, or empty", |t| {
            if t.is_empty() {
                Some(None)
            } else {
                t.parse().ok().map(Some)
            }
        })
    }

    /// A finite real number >= 0 (every real column of these files is a
    /// time, a speed, a length, a severity or a |jerk|).
    fn real(&self, column: usize) -> Result<f64, SimError> {
        self.cell(column, "a finite number >= 0", real)
    }

    /// A finite real number >= 0, or empty.
    fn optional_real(&self, column: usize) -> Result<Option<f64>, SimError> {
        self.cell(column, "a finite number >= 0, or empty", |t| {
            if t.is_empty() { Some(None) } else { real(t).map(Some) }
        })
    }

    /// `true` or `false`.
    fn flag(&self, column: usize) -> Result<bool, SimError> {
        self.cell(column, "true or false", |t| match t {
            "true" => Some(true),
            "false" => Some(false),
            _ => None,
        })
    }

    /// A running style's name.
    fn style(&self, column: usize) -> Result<RunningStyle, SimError> {
        self.cell(column, "railer, middle or wide", |t| {
            RunningStyle::ALL.into_iter().find(|s| s.name() == t)
        })
    }

    /// An event kind's name.
    fn kind(&self, column: usize) -> Result<EventKind, SimError> {
        self.cell(column, "bump, check, crowd, fall or fence", |t| {
            EventKind::EVERY.into_iter().find(|k| k.name() == t)
        })
    }

    /// A section's name: any text but none (which sections a race has is
    /// `merge`'s check).
    fn name(&self, column: usize) -> Result<String, SimError> {
        self.cell(column, "a section name", |t| (!t.is_empty()).then(|| t.to_string()))
    }
}

/// A finite number >= 0.
fn real(text: &str) -> Option<f64> {
    text.parse::<f64>().ok().filter(|v| v.is_finite() && *v >= 0.0)
}

impl Row for ResultRow {
    const FILE: &'static str = "results.csv";
    const FOLDER: &'static str = "batch";
    type Columns = usize;

    fn columns(header: &Header) -> Result<usize, SimError> {
        batch_header(header, RESULTS_HEADER)
    }

    fn parse(cells: &Cells, width: &usize) -> Result<Self, SimError> {
        let c = Typed::of(cells, *width)?;
        // Read in column order, so the first bad cell is the one named.
        let (seed, box_number, place, finish_time_s) =
            (c.whole(0)?, c.whole(1)?, c.optional_whole(2)?, c.optional_real(3)?);
        let (top_speed_mps, bumps, checks, max_abs_yaw_rate) = (c.real(4)?, c.whole(5)?, c.whole(6)?, c.real(7)?);
        let (first_bend_bumps, first_bend_checks, crowds, fell) = (c.whole(8)?, c.whole(9)?, c.whole(10)?, c.flag(11)?);
        let (path_length_m, first_bend_crowds, style) = (c.real(12)?, c.whole(13)?, c.style(14)?);
        let (peak_jerk, peak_entry_jerk, first_split_s) = (c.real(15)?, c.real(16)?, c.optional_real(17)?);
        let fences = c.whole(18)?;
        Ok(Self {
            seed,
            box_number,
            place,
            finish_time_s,
            top_speed_mps,
            bumps,
            checks,
            max_abs_yaw_rate,
            first_bend: FirstBend {
                bumps: first_bend_bumps,
                checks: first_bend_checks,
                crowds: first_bend_crowds,
            },
            crowds,
            fell,
            path_length_m,
            style,
            peak_jerk,
            peak_entry_jerk,
            first_split_s,
            fences,
        })
    }
}

impl Row for SectionRow {
    const FILE: &'static str = "sections.csv";
    const FOLDER: &'static str = "batch";
    type Columns = usize;

    fn columns(header: &Header) -> Result<usize, SimError> {
        batch_header(header, SECTIONS_HEADER)
    }

    fn parse(cells: &Cells, width: &usize) -> Result<Self, SimError> {
        let c = Typed::of(cells, *width)?;
        Ok(Self {
            seed: c.whole(0)?,
            section: c.name(1)?,
            events: [c.whole(2)?, c.whole(3)?, c.whole(4)?, c.whole(5)?],
            jerk_peak_mean: c.optional_real(6)?,
            fences: c.whole(7)?,
            interfered: c.whole(8)?,
        })
    }
}

impl Row for EventRow {
    const FILE: &'static str = "events.csv";
    const FOLDER: &'static str = "batch";
    type Columns = usize;

    fn columns(header: &Header) -> Result<usize, SimError> {
        batch_header(header, EVENTS_HEADER)
    }

    fn parse(cells: &Cells, width: &usize) -> Result<Self, SimError> {
        let c = Typed::of(cells, *width)?;
        // A struct expression evaluates its fields in the order written:
        // column order.
        Ok(Self {
            seed: c.whole(0)?,
            tick: c.whole(1)?,
            t: c.real(2)?,
            kind: c.kind(3)?,
            box_a: c.whole(4)?,
            box_b: c.optional_whole(5)?,
            section: c.name(6)?,
            severity: c.real(7)?,
        })
    }
}
