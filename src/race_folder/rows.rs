//! The typed rows of the race folder's four CSV files, each found by the
//! column names the writer uses ([`crate::race_files`]). Units are those
//! of the files: m, s, m/s, rad, rad/s.

use super::csv::{Cells, Header, Row};
use crate::error::SimError;
use crate::race_files::{
    EVENT_COLUMNS, EVENTS_FILE, FACTOR_SUFFIXES, LURE_COLUMNS, LURE_FILE, RACE_COLUMNS, RACE_FILE, RUNNER_COLUMNS,
    RUNNERS_FILE,
};
use crate::sim::components::EventKind;
use glam::DVec2;

/// One runner at one recorded tick (`runners.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct RunnerRow {
    /// Tick (0: the boxes opening).
    pub tick: u64,
    /// Race time, s.
    pub t: f64,
    /// Box number, from 1.
    pub box_number: usize,
    /// Position, m.
    pub position: DVec2,
    /// Velocity, m/s.
    pub velocity: DVec2,
    /// Speed, m/s.
    pub speed: f64,
    /// Heading, rad.
    pub heading: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate: f64,
    /// Distance run along the running line from the start line, m.
    pub distance: f64,
    /// Lateral offset from the inside rail, m.
    pub rail_offset: f64,
    /// Track section name.
    pub section: String,
    /// Whether the runner has finished.
    pub finished: bool,
    /// Each factor's contribution, m/s, in the order of
    /// [`RunnerColumns::factor_names`].
    pub factors: Vec<DVec2>,
}

impl RunnerRow {
    /// How many of the row's real numbers are NaN or infinite.
    pub fn non_finite(&self) -> usize {
        let scalars = [
            self.t,
            self.speed,
            self.heading,
            self.yaw_rate,
            self.distance,
            self.rail_offset,
        ];
        let vectors = [self.position, self.velocity]
            .into_iter()
            .chain(self.factors.iter().copied());
        scalars.iter().filter(|v| !v.is_finite()).count()
            + vectors
                .map(|v| usize::from(!v.x.is_finite()) + usize::from(!v.y.is_finite()))
                .sum::<usize>()
    }
}

/// Where a `runners.csv` row's fields are: the fixed columns and, after
/// them, one `<factor>_x,<factor>_y` pair per factor, named by the header
/// (the factor list is the race's own, user factors included).
pub struct RunnerColumns {
    fixed: [usize; RUNNER_COLUMNS.len()],
    factors: Vec<[usize; 2]>,
    names: Vec<String>,
}

impl RunnerColumns {
    /// The factors' names, in summation order.
    pub fn factor_names(&self) -> &[String] {
        &self.names
    }
}

impl Row for RunnerRow {
    const FILE: &'static str = RUNNERS_FILE;
    type Columns = RunnerColumns;

    fn columns(header: &Header) -> Result<RunnerColumns, SimError> {
        let fixed = header.columns(&RUNNER_COLUMNS)?;
        let rest: Vec<(usize, &String)> = header
            .names()
            .iter()
            .enumerate()
            .filter(|(_, n)| !RUNNER_COLUMNS.contains(&n.as_str()))
            .collect();
        let (mut factors, mut names) = (Vec::new(), Vec::new());
        for pair in rest.chunks(2) {
            let [(ix, x), (iy, y)] = pair else {
                return Err(header.error(&format!("column `{}` has no partner", pair[0].1)));
            };
            let name = x.strip_suffix(FACTOR_SUFFIXES[0]);
            if name.is_none() || name != y.strip_suffix(FACTOR_SUFFIXES[1]) {
                return Err(header.error(&format!("`{x},{y}` is not a factor's `_x,_y` pair")));
            }
            factors.push([*ix, *iy]);
            names.extend(name.map(str::to_string));
        }
        Ok(RunnerColumns { fixed, factors, names })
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
            section,
            finished,
        ] = columns.fixed;
        let factors = columns
            .factors
            .iter()
            .map(|&[fx, fy]| c.vec2(fx, fy))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            tick: c.whole(tick)?,
            t: c.number(t)?,
            box_number: c.whole(b)?,
            position: c.vec2(x, y)?,
            velocity: c.vec2(vx, vy)?,
            speed: c.number(speed)?,
            heading: c.number(heading)?,
            yaw_rate: c.number(yaw_rate)?,
            distance: c.number(distance)?,
            rail_offset: c.number(rail_offset)?,
            section: c.text(section)?.to_string(),
            finished: match c.text(finished)? {
                "0" => false,
                "1" => true,
                other => return Err(c.error(finished, &format!("`{other}` is not 0 or 1"))),
            },
            factors,
        })
    }
}

/// The lure at one recorded tick (`lure.csv`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LureRow {
    /// Tick.
    pub tick: u64,
    /// Race time, s.
    pub t: f64,
    /// Position, m.
    pub position: DVec2,
    /// Speed, m/s.
    pub speed: f64,
    /// Distance along the lure path, m.
    pub distance: f64,
    /// Along-track distance from the leader to the lure, m.
    pub separation: f64,
}

impl Row for LureRow {
    const FILE: &'static str = LURE_FILE;
    type Columns = [usize; LURE_COLUMNS.len()];

    fn columns(header: &Header) -> Result<Self::Columns, SimError> {
        header.columns(&LURE_COLUMNS)
    }

    fn parse(c: &Cells, columns: &Self::Columns) -> Result<Self, SimError> {
        let [tick, t, x, y, speed, distance, separation] = *columns;
        Ok(Self {
            tick: c.whole(tick)?,
            t: c.number(t)?,
            position: c.vec2(x, y)?,
            speed: c.number(speed)?,
            distance: c.number(distance)?,
            separation: c.number(separation)?,
        })
    }
}

/// The field at one recorded tick (`race.csv`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RaceRow {
    /// Tick.
    pub tick: u64,
    /// Race time, s.
    pub t: f64,
    /// The leader's box number.
    pub leader_box: usize,
    /// Mean distance of the runners from the pack centroid, m.
    pub centroid_mean_dist: f64,
    /// Mean distance of the runners from the lure, m.
    pub lure_mean_dist: f64,
    /// Bumps so far.
    pub bumps: u64,
    /// Checks so far.
    pub checks: u64,
}

impl Row for RaceRow {
    const FILE: &'static str = RACE_FILE;
    type Columns = [usize; RACE_COLUMNS.len()];

    fn columns(header: &Header) -> Result<Self::Columns, SimError> {
        header.columns(&RACE_COLUMNS)
    }

    fn parse(c: &Cells, columns: &Self::Columns) -> Result<Self, SimError> {
        let [tick, t, leader, centroid, lure, bumps, checks] = *columns;
        Ok(Self {
            tick: c.whole(tick)?,
            t: c.number(t)?,
            leader_box: c.whole(leader)?,
            centroid_mean_dist: c.number(centroid)?,
            lure_mean_dist: c.number(lure)?,
            bumps: c.whole(bumps)?,
            checks: c.whole(checks)?,
        })
    }
}

/// One bump or check (`events.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct EventRow {
    /// Tick.
    pub tick: u64,
    /// Race time, s.
    pub t: f64,
    /// Bump or check.
    pub kind: EventKind,
    /// The runner (a bump: the lower box of the two).
    pub box_a: usize,
    /// The other runner of a bump.
    pub box_b: Option<usize>,
    /// Where, m.
    pub position: DVec2,
    /// Distance run by `box_a`, m.
    pub distance: f64,
    /// Track section name.
    pub section: String,
}

impl Row for EventRow {
    const FILE: &'static str = EVENTS_FILE;
    type Columns = [usize; EVENT_COLUMNS.len()];

    fn columns(header: &Header) -> Result<Self::Columns, SimError> {
        header.columns(&EVENT_COLUMNS)
    }

    fn parse(c: &Cells, columns: &Self::Columns) -> Result<Self, SimError> {
        let [tick, t, kind, box_a, box_b, x, y, distance, section] = *columns;
        let name = c.text(kind)?;
        let kind = [EventKind::Bump, EventKind::Check]
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| c.error(kind, &format!("`{name}` is not an event kind")))?;
        Ok(Self {
            tick: c.whole(tick)?,
            t: c.number(t)?,
            kind,
            box_a: c.whole(box_a)?,
            box_b: c.optional_whole(box_b)?,
            position: c.vec2(x, y)?,
            distance: c.number(distance)?,
            section: c.text(section)?.to_string(),
        })
    }
}
