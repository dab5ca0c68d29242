//! The contact model's mechanisms, each on a race set up to show it:
//! running styles hold their lines, contacts exchange momentum, crowds and
//! falls are logged as the issue counts them, and a fallen runner stops,
//! stays out of the places and the race still ends.

use glam::DVec2;
use greyhound_sim::scenario::{RunnerOverride, RunningStyle, Scenario, crowded_start, parse_str};
use greyhound_sim::sim::Race;
use greyhound_sim::sim::components::{Character, EventKind, Runner};

mod common;

fn default() -> Scenario {
    parse_str(common::DEFAULT, "default").unwrap()
}

/// Each runner's mass, kg, in box order.
fn masses(race: &mut Race) -> Vec<f64> {
    let mut m: Vec<(usize, f64)> = race
        .world_mut()
        .query_filtered::<&Character, bevy_ecs::query::With<Runner>>()
        .iter(race.world())
        .map(|c| (c.0.box_number, c.0.mass))
        .collect();
    m.sort_by_key(|x| x.0);
    m.into_iter().map(|x| x.1).collect()
}

/// Box 1's mean rail offset in the first bend, m, when it runs `style`.
fn box_1_in_the_first_bend(style: RunningStyle) -> f64 {
    let mut s = default();
    s.runners.overrides = vec![RunnerOverride {
        box_number: 1,
        style: Some(style),
        ..Default::default()
    }];
    let mut race = Race::new(&s);
    let mut offsets = Vec::new();
    while race.step().unwrap() {
        let r = &race.snapshot().runners[0];
        if r.section == "first_bend" && !r.fallen {
            offsets.push(r.rail_offset);
        }
    }
    assert!(!offsets.is_empty());
    offsets.iter().sum::<f64>() / offsets.len() as f64
}

#[test]
fn a_wide_runner_holds_its_line_into_the_first_bend_where_a_railer_takes_the_rail() {
    // The same race, box 1 a railer then a wide runner: the wide runner's
    // line is 2.4 m outside a railer's (model default), and it holds it.
    let railer = box_1_in_the_first_bend(RunningStyle::Railer);
    let wide = box_1_in_the_first_bend(RunningStyle::Wide);
    assert!(wide > railer + 1.5, "wide {wide:.2} m, railer {railer:.2} m");
    assert!(railer < 1.5, "the railer from box 1 runs the rail: {railer:.2} m");
}

#[test]
fn contacts_exchange_momentum_and_are_logged_as_bumps_with_their_severity() {
    // Without the speed loss, a contact's impulses are equal and opposite:
    // the field's momentum change from contacts is zero every tick.
    let mut s = crowded_start();
    s.model.contact_speed_loss = 0.0;
    let mut race = Race::new(&s);
    let m = masses(&mut race);
    let names: Vec<&str> = race
        .world()
        .resource::<greyhound_sim::sim::FactorRegistry>()
        .names()
        .collect();
    let contact = names.iter().position(|&n| n == "contact").unwrap();
    let (mut ticks_in_contact, mut bumps) = (0, 0);
    while race.step().unwrap() {
        let snap = race.snapshot();
        let p: DVec2 = snap
            .runners
            .iter()
            .map(|r| r.factors[contact] * m[r.box_number - 1])
            .sum();
        let moved = snap.runners.iter().any(|r| r.factors[contact].length() > 1e-9);
        ticks_in_contact += usize::from(moved);
        // Heading turns and rails aside, kg·m/s summed over the field.
        assert!(p.length() < 1e-6 * 30.0, "tick {}: momentum changed by {p}", snap.tick);
        for e in &snap.events {
            if e.kind == EventKind::Bump {
                bumps += 1;
                assert!(e.box_b.is_some_and(|b| b > e.box_a), "{e:?}");
                assert!(e.severity >= 0.0 && e.severity < 20.0, "{e:?}");
            }
        }
    }
    assert!(
        ticks_in_contact > 0 && bumps > 0,
        "{ticks_in_contact} ticks, {bumps} bumps"
    );
}

#[test]
fn a_fallen_runner_stops_has_no_place_and_the_race_still_ends() {
    // Every bump brings a runner down (any severity, any speed).
    let mut s = crowded_start();
    s.model.fall_bump_scale = 0.01;
    s.model.fall_min_speed = 0.0;
    let mut race = Race::new(&s);
    let mut falls = Vec::new();
    let contact = {
        let names = race.world().resource::<greyhound_sim::sim::FactorRegistry>();
        names.names().position(|n| n == "contact").unwrap()
    };
    // Fallen runners another body pushed (a fallen body is an obstacle).
    let mut pushed = std::collections::BTreeSet::new();
    let mut last = None;
    while race.step().unwrap() {
        let snap = race.snapshot();
        falls.extend(snap.events.iter().filter(|e| e.kind == EventKind::Fall).cloned());
        pushed.extend(
            snap.runners
                .iter()
                .filter(|r| r.fallen && r.factors[contact] != DVec2::ZERO)
                .map(|r| r.box_number),
        );
        last = Some(snap.clone());
    }
    let outcome = race.outcome();
    let fell: Vec<_> = outcome.runners.iter().filter(|r| r.fell).collect();
    assert!(!fell.is_empty(), "no runner fell");
    assert_eq!(fell.len(), falls.len(), "one fall event per fallen runner");
    let last = last.unwrap();
    for r in &fell {
        assert_eq!((r.place, r.finish_time_s), (None, None), "box {}", r.box_number);
        // It slides to a stop at grip·g, no factor acting on it any more.
        let row = &last.runners[r.box_number - 1];
        let fall = falls.iter().find(|e| e.box_a == r.box_number).unwrap();
        // Unless another runner ran into it since.
        let run_into = pushed.contains(&r.box_number);
        let slowed = fall.severity - s.model.grip * 9.806_65 * (last.time - fall.time);
        assert!(
            row.fallen && (run_into || row.speed <= slowed.max(0.0) + 1e-6),
            "box {}: {row:?}",
            r.box_number
        );
        let names = race.world().resource::<greyhound_sim::sim::FactorRegistry>().clone();
        for (name, f) in names.factors().iter().map(|f| f.name).zip(&row.factors) {
            assert_eq!(
                *f,
                DVec2::ZERO,
                "box {}: factor {name}, fell at {} s, now {} s",
                r.box_number,
                fall.time,
                last.time
            );
        }
    }
    // The others are placed 1..n, and the race ended before the time
    // limit: every runner finished or fell.
    let mut places: Vec<usize> = outcome.runners.iter().filter_map(|r| r.place).collect();
    places.sort_unstable();
    assert_eq!(places, (1..=outcome.runners.len() - fell.len()).collect::<Vec<_>>());
    assert!(outcome.time_s < s.simulation.time_limit - 1.0, "{}", outcome.time_s);
}

#[test]
fn a_crowd_names_the_squeezed_runner_and_the_nearest_squeezing_it() {
    let mut race = Race::new(&crowded_start());
    let mut crowds = Vec::new();
    while race.step().unwrap() {
        let snap = race.snapshot();
        for e in snap.events.iter().filter(|e| e.kind == EventKind::Crowd) {
            let me = &snap.runners[e.box_a - 1];
            let other = &snap.runners[e.box_b.expect("a runner squeezes it") - 1];
            // Level with it, and beside it within the room it lacked.
            assert!((me.distance - other.distance).abs() < 1.0, "{e:?}");
            assert!((me.rail_offset - other.rail_offset).abs() < 0.6 + 0.3, "{e:?}");
            assert!(e.severity > 0.0 && e.severity <= 0.6, "{e:?}");
            crowds.push(e.clone());
        }
    }
    assert!(!crowds.is_empty(), "a crowded start crowds");
    // One event per episode: no runner is crowded twice in one tick.
    let mut keys: Vec<(u64, usize)> = crowds.iter().map(|e| (e.tick, e.box_a)).collect();
    keys.dedup();
    assert_eq!(keys.len(), crowds.len());
}
