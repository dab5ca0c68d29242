//! The reduce set: sum the factors, apply the limits, integrate.
//!
//! [`sum_eight`](super::factor::sum_eight) sets each runner's
//! [`VelocitySum`] to the sum of the built-in factors; one
//! [`accumulate`](super::factor::accumulate) system per factor a user
//! registers adds its contribution, in registration order (so the
//! floating-point sum is the same every run); [`integrate`] then applies the limits and steps
//! the state with explicit Euler (paper eq. 19, `S_new = S_old + v·dt`):
//!
//! - speed `|V|` clamped to `[min_speed, 1.1·v_top]` (m/s);
//! - heading change clamped to `±max_yaw_rate·min(1, v/turn_speed)·dt`
//!   (rad): no pivoting at a standstill;
//! - the rails are solid: a runner whose body would cross the inside rail
//!   or the fence is put back against it and loses the velocity component
//!   into it (the rail-avoidance factor normally keeps it clear).
//!
//! A non-finite velocity stops the race: the fault is stored in
//! [`RuntimeFault`] with the tick and the runner, and the driver names the
//! factor that produced it.

use super::components::{Character, Heat, Kinematics, RaceClock, RaceParams, RaceProgress, Runner, VelocitySum};
use super::components::{TrackEntity, TrackGeometry};
use crate::angle::{signed_angle, turn};
use crate::track::TrackCoord;
use bevy_ecs::prelude::*;
use glam::DVec2;

/// A runtime fault found by the reducer.
#[derive(Resource, Debug, Clone, Default)]
pub struct RuntimeFault {
    /// The first fault.
    pub fault: Option<Fault>,
}

/// Where and what a runtime fault was.
#[derive(Debug, Clone, PartialEq)]
pub struct Fault {
    /// Tick it happened in.
    pub tick: u64,
    /// The runner's heat.
    pub heat: usize,
    /// The runner's box number.
    pub box_number: usize,
    /// What went wrong.
    pub what: String,
}

/// Starts runners whose reaction time has passed, then limits and
/// integrates every started runner.
#[allow(clippy::type_complexity)]
pub fn integrate(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    mut fault: ResMut<RuntimeFault>,
    mut runners: Query<(&Heat, &Character, &VelocitySum, &mut Kinematics, &mut RaceProgress), With<Runner>>,
) {
    let dt = clock.dt;
    let line = track.track.line();
    let width = track.track.width();
    let lap = line.lap();
    for (heat, Character(c), sum, mut k, mut progress) in &mut runners {
        // Of several faults in one tick, the lowest heat and box is
        // reported, whatever the query order.
        let mut report = |what: String| {
            let first = fault
                .fault
                .as_ref()
                .is_none_or(|f| (heat.0, c.box_number) < (f.heat, f.box_number));
            if first {
                fault.fault = Some(Fault {
                    tick: clock.tick,
                    heat: heat.0,
                    box_number: c.box_number,
                    what,
                });
            }
        };
        if !k.started {
            // The boxes open at t = 0; the runner leaves `reaction_time` later.
            if clock.time + 1e-9 >= c.reaction_time {
                k.started = true;
                k.start_time = c.reaction_time;
            }
            continue;
        }
        let v = sum.0;
        if !v.is_finite() {
            report(format!("velocity sum {v}"));
            continue;
        }
        let max_turn = params.model.max_yaw_rate * (k.speed / params.model.turn_speed).min(1.0) * dt;
        let raw = v.length();
        // The new heading turns toward the summed velocity by at most the
        // hard limit: measured with one atan2, applied as a rotation.
        let (heading, direction) = if raw > 1e-9 {
            limited_turn(k.heading, k.direction, v / raw, max_turn)
        } else {
            (k.heading, k.direction)
        };
        let speed = raw.clamp(params.min_speed, 1.1 * c.top_speed);
        let mut velocity = direction * speed;
        let mut position = k.position + velocity * dt;
        let Some((mut coord, track_direction)) = line.project_near(position, progress.s) else {
            report(format!("left the track at {position}"));
            continue;
        };
        let (lo, hi) = (c.body_radius, width - c.body_radius);
        let (mut new_heading, mut direction) = (heading, direction);
        if coord.n < lo || coord.n > hi {
            coord.n = coord.n.clamp(lo, hi);
            position = line.to_world(coord);
            let outward = -track_direction.perp();
            let into = if coord.n <= lo { -outward } else { outward };
            let push = velocity.dot(into);
            if push > 0.0 {
                velocity -= into * push;
                // Sliding along a rail turns the runner with it, but no
                // faster than the hard turn-rate limit.
                let along = velocity.length();
                if along > 1e-9 {
                    (new_heading, direction) = limited_turn(k.heading, k.direction, velocity / along, max_turn);
                }
            }
        }
        let speed = velocity.length();
        let velocity = direction * speed;
        let mut ds = coord.s - progress.s;
        if ds > 0.5 * lap {
            ds -= lap;
        } else if ds < -0.5 * lap {
            ds += lap;
        }
        k.yaw_rate = (new_heading - k.heading) / dt;
        k.heading = new_heading;
        k.direction = direction;
        k.speed = speed;
        k.velocity = velocity;
        k.position = position;
        progress.s = coord.s;
        progress.track_direction = track_direction;
        progress.rail_offset = coord.n;
        progress.previous_distance = progress.distance;
        progress.distance += ds;
    }
}

/// Turns heading `heading` (rad, unit vector `dir`) toward unit vector
/// `wanted` by at most `max_turn` rad; returns the new heading and its unit
/// vector (exactly `wanted` when within the limit).
fn limited_turn(heading: f64, dir: DVec2, wanted: DVec2, max_turn: f64) -> (f64, DVec2) {
    let delta = signed_angle(dir, wanted);
    if delta.abs() <= max_turn {
        (heading + delta, wanted)
    } else {
        let step = max_turn.copysign(delta);
        (heading + step, turn(dir, step))
    }
}

/// Track coordinates of a world point for a runner that is not moving yet.
pub fn coord_of(track: &TrackGeometry, p: DVec2) -> Option<TrackCoord> {
    track.track.to_track(p)
}
