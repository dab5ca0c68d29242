//! Reading a race folder back: the one reader of the files `race` writes
//! ([`crate::race_files`]), shared by the figures, the plots, the report
//! and the replay.
//!
//! [`RaceFolder::read`] loads the whole folder, the runners' rows grouped
//! per box in box order (the figures and plots want whole series);
//! [`Rows`] streams one file row by row (the replay, whose memory should
//! not grow with the race). Columns are found by the writer's names, the
//! factor columns of `runners.csv` by its header, and every malformed row
//! is an [`InputError`] (exit 2) naming the
//! file, the line and the column.

mod check;
mod csv;
mod rows;

pub use check::{ReplayBounds, check_replay, check_replay_with};
pub use csv::{Cells, Header, Located, Row, Rows};
pub use rows::{LureRecord, RaceRecord, Recorded, RunnerColumns, RunnerRecord};

use crate::error::{InputError, SimError};
use crate::race_files::{RUNNERS_FILE, SCENARIO_FILE, SUMMARY_FILE};
pub use crate::race_summary::RaceSummary;
use crate::scenario::{Scenario, load_file};
use crate::sim::components::CongestionEvent;
use std::path::{Path, PathBuf};

/// One runner's rows, in tick order.
#[derive(Debug, Clone, PartialEq)]
pub struct RunnerRows {
    /// Box number, from 1.
    pub box_number: usize,
    /// Its rows of `runners.csv`.
    pub rows: Vec<RunnerRecord>,
}

impl RunnerRows {
    /// One value per row (a series to plot or reduce).
    pub fn series<T>(&self, value: impl Fn(&RunnerRecord) -> T) -> Vec<T> {
        self.rows.iter().map(value).collect()
    }
}

/// A whole race folder, read.
#[derive(Debug, Clone)]
pub struct RaceFolder {
    /// The folder.
    pub dir: PathBuf,
    /// Its resolved scenario (`scenario.toml`).
    pub scenario: Scenario,
    /// `summary.json`.
    pub summary: RaceSummary,
    /// The factors of `runners.csv`, in summation order.
    pub factor_names: Vec<String>,
    /// Every runner's rows, one entry per box of the scenario, in box order.
    pub runners: Vec<RunnerRows>,
    /// `lure.csv`.
    pub lure: Vec<LureRecord>,
    /// `race.csv`.
    pub race: Vec<RaceRecord>,
    /// `events.csv`.
    pub events: Vec<CongestionEvent>,
}

impl RaceFolder {
    /// Reads the race folder `dir`, checked first as a replay checks it
    /// ([`check_replay`]: every file complete, consistent and in range),
    /// so no reader meets a damaged or mixed-up folder.
    pub fn read(dir: &Path) -> Result<Self, SimError> {
        let scenario = read_scenario(dir)?;
        let summary = read_summary(dir)?;
        check_replay_with(dir, &scenario, &summary)?;
        let count = scenario.runners.count;
        let mut runners: Vec<RunnerRows> = (1..=count)
            .map(|box_number| RunnerRows {
                box_number,
                rows: Vec::new(),
            })
            .collect();
        let mut stream = Rows::<RunnerRecord>::open(dir)?;
        let factor_names = stream.columns().factor_names().to_vec();
        while let Some(row) = stream.next_of(count)? {
            runners[row.box_number - 1].rows.push(row);
        }
        if let Some(empty) = runners.iter().find(|r| r.rows.is_empty()) {
            return Err(InputError::file(
                dir.join(RUNNERS_FILE).display().to_string(),
                format!("no rows for box {}", empty.box_number),
            )
            .into());
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            scenario,
            summary,
            factor_names,
            runners,
            lure: Rows::open(dir)?.collect::<Result<_, _>>()?,
            race: Rows::open(dir)?.collect::<Result<_, _>>()?,
            events: Rows::open(dir)?.collect::<Result<_, _>>()?,
        })
    }

    /// The winner's box from `summary.json` (place 1), if any finished.
    pub fn winner_box(&self) -> Option<usize> {
        self.summary.winner()
    }

    /// The winning time from `summary.json`, s (NaN when none finished).
    pub fn winner_time(&self) -> f64 {
        self.summary.winner_time_s.unwrap_or(f64::NAN)
    }
}

impl Rows<RunnerRecord> {
    /// The next row, its box checked to be one of the race's `count`.
    pub fn next_of(&mut self, count: usize) -> Result<Option<RunnerRecord>, SimError> {
        let Some(row) = self.next().transpose()? else {
            return Ok(None);
        };
        if !(1..=count).contains(&row.box_number) {
            return Err(self.error(&format!(
                "column `box`: box {} is not in the race (1..={count})",
                row.box_number
            )));
        }
        Ok(Some(row))
    }
}

/// The folder's resolved scenario, `scenario.toml`.
pub fn read_scenario(dir: &Path) -> Result<Scenario, SimError> {
    Ok(load_file(&dir.join(SCENARIO_FILE))?)
}

/// The folder's `summary.json`, typed; an error names the file, the
/// field by its path (`runners[2].place`) and, for a wrong value, its line
/// and column.
pub fn read_summary(dir: &Path) -> Result<RaceSummary, SimError> {
    let path = dir.join(SUMMARY_FILE);
    let label = path.display().to_string();
    let text = crate::input_file::read_text(&path, &label, &format!("the race folder's {SUMMARY_FILE}"))?;
    Ok(crate::json_file::parse(&label, &text, "a race of this version", &[])?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::race_files::{LURE_FILE, RUNNER_COLUMNS};

    /// A scratch folder holding `files` (name, text).
    fn folder(name: &str, files: &[(&str, &str)]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("greyhound-sim-race-folder-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for (file, text) in files {
            std::fs::write(dir.join(file), text).unwrap();
        }
        dir
    }

    fn message(e: SimError) -> String {
        assert!(matches!(e, SimError::Input(_)), "an input error: {e}");
        e.to_string()
    }

    #[test]
    fn errors_name_the_file_line_and_column() {
        let good = "tick,t,x,y,speed,distance,separation\n0,0.0000,1,2,3,4,5\n";
        let dir = folder("errors", &[(LURE_FILE, good)]);
        let rows: Vec<LureRecord> = Rows::open(&dir).unwrap().collect::<Result<_, _>>().unwrap();
        assert_eq!(rows[0].position, glam::DVec2::new(1.0, 2.0));
        assert_eq!(rows[0].separation, 5.0);
        std::fs::write(dir.join(LURE_FILE), format!("{good}1,0.0100,1,2,fast,4,5\n")).unwrap();
        let e = message(Rows::<LureRecord>::open(&dir).unwrap().nth(1).unwrap().unwrap_err());
        assert!(
            e.contains("lure.csv:3:") && e.contains("column `speed`") && e.contains("`fast`"),
            "{e}"
        );
        std::fs::write(dir.join(LURE_FILE), "tick,t,x,y,speed,distance\n").unwrap();
        let e = message(Rows::<LureRecord>::open(&dir).err().unwrap());
        assert!(e.contains("lure.csv:1:") && e.contains("no `separation` column"), "{e}");
        let e = message(Rows::<CongestionEvent>::open(&dir).err().unwrap());
        assert!(e.contains("events.csv") && e.contains("cannot read"), "{e}");
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn factor_columns_come_from_the_header() {
        let header = format!("{},stride_x,stride_y,startle_x,startle_y", RUNNER_COLUMNS.join(","));
        let row = "5,0.0500,2,1,2,3,4,5,0.1,0.2,6,1.5,home_straight,0,0,0.5,0.25,-1,inf";
        let dir = folder("factors", &[(RUNNERS_FILE, &format!("{header}\n{row}\n"))]);
        let mut rows = Rows::<RunnerRecord>::open(&dir).unwrap();
        assert_eq!(rows.columns().factor_names(), ["stride", "startle"]);
        let r = rows.next_of(8).unwrap().unwrap();
        assert_eq!(
            (r.tick, r.box_number, r.section, r.finished),
            (5, 2, "home_straight", false)
        );
        assert_eq!(
            r.factors,
            [glam::DVec2::new(0.5, 0.25), glam::DVec2::new(-1.0, f64::INFINITY)]
        );
        assert_eq!(r.non_finite(), 1);
        // A box outside the race, and a factor column without its pair.
        let e = message(Rows::<RunnerRecord>::open(&dir).unwrap().next_of(1).unwrap_err());
        assert!(
            e.contains("runners.csv:2:") && e.contains("box 2 is not in the race"),
            "{e}"
        );
        std::fs::write(dir.join(RUNNERS_FILE), format!("{header},odd\n")).unwrap();
        let e = message(Rows::<RunnerRecord>::open(&dir).err().unwrap());
        assert!(e.contains("runners.csv:1:") && e.contains("`odd`"), "{e}");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
