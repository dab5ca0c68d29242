//! `[track.survey]`: a surveyed inside rail (and camber) as the track's plan
//! view, read from CSV files beside the scenario, checked and fitted once
//! when the scenario loads.
//!
//! `rail` (columns `x,y`, m; rows of a `rails.csv` export with a `rail`
//! column other than `inside` are skipped) is a closed loop whose first
//! point is the start of the home straight (`s = 0`) unless
//! `home_straight_start = [x, y]` names another point (the nearest point of
//! the surveyed loop, within [`START_REACH`]), in the racing direction unless
//! `reverse = true`. `camber` (columns `s,camber_percent`: m along the
//! running line from the start of the home straight, %) is linear between
//! samples and across the lap's start. Relative paths resolve against the
//! scenario file's folder, and are kept absolute in the scenario as loaded
//! (so the `scenario.toml` a run writes finds them again).

use super::TrackSpec;
use super::range::{Interval, Problem, in_range, problem};
use super::survey_check::{Point, check_rail};
use super::survey_csv::read_columns;
use crate::error::InputError;
use crate::track::{SurveyFit, fit_rail};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// How far `home_straight_start` may be from the surveyed rail, m.
pub const START_REACH: f64 = 2.0;
/// Allowed camber of a camber file's samples, %.
pub const CAMBER_RANGE: (f64, f64) = (0.0, 30.0);

/// The survey files of a track.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurveySpec {
    /// CSV file of the inside rail's surveyed points, columns `x,y` (m).
    pub rail: String,
    /// CSV file of the camber, columns `s,camber_percent` (m, %); without
    /// it the camber fields of `[track]` apply to the fitted sections.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camber: Option<String>,
    /// The point where the home straight starts, `[x, y]` (m; default the
    /// first point).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub home_straight_start: Option<[f64; 2]>,
    /// Whether the points run against the racing direction (default false).
    #[serde(default)]
    pub reverse: bool,
    /// Standard deviation of the Gaussian that smooths the rail's curvature
    /// along it, m (default 3, in [0.5, 20]).
    #[serde(default = "default_smoothing")]
    pub smoothing: f64,
    /// SHA-256 (hex) of the rail file as read: set by the loader and
    /// written into the scenario as run, so a re-run or a merge of shards
    /// whose rail file was edited, or differs between machines, is refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rail_sha256: Option<String>,
    /// SHA-256 (hex) of the camber file as read (as `rail_sha256`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camber_sha256: Option<String>,
    /// The files as read and fitted (set by the loader).
    #[serde(skip)]
    pub loaded: Option<Arc<LoadedSurvey>>,
}

/// The SHA-256 of the survey file at `path`, checked against the one a
/// scenario as run recorded for it (`field`), and then recorded.
fn record_hash(path: &Path, label: &str, field: &str, recorded: &mut Option<String>) -> Result<(), SurveyError> {
    let hash = crate::output::manifest::Written::of_file(path)
        .map_err(|e| SurveyError::File(InputError::file(label, format!("cannot read the file: {e}"))))?
        .sha256;
    if let Some(want) = recorded.as_ref()
        && *want != hash
    {
        return Err(SurveyError::Field(problem(
            field,
            format!(
                "{label} has SHA-256 {hash}, not the {want} this scenario was run with: \
                 the survey file was edited since, or differs between machines"
            ),
            "the SHA-256 of the file the scenario was run with (remove the field to accept the file as it is now)",
        )));
    }
    *recorded = Some(hash);
    Ok(())
}

fn default_smoothing() -> f64 {
    3.0
}

impl PartialEq for SurveySpec {
    fn eq(&self, o: &Self) -> bool {
        self.rail == o.rail
            && self.camber == o.camber
            && self.home_straight_start == o.home_straight_start
            && self.reverse == o.reverse
            && self.smoothing == o.smoothing
            && self.rail_sha256 == o.rail_sha256
            && self.camber_sha256 == o.camber_sha256
            && self.loaded.as_ref().map(|l| (&l.rail, &l.camber)) == o.loaded.as_ref().map(|l| (&l.rail, &l.camber))
    }
}

/// A survey as read, checked and fitted.
#[derive(Debug)]
pub struct LoadedSurvey {
    /// The rail points as fitted, m: in the racing direction from the start
    /// of the home straight.
    pub rail: Vec<DVec2>,
    /// The camber samples `(s, camber)` (m, fraction), if a camber file is given.
    pub camber: Option<Vec<(f64, f64)>>,
    /// The fitted running line and its sections.
    pub fit: SurveyFit,
}

/// What stops a survey from loading: a scenario field, or a survey file.
pub(super) enum SurveyError {
    /// A field of the scenario file.
    Field(Problem),
    /// A survey file.
    File(InputError),
}

/// Reads, checks and fits the survey of `track`, relative paths against
/// `base` (the scenario's folder), and stores it in `track.survey.loaded`.
pub(super) fn load(track: &mut TrackSpec, base: &Path) -> Result<(), SurveyError> {
    let Some(spec) = track.survey.as_mut() else {
        return Ok(());
    };
    in_range(
        "track.survey.smoothing",
        spec.smoothing,
        Interval::closed(0.5, 20.0, "m"),
    )
    .map_err(SurveyError::Field)?;
    let resolve = |p: &str| {
        let p = base.join(p);
        std::path::absolute(&p).unwrap_or(p)
    };
    let rail_path: PathBuf = resolve(&spec.rail);
    let label = rail_path.display().to_string();
    spec.rail = label.clone();
    let rows = read_columns(&rail_path, &label, &[("x", "m"), ("y", "m")], Some(("rail", "inside")))
        .map_err(SurveyError::File)?;
    record_hash(&rail_path, &label, "track.survey.rail_sha256", &mut spec.rail_sha256)?;
    let mut points: Vec<Point> = rows
        .iter()
        .map(|r| (r.line, DVec2::new(r.values[0], r.values[1])))
        .collect();
    if spec.reverse {
        points.reverse();
    }
    check_rail(&mut points, &label).map_err(SurveyError::File)?;
    if let Some([x, y]) = spec.home_straight_start {
        start_at(&mut points, DVec2::new(x, y)).map_err(SurveyError::Field)?;
    }
    let rail: Vec<DVec2> = points.iter().map(|p| p.1).collect();
    let fit = fit_rail(&rail, track.running_line_offset, spec.smoothing)
        .map_err(|e| SurveyError::File(InputError::file(&label, format!("cannot fit a track to the rail: {e}"))))?;
    let camber = match &spec.camber {
        Some(file) => {
            let path = resolve(file);
            let label = path.display().to_string();
            spec.camber = Some(label.clone());
            let samples = read_camber(&path, &label, fit.lap()).map_err(SurveyError::File)?;
            record_hash(&path, &label, "track.survey.camber_sha256", &mut spec.camber_sha256)?;
            Some(samples)
        }
        None => None,
    };
    spec.loaded = Some(Arc::new(LoadedSurvey { rail, camber, fit }));
    Ok(())
}

/// Rotates the loop `points` to start at the point of it nearest `p` (m):
/// a surveyed point within 1 mm, else the foot point on a chord.
fn start_at(points: &mut Vec<Point>, p: DVec2) -> Result<(), Problem> {
    let n = points.len();
    let (mut best, mut at, mut foot) = (f64::MAX, 0, p);
    for i in 0..n {
        let (a, b) = (points[i].1, points[(i + 1) % n].1);
        let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
        let q = a + t * (b - a);
        if q.distance(p) < best {
            (best, at, foot) = (q.distance(p), i, q);
        }
    }
    if best > START_REACH {
        return Err(problem(
            "track.survey.home_straight_start",
            format!("[{}, {}] is {best:.2} m from the surveyed rail", p.x, p.y),
            format!("a point within {START_REACH} m of the rail"),
        ));
    }
    points.rotate_left(at);
    if foot.distance(points[0].1) >= 1e-3 {
        let next = points[1 % n].1;
        if foot.distance(next) < 1e-3 {
            points.rotate_left(1);
        } else {
            points.insert(1, (points[0].0, foot));
            points.rotate_left(1);
        }
    }
    Ok(())
}

/// The camber file's samples `(s, camber)` (m, fraction): `s` increasing in
/// `[0, lap)`, camber within [`CAMBER_RANGE`].
fn read_camber(path: &Path, label: &str, lap: f64) -> Result<Vec<(f64, f64)>, InputError> {
    let rows = read_columns(path, label, &[("s", "m"), ("camber_percent", "%")], None)?;
    if rows.is_empty() {
        let mut e = InputError::file(label, "the camber file has no rows");
        e.allowed = Some("at least one row s,camber_percent".to_string());
        return Err(e);
    }
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let (s, c) = (r.values[0], r.values[1]);
        let field = |name: &str, message: String, allowed: String| {
            InputError::field(label, name, format!("row {}: {message}", r.line), allowed).at(r.line, 1)
        };
        if !(0.0..lap).contains(&s) {
            return Err(field(
                "s",
                format!("s = {s} m is outside the lap of the fitted running line"),
                format!("[0, {lap:.3}) m"),
            ));
        }
        if i > 0 && s <= rows[i - 1].values[0] {
            return Err(field(
                "s",
                format!(
                    "s = {s} m is not above the previous row's {} m (row {})",
                    rows[i - 1].values[0],
                    rows[i - 1].line
                ),
                "s increasing from row to row".to_string(),
            ));
        }
        if !(CAMBER_RANGE.0..=CAMBER_RANGE.1).contains(&c) {
            return Err(field(
                "camber_percent",
                format!("{c} % is out of range"),
                format!("[{}, {}] %", CAMBER_RANGE.0, CAMBER_RANGE.1),
            ));
        }
        out.push((s, c / 100.0));
    }
    Ok(out)
}

/// The `[track]` fields a survey makes unused and the file gives (dotted
/// paths): the plan view's, and with a camber file the camber's. Left out,
/// they are [`super::UNSET`] and not listed.
pub fn unused_track_fields(t: &TrackSpec) -> Vec<&'static str> {
    let Some(survey) = &t.survey else {
        return Vec::new();
    };
    let given = |v: f64| !v.is_nan();
    let second = t.second_bend.as_ref();
    let mut out = Vec::new();
    for (name, value) in [
        ("track.straight_length", t.straight_length),
        ("track.bend_radius", t.bend_radius),
        ("track.easement_length", t.easement_length),
    ] {
        if given(value) {
            out.push(name);
        }
    }
    if second.is_some_and(|b| b.radius.is_some()) {
        out.push("track.second_bend.radius");
    }
    if second.is_some_and(|b| b.easement_length.is_some()) {
        out.push("track.second_bend.easement_length");
    }
    if survey.camber.is_some() {
        for (name, value) in [
            ("track.camber_bend", t.camber_bend),
            ("track.camber_straight", t.camber_straight),
            ("track.camber_transition_length", t.camber_transition_length),
        ] {
            if given(value) {
                out.push(name);
            }
        }
        if second.is_some_and(|b| b.camber.is_some()) {
            out.push("track.second_bend.camber");
        }
    }
    out
}
