//! The typed rows of the race folder's four CSV files: the snapshot rows
//! and congestion events the writer ([`crate::race_files`]) wrote them
//! from, each column found by the writer's name. Units are those of the
//! files: m, s, m/s, rad, rad/s.

use super::csv::{Cells, Header, Row};
use crate::error::SimError;
use crate::output::names::excerpt;
use crate::race_files::{
    EVENT_COLUMNS, EVENTS_FILE, FACTOR_SUFFIXES, LATERAL_JERK_COLUMN, LURE_COLUMNS, LURE_FILE, PERCEIVED_COLUMN,
    RACE_COLUMNS, RACE_FILE, RUNNER_COLUMNS, RUNNER_OPTIONAL_COLUMNS, RUNNERS_FILE,
};
use crate::sim::components::{CongestionEvent, EventKind};
use crate::sim::record::{LureRow, RaceRow, RunnerRow};
use crate::track::SECTION_NAMES;

/// A row of a per-tick file: the tick, its time and the snapshot's row it
/// was written from (so the reader returns the writer's own types; the
/// row's fields read through, as `record.speed`).
#[derive(Debug, Clone, PartialEq)]
pub struct Recorded<T> {
    /// Tick (0: the boxes opening).
    pub tick: u64,
    /// Race time, s.
    pub t: f64,
    /// What the snapshot held.
    pub row: T,
}

impl<T> std::ops::Deref for Recorded<T> {
    type Target = T;

    fn deref(&self) -> &T {
        &self.row
    }
}

/// One runner at one recorded tick (`runners.csv`).
pub type RunnerRecord = Recorded<RunnerRow>;
/// The lure at one recorded tick (`lure.csv`).
pub type LureRecord = Recorded<LureRow>;
/// The field at one recorded tick (`race.csv`).
pub type RaceRecord = Recorded<RaceRow>;

impl RunnerRecord {
    /// How many of the row's real numbers are NaN or infinite.
    pub fn non_finite(&self) -> usize {
        let r = &self.row;
        let scalars = [self.t, r.speed, r.heading, r.yaw_rate, r.distance, r.rail_offset];
        let jerk = r.lateral_jerk.iter().filter(|v| !v.is_finite()).count();
        let vectors = [r.position, r.velocity].into_iter().chain(r.factors.iter().copied());
        scalars.iter().filter(|v| !v.is_finite()).count()
            + jerk
            + vectors
                .map(|v| usize::from(!v.x.is_finite()) + usize::from(!v.y.is_finite()))
                .sum::<usize>()
    }
}

/// The section named in the cell: one of the track's [`SECTION_NAMES`].
fn section(c: &Cells, column: usize) -> Result<&'static str, SimError> {
    let name = c.text(column)?;
    SECTION_NAMES
        .iter()
        .copied()
        .find(|s| *s == name)
        .ok_or_else(|| c.error(column, &format!("`{}` is not a section of the track", excerpt(name))))
}

/// Where a `runners.csv` row's fields are: the fixed columns, the optional
/// ones where the header has them (`lateral_jerk`, `perceived`: a folder
/// written before them has none, and reads with `None` there) and, after
/// them, one
/// `<factor>_x,<factor>_y` pair per factor, named by the header (the factor
/// list is the race's own, user factors included).
pub struct RunnerColumns {
    fixed: [usize; RUNNER_COLUMNS.len()],
    lateral_jerk: Option<usize>,
    perceived: Option<usize>,
    factors: Vec<[usize; 2]>,
    names: Vec<String>,
}

impl RunnerColumns {
    /// The factors' names, in summation order.
    pub fn factor_names(&self) -> &[String] {
        &self.names
    }

    /// Whether the file has the `lateral_jerk` column.
    pub fn has_lateral_jerk(&self) -> bool {
        self.lateral_jerk.is_some()
    }
}

impl Row for RunnerRecord {
    const FILE: &'static str = RUNNERS_FILE;
    type Columns = RunnerColumns;

    fn columns(header: &Header) -> Result<RunnerColumns, SimError> {
        let fixed = header.columns(&RUNNER_COLUMNS)?;
        let lateral_jerk = header.column(LATERAL_JERK_COLUMN).ok();
        let perceived = header.column(PERCEIVED_COLUMN).ok();
        let rest: Vec<(usize, &String)> = header
            .names()
            .iter()
            .enumerate()
            .filter(|(_, n)| !RUNNER_COLUMNS.contains(&n.as_str()) && !RUNNER_OPTIONAL_COLUMNS.contains(&n.as_str()))
            .collect();
        let (mut factors, mut names) = (Vec::new(), Vec::new());
        for pair in rest.chunks(2) {
            let [(ix, x), (iy, y)] = pair else {
                return Err(header.error(&format!("column `{}` has no partner", excerpt(pair[0].1))));
            };
            let name = x.strip_suffix(FACTOR_SUFFIXES[0]);
            if name.is_none() || name != y.strip_suffix(FACTOR_SUFFIXES[1]) {
                return Err(header.error(&format!(
                    "`{},{}` is not a factor's `_x,_y` pair",
                    excerpt(x),
                    excerpt(y)
                )));
            }
            factors.push([*ix, *iy]);
            names.extend(name.map(str::to_string));
        }
        Ok(RunnerColumns {
            fixed,
            lateral_jerk,
            perceived,
            factors,
            names,
        })
    }

    fn parse(c: &Cells, columns: &RunnerColumns) -> Result<Self, SimError> {
        let [
            tick,
            t,
            b,
            x,
            y,
            vx,
            vy,
            speed,
            heading,
            yaw_rate,
            distance,
            rail_offset,
            sec,
            finished,
            fell,
        ] = columns.fixed;
        let factors = columns
            .factors
            .iter()
            .map(|&[fx, fy]| c.vec2(fx, fy))
            .collect::<Result<_, _>>()?;
        Ok(Recorded {
            tick: c.whole(tick)?,
            t: c.number(t)?,
            row: RunnerRow {
                box_number: c.whole(b)?,
                position: c.vec2(x, y)?,
                velocity: c.vec2(vx, vy)?,
                speed: c.number(speed)?,
                heading: c.number(heading)?,
                yaw_rate: c.number(yaw_rate)?,
                distance: c.number(distance)?,
                rail_offset: c.number(rail_offset)?,
                section: section(c, sec)?,
                finished: flag(c, finished)?,
                fallen: flag(c, fell)?,
                lateral_jerk: columns
                    .lateral_jerk
                    .map(|j| optional_number(c, j))
                    .transpose()?
                    .flatten(),
                perceived: columns.perceived.map(|p| c.optional_whole(p)).transpose()?.flatten(),
                factors,
            },
        })
    }
}

/// A number, or `None` for an empty cell.
fn optional_number(c: &Cells, column: usize) -> Result<Option<f64>, SimError> {
    if c.text(column)?.is_empty() {
        Ok(None)
    } else {
        c.number(column).map(Some)
    }
}

/// A 0/1 column.
fn flag(c: &Cells, column: usize) -> Result<bool, SimError> {
    match c.text(column)? {
        "0" => Ok(false),
        "1" => Ok(true),
        other => Err(c.error(column, &format!("`{}` is not 0 or 1", excerpt(other)))),
    }
}

impl Row for LureRecord {
    const FILE: &'static str = LURE_FILE;
    type Columns = [usize; LURE_COLUMNS.len()];

    fn columns(header: &Header) -> Result<Self::Columns, SimError> {
        header.columns(&LURE_COLUMNS)
    }

    fn parse(c: &Cells, columns: &Self::Columns) -> Result<Self, SimError> {
        let [tick, t, x, y, speed, distance, separation] = *columns;
        Ok(Recorded {
            tick: c.whole(tick)?,
            t: c.number(t)?,
            row: LureRow {
                position: c.vec2(x, y)?,
                speed: c.number(speed)?,
                distance: c.number(distance)?,
                separation: c.number(separation)?,
            },
        })
    }
}

impl Row for RaceRecord {
    const FILE: &'static str = RACE_FILE;
    type Columns = [usize; RACE_COLUMNS.len()];

    fn columns(header: &Header) -> Result<Self::Columns, SimError> {
        header.columns(&RACE_COLUMNS)
    }

    fn parse(c: &Cells, columns: &Self::Columns) -> Result<Self, SimError> {
        let [tick, t, leader, centroid, lure, bumps, checks, crowds, falls] = *columns;
        Ok(Recorded {
            tick: c.whole(tick)?,
            t: c.number(t)?,
            row: RaceRow {
                leader_box: c.whole(leader)?,
                centroid_mean_dist: c.number(centroid)?,
                lure_mean_dist: c.number(lure)?,
                bumps: c.whole(bumps)?,
                checks: c.whole(checks)?,
                crowds: c.whole(crowds)?,
                falls: c.whole(falls)?,
            },
        })
    }
}

/// One bump, check, crowd or fall (`events.csv`): the event as the race logged it.
impl Row for CongestionEvent {
    const FILE: &'static str = EVENTS_FILE;
    type Columns = [usize; EVENT_COLUMNS.len()];

    fn columns(header: &Header) -> Result<Self::Columns, SimError> {
        header.columns(&EVENT_COLUMNS)
    }

    fn parse(c: &Cells, columns: &Self::Columns) -> Result<Self, SimError> {
        let [tick, t, kind, box_a, box_b, x, y, distance, sec, severity] = *columns;
        let name = c.text(kind)?;
        let kind = EventKind::EVERY
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| c.error(kind, &format!("`{}` is not an event kind", excerpt(name))))?;
        Ok(Self {
            tick: c.whole(tick)?,
            time: c.number(t)?,
            kind,
            box_a: c.whole(box_a)?,
            box_b: c.optional_whole(box_b)?,
            position: c.vec2(x, y)?,
            distance: c.number(distance)?,
            section: section(c, sec)?,
            severity: c.number(severity)?,
        })
    }
}
