//! The track model: plan view, sections, camber, 3D surface, rails, surface
//! zones, and the race layout on it.
//!
//! Built once from a [`TrackSpec`] and read-only afterwards: the plan view
//! is the oval or egg of its fields (`layout`, `egg`), or the running line
//! fitted to a surveyed rail (`fit`, sections by `bends`), loaded with the
//! scenario. Conversions
//! between world points `(x, y)` (m) and track coordinates `(s, n)` (m along
//! the running line, m out from the inside rail) go through
//! [`RunningLine`]; see `ARCHITECTURE.md` for how the pieces fit.

mod bends;
mod camber;
mod derived;
mod egg;
mod fit;
mod grid;
mod layout;
mod line;
mod rails;
mod section;
mod segment;
mod start;
mod surface;

pub use camber::CamberProfile;
pub use derived::{Derived, GeometryChange, changes_line, derived_geometry, geometry_changes};
pub use egg::{egg_lap_length, egg_turnings};
pub use fit::{SurveyFit, fit_rail};
pub use grid::UniformGrid;
pub use layout::oval_lap_length;
pub use line::{Across, PROJECTION_MARGIN, Pose, RunningLine, TrackCoord};
pub use rails::{RailKind, RailPoint, Rails};
pub use section::{BACK_STRAIGHT, FIRST_BEND, HOME_STRAIGHT, SECOND_BEND, SECTION_NAMES, Section, SectionKind};
pub use segment::{Segment, SegmentKind};
pub use start::{RaceLayout, StartBox};
pub use surface::{MAX_SURFACE_TRIANGLES, Surface, SurfaceHit, surface_triangles};

use crate::scenario::{SurfaceZoneSpec, TrackSpec};

/// Lap length at the running line of `t`'s plan view, m: the fitted lap of
/// a loaded survey, else the oval's or egg's (`None` when the egg does not
/// close).
pub fn plan_lap_length(t: &TrackSpec) -> Option<f64> {
    if let Some(loaded) = t.survey.as_ref().and_then(|s| s.loaded.as_ref()) {
        return Some(loaded.fit.lap());
    }
    if t.is_asymmetric() {
        egg::egg_lap_length(t)
    } else {
        Some(layout::oval_lap_length(t))
    }
}
use glam::DVec2;

/// Surface hardness and friction multipliers at a point (1 = nominal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceCondition {
    /// Hardness multiplier, dimensionless.
    pub hardness: f64,
    /// Paw-surface friction multiplier, dimensionless.
    pub friction: f64,
}

impl SurfaceCondition {
    /// The nominal surface.
    pub const NOMINAL: Self = Self {
        hardness: 1.0,
        friction: 1.0,
    };
}

/// A built track.
#[derive(Debug, Clone)]
pub struct Track {
    name: String,
    line: RunningLine,
    width: f64,
    sections: Vec<Section>,
    camber: CamberProfile,
    surface: Surface,
    rails: Rails,
    zones: Vec<SurfaceZoneSpec>,
    finish_post: f64,
}

impl Track {
    /// Builds the track described by a validated `spec` (one with a survey
    /// loaded by [`crate::scenario::parse_str`] or `load_file`).
    pub fn new(spec: &TrackSpec) -> Self {
        let survey = spec.survey.as_ref().map(|s| {
            s.loaded
                .as_ref()
                .expect("a scenario's survey is loaded with the scenario")
        });
        let (segments, sections) = match survey {
            Some(loaded) => (loaded.fit.segments.clone(), loaded.fit.sections.clone()),
            None => layout::plan(spec),
        };
        let line = RunningLine::new(segments, spec.running_line_offset, spec.width);
        let camber = match survey.and_then(|l| l.camber.as_ref()) {
            Some(samples) => CamberProfile::from_samples(samples, line.lap()),
            // A surveyed rail's bends have no easement fields: their camber
            // changes over the straights' blends.
            None if survey.is_some() => CamberProfile::oval(spec, &sections, [0.0; 2]),
            None => CamberProfile::oval(spec, &sections, [spec.easement_length, spec.second_bend().1]),
        };
        let surface = Surface::new(&line, spec.width, &camber, spec.surface_max_edge);
        let rails = Rails::new(&line, spec.width, spec.rail_spacing);
        Self {
            name: spec.name.clone(),
            line,
            width: spec.width,
            sections,
            camber,
            surface,
            rails,
            zones: spec.surface_zones.clone(),
            finish_post: spec.finish_post,
        }
    }

    /// Track name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The running line.
    pub fn line(&self) -> &RunningLine {
        &self.line
    }
    /// Lap length at the running line, m.
    pub fn lap(&self) -> f64 {
        self.line.lap()
    }
    /// Width from the inside rail to the fence, m.
    pub fn width(&self) -> f64 {
        self.width
    }
    /// Named sections in chain order.
    pub fn sections(&self) -> &[Section] {
        &self.sections
    }
    /// The triangulated surface.
    pub fn surface(&self) -> &Surface {
        &self.surface
    }
    /// The sampled, indexed rails.
    pub fn rails(&self) -> &Rails {
        &self.rails
    }
    /// Running-line `s` of the finish post, m.
    pub fn finish_post(&self) -> f64 {
        self.finish_post
    }

    /// The section containing running-line `s` (wrapped to one lap).
    pub fn section_at(&self, s: f64) -> &Section {
        &self.sections[self.section_index_at(s)]
    }

    /// Index into [`Track::sections`] of the section containing `s`.
    pub fn section_index_at(&self, s: f64) -> usize {
        let s = self.line.wrap(s);
        self.sections.partition_point(|sec| sec.start <= s).saturating_sub(1)
    }

    /// The camber profile along one lap (`s` in `[0, lap]`, unwrapped).
    pub fn camber(&self) -> &CamberProfile {
        &self.camber
    }

    /// Camber at `s`, as a fraction (0.08 = 8 %).
    pub fn camber_at(&self, s: f64) -> f64 {
        self.camber.at(self.line.wrap(s))
    }

    /// World point of track coordinates `c`, m.
    pub fn to_world(&self, c: TrackCoord) -> DVec2 {
        self.line.to_world(c)
    }

    /// Track coordinates of world point `p`, if it is near the track.
    pub fn to_track(&self, p: DVec2) -> Option<TrackCoord> {
        self.line.to_track(p)
    }

    /// The surface triangle under world point `p`, if on the surface.
    pub fn surface_at(&self, p: DVec2) -> Option<SurfaceHit> {
        let c = self.line.to_track(p)?;
        self.surface.locate(p, c)
    }

    /// Surface condition at running-line `s`: the first zone containing `s`
    /// (zones may wrap past the end of the lap), else nominal.
    pub fn condition_at(&self, s: f64) -> SurfaceCondition {
        let s = self.line.wrap(s);
        let lap = self.lap();
        self.zones
            .iter()
            .find(|z| (s - z.from).rem_euclid(lap) < z.length)
            .map_or(SurfaceCondition::NOMINAL, |z| SurfaceCondition {
                hardness: z.hardness,
                friction: z.friction,
            })
    }
}
