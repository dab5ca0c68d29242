//! The track as files a user can inspect: `track.json` (lap, sections,
//! camber, boxes, finish post), `rails.csv` (`rail,s,x,y`), `camber.csv`
//! (`s,camber_percent`: the camber profile's knots, linear between them) and
//! `surface.obj` (the triangulated racing surface, z up, for any 3D viewer).
//! `rails.csv` and `camber.csv` re-import as a `[track.survey]`.

use crate::error::SimError;
use crate::output::OutputDir;
use crate::track::{RaceLayout, RailKind, Section, Track, TrackCoord};
use serde::Serialize;

#[derive(Serialize)]
struct CamberAt {
    percent: f64,
    degrees: f64,
}

impl CamberAt {
    fn new(fraction: f64) -> Self {
        Self {
            percent: fraction * 100.0,
            degrees: fraction.atan().to_degrees(),
        }
    }
}

#[derive(Serialize)]
struct SectionOut<'a> {
    #[serde(flatten)]
    section: &'a Section,
    /// Inside-rail radius of the circular part, m (bends only).
    inside_rail_radius: Option<f64>,
    camber_start: CamberAt,
    camber_middle: CamberAt,
    camber_end: CamberAt,
}

#[derive(Serialize)]
struct BoxOut {
    number: usize,
    s: f64,
    rail_offset: f64,
    x: f64,
    y: f64,
    heading_rad: f64,
    heading_deg: f64,
}

#[derive(Serialize)]
struct RailOut {
    points: usize,
    spacing: f64,
    length: f64,
}

#[derive(Serialize)]
struct TrackOut<'a> {
    name: &'a str,
    /// All lengths m, angles rad unless named `_deg`.
    units: &'static str,
    lap_length: f64,
    width: f64,
    running_line_offset: f64,
    sections: Vec<SectionOut<'a>>,
    finish_post: PointOut,
    start_line: PointOut,
    race_distance: f64,
    boxes: Vec<BoxOut>,
    inside_rail: RailOut,
    outside_fence: RailOut,
    surface_vertices: usize,
    surface_triangles: usize,
}

#[derive(Serialize)]
struct PointOut {
    s: f64,
    x: f64,
    y: f64,
}

/// What `track.json` holds of `track` and the race `race` on it.
fn track_doc<'t>(track: &'t Track, race: &RaceLayout) -> TrackOut<'t> {
    let line = track.line();
    let point = |s: f64| {
        let p = track.to_world(TrackCoord { s, n: line.offset() });
        PointOut { s, x: p.x, y: p.y }
    };
    let sections = track
        .sections()
        .iter()
        .map(|sec| SectionOut {
            section: sec,
            inside_rail_radius: sec.radius.map(|r| r - line.offset()),
            camber_start: CamberAt::new(track.camber_at(sec.start)),
            camber_middle: CamberAt::new(track.camber_at(sec.start + 0.5 * sec.length)),
            camber_end: CamberAt::new(track.camber().at(sec.end())),
        })
        .collect();
    let rail = |kind: RailKind, n: f64| RailOut {
        points: track.rails().points().iter().filter(|p| p.rail == kind).count(),
        spacing: track.rails().spacing(kind),
        length: line.lap_at(n),
    };
    TrackOut {
        name: track.name(),
        units: "m, rad",
        lap_length: track.lap(),
        width: track.width(),
        running_line_offset: line.offset(),
        sections,
        finish_post: point(race.finish_s),
        start_line: point(race.start_s),
        race_distance: race.distance,
        boxes: race
            .boxes
            .iter()
            .map(|b| BoxOut {
                number: b.number,
                s: b.coord.s,
                rail_offset: b.coord.n,
                x: b.position.x,
                y: b.position.y,
                heading_rad: b.heading,
                heading_deg: b.heading.to_degrees(),
            })
            .collect(),
        inside_rail: rail(RailKind::Inside, 0.0),
        outside_fence: rail(RailKind::Fence, track.width()),
        surface_vertices: track.surface().vertices().len(),
        surface_triangles: track.surface().triangles().len(),
    }
}

/// Writes `track.json`, `rails.csv`, `camber.csv` and `surface.obj` into `out`.
pub fn write_track_files(out: &OutputDir, track: &Track, race: &RaceLayout) -> Result<(), SimError> {
    let doc = track_doc(track, race);
    out.write_with("track.json", |w| {
        serde_json::to_writer_pretty(&mut *w, &doc)?;
        writeln!(w)
    })?;
    out.write_with("rails.csv", |w| {
        writeln!(w, "rail,s,x,y")?;
        for p in track.rails().points() {
            writeln!(w, "{},{},{},{}", p.rail.name(), p.s, p.position.x, p.position.y)?;
        }
        Ok(())
    })?;
    out.write_with("camber.csv", |w| {
        writeln!(w, "s,camber_percent")?;
        let mut last = None;
        for &(s, c) in track.camber().knots() {
            // One row per s: where sections meet, the knot is given twice.
            if s < track.lap() && last != Some(s) {
                writeln!(w, "{s},{}", c * 100.0)?;
            }
            last = Some(s);
        }
        Ok(())
    })?;
    out.write_with("surface.obj", |w| {
        writeln!(
            w,
            "# {} racing surface: x, y in plan (m), z up (m above the inside rail)",
            track.name()
        )?;
        for v in track.surface().vertices() {
            writeln!(w, "v {} {} {}", v.x, v.y, v.z)?;
        }
        for t in track.surface().triangles() {
            writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
        }
        Ok(())
    })
}
