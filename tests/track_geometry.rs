//! The track model against analytical values: lap length, world/track
//! round trips, banking angles, rail sampling, boxes and start line, and a
//! track with clothoid transitions. Most run on the legacy layout (80 m
//! straights, semicircular bends: closed forms); the default layout's own
//! figures are checked in `the_default_is_the_meadows_as_built`.

mod common;
use common::legacy_scenario;
use glam::DVec2;
use greyhound_sim::scenario::{DEFAULT_SCENARIO_TOML, Scenario, parse_str};
use greyhound_sim::track::{RaceLayout, RailKind, SectionKind, SegmentKind, Track, TrackCoord};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use std::f64::consts::PI;

#[test]
fn the_default_is_the_meadows_as_built() {
    // 40 m straights, 20 m clothoids into 52 m arcs: 2·40 + 2·(π·52 + 20).
    let s = parse_str(DEFAULT_SCENARIO_TOML, "default").unwrap();
    let track = Track::new(&s.track);
    let expected = 80.0 + 2.0 * (PI * 52.0 + 20.0);
    assert!((track.lap() - expected).abs() < 1e-9, "lap {}", track.lap());
    assert!(
        (445.0..=452.0).contains(&track.lap()),
        "the published 450 m post to post"
    );
    let layout = RaceLayout::new(&track, s.race.distance, &s.boxes, &s.lure);
    // The boxes 525 m less a lap behind the post, on the second bend's
    // exit arc; the start phase runs to the first bend's clothoid.
    let second = track.sections().iter().find(|x| x.name == "second_bend").unwrap();
    let into = (layout.start_s - second.start).rem_euclid(track.lap());
    assert!(
        into > 20.0 && into < second.length - 20.0,
        "boxes {into} m into the second bend"
    );
    assert!((second.end() - layout.start_s - 58.2744).abs() < 1e-3);
    assert!(
        (layout.start_run - 98.2744).abs() < 1e-3,
        "start run {}",
        layout.start_run
    );
    // Camber: 4 % on the straights, rising along each clothoid to 8 %.
    let first = track.sections().iter().find(|x| x.name == "first_bend").unwrap();
    assert!((track.camber_at(first.start - 10.0) - 0.04).abs() < 1e-12);
    assert!((track.camber_at(first.start + 10.0) - 0.06).abs() < 1e-12);
    assert!((track.camber_at(first.start + 20.0) - 0.08).abs() < 1e-12);
    assert!((track.camber_at(first.start + 0.5 * first.length) - 0.08).abs() < 1e-12);
}

fn wrapped_diff(a: f64, b: f64, lap: f64) -> f64 {
    let d = (a - b).rem_euclid(lap);
    d.min(lap - d)
}

#[test]
fn lap_length_at_the_running_line_is_analytical() {
    let track = Track::new(&legacy_scenario().track);
    let expected = 2.0 * 80.0 + 2.0 * PI * 52.0; // 486.73 m
    assert!(
        (track.lap() - expected).abs() < 0.1,
        "lap {} vs {expected}",
        track.lap()
    );
    // Independently of the parametrisation: sum of 1 cm chords.
    let n = 48_673;
    let chords: f64 = (0..n)
        .map(|i| {
            let a = track.line().pose(i as f64 * track.lap() / n as f64).point;
            let b = track.line().pose((i + 1) as f64 * track.lap() / n as f64).point;
            a.distance(b)
        })
        .sum();
    assert!((chords - expected).abs() < 0.01, "chord sum {chords}");
}

#[test]
fn sections_are_in_race_order_with_published_lengths() {
    let track = Track::new(&legacy_scenario().track);
    let names: Vec<_> = track.sections().iter().map(|s| s.name).collect();
    assert_eq!(names, ["home_straight", "first_bend", "back_straight", "second_bend"]);
    for sec in track.sections() {
        let expected = match sec.kind {
            SectionKind::Straight => 80.0,
            SectionKind::Bend => PI * 52.0,
        };
        assert!((sec.length - expected).abs() < 1e-9, "{}", sec.name);
    }
    assert_eq!(track.section_at(100.0).name, "first_bend");
    assert_eq!(track.section_at(track.lap() + 10.0).name, "home_straight");
}

#[test]
fn world_track_round_trip_within_a_millimetre() {
    let track = Track::new(&legacy_scenario().track);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut worst: f64 = 0.0;
    for _ in 0..10_000 {
        let c = TrackCoord {
            s: rng.random_range(0.0..track.lap()),
            n: rng.random_range(0.0..=track.width()),
        };
        let p = track.to_world(c);
        let back = track.to_track(p).expect("a point on the track projects");
        let p2 = track.to_world(back);
        let err = wrapped_diff(back.s, c.s, track.lap())
            .max((back.n - c.n).abs())
            .max(p.distance(p2));
        worst = worst.max(err);
    }
    assert!(worst < 1e-3, "worst round-trip error {worst} m");
    // Far from the track: no coordinates.
    assert!(track.to_track(DVec2::ZERO).is_none());
}

#[test]
fn banking_angles_mid_bend_and_mid_straight() {
    let track = Track::new(&legacy_scenario().track);
    let angle_at = |name: &str| {
        let sec = track.sections().iter().find(|s| s.name == name).unwrap();
        let p = track.to_world(TrackCoord {
            s: sec.start + 0.5 * sec.length,
            n: 3.3,
        });
        track.surface_at(p).expect("on the surface").bank_angle.to_degrees()
    };
    for bend in ["first_bend", "second_bend"] {
        let a = angle_at(bend);
        assert!((a - 4.57).abs() < 0.05, "{bend}: {a} deg");
    }
    for straight in ["home_straight", "back_straight"] {
        let a = angle_at(straight);
        assert!((a - 2.29).abs() < 0.05, "{straight}: {a} deg");
    }
}

#[test]
fn surface_triangles_are_small_and_cover_the_track() {
    let track = Track::new(&legacy_scenario().track);
    let surf = track.surface();
    let mut longest: f64 = 0.0;
    for t in surf.triangles() {
        let [a, b, c] = t.map(|v| surf.vertices()[v as usize]);
        longest = longest.max(a.distance(b)).max(b.distance(c)).max(c.distance(a));
    }
    assert!(longest <= 1.0, "longest edge {longest} m");
    assert!(longest > 0.8, "not needlessly fine: {longest} m");
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..2_000 {
        let c = TrackCoord {
            s: rng.random_range(0.0..track.lap()),
            n: rng.random_range(0.001..track.width() - 0.001),
        };
        let p = track.to_world(c);
        let hit = track.surface_at(p).expect("every point on the track has a triangle");
        // Height of a plane through the triangle agrees with camber * n to
        // within the linear interpolation error.
        assert!(
            (hit.height - track.camber_at(c.s) * c.n).abs() < 0.01,
            "{c:?}: {}",
            hit.height
        );
        assert!(hit.normal.z > 0.99);
    }
}

#[test]
fn rails_are_evenly_spaced_and_indexed() {
    let track = Track::new(&legacy_scenario().track);
    let rails = track.rails();
    for kind in [RailKind::Inside, RailKind::Fence] {
        let pts: Vec<_> = rails.points().iter().filter(|p| p.rail == kind).collect();
        let spacing = rails.spacing(kind);
        assert!(spacing <= 0.5 && spacing > 0.499, "{kind:?} spacing {spacing}");
        for w in pts.windows(2) {
            let chord = w[0].position.distance(w[1].position);
            // Chord vs arc on a 51 m radius differs by < 1e-6 m.
            assert!((chord - spacing).abs() < 1e-4, "{kind:?}: chord {chord}");
        }
        let n = if kind == RailKind::Inside { 0.0 } else { track.width() };
        for p in &pts {
            let c = track.to_track(p.position).unwrap();
            assert!((c.n - n).abs() < 1e-6, "{kind:?} point off its rail: {c:?}");
        }
    }
    // Inside rail: 2 x 80 m + 2 pi x 51 m.
    let inside_len = track.line().lap_at(0.0);
    assert!((inside_len - (160.0 + 2.0 * PI * 51.0)).abs() < 1e-9);
    // The index finds the same nearest point as a scan.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..500 {
        let c = TrackCoord {
            s: rng.random_range(0.0..track.lap()),
            n: rng.random_range(-0.5..1.5),
        };
        let p = track.to_world(c);
        let scan = rails
            .points()
            .iter()
            .filter(|q| q.rail == RailKind::Inside)
            .min_by(|a, b| a.position.distance(p).total_cmp(&b.position.distance(p)))
            .unwrap();
        let found = rails
            .nearest(p, RailKind::Inside, 3.0)
            .expect("a rail point within 3 m");
        assert_eq!(found.position, scan.position);
    }
}

#[test]
fn boxes_sit_on_the_start_line_525_m_before_the_finish() {
    let s = legacy_scenario();
    let track = Track::new(&s.track);
    let race = RaceLayout::new(&track, s.race.distance, &s.boxes, &s.lure);
    assert_eq!(race.boxes.len(), 8);
    // Analytically: the start is 525 - lap = 38.27 m behind the finish post,
    // which is 60 m into the home straight (x from -40 m, y = -52 m).
    let lap = 160.0 + 104.0 * PI;
    let start_x = -40.0 + 60.0 - (525.0 - lap);
    let start = track.to_world(TrackCoord {
        s: race.start_s,
        n: 1.0,
    });
    assert!(
        (start - DVec2::new(start_x, -52.0)).length() < 1e-9,
        "start line at {start:?}"
    );
    assert!((race.start_to_finish(track.lap()) - 525.0).abs() < 1e-9);
    assert_eq!(track.section_at(race.start_s).name, "home_straight");
    let mut last_n = 0.0;
    for b in &race.boxes {
        let c = track.to_track(b.position).unwrap();
        assert!(c.n > last_n, "box {} out of order", b.number);
        assert!(
            c.n - 0.35 > 0.0 && c.n + 0.35 < track.width(),
            "box {} not inside the track: {c:?}",
            b.number
        );
        assert!(wrapped_diff(c.s, race.start_s, track.lap()) < 1e-9);
        assert!((b.heading - 3f64.to_radians()).abs() < 1e-12, "box angle");
        last_n = c.n;
    }
}

#[test]
fn clothoid_transitions_have_continuous_heading_and_linear_curvature() {
    let mut s = legacy_scenario();
    s.track.easement_length = 30.0;
    let track = Track::new(&s.track);
    let line = track.line();
    let expected_lap = 160.0 + 2.0 * (PI * 52.0 + 30.0);
    assert!((track.lap() - expected_lap).abs() < 1e-9);
    let clothoids: Vec<_> = line
        .segments()
        .iter()
        .filter(|g| g.kind == SegmentKind::Clothoid)
        .collect();
    assert_eq!(clothoids.len(), 4);
    let h = 1e-4;
    // Heading from positions alone, so the check does not trust the
    // segments' own heading formula.
    let heading_from_points = |s: f64| {
        let d = line.pose(s + h).point - line.pose(s - h).point;
        d.y.atan2(d.x)
    };
    for seg in line.segments() {
        let s0 = seg.s0;
        if s0 == 0.0 {
            continue;
        }
        let before = line.pose(s0 - 1e-7);
        let after = line.pose(s0 + 1e-7);
        assert!(before.point.distance(after.point) < 1e-6, "position jump at s = {s0}");
        assert!(
            (before.heading - after.heading).abs() < 1e-6,
            "heading jump at s = {s0}"
        );
    }
    let first = clothoids[0];
    for k in 1..30 {
        let u = k as f64;
        let s = first.s0 + u;
        // Curvature from the turning of the point-derived heading.
        let dpsi = heading_from_points(s + 0.05) - heading_from_points(s - 0.05);
        let kappa = dpsi / 0.1;
        let linear = u / 30.0 / 52.0;
        assert!((kappa - linear).abs() < 1e-5, "u = {u}: curvature {kappa} vs {linear}");
    }
    // The loop still closes and the sections still cover it.
    let last = line.segments().last().unwrap();
    assert!(last.end().distance(line.segments()[0].start) < 1e-9);
    let bend = track.sections().iter().find(|x| x.name == "first_bend").unwrap();
    assert!((bend.length - (PI * 52.0 + 30.0)).abs() < 1e-9);
}

#[test]
fn surface_zones_apply_where_they_are() {
    let mut s = legacy_scenario();
    s.track.surface_zones.push(greyhound_sim::scenario::SurfaceZoneSpec {
        from: 480.0,
        length: 20.0,
        hardness: 1.2,
        friction: 0.8,
    });
    let track = Track::new(&s.track);
    assert_eq!(track.condition_at(485.0).friction, 0.8);
    assert_eq!(track.condition_at(5.0).hardness, 1.2, "zone wraps past the lap");
    assert_eq!(track.condition_at(100.0).friction, 1.0);
}

#[test]
fn closed_form_projection_agrees_with_newton() {
    // `to_track_near` (closed form on straights and arcs) and `to_track`
    // (index + Newton) agree within 1 µm on points all round the track.
    let track = Track::new(&legacy_scenario().track);
    let line = track.line();
    for i in 0..2000 {
        let s = i as f64 * line.lap() / 2000.0;
        let n = -0.5 + (i % 17) as f64 * 0.45;
        let p = line.to_world(TrackCoord { s, n });
        let a = line.to_track(p).unwrap();
        let b = line
            .to_track_near(p, s + 0.7)
            .unwrap_or_else(|| panic!("no projection at s {s}, n {n}"));
        let ds = (a.s - b.s).abs().min(line.lap() - (a.s - b.s).abs());
        assert!(ds < 1e-6 && (a.n - b.n).abs() < 1e-6, "at s {s}, n {n}: {a:?} vs {b:?}");
    }
}

#[test]
fn the_transition_design_pair_differs_only_in_the_bends() {
    // The step's straights are 10 m longer at each end, so the pair keeps
    // the lap, and the boxes and the post stand at the same place relative
    // to the bends: a compare of the two measures the transitions, not a
    // start moved closer to the bend.
    let load = |name: &str| {
        greyhound_sim::scenario::load_file(std::path::Path::new(&format!("assets/scenarios/{name}.toml"))).unwrap()
    };
    let geometry = |s: &Scenario| {
        let track = Track::new(&s.track);
        let layout = RaceLayout::new(&track, s.race.distance, &s.boxes, &s.lure);
        let bend = track.sections().iter().find(|x| x.name == "first_bend").unwrap().start;
        (
            track.lap(),
            (bend - layout.start_s).rem_euclid(track.lap()),
            (bend - layout.finish_s).rem_euclid(track.lap()),
        )
    };
    let (none, clothoid) = (load("design-transition-none"), load("design-transition-clothoid"));
    assert_eq!(none.track.easement_length, 0.0);
    assert_eq!(clothoid.track.easement_length, 20.0);
    let (a, b) = (geometry(&none), geometry(&clothoid));
    // The step's arc begins where the clothoid is half-way (the clothoid
    // replaces the straight's last 10 m and the arc's first 10 m): the
    // first bend section of the clothoid pair starts 10 m earlier.
    for (what, x, y) in [
        ("lap", a.0, b.0),
        ("start to first bend", a.1, b.1 + 10.0),
        ("finish post to first bend", a.2, b.2 + 10.0),
    ] {
        assert!((x - y).abs() < 1e-6, "{what}: {x} m vs {y} m");
    }
    assert!((b.1 - 98.274).abs() < 1e-3, "start to first bend {} m", b.1);
}
