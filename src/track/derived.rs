//! The race geometry a scenario's fields set *together*: a design change
//! named in one field moves others with it (`track.easement_length = 30`
//! alone lengthens the lap and, with the finish post held, brings the boxes
//! 10 m closer to the first bend). `compare` and `sweep` list these for
//! each side, so a user reads what else moved beside the answer (issue
//! #39, point 4).

use super::{RaceLayout, Track};
use crate::scenario::Scenario;
use serde::Serialize;

/// One derived quantity of a scenario's race geometry.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Derived {
    /// What it is, with its unit.
    pub quantity: &'static str,
    /// A short name with its unit, for a figure's title line.
    #[serde(skip)]
    pub short: (&'static str, &'static str),
    /// Its value, in that unit.
    pub value: f64,
}

/// Two values closer than this (in their unit: m, deg) are the same: below
/// anything a design changes, above the rounding of a rebuilt track.
const SAME: f64 = 1e-3;

/// The derived race geometry of `scenario`: the lap at the running line
/// (m), the run from the start line to the first bend (m), where the start
/// line lies on the lap (running-line `s`, m from the lap's origin at the
/// start of the home straight), box 1's and the last box's centre from the
/// inside rail (m) and the boxes' heading against the track (deg).
pub fn derived_geometry(scenario: &Scenario) -> Vec<Derived> {
    let track = Track::new(&scenario.track);
    let race = RaceLayout::new(&track, scenario.race.distance, &scenario.boxes, &scenario.lure);
    let first = race.boxes.first().map_or(f64::NAN, |b| b.coord.n);
    let last = race.boxes.last().map_or(f64::NAN, |b| b.coord.n);
    vec![
        Derived {
            quantity: "lap at the running line (m)",
            short: ("lap", "m"),
            value: track.lap(),
        },
        Derived {
            quantity: "run from the boxes to the first bend (m)",
            short: ("boxes to the first bend", "m"),
            value: race.start_run,
        },
        Derived {
            quantity: "start line on the lap (m from the home straight's start)",
            short: ("start line", "m"),
            value: race.start_s,
        },
        Derived {
            quantity: "finish post on the lap (m from the home straight's start)",
            short: ("finish post", "m"),
            value: race.finish_s,
        },
        Derived {
            quantity: "box 1 centre from the inside rail (m)",
            short: ("box 1 from the rail", "m"),
            value: first,
        },
        Derived {
            quantity: "last box's centre from the inside rail (m)",
            short: ("last box from the rail", "m"),
            value: last,
        },
        Derived {
            quantity: "boxes' angle toward the rail (deg)",
            short: ("box angle", "deg"),
            value: scenario.boxes.angle,
        },
    ]
}

/// One quantity of two sides' derived geometry.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GeometryChange {
    /// What it is, with its unit.
    pub quantity: &'static str,
    /// A short name with its unit, for a figure's title line.
    #[serde(skip)]
    pub short: (&'static str, &'static str),
    /// Side A's value.
    pub a: f64,
    /// Side B's value.
    pub b: f64,
    /// B − A.
    pub difference: f64,
    /// Whether it moved (by more than a millimetre or a thousandth of a
    /// degree).
    pub changed: bool,
}

/// The derived geometry of `a` and `b` side by side, in
/// [`derived_geometry`]'s order.
pub fn geometry_changes(a: &Scenario, b: &Scenario) -> Vec<GeometryChange> {
    derived_geometry(a)
        .into_iter()
        .zip(derived_geometry(b))
        .map(|(x, y)| GeometryChange {
            quantity: x.quantity,
            short: x.short,
            a: x.value,
            b: y.value,
            difference: y.value - x.value,
            changed: (y.value - x.value).abs() > SAME,
        })
        .collect()
}

/// The changed quantities of `changes` in one line, by their short names
/// (`"lap +20.00 m, boxes to the first bend -20.00 m"`), or `"none"`.
pub fn changes_line(changes: &[GeometryChange]) -> String {
    let moved: Vec<String> = changes
        .iter()
        .filter(|c| c.changed)
        .map(|c| format!("{} {:+.2} {}", c.short.0, c.difference, c.short.1))
        .collect();
    if moved.is_empty() {
        "none".into()
    } else {
        moved.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(set: &[(&str, &str)]) -> Scenario {
        use crate::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, Override, parse_with_overrides};
        let overrides: Vec<Override> = set
            .iter()
            .map(|(k, v)| Override::parse("--set", &format!("{k}={v}")).unwrap())
            .collect();
        parse_with_overrides(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME, &overrides).unwrap()
    }

    #[test]
    fn a_longer_easement_moves_the_lap_and_the_run_to_the_first_bend() {
        let a = scenario(&[]);
        let b = scenario(&[("track.easement_length", "30")]);
        let changes = geometry_changes(&a, &b);
        let by = |q: &str| changes.iter().find(|c| c.quantity.starts_with(q)).unwrap().clone();
        // Four clothoids 10 m longer: the lap grows, and with the finish
        // post 20 m into the home straight the start line moves with it.
        let lap = by("lap");
        assert!(lap.changed && lap.difference > 10.0 && lap.difference < 25.0, "{lap:?}");
        let run = by("run from the boxes");
        assert!(run.changed, "{run:?}");
        assert!((a.race.distance - b.race.distance).abs() < 1e-12);
        // The boxes' offsets from the rail are held.
        assert!(!by("box 1").changed && !by("last box").changed && !by("boxes' angle").changed);
        assert!(changes_line(&changes).starts_with("lap +20.00 m, boxes to the first bend -20.00 m"));
        // A side against itself: nothing moved.
        assert_eq!(changes_line(&geometry_changes(&a, &a)), "none");
    }

    #[test]
    fn moving_the_boxes_out_moves_only_the_boxes() {
        let a = scenario(&[]);
        let b = scenario(&[("boxes.rail_clearance", "1.0")]);
        let moved: Vec<&str> = geometry_changes(&a, &b)
            .into_iter()
            .filter(|c| c.changed)
            .map(|c| c.quantity)
            .collect();
        assert_eq!(
            moved,
            [
                "box 1 centre from the inside rail (m)",
                "last box's centre from the inside rail (m)"
            ]
        );
    }
}
