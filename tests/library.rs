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

greyhound_sim::velocity_factor!(
    /// A one-tick sideways kick, as a gait factor.
    GaitKick,
    "gait_kick"
);

greyhound_sim::velocity_factor!(
    /// The same kick, declared a reflex.
    ReflexKick,
    "reflex_kick",
    Reflex
);

/// The tick of the kick.
#[derive(Resource, Clone, Copy)]
struct KickTick(u64);

/// The kick: 0.03 m/s sideways (3 m/s² for one tick) on the kick's tick.
fn kick_of(clock: &RaceClock, at: KickTick, p: &RaceProgress) -> DVec2 {
    if clock.tick == at.0 {
        p.track_direction.perp() * 0.03
    } else {
        DVec2::ZERO
    }
}

fn gait_kick(
    clock: Res<RaceClock>,
    at: Res<KickTick>,
    mut runners: Query<(&RaceProgress, &mut GaitKick), With<Running>>,
) {
    for (p, mut f) in &mut runners {
        f.0 = kick_of(&clock, *at, p);
    }
}

fn reflex_kick(
    clock: Res<RaceClock>,
    at: Res<KickTick>,
    mut runners: Query<(&RaceProgress, &mut ReflexKick), With<Running>>,
) {
    for (p, mut f) in &mut runners {
        f.0 = kick_of(&clock, *at, p);
    }
}

/// Box 1's JSON components after tick `tick` of `race`.
fn box_1_at(race: &mut Race, tick: u64) -> serde_json::Value {
    while race.tick() < tick {
        assert!(race.step().unwrap(), "the race ended before tick {tick}");
    }
    race.inspect(EntitySelector::Box(1)).remove(0).1
}

fn velocity(v: &serde_json::Value) -> DVec2 {
    let k = &v["kinematics"]["velocity"];
    DVec2::new(k[0].as_f64().unwrap(), k[1].as_f64().unwrap())
}

/// Issue #36 point 3: a factor's kind is in its contract. On the back
/// straight (running at speed, well inside the grip), a kick declared
/// `Reflex` reaches the velocity that tick; the same kick as `Gait` is
/// smoothed by the gait's lateral jerk limit (7 m/s³: at most 0.07 m/s² more
/// sideways acceleration a tick, 0.0007 m/s of velocity, 2.3 % of the kick).
#[test]
fn a_reflex_factor_is_not_jerk_limited_and_a_gait_one_is() {
    use greyhound_sim::sim::{FactorKind, VelocityFactor};
    assert_eq!(GaitKick::KIND, FactorKind::Gait);
    assert_eq!(ReflexKick::KIND, FactorKind::Reflex);
    let scenario = Scenario::default_meadows();
    // The tick box 1 is 300 m into the race: the middle of the back straight.
    let mut plain = Race::new(&scenario);
    let mut tick = 0;
    while box_1_at(&mut plain, tick)["progress"]["distance"].as_f64().unwrap() < 300.0 {
        tick += 1;
    }
    let after = box_1_at(&mut plain, tick + 1);
    assert_eq!(after["section"], "back_straight", "{after}");
    let plain = velocity(&after);
    let kicked = |kind: FactorKind| {
        let mut race = Race::new(&scenario);
        race.world_mut().insert_resource(KickTick(tick + 1));
        match kind {
            FactorKind::Gait => race.add_factor::<GaitKick, _>(gait_kick).unwrap(),
            FactorKind::Reflex => race.add_factor::<ReflexKick, _>(reflex_kick).unwrap(),
        };
        (velocity(&box_1_at(&mut race, tick + 1)) - plain).length()
    };
    let (gait, reflex) = (kicked(FactorKind::Gait), kicked(FactorKind::Reflex));
    assert!(reflex > 0.025, "the reflex kick reached {reflex:.4} m/s of 0.03");
    assert!(
        gait < 0.002,
        "the gait kick passed the jerk limit: {gait:.4} m/s of 0.03"
    );
}
