//! A new behaviour as one system plus one registration call: a **startle
//! swerve**. At a given time a sudden disturbance at a point beside the
//! track (a photographer's flash, say) makes every runner within 15 m veer
//! away from it for half a second. No edit to the crate: the factor is a
//! component declared with `velocity_factor!` (its change of velocity this
//! tick), written by an ordinary system over the `Running` runners, and
//! `race.add_factor` puts the system in the factor set and has the reducer
//! sum it. It appears in `runners.csv` as `startle_x,startle_y`.
//!
//! Run: `cargo run --example custom_behaviour` — prints how far the
//! startle moved each runner compared with the same race without it.

// One `use` for the ECS, `DVec2`, the race and the runner components.
use greyhound_sim::prelude::*;

/// Where and when the disturbance happens.
#[derive(Resource, Clone, Copy)]
pub struct Startle {
    /// The disturbance, m (world coordinates).
    pub at: DVec2,
    /// When it starts, s.
    pub time: f64,
    /// How long runners react, s.
    pub duration: f64,
    /// Strength of the swerve, m/s².
    pub strength: f64,
}

greyhound_sim::velocity_factor!(
    /// The startle factor: a push away from the disturbance, m/s. A reflex
    /// by nature, not part of the line the runner chooses: declared
    /// `Reflex`, the integrator adds it on top of the gait's jerk-limited
    /// line (within the grip) instead of smoothing it as a turn.
    StartleFactor,
    "startle",
    Reflex
);

/// Writes the startle factor: runners within 15 m veer away, harder the closer.
pub fn startle(
    clock: Res<RaceClock>,
    startle: Res<Startle>,
    mut runners: Query<(&Kinematics, &mut StartleFactor), With<Running>>,
) {
    let active = (startle.time..startle.time + startle.duration).contains(&clock.time);
    for (k, mut f) in &mut runners {
        let away = k.position - startle.at;
        let d = away.length();
        f.0 = if active && d < 15.0 {
            away / d * (startle.strength * (1.0 - d / 15.0) * clock.dt)
        } else {
            DVec2::ZERO
        };
    }
}

/// Runs the default race with and without the startle (at `time`, 3 m
/// outside the fence 80 m into the race); returns the largest distance
/// between each runner's two paths, m, in box order.
pub fn run(time: f64) -> Vec<f64> {
    let scenario = Scenario::default_meadows();
    let mut plain = Race::new(&scenario);
    let mut startled = Race::new(&scenario);
    // The point: 3 m outside the fence, 80 m after the start line.
    let at = {
        use greyhound_sim::track::{RaceLayout, Track, TrackCoord};
        let track = Track::new(&scenario.track);
        let layout = RaceLayout::new(&track, scenario.race.distance, &scenario.boxes, &scenario.lure);
        track.to_world(TrackCoord {
            s: layout.start_s + 80.0,
            n: scenario.track.width + 3.0,
        })
    };
    startled.world_mut().insert_resource(Startle {
        at,
        time,
        duration: 0.5,
        strength: 20.0,
    });
    // The one registration call.
    startled
        .add_factor::<StartleFactor, _>(startle)
        .expect("a new factor, before the first step");
    let mut gap = vec![0.0_f64; scenario.runners.count];
    loop {
        let a = plain.step().expect("plain race");
        let b = startled.step().expect("startled race");
        let (pa, pb) = (plain.snapshot().clone(), startled.snapshot().clone());
        for (g, (ra, rb)) in gap.iter_mut().zip(pa.runners.iter().zip(&pb.runners)) {
            *g = g.max(ra.position.distance(rb.position));
        }
        if !a || !b {
            break;
        }
    }
    gap
}

#[allow(dead_code)]
fn main() {
    let gaps = run(5.2);
    for (i, g) in gaps.iter().enumerate() {
        println!("box {}: paths differ by up to {g:.2} m", i + 1);
    }
}
