//! The library as a user meets it (issue #25, points 11-13): one
//! `use greyhound_sim::prelude::*;` for a factor and its system, the
//! default scenario in one call, the race files from the library in one
//! call, and a runner's section by name.

mod common;

use common::{RACE_FILES, scratch};
use greyhound_sim::prelude::*;

greyhound_sim::velocity_factor!(
    /// A push toward the infield on the back straight, m/s.
    BackStraightDrift,
    "back_straight_drift"
);

/// Only the prelude's names: the track, the progress, the clock.
fn drift(
    clock: Res<RaceClock>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    mut runners: Query<(&RaceProgress, &mut BackStraightDrift), With<Running>>,
) {
    for (p, mut f) in &mut runners {
        f.0 = if p.section_name(&track) == "back_straight" {
            -p.track_direction.perp() * (-0.5 * clock.dt)
        } else {
            DVec2::ZERO
        };
    }
}

/// Every section name box 1 passes, in order.
#[derive(Resource, Default)]
struct Passed(Vec<&'static str>);

fn note_sections(
    track: Single<&TrackGeometry, With<TrackEntity>>,
    runners: Query<(&BoxNumber, &RaceProgress)>,
    mut passed: ResMut<Passed>,
) {
    for (b, p) in &runners {
        let name = p.section_name(&track);
        if b.0 == 1 && passed.0.last() != Some(&name) {
            passed.0.push(name);
        }
    }
}

#[test]
fn a_factor_from_the_prelude_runs_and_the_race_writes_its_folder() {
    let scenario = Scenario::default_meadows();
    assert_eq!(scenario.race.distance, 525.0);
    let mut race = Race::new(&scenario);
    race.add_factor::<BackStraightDrift, _>(drift).unwrap();
    race.world_mut().init_resource::<Passed>();
    race.add_systems(greyhound_sim::sim::RaceSystems::Sense, note_sections)
        .unwrap();
    let dir = scratch("library");
    let out = dir.join("race");
    // The race's own files, in one call.
    let outcome = race.run_to_folder(&scenario, &out, false).unwrap();
    assert!(outcome.runners.iter().all(|r| r.place.is_some() || r.fell));
    let passed_ref = race.world_mut().resource::<Passed>().0.clone();
    for name in RACE_FILES {
        assert!(out.join(name).is_file(), "{name}");
    }
    let header = std::fs::read_to_string(out.join("runners.csv")).unwrap();
    assert!(header.lines().next().unwrap().contains("back_straight_drift_x"));
    // Box 1 runs the phases in race order: the start counted as the home
    // straight, then the first bend, the back straight, the second bend
    // and the run home.
    assert_eq!(
        &passed_ref[..4],
        ["home_straight", "first_bend", "back_straight", "second_bend"],
        "{passed_ref:?}"
    );
    // A second run into the same folder: refused without force, done with it.
    assert!(Race::new(&scenario).run_to_folder(&scenario, &out, false).is_err());
    Race::new(&scenario).run_to_folder(&scenario, &out, true).unwrap();
    // Issue #39 point 8: the folder `race` writes, report and Inspector
    // included, with the own factor among the Inspector's arrows.
    let mut race = Race::new(&scenario);
    race.add_factor::<BackStraightDrift, _>(drift).unwrap();
    let full = dir.join("full");
    race.run_to_report_folder(&scenario, &full, false).unwrap();
    for plot in greyhound_sim::plots::PLOT_FILES {
        assert!(full.join("plots").join(plot).is_file(), "{plot}");
    }
    let html = std::fs::read_to_string(full.join("report.html")).unwrap();
    assert!(html.contains("id=\"gi-meta\""), "the Inspector is in the report");
    assert!(
        html.contains("back_straight_drift"),
        "the own factor is in the Inspector"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(full.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["complete"], true);
    std::fs::remove_dir_all(dir).unwrap();
}
