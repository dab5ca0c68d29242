//! The race as a program: determinism, outputs, congestion events, the
//! runtime guard, and extension by a user factor.

use glam::DVec2;
use greyhound_sim::output::OutputDir;
use greyhound_sim::race_files::{run_with_files, write_scenario};
use greyhound_sim::scenario::Scenario;
use greyhound_sim::sim::Race;
use greyhound_sim::sim::components::Runner;
use std::path::Path;

mod common;
use common::scratch;

/// Runs `race` on `scenario` into `dir` the way the CLI does.
fn run_into(race: Race, scenario: &Scenario, dir: &Path) -> Result<(), greyhound_sim::error::SimError> {
    let out = OutputDir::prepare(dir, true).unwrap();
    write_scenario(&out, scenario).unwrap();
    run_with_files(race, scenario, &out, scenario.outputs.record_every).map(|_| ())
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap()
}

#[test]
fn same_seed_gives_byte_identical_files_and_another_seed_does_not() {
    let s = Scenario::default_meadows();
    let (a, b, c) = (scratch("det-a"), scratch("det-b"), scratch("det-c"));
    run_into(Race::new(&s), &s, &a).unwrap();
    run_into(Race::new(&s), &s, &b).unwrap();
    let mut other = s.clone();
    other.simulation.seed += 1;
    run_into(Race::new(&other), &other, &c).unwrap();
    for name in common::RACE_FILES {
        assert_eq!(
            read(&a, name),
            read(&b, name),
            "{name} differs between two runs of one seed"
        );
    }
    assert_ne!(read(&a, "runners.csv"), read(&c, "runners.csv"));
    for d in [a, b, c] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn output_columns_ticks_and_summary() {
    let s = Scenario::default_meadows();
    let dir = scratch("columns");
    run_into(Race::new(&s), &s, &dir).unwrap();
    let runners = read(&dir, "runners.csv");
    let header = runners.lines().next().unwrap();
    assert_eq!(
        header,
        "tick,t,box,x,y,vx,vy,speed,heading,yaw_rate,distance,rail_offset,section,finished,fell,lateral_jerk,perceived,\
         stride_x,stride_y,lure_sight_x,lure_sight_y,steering_x,steering_y,avoidance_x,avoidance_y,\
         camber_x,camber_y,rail_avoidance_x,rail_avoidance_y,surface_x,surface_y,\
         rail_offset_habit_x,rail_offset_habit_y,limits_x,limits_y,contact_x,contact_y,rails_x,rails_y"
    );
    assert_eq!(
        read(&dir, "lure.csv").lines().next().unwrap(),
        "tick,t,x,y,speed,distance,separation"
    );
    assert_eq!(
        read(&dir, "race.csv").lines().next().unwrap(),
        "tick,t,leader_box,centroid_mean_dist,lure_mean_dist,bumps,checks,crowds,falls"
    );
    assert_eq!(
        read(&dir, "events.csv").lines().next().unwrap(),
        "tick,t,kind,box_a,box_b,x,y,distance,section,severity"
    );
    let summary: serde_json::Value = serde_json::from_str(&read(&dir, "summary.json")).unwrap();
    let ticks = summary["ticks"].as_u64().unwrap();
    // One row per tick per runner, ticks 0..=ticks.
    assert_eq!(runners.lines().count() as u64, 1 + 8 * (ticks + 1));
    assert_eq!(read(&dir, "lure.csv").lines().count() as u64, ticks + 2);
    assert_eq!(summary["complete"], true);
    assert_eq!(summary["dt"], 0.01);
    assert_eq!(summary["race_distance_m"], 525.0);
    let winner = summary["winner_time_s"].as_f64().unwrap();
    assert!((27.0..33.0).contains(&winner), "winning time {winner} s");
    // The race ends one run-out second after the last finish.
    let last = summary["runners"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["finish_time_s"].as_f64().unwrap())
        .fold(0.0, f64::max);
    let end = summary["time_s"].as_f64().unwrap();
    assert!((end - last - 1.0).abs() <= 0.011, "end {end} s, last finish {last} s");
    let mut places: Vec<u64> = summary["runners"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["place"].as_u64().unwrap())
        .collect();
    places.sort_unstable();
    assert_eq!(places, (1..=8).collect::<Vec<_>>());
    // The winner's finish time is interpolated inside its finishing tick,
    // where its distance crosses 525 m.
    let rows: Vec<Vec<&str>> = runners.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let winner_box = common::winner_box(&summary).to_string();
    let crossing = rows
        .iter()
        .filter(|r| r[2] == winner_box)
        .find(|r| r[10].parse::<f64>().unwrap() >= 525.0)
        .unwrap();
    let t_cross: f64 = crossing[1].parse().unwrap();
    assert!(
        winner <= t_cross && winner > t_cross - 0.01,
        "{winner} vs tick at {t_cross}"
    );
    // The resolved scenario reproduces the race from its own folder.
    let again = greyhound_sim::scenario::load_file(&dir.join("scenario.toml")).unwrap();
    let dir2 = scratch("columns-again");
    run_into(Race::new(&again), &again, &dir2).unwrap();
    assert_eq!(read(&dir, "runners.csv"), read(&dir2, "runners.csv"));
    std::fs::remove_dir_all(dir).unwrap();
    std::fs::remove_dir_all(dir2).unwrap();
}

#[test]
fn a_crowded_start_records_bumps() {
    let s = common::crowded_start();
    let dir = scratch("crowded");
    run_into(Race::new(&s), &s, &dir).unwrap();
    let events = read(&dir, "events.csv");
    let bumps: Vec<&str> = events.lines().filter(|l| l.contains(",bump,")).collect();
    assert!(bumps.len() >= 3, "a crowded start bumps: {events}");
    // Every bump names two different boxes (lower first) and a section.
    for b in &bumps {
        let f: Vec<&str> = b.split(',').collect();
        let (a, c): (usize, usize) = (f[3].parse().unwrap(), f[4].parse().unwrap());
        assert!(a < c);
        assert!(greyhound_sim::track::SECTION_NAMES.contains(&f[8]));
    }
    // A contact counts once: no pair bumps on two consecutive ticks.
    let keyed: Vec<(u64, &str, &str)> = bumps
        .iter()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].parse().unwrap(), f[3], f[4])
        })
        .collect();
    for (t, a, b) in &keyed {
        assert!(!keyed.iter().any(|(t2, a2, b2)| *t2 == t + 1 && a2 == a && b2 == b));
    }
    // The totals in summary.json and race.csv agree with events.csv.
    let summary: serde_json::Value = serde_json::from_str(&read(&dir, "summary.json")).unwrap();
    assert_eq!(summary["bumps"].as_u64().unwrap() as usize, bumps.len());
    let per_runner: u64 = summary["runners"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["bumps"].as_u64().unwrap())
        .sum();
    assert_eq!(
        per_runner as usize,
        2 * bumps.len(),
        "each bump counts for both runners"
    );
    let last = read(&dir, "race.csv").lines().last().unwrap().to_string();
    assert_eq!(last.split(',').nth(5).unwrap().parse::<usize>().unwrap(), bumps.len());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_slow_dog_on_the_rail_checks_the_field_behind_it() {
    // Box 1 leaves first but tops out at 16 m/s; the others dive for the
    // rail and, told not to pass, must brake behind it.
    let mut s = Scenario::default_meadows();
    s.runners.overrides = vec![greyhound_sim::scenario::RunnerOverride {
        box_number: 1,
        top_speed: Some(16.0),
        reaction_time: Some(0.05),
        ..Default::default()
    }];
    s.model.avoidance_pass_bias = 0.0;
    s.model.lane_change = 1.0;
    s.model.lane_change_straight = 1.0;
    let dir = scratch("checks");
    run_into(Race::new(&s), &s, &dir).unwrap();
    let events = read(&dir, "events.csv");
    let checks: Vec<Vec<String>> = events
        .lines()
        .filter(|l| l.contains(",check,"))
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert!(!checks.is_empty(), "runners are checked: {events}");
    // The field behind is checked; the slow leader only when it is run
    // into (a contact forces its loss of speed too).
    assert!(
        checks.iter().any(|c| c[3] != "1"),
        "the field behind is checked: {events}"
    );
    for c in &checks {
        assert_eq!(c[4], "", "a check names one runner");
        if c[3] == "1" {
            let bumped = events
                .lines()
                .filter(|l| l.contains(",bump,"))
                .any(|l| l.split(',').nth(3) == Some("1") || l.split(',').nth(4) == Some("1"));
            assert!(bumped, "the slow leader is checked only when bumped: {events}");
        }
    }
    // A check is a real loss of speed (more than 1 m/s within 0.5 s in
    // runners.csv) or a forced swerve (its yaw rate past 0.6 rad/s then);
    // behind a slow leader, some are losses of speed.
    let runners = read(&dir, "runners.csv");
    let row_at = |t: u64, b: &str| -> Vec<f64> {
        runners
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .find(|f| f[0] == t.to_string() && f[2] == b)
            .map(|f| f.iter().map(|x| x.parse().unwrap_or(f64::NAN)).collect())
            .unwrap()
    };
    let mut losses = 0;
    for c in &checks {
        let tick: u64 = c[0].parse().unwrap();
        let now = row_at(tick, &c[3]);
        let peak = (tick.saturating_sub(50)..tick)
            .map(|t| row_at(t, &c[3])[7])
            .fold(0.0, f64::max);
        if peak - now[7] > 1.0 {
            losses += 1;
        } else {
            assert!(
                now[9].abs() > 0.6,
                "box {} at tick {tick}: neither a loss nor a swerve",
                c[3]
            );
        }
    }
    assert!(losses > 0, "no check is a loss of speed: {events}");
    let summary: serde_json::Value = serde_json::from_str(&read(&dir, "summary.json")).unwrap();
    assert_eq!(summary["checks"].as_u64().unwrap() as usize, checks.len());
    std::fs::remove_dir_all(dir).unwrap();
}

greyhound_sim::velocity_factor!(
    /// A user factor that turns non-finite at 2 s.
    Faulty,
    "faulty"
);

fn faulty(
    clock: bevy_ecs::system::Res<greyhound_sim::sim::components::RaceClock>,
    mut q: bevy_ecs::system::Query<(&greyhound_sim::sim::components::BoxNumber, &mut Faulty)>,
) {
    for (b, mut f) in &mut q {
        f.0 = if b.0 == 3 && clock.time >= 2.0 {
            DVec2::NAN
        } else {
            DVec2::ZERO
        };
    }
}

#[test]
fn a_non_finite_factor_stops_the_race_and_is_named() {
    let s = Scenario::default_meadows();
    let dir = scratch("nan");
    let mut race = Race::new(&s);
    race.add_factor::<Faulty, _>(faulty).unwrap();
    let err = run_into(race, &s, &dir).unwrap_err().to_string();
    assert!(err.contains("tick 200"), "{err}");
    assert!(err.contains("box 3"), "{err}");
    assert!(err.contains("factor `faulty`"), "{err}");
    let summary: serde_json::Value = serde_json::from_str(&read(&dir, "summary.json")).unwrap();
    assert_eq!(summary["complete"], false);
    assert!(summary["error"].as_str().unwrap().contains("faulty"));
    // The files written so far are kept, with the custom factor's columns.
    let runners = read(&dir, "runners.csv");
    // User factors come after the built-in ones, the corrections last.
    assert!(
        runners
            .lines()
            .next()
            .unwrap()
            .ends_with(",rail_offset_habit_y,faulty_x,faulty_y,limits_x,limits_y,contact_x,contact_y,rails_x,rails_y")
    );
    assert_eq!(runners.lines().count(), 1 + 8 * 200);
    std::fs::remove_dir_all(dir).unwrap();
}

greyhound_sim::velocity_factor!(
    /// A user factor: a constant push toward the fence for box 1.
    Swerve,
    "swerve"
);

fn swerve(
    clock: bevy_ecs::system::Res<greyhound_sim::sim::components::RaceClock>,
    mut q: bevy_ecs::system::Query<
        (&greyhound_sim::sim::components::BoxNumber, &mut Swerve),
        bevy_ecs::query::With<greyhound_sim::sim::components::Running>,
    >,
) {
    for (b, mut f) in &mut q {
        let on = b.0 == 1 && (2.0..3.0).contains(&clock.time);
        f.0 = if on {
            DVec2::new(0.0, -6.0 * clock.dt)
        } else {
            DVec2::ZERO
        };
    }
}

#[test]
fn a_user_factor_is_one_system_and_one_call() {
    let s = Scenario::default_meadows();
    let mut plain = Race::new(&s);
    let mut custom = Race::new(&s);
    custom.add_factor::<Swerve, _>(swerve).unwrap();
    let mut max_gap: f64 = 0.0;
    while plain.step().unwrap() && custom.step().unwrap() {
        let a = &plain.snapshot().runners[0];
        let b = &custom.snapshot().runners[0];
        max_gap = max_gap.max(a.position.distance(b.position));
        assert_eq!(
            b.factors.len(),
            12,
            "the custom factor is recorded with the eight built-in ones and the three corrections"
        );
    }
    assert!(max_gap > 0.5, "the swerve moved box 1 by {max_gap:.2} m");
    let n = custom
        .world_mut()
        .query_filtered::<&Swerve, bevy_ecs::query::With<Runner>>()
        .iter(custom.world())
        .count();
    assert_eq!(n, 8, "every runner carries the factor component");
}

#[derive(bevy_ecs::component::Component, Default)]
struct Shared(f64);

fn writer_a(mut q: bevy_ecs::system::Query<&mut Shared>) {
    for mut s in &mut q {
        s.0 += 1.0;
    }
}

fn writer_b(mut q: bevy_ecs::system::Query<&mut Shared>) {
    for mut s in &mut q {
        s.0 *= 2.0;
    }
}

#[test]
fn an_unordered_conflicting_pair_fails_to_build() {
    // Ambiguity detection is an error: two systems writing the same
    // component with no order between them would make the result depend on
    // the executor, so the schedule refuses to build.
    let s = Scenario::default_meadows();
    let mut race = Race::new(&s);
    race.add_systems(greyhound_sim::sim::RaceSystems::Factors, (writer_a, writer_b))
        .unwrap();
    let err = race.step().unwrap_err().to_string();
    assert!(err.contains("schedule does not build"), "{err}");
    // Ordered, the same pair is fine.
    let mut ordered = Race::new(&s);
    use bevy_ecs::schedule::IntoScheduleConfigs;
    ordered
        .add_systems(greyhound_sim::sim::RaceSystems::Factors, (writer_a, writer_b).chain())
        .unwrap();
    assert!(ordered.step().unwrap());
}

#[derive(bevy_ecs::component::Component)]
struct Marker(u64);

fn mark_each_tick(
    mut commands: bevy_ecs::system::Commands,
    clock: bevy_ecs::system::Res<greyhound_sim::sim::components::RaceClock>,
) {
    commands.spawn(Marker(clock.tick));
}

#[test]
fn a_user_system_s_commands_are_applied_every_tick() {
    // The built-in systems queue no commands, so the race skips the
    // end-of-tick command pass until a user adds systems; a user's system
    // must then see its commands applied by the end of each tick.
    let s = Scenario::default_meadows();
    let mut race = Race::new(&s);
    race.add_systems(greyhound_sim::sim::RaceSystems::Bookkeeping, mark_each_tick)
        .unwrap();
    for _ in 0..3 {
        assert!(race.step().unwrap());
    }
    let mut ticks: Vec<u64> = race
        .world_mut()
        .query::<&Marker>()
        .iter(race.world())
        .map(|m| m.0)
        .collect();
    ticks.sort_unstable();
    assert_eq!(ticks, vec![1, 2, 3]);
}

#[test]
fn lateral_jerk_is_recorded_and_its_peaks_reach_the_results() {
    let s = Scenario::default_meadows();
    let dir = scratch("jerk");
    run_into(Race::new(&s), &s, &dir).unwrap();
    let folder = greyhound_sim::race_folder::RaceFolder::read(&dir).unwrap();
    let summary = &folder.summary;
    // The value on a row belongs to half a stride (N = 29 ticks) earlier.
    let max_ticks = (s.simulation.time_limit / s.simulation.dt).ceil() as u64;
    let n = greyhound_sim::sim::jerk::stride_ticks(s.model.stride_frequency, s.simulation.dt, max_ticks);
    assert_eq!(n, 29);
    let half = 0.5 * n as f64 * s.simulation.dt;
    let results = &summary.runners;
    let mut peaks = Vec::new();
    for (runner, result) in folder.runners.iter().zip(results) {
        let finish = result.finish_time_s.unwrap();
        let js: Vec<(f64, f64)> = runner.series(|r| (r.t, r.lateral_jerk.expect("the column is written")));
        assert!(js.iter().all(|(_, j)| j.is_finite()), "box {}", runner.box_number);
        // Zero until the runner has run a stride (it leaves its box after
        // its reaction time, at most 0.30 s).
        assert!(js.iter().take_while(|(t, _)| *t < 0.29).all(|(_, j)| *j == 0.0));
        let peak = js
            .iter()
            .filter(|(t, _)| t - half < finish)
            .map(|(_, j)| j.abs())
            .fold(0.0, f64::max);
        let (result_peak, entry) = (result.peak_jerk, result.peak_entry_jerk);
        // The file's six decimals.
        assert!(
            (peak - result_peak).abs() <= 1e-6,
            "box {}: {peak} vs {result_peak}",
            runner.box_number
        );
        // A step bend asks up to (v²/R)·f ≈ 20 m/s³ of a runner that would
        // follow it exactly; the race's own manoeuvres add to that.
        assert!((1.0..200.0).contains(&peak), "box {}: peak {peak}", runner.box_number);
        assert!(
            entry > 0.1 && entry <= result_peak,
            "box {}: entry {entry}",
            runner.box_number
        );
        peaks.push((result_peak, entry));
    }
    let mean = |f: fn(&(f64, f64)) -> f64| peaks.iter().map(f).sum::<f64>() / peaks.len() as f64;
    assert!((summary.peak_jerk_mean - mean(|p| p.0)).abs() < 1e-9);
    assert!((summary.peak_entry_jerk_mean - mean(|p| p.1)).abs() < 1e-9);
    // The 525 m race enters every section; a section's mean of the
    // runners' peaks there is at most the largest peak.
    let sections = &summary.sections;
    let names: Vec<&str> = sections.iter().map(|x| x.section.as_str()).collect();
    assert_eq!(names, greyhound_sim::track::SECTION_NAMES);
    let largest = peaks.iter().map(|p| p.0).fold(0.0, f64::max);
    for x in sections {
        let j = x.jerk_peak_mean.unwrap();
        assert!(j > 0.0 && j <= largest, "{x:?}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}
