//! v4, collision avoidance: the clearance vector that keeps a runner off the
//! runners around it (paper eq. 10).
//!
//! For each neighbour within [`ModelSpec::avoidance_radius`] that is not
//! wholly behind, the relative motion is extrapolated to the time of closest
//! approach within the horizon `T`; the two bodies (capsules along the
//! headings, `body_length` by `body_width`, see `sim::body`) are tested
//! there: an intrusion `δ` is how far the gap between them falls short of
//! the margin. An intrusion of depth `δ` adds
//! `k·δ·(1 − t*/2T)` m/s toward the conflict to the avoidance vector `a`.
//! A conflict ahead (forward part `f = û·ĥ > 0` of its direction `û`) is
//! passed on the outside, as greyhounds do with the rail occupied: its
//! direction gains `pass_bias·f` toward the rail, so the clearance leans
//! outward. The clearance vector `c = v·ĥ − a` (eq. 10) changes the relative motion,
//! so the test is repeated with `c` (under-relaxed by ½) until `c` moves by
//! less than the tolerance or the iteration cap is hit. The runner cannot
//! reverse: the forward part of `c` is kept ≥ 0. Its body limits how fast it
//! can brake or swerve: the contribution is `c − v·ĥ` capped at
//! [`ModelSpec::avoidance_max_accel`]`·dt`.
//!
//! The first pass screens the neighbours: one wholly behind never intrudes,
//! and one out of reach stays out in a later pass unless the clearance has
//! drifted enough to close the gap (the relative speed changes by at most
//! the drift), so later passes test only the rest. A neighbour that cannot
//! intrude adds an exact zero, so the screening does not change the sum.
//!
//! What avoidance forces on the runner is published as [`Forced`]: the
//! part of the contribution against the heading (braking, m/s this tick)
//! and the yaw rate its sideways part turns the runner at (rad/s), which
//! the race bookkeeping turns into **checks**.
//!
//! The neighbours are what the runner *perceived*: where they were
//! relative to it a perception delay ago, within its field of view (see
//! `sim::sense`), so the clearance is computed from a stale picture and a
//! runner cannot always get out of the way in time.
//!
//! [`ModelSpec::avoidance_radius`]: crate::scenario::ModelSpec::avoidance_radius
//! [`ModelSpec::avoidance_max_accel`]: crate::scenario::ModelSpec::avoidance_max_accel

use crate::scenario::ModelSpec;
use crate::sim::body::{half_spine, spine_gap};
use crate::sim::components::{Forced, Kinematics, Neighbour, RaceClock, RaceParams, Running, Senses};
use crate::sim::factor::velocity_factor;
use crate::sim::tolerance::{DIRECTION_MIN_SPEED, RELATIVE_SPEED2_MIN, SCREEN_SLACK};
use bevy_ecs::prelude::*;
use glam::DVec2;

velocity_factor!(
    /// v4: collision-avoidance correction, m/s.
    AvoidanceFactor,
    "avoidance",
    Reflex
);

/// Writes [`AvoidanceFactor`] for every runner.
pub fn avoidance(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    mut runners: Query<(&Kinematics, &Senses, &mut AvoidanceFactor, &mut Forced), With<Running>>,
    mut screens: Local<Vec<Screen>>,
) {
    let m = &params.model;
    let shape = Shape {
        length: m.body_length,
        width: m.body_width,
        half_spine: half_spine(m.body_length, m.body_width),
        margin: m.avoidance_margin,
        horizon: m.avoidance_horizon,
    };
    for (k, senses, mut f, mut forced) in &mut runners {
        if senses.neighbours.is_empty() {
            f.0 = DVec2::ZERO;
            *forced = Forced::default();
            continue;
        }
        let h = k.direction;
        let own = h * k.speed;
        let clearance = clearance(own, h, senses, m, &shape, &mut screens);
        f.0 = (clearance - own).clamp_length_max(m.avoidance_max_accel * clock.dt);
        *forced = Forced {
            braking: (-f.0.dot(h)).max(0.0),
            swerve: if k.speed > DIRECTION_MIN_SPEED {
                f.0.dot(h.perp()) / (k.speed * clock.dt)
            } else {
                0.0
            },
        };
    }
}

/// The side a conflict ahead is passed on, from the room between the
/// runner's body and the fence `fence_room` (m): `+1` (outside) with room for
/// a body and its margins twice over, `0` with room for one, `−1` (inside)
/// against the fence, linear between. A runner sees the fence as it sees the
/// rail; it does not pass into it.
pub fn pass_side(fence_room: f64, m: &ModelSpec) -> f64 {
    let need = m.body_width + 2.0 * m.avoidance_margin;
    ((fence_room - need) / need).clamp(-1.0, 1.0)
}

/// The clearance `next` with its outward part held to what the fence
/// allows over the horizon, `(fence_room − margin)/T` m/s, or to the
/// runner's own outward speed `own_out` where that is more: avoidance never
/// sends a runner into the fence, and it does not steer it off the fence
/// either (the rail's push, v6, does that).
#[inline]
fn within_fence(next: DVec2, own_out: f64, senses: &Senses, m: &ModelSpec) -> DVec2 {
    let cap = ((senses.fence_room - m.avoidance_margin).max(0.0) / m.avoidance_horizon).max(own_out);
    let out = next.dot(senses.outward);
    if out > cap {
        next - senses.outward * (out - cap)
    } else {
        next
    }
}

/// One intruding neighbour's part of the avoidance vector: its direction
/// `dir`, depth and time to conflict `t` (s), for a runner heading `h`
/// with `outward` pointing off the rail.
#[inline]
fn contribution((dir, depth, t): (DVec2, f64, f64), h: DVec2, outward: DVec2, side: f64, m: &ModelSpec) -> DVec2 {
    // A conflict ahead is passed on the outside where there is room: the
    // avoidance vector leans toward the rail, so the clearance vector leans
    // away from it; with the fence too close it leans the other way.
    let dir = dir - outward * (m.avoidance_pass_bias * side * dir.dot(h).max(0.0));
    dir * (m.avoidance_gain * depth * (1.0 - 0.5 * t / m.avoidance_horizon))
}

/// The clearance vector (eq. 10) of a runner with velocity `own` heading
/// `h` among its `senses.neighbours`: iterated, relaxed by half each pass,
/// until it moves less than the tolerance or the pass cap is hit; the
/// first pass's screens (`screens`) let later passes skip neighbours that
/// cannot intrude.
#[inline]
fn clearance(own: DVec2, h: DVec2, senses: &Senses, m: &ModelSpec, shape: &Shape, screens: &mut Vec<Screen>) -> DVec2 {
    let tolerance2 = m.avoidance_tolerance * m.avoidance_tolerance;
    let side = pass_side(senses.fence_room, m);
    let own_out = own.dot(senses.outward);
    let mut clearance = own;
    let intrusion_at = |nb: &Neighbour, clearance: DVec2| intrusion(nb, clearance, h, shape);
    for pass in 0..m.avoidance_iterations {
        // Neighbours that add nothing add exact zeros, so skipping them
        // leaves the sum bit for bit as it was.
        let mut avoid = DVec2::ZERO;
        if pass == 0 {
            screens.clear();
            for nb in &senses.neighbours {
                match intrusion_at(nb, clearance) {
                    Ok(found) => {
                        screens.push(Screen::Test);
                        avoid += contribution(found, h, senses.outward, side, m);
                    }
                    Err(screen) => screens.push(screen),
                }
            }
        } else {
            // The relative speed has changed by at most the clearance's
            // drift from the first pass: a neighbour out of reach by more
            // than that (and a rounding allowance) stays out.
            let drift = (clearance - own).length() * m.avoidance_horizon + SCREEN_SLACK;
            for (nb, screen) in senses.neighbours.iter().zip(screens.iter()) {
                let skip = match *screen {
                    Screen::Behind => true,
                    Screen::OutOfReach(reach) => nb.offset.length_squared() > (reach + drift) * (reach + drift),
                    Screen::Test => false,
                };
                if !skip && let Ok(found) = intrusion_at(nb, clearance) {
                    avoid += contribution(found, h, senses.outward, side, m);
                }
            }
        }
        let mut next = within_fence(own - avoid, own_out, senses, m);
        let forward = next.dot(h);
        if forward < 0.0 {
            next -= h * forward;
        }
        let relaxed = 0.5 * (clearance + next);
        // Squared, to keep a square root off the iteration's critical path.
        let moved2 = relaxed.distance_squared(clearance);
        clearance = relaxed;
        if moved2 < tolerance2 {
            break;
        }
    }
    clearance
}

/// Why a neighbour could not intrude in the first pass, which the later
/// passes of the same runner reuse.
#[derive(Debug, Clone, Copy)]
pub enum Screen {
    /// Wholly behind the runner: whatever the clearance, no intrusion.
    Behind,
    /// Farther than its reach (m): the bodies plus the margin plus the
    /// relative speed over the horizon.
    OutOfReach(f64),
    /// Tested in every pass.
    Test,
}

/// Predicted intrusion of neighbour `nb` on a runner moving at `velocity`
/// along unit heading `heading`, both bodies capsules of `shape`: unit
/// direction toward the conflict, depth (m) by which the gap between the
/// bodies falls short of the margin, and the time of closest approach (s);
/// zero depth when they stay clear; or why it cannot intrude at all.
fn intrusion(nb: &Neighbour, velocity: DVec2, heading: DVec2, shape: &Shape) -> Result<(DVec2, f64, f64), Screen> {
    if nb.offset.dot(heading) < -shape.length {
        return Err(Screen::Behind);
    }
    let rel_v = nb.velocity - velocity;
    // A capsule lies within the circle of half its length about its centre.
    let reach = shape.length + shape.margin + rel_v.length() * shape.horizon;
    if nb.offset.length_squared() > reach * reach {
        return Err(Screen::OutOfReach(reach));
    }
    let speed2 = rel_v.length_squared();
    let t = if speed2 > RELATIVE_SPEED2_MIN {
        (-nb.offset.dot(rel_v) / speed2).clamp(0.0, shape.horizon)
    } else {
        0.0
    };
    let at = nb.offset + rel_v * t;
    let (spines, dir) = spine_gap(at, heading, nb.direction, shape.half_spine, heading);
    let depth = shape.margin - (spines - shape.width);
    Ok(if depth > 0.0 {
        (dir, depth, t)
    } else {
        (DVec2::ZERO, 0.0, 0.0)
    })
}

/// The bodies and the prediction the avoidance test uses.
#[derive(Debug, Clone, Copy)]
struct Shape {
    /// Body length nose to tail, m.
    length: f64,
    /// Body width, m.
    width: f64,
    /// Half the spine segment, m.
    half_spine: f64,
    /// Clearance kept between the bodies, m.
    margin: f64,
    /// Prediction horizon, s.
    horizon: f64,
}
