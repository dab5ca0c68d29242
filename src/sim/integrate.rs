//! The integrator: from the summed velocity to the new state, as small
//! chained systems ([`IntegrateSystems`], in the style of avian's
//! integrator), each doing one job. Before them, at the start of the tick,
//! [`start_runners`] lets a runner whose reaction time has passed leave its
//! box: it gets the [`Running`] marker, so this tick's factors and
//! integrator act on it.
//!
//! 1. [`apply_limits`]: the summed velocity `V` (paper eq. 1) is limited.
//!    **Grip** first: what the runner's own legs do this tick, the
//!    acceleration `a = (V − v)/dt`, stays inside the friction circle of the
//!    surface under it, `|a − g_s| ≤ μ·g·cos θ` (`μ` = `model.grip`, `θ` the
//!    bank angle, `g_s = g·cos θ·N_h` the down-slope part of gravity in the
//!    horizontal plane, `N_h` the surface normal's horizontal part): turning,
//!    braking, swerving and pushing share one budget, so a runner on a bend
//!    at speed has little left to dodge with and one entering a bend too
//!    fast is carried wide. The forward push alone may reach the higher
//!    pitch limit `model.drive·g` (an ellipse: claws in the sand hold a
//!    straight push better than a sideways slide). Then the heading change is limited to
//!    `±max_yaw_rate·min(1, v/turn_speed)·dt` rad (no pivoting at a
//!    standstill) and the speed to `[min_speed, speed_cap_ratio·v_top]` m/s.
//!    What the limits changed is [`LimitsChange`] (m/s). A [`Fallen`]
//!    runner instead slides to a stop at `μ·g` ([`slide_fallen`]);
//! 2. [`euler_step`]: explicit Euler (paper eq. 19), `p += v·dt`, and where
//!    that lands on the track ([`Landing`]);
//! 3. contacts (`sim::contact`): bodies that touch exchange momentum;
//! 4. [`solid_rails`]: a runner whose body would cross the inside rail or
//!    the fence is put back against it and loses the velocity component
//!    into it, turning along the rail within the same hard limit; what that
//!    changed is [`RailsChange`] (m/s);
//! 5. [`track_progress_step`]: the running-line coordinates, the distance
//!    run and the length of the path run.
//!
//! So for every running runner and tick, the velocity after the tick is
//! exactly `v + Σ factors + limits + contact + rails` (up to rounding): the
//! columns of `runners.csv` add up to the change of velocity.
//!
//! A non-finite velocity, or a step off the track, stops the race: the
//! fault is stored in [`RuntimeFault`] with the tick and the runner, and the
//! driver names the factor that produced it.

use super::components::{
    Character, Fallen, Heat, Kinematics, Landing, RaceClock, RaceParams, RaceProgress, ReflexSum, Runner, Running,
    Senses, TickStart, TrackEntity, TrackGeometry, VelocitySum,
};
use super::factor::velocity_factor;
use super::factors::G;
use super::fence::FenceTouch;
use super::tolerance::{DIRECTION_MIN_SPEED, TIME_EPSILON};
use crate::angle::{signed_angle, turn};
use bevy_ecs::prelude::*;
use bevy_ecs::query::QueryData;
use bevy_ecs::schedule::SystemSet;
use glam::DVec2;

velocity_factor!(
    /// What the reducer's limits (turn rate, speed range) changed of the
    /// summed velocity this tick, m/s. Not a factor: recorded after them.
    LimitsChange,
    "limits"
);

velocity_factor!(
    /// What the solid rails changed of the limited velocity this tick, m/s
    /// (zero unless the runner's body met the rail or the fence).
    RailsChange,
    "rails"
);

/// The ordered steps of the integrator, chained in `sim::tick_schedule`.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IntegrateSystems {
    /// Grip, turn-rate and speed limits on the summed velocity (and the
    /// fallen runners' slide).
    Limits,
    /// Explicit Euler and the landing point on the track.
    Step,
    /// Bodies in contact exchange momentum (`sim::contact`).
    Contact,
    /// The inside rail and the fence are solid.
    Rails,
    /// Running-line coordinates and distance run.
    Progress,
}

/// A runtime fault found by the integrator.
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

impl RuntimeFault {
    /// The `box_number` of a fault of the lure, not of a runner.
    pub const LURE: usize = 0;

    /// Records a fault; of several in one tick the lowest heat and box is
    /// kept, whatever the query order.
    pub(super) fn report(&mut self, tick: u64, heat: usize, box_number: usize, what: String) {
        if self
            .fault
            .as_ref()
            .is_none_or(|f| (heat, box_number) < (f.heat, f.box_number))
        {
            self.fault = Some(Fault {
                tick,
                heat,
                box_number,
                what,
            });
        }
    }
}

/// A runner still in its box.
type InBox = (With<Runner>, Without<Running>, Without<Fallen>);

/// A runner that moves this tick: running, or fallen and sliding.
pub type Moving = Or<(With<Running>, With<Fallen>)>;

/// Starts the runners whose reaction time has passed by the start of this
/// tick: the boxes open at t = 0 and a runner leaves `reaction_time` later,
/// so its first step is the first tick that begins at or after that time.
pub fn start_runners(
    clock: Res<RaceClock>,
    mut commands: Commands,
    mut runners: Query<(Entity, &Character, &mut Kinematics), InBox>,
) {
    let tick_start = (clock.tick - 1) as f64 * clock.dt;
    for (entity, Character(c), mut k) in &mut runners {
        if tick_start + TIME_EPSILON >= c.reaction_time {
            k.start_time = c.reaction_time;
            commands.entity(entity).insert(Running);
        }
    }
}

/// A running runner as the limits read it (its sum of factors and the
/// reflexes' part of it: the integrator names no factor, each factor's
/// [`FactorKind`](crate::sim::FactorKind) decides), and what they write.
#[derive(QueryData)]
#[query_data(mutable)]
pub struct LimitedRunner {
    heat: &'static Heat,
    character: &'static Character,
    velocity_sum: &'static VelocitySum,
    senses: &'static Senses,
    reflex_sum: &'static ReflexSum,
    kinematics: &'static mut Kinematics,
    tick_start: &'static mut TickStart,
    limits_change: &'static mut LimitsChange,
}

/// Limits the summed velocity: the heading turns toward it by at most the
/// hard turn limit, the speed is clamped to the runner's range.
pub fn apply_limits(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    mut fault: ResMut<RuntimeFault>,
    mut runners: Query<LimitedRunner, With<Running>>,
) {
    let m = &params.model;
    for LimitedRunnerItem {
        heat,
        character: Character(c),
        velocity_sum: sum,
        senses,
        reflex_sum,
        kinematics: mut k,
        tick_start: mut start,
        limits_change: mut change,
    } in &mut runners
    {
        let wanted = sum.0;
        if !wanted.is_finite() {
            fault.report(clock.tick, heat.0, c.box_number, format!("velocity sum {wanted}"));
            continue;
        }
        // The line first, at the gait's jerk limit; then the reflexes (the
        // dodges of others and of the rail, the ground's pushes: camber,
        // stride variation, and any factor of one's own declared `Reflex`)
        // on top, the total within the grip.
        let reflex = reflex_sum.0;
        let (line, line_lateral) = within_gait(wanted - reflex, &k, m.lateral_jerk_limit, clock.dt);
        let grip = Grip {
            mu: m.grip,
            drive: m.drive,
        };
        let v = within_grip(
            k.velocity,
            line + reflex,
            k.direction,
            senses.surface_normal,
            grip,
            clock.dt,
        );
        let max_turn = m.max_yaw_rate * (k.speed / m.turn_speed).min(1.0) * clock.dt;
        *start = TickStart {
            heading: k.heading,
            direction: k.direction,
            max_turn,
        };
        let raw = v.length();
        let (heading, direction) =
            turn_toward(k.heading, k.direction, v, max_turn).map_or((k.heading, k.direction), |(h, d, _)| (h, d));
        let speed = raw.clamp(params.min_speed, m.speed_cap_ratio * c.top_speed);
        let velocity = direction * speed;
        change.0 = velocity - wanted;
        k.lateral_accel = (velocity - k.velocity).dot(k.direction.perp()) / clock.dt;
        k.line_lateral_accel = line_lateral;
        k.yaw_rate = (heading - k.heading) / clock.dt;
        k.heading = heading;
        k.direction = direction;
        k.speed = speed;
        k.velocity = velocity;
    }
}

/// The velocity the legs can reach toward `wanted` from `v` (m/s) in one
/// tick of `dt` s on a surface of unit normal `normal`, for a runner
/// heading along the unit vector `ahead`: the acceleration kept inside the
/// friction ellipse centred on the down-slope part of gravity `g_s`,
/// `(a_f/(μ_d·g·cos θ))² + (a_s/(μ·g·cos θ))² ≤ 1`, where `a_f` is the
/// forward push of `a − g_s` (along `ahead`, when positive), `a_s` the
/// rest, `μ` = `model.grip` and `μ_d` = `model.drive` (the pitch limit of
/// the push, at least `μ`). Braking and turning keep the circle of radius
/// `μ·g·cos θ`; an over-limit acceleration is scaled back along itself.
fn within_grip(v: DVec2, wanted: DVec2, ahead: DVec2, normal: glam::DVec3, grip: Grip, dt: f64) -> DVec2 {
    let cos = normal.z;
    let slope = DVec2::new(normal.x, normal.y) * (G * cos);
    let a = (wanted - v) / dt;
    let own = a - slope;
    let side_limit = grip.mu * G * cos;
    let forward = own.dot(ahead);
    let side = own - ahead * forward;
    let drive_limit = if forward > 0.0 {
        grip.drive.max(grip.mu) * G * cos
    } else {
        side_limit
    };
    let reach = (forward / drive_limit).powi(2) + side.length_squared() / (side_limit * side_limit);
    if reach <= 1.0 {
        wanted
    } else {
        v + (slope + own / reach.sqrt()) * dt
    }
}

/// The two grip coefficients of [`within_grip`], dimensionless.
#[derive(Debug, Clone, Copy)]
struct Grip {
    /// The sliding grip, `model.grip`.
    mu: f64,
    /// The push's pitch limit, `model.drive`.
    drive: f64,
}

/// The velocity `v` (m/s) toward which the runner's own lateral
/// acceleration may move this tick, and that lateral acceleration (m/s²):
/// the lateral part (across the heading `ĥ` of `k`) of `a = (v − v₀)/dt`
/// kept within `J·dt` of last tick's [`Kinematics::line_lateral_accel`]
/// (`J` = `model.lateral_jerk_limit`, m/s³). The forward part is left as it
/// is: a dog leans into a bend over strides while its drive goes on.
fn within_gait(v: DVec2, k: &Kinematics, jerk: f64, dt: f64) -> (DVec2, f64) {
    let left = k.direction.perp();
    let lateral = (v - k.velocity).dot(left) / dt;
    let step = jerk * dt;
    let last = k.line_lateral_accel;
    let kept = lateral.clamp(last - step, last + step);
    (v + left * ((kept - lateral) * dt), kept)
}

/// A fallen runner slides to a stop: its speed falls at `μ·g` (the grip of
/// a body on the surface) along its heading; the change is its `limits`
/// column.
pub fn slide_fallen(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    mut runners: Query<(&mut Kinematics, &mut TickStart, &mut LimitsChange), With<Fallen>>,
) {
    let loss = params.model.grip * G * clock.dt;
    for (mut k, mut start, mut change) in &mut runners {
        let before = k.velocity;
        // A sliding body turns along a rail it meets without a limit.
        *start = TickStart {
            heading: k.heading,
            direction: k.direction,
            max_turn: std::f64::consts::PI,
        };
        k.speed = (k.speed - loss).max(0.0);
        k.velocity = k.direction * k.speed;
        k.yaw_rate = 0.0;
        // The slide is recorded with the limits: no factor acts on it.
        change.0 = k.velocity - before;
    }
}

/// Explicit Euler, `p += v·dt`, and the track coordinates of the new
/// position (projected from the segment under the old one).
pub fn euler_step(
    clock: Res<RaceClock>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    mut fault: ResMut<RuntimeFault>,
    mut runners: Query<(&Heat, &Character, &RaceProgress, &mut Kinematics, &mut Landing), Moving>,
) {
    let line = track.track.line();
    for (heat, Character(c), progress, mut k, mut landing) in &mut runners {
        let position = k.position + k.velocity * clock.dt;
        let Some((coord, track_direction)) = line.project_near(position, progress.s) else {
            fault.report(
                clock.tick,
                heat.0,
                c.box_number,
                format!("left the track at {position}"),
            );
            continue;
        };
        *landing = Landing {
            from: k.position,
            coord,
            track_direction,
        };
        k.position = position;
    }
}

/// A moving runner as the solid rails read it, and what they write.
#[derive(QueryData)]
#[query_data(mutable)]
pub struct RailedRunner {
    character: &'static Character,
    fence_touch: &'static mut FenceTouch,
    tick_start: &'static TickStart,
    kinematics: &'static mut Kinematics,
    landing: &'static mut Landing,
    rails_change: &'static mut RailsChange,
}

/// The inside rail and the fence are solid: a body past either is put back
/// against it and loses its velocity into it.
pub fn solid_rails(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    mut runners: Query<RailedRunner, Moving>,
) {
    let line = track.track.line();
    let width = track.track.width();
    for RailedRunnerItem {
        character: Character(c),
        fence_touch: mut touch,
        tick_start: start,
        kinematics: mut k,
        mut landing,
        rails_change: mut change,
    } in &mut runners
    {
        let (lo, hi) = (c.body_radius, width - c.body_radius);
        let n = landing.coord.n;
        if (lo..=hi).contains(&n) {
            change.0 = DVec2::ZERO;
            continue;
        }
        landing.coord.n = n.clamp(lo, hi);
        k.position = line.to_world(landing.coord);
        let outward = -landing.track_direction.perp();
        let at_fence = n > hi;
        let into = if at_fence { outward } else { -outward };
        let before = k.velocity;
        let push = before.dot(into);
        if push > 0.0 {
            let along = before - into * push;
            // Meeting the fence costs speed as a bump does (`sim::fence`).
            let loss = if at_fence {
                touch.now = Some(push);
                params.model.contact_speed_loss * push
            } else {
                0.0
            };
            let speed = (along.length() - loss).max(0.0);
            // Sliding along a rail turns the runner with it, but no faster
            // than the hard turn-rate limit.
            if let Some((heading, direction, _)) = turn_toward(start.heading, start.direction, along, start.max_turn) {
                k.yaw_rate = (heading - start.heading) / clock.dt;
                k.heading = heading;
                k.direction = direction;
            }
            k.speed = speed;
            k.velocity = k.direction * speed;
        }
        change.0 = k.velocity - before;
    }
}

/// Commits the landing point: running-line `s`, rail offset, the
/// distance run (the change of `s`, unwrapped across the lap) and, until the
/// finish, the length of the path actually run.
pub fn track_progress_step(
    track: Single<&TrackGeometry, With<TrackEntity>>,
    mut runners: Query<(&Kinematics, &Landing, &mut RaceProgress), Moving>,
) {
    let line = track.track.line();
    for (k, landing, mut progress) in &mut runners {
        if progress.finish_time.is_none() {
            progress.path_length += k.position.distance(landing.from);
        }
        let ds = line.unwrap_ds(landing.coord.s - progress.s);
        progress.s = landing.coord.s;
        progress.track_direction = landing.track_direction;
        progress.rail_offset = landing.coord.n;
        progress.previous_distance = progress.distance;
        progress.distance += ds;
    }
}

/// Where a runner heading `heading` (rad, unit vector `dir`) points once
/// it moves at `velocity` (m/s): turned toward the velocity by at most
/// `max_turn` rad (`f64::INFINITY`: all the way), as `(heading, unit
/// direction, turn)` (rad, -, rad); `None` at or below
/// [`DIRECTION_MIN_SPEED`], where the direction of a near-zero velocity is
/// noise and the runner keeps its own. The one rule for the reducer's
/// limits, a slide along a rail and a contact's push; the caller sets the
/// velocity to the direction times its speed.
pub fn turn_toward(heading: f64, dir: DVec2, velocity: DVec2, max_turn: f64) -> Option<(f64, DVec2, f64)> {
    let speed = velocity.length();
    (speed > DIRECTION_MIN_SPEED).then(|| limited_turn(heading, dir, velocity / speed, max_turn))
}

/// Turns heading `heading` (rad, unit vector `dir`) toward unit vector
/// `wanted` by at most `max_turn` rad; returns the new heading, its unit
/// vector (exactly `wanted` when within the limit) and the turn.
fn limited_turn(heading: f64, dir: DVec2, wanted: DVec2, max_turn: f64) -> (f64, DVec2, f64) {
    let delta = signed_angle(dir, wanted);
    if delta.abs() <= max_turn {
        (heading + delta, wanted, delta)
    } else {
        let step = max_turn.copysign(delta);
        (heading + step, turn(dir, step), step)
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, parse_str};
    use crate::sim::{FactorRegistry, Race};
    use glam::DVec2;

    /// Runs `race` to its end and checks, for every runner and tick, that
    /// the recorded columns (factors, limits, contact, rails) add up to the
    /// tick's change of velocity; returns how many runner-ticks the limits,
    /// the contacts and the rails changed something (m/s beyond rounding).
    fn columns_add_up(mut race: Race) -> (usize, usize, usize) {
        let names: Vec<&str> = race.world().resource::<FactorRegistry>().names().collect();
        let column = |name: &str| names.iter().position(|&n| n == name).expect("a column");
        let (limits, contact, rails) = (column("limits"), column("contact"), column("rails"));
        let mut before: Vec<DVec2> = race.snapshot().runners.iter().map(|r| r.velocity).collect();
        let (mut limited, mut touched, mut railed) = (0, 0, 0);
        while race.step().expect("the race runs") {
            let snap = race.snapshot();
            for (r, v0) in snap.runners.iter().zip(&mut before) {
                let sum: DVec2 = *v0 + r.factors.iter().copied().sum::<DVec2>();
                let gap = (sum - r.velocity).length();
                assert!(
                    gap < 1e-9,
                    "tick {} box {}: columns miss by {gap} m/s",
                    snap.tick,
                    r.box_number
                );
                limited += usize::from(r.factors[limits].length() > 1e-9);
                touched += usize::from(r.factors[contact].length() > 1e-9);
                railed += usize::from(r.factors[rails].length() > 1e-9);
                *v0 = r.velocity;
            }
        }
        (limited, touched, railed)
    }

    #[test]
    fn a_tick_s_columns_add_up_to_its_change_of_velocity() {
        let s = parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME).expect("default is valid");
        let (limited, touched, _) = columns_add_up(Race::new(&s));
        assert!(limited > 0, "the limits never acted");
        assert!(touched > 0, "no runner touched another");
        // A crowded start of railers without the rail's push (v6 left out:
        // its push and its stop before the rail), aiming hard at the lure's
        // path: the rails column is exercised too.
        let mut crowded = crate::scenario::crowded_start();
        crowded.simulation.factors_off = vec!["rail_avoidance".into()];
        crowded.model.lane_change = 1.0;
        crowded.runners.styles = crate::scenario::StyleShares {
            railer: 1.0,
            middle: 0.0,
            wide: 0.0,
        };
        let (_, _, railed) = columns_add_up(Race::new(&crowded));
        assert!(railed > 0, "no runner met the rails");
    }
}
