//! The checks on `[track]`: its plan view (or survey), camber, surface and
//! the sizes that bound what building the track allocates. Each names the
//! dotted field path and the allowed range, as [`super::validate`] does.

use super::TrackSpec;
use super::field_tables::in_section_range;
use super::range::{Check, Interval, fmt_num, in_range, problem};
use crate::track::{MAX_SURFACE_TRIANGLES, SectionKind, surface_triangles};
use std::f64::consts::PI;

/// The checks a survey's fit needs before it runs: the track width, the
/// running-line offset, and a finite `home_straight_start`.
pub(super) fn validate_survey_inputs(t: &TrackSpec) -> Check {
    in_section_range("track.width", "track.width", t.width)?;
    in_range(
        "track.running_line_offset",
        t.running_line_offset,
        Interval::open(0.0, t.width, "m (inside the track width)"),
    )?;
    if let Some(p) = t.survey.as_ref().and_then(|s| s.home_straight_start) {
        for v in p {
            in_range(
                "track.survey.home_straight_start",
                v,
                Interval::closed(-1e6, 1e6, "m (a point near the rail)"),
            )?;
        }
    }
    Ok(())
}

pub(super) fn validate_track(t: &TrackSpec) -> Check {
    if t.name.trim().is_empty() {
        return Err(problem("track.name", "must not be empty", "any non-empty text"));
    }
    // With a survey the plan-view fields are not used, nor with a camber
    // file the camber fields.
    let survey = t.survey.as_ref().and_then(|s| s.loaded.as_ref());
    if survey.is_none() {
        in_section_range("track.straight_length", "track.straight_length", t.straight_length)?;
    }
    validate_survey_inputs(t)?;
    if survey.is_none() {
        in_range(
            "track.bend_radius",
            t.bend_radius,
            Interval::open_closed(
                t.running_line_offset,
                1000.0,
                "m (the inside rail radius must stay positive)",
            ),
        )?;
        in_range(
            "track.easement_length",
            t.easement_length,
            Interval::closed_open(0.0, PI * t.bend_radius, "m (below pi x bend_radius)"),
        )?;
        validate_second_bend(t)?;
    }
    let (home, shortest) = match survey {
        Some(l) => {
            let straights = l.fit.sections.iter().filter(|s| s.kind == SectionKind::Straight);
            (
                l.fit.sections[0].length,
                straights.map(|s| s.length).fold(f64::MAX, f64::min),
            )
        }
        None => (t.straight_length, t.straight_length),
    };
    if survey.is_none_or(|l| l.camber.is_none()) {
        in_section_range("track.camber_bend", "track.camber_bend", t.camber_bend)?;
        in_section_range("track.camber_straight", "track.camber_straight", t.camber_straight)?;
        in_range(
            "track.camber_transition_length",
            t.camber_transition_length,
            Interval::closed(0.0, shortest / 2.0, "m (at most half a straight)"),
        )?;
    }
    in_range(
        "track.finish_post",
        t.finish_post,
        Interval::closed_open(0.0, home, "m (on the home straight)"),
    )?;
    in_section_range("track.rail_spacing", "track.rail_spacing", t.rail_spacing)?;
    in_section_range("track.surface_max_edge", "track.surface_max_edge", t.surface_max_edge)?;
    let lap = crate::track::plan_lap_length(t).unwrap_or(f64::NAN);
    validate_surface_size(t, lap)?;
    for (i, z) in t.surface_zones.iter().enumerate() {
        let f = |name: &str| format!("track.surface_zones[{i}].{name}");
        in_range(&f("from"), z.from, Interval::closed_open(0.0, lap, "m (one lap)"))?;
        in_range(&f("length"), z.length, Interval::open_closed(0.0, lap, "m (one lap)"))?;
        in_section_range("track.surface_zones[].hardness", &f("hardness"), z.hardness)?;
        in_section_range("track.surface_zones[].friction", &f("friction"), z.friction)?;
    }
    Ok(())
}

/// The surface's triangle count within [`MAX_SURFACE_TRIANGLES`], before
/// anything is built: it grows with the lap and the width over the square
/// of `surface_max_edge`, and a 10 km lap 50 m wide at 0.2 m edges would
/// need 56 million (~6 GB).
fn validate_surface_size(t: &TrackSpec, lap: f64) -> Check {
    let kappa_max = match t.survey.as_ref().and_then(|s| s.loaded.as_ref()) {
        Some(l) => l
            .fit
            .segments
            .iter()
            .map(|s| s.kappa0.abs().max(s.kappa1.abs()))
            .fold(0.0, f64::max),
        None => 1.0 / t.bend_radius.min(t.second_bend().0),
    };
    let triangles = surface_triangles(lap, t.width, t.running_line_offset, t.surface_max_edge, kappa_max);
    // A lap that is no number (an egg that does not close) is refused by
    // its own check.
    if triangles > MAX_SURFACE_TRIANGLES {
        return Err(problem(
            "track.surface_max_edge",
            format!(
                "{} m edges on a {lap:.0} m lap {} m wide need {triangles:.0} surface triangles",
                fmt_num(t.surface_max_edge),
                fmt_num(t.width)
            ),
            format!("at most {MAX_SURFACE_TRIANGLES:.0} triangles: longer edges, a narrower track or a shorter lap"),
        ));
    }
    Ok(())
}

/// `[track.second_bend]`: its fields' ranges, and that the egg closes.
fn validate_second_bend(t: &TrackSpec) -> Check {
    let Some(b) = &t.second_bend else {
        return Ok(());
    };
    let (r2, _, _) = t.second_bend();
    if let Some(r) = b.radius {
        in_range(
            "track.second_bend.radius",
            r,
            Interval::open_closed(
                t.running_line_offset,
                1000.0,
                "m (the inside rail radius must stay positive)",
            ),
        )?;
    }
    if let Some(le) = b.easement_length {
        in_range(
            "track.second_bend.easement_length",
            le,
            Interval::closed_open(0.0, PI * r2, "m (below pi x the second bend's radius)"),
        )?;
    }
    if let Some(c) = b.camber {
        in_section_range("track.second_bend.camber", "track.second_bend.camber", c)?;
    }
    if t.is_asymmetric() && crate::track::egg_turnings(t).is_none() {
        return Err(problem(
            "track.second_bend",
            "the two bends cannot be joined by equal tangent straights: an easement is longer \
             than its bend's turning allows",
            "easements with 2 x easement_length / radius below each bend's turning angle",
        ));
    }
    Ok(())
}
