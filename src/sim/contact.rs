//! Contacts between runners: bodies that touch exchange momentum, and the
//! **bump** events.
//!
//! A body is a capsule along the runner's heading, `model.body_length` nose
//! to tail and `model.body_width` wide (MODEL.md: side-by-side runners can
//! be centimetres apart, nose-to-tail ones a length apart; one circle would
//! overstate the lateral spacing). After the Euler step, [`resolve_contacts`]
//! tests the pairs of each heat: two capsules of one width overlap where
//! their spines (parry's segment closest points) come closer than that
//! width, and the line between those points is the contact normal (exact
//! for capsules, so no iterative GJK/EPA query). Two bodies
//! that overlap and approach along the contact normal `n̂` exchange the
//! impulse of a collision with restitution `e` (`model.contact_restitution`):
//!
//! `J = −(1 + e)·v_n / (1/m_a + 1/m_b)`, `Δv_a = −J/m_a·n̂`, `Δv_b = +J/m_b·n̂`,
//!
//! with `v_n = (v_b − v_a)·n̂ < 0` the relative normal speed, spread over
//! the contact's duration `model.contact_time` (each tick of contact
//! exchanges `dt / contact_time` of it, and undoes as much of the overlap:
//! bodies in a bump give a little, and a heading turns over the bump, not
//! in one tick); each then
//! loses `model.contact_speed_loss` times its `|Δv|` of forward speed (a
//! bump breaks the stride), its heading turns with its new velocity (a
//! bump may turn a runner faster than any limit), and the bodies are pushed
//! apart, shared by inverse mass. What that changed is the
//! `contact` column ([`ContactChange`]); the speed lost and the turn are
//! added to the runner's [`Forced`] (checks).
//!
//! Each heat's pairs within half a body width of touching are published in
//! [`Touching`]; [`log_bumps`] logs a **bump** (severity: `|v_n|`, m/s) when
//! a pair first overlaps, and the pair must come apart by more than that
//! half width before it can bump again. A bump adds to both runners' fall
//! hazard (see `sim::falls`). Pairs are only ever formed within a heat.

use super::components::{
    BoxNumber, Character, Congestion, CongestionEvent, EventKind, FallHazard, Forced, Heat, Kinematics, Landing,
    RaceClock, RaceLogs, RaceParams, RaceProgress, TrackEntity, TrackGeometry,
};
use super::factor::velocity_factor;
use super::field::{ByHeat, heat_slot};
use super::integrate::{Moving, turn_toward};
use crate::scenario::ModelSpec;
use crate::sim::body::half_spine;
use crate::sim::tolerance::SPINES_CROSS;
use crate::track::RunningLine;
use bevy_ecs::prelude::*;
use bevy_ecs::query::QueryData;
use glam::DVec2;
use parry2d::query::closest_points::closest_points_segment_segment_2d;
use parry2d::shape::SegmentPointLocation;

velocity_factor!(
    /// What contacts with other runners changed of the velocity this tick,
    /// m/s (zero unless the body touched another). Not a factor: recorded
    /// after the limits.
    ContactChange,
    "contact"
);

/// One pair of a heat near or in contact this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touch {
    /// Lower box of the pair.
    pub a: usize,
    /// Higher box.
    pub b: usize,
    /// Distance between the bodies, m (negative: overlapping by that much).
    pub gap: f64,
    /// Relative normal speed of approach before the impulse, m/s (≥ 0).
    pub severity: f64,
    /// Midpoint of the two centres, m.
    pub position: DVec2,
}

/// Each heat's pairs near or in contact this tick, indexed by heat.
#[derive(Resource, Debug, Clone, Default)]
pub struct Touching(pub Vec<Vec<Touch>>);

/// One runner's body as the contact test sees it.
#[derive(Debug, Clone, Copy)]
struct Body {
    heat: usize,
    box_number: usize,
    /// m.
    position: DVec2,
    /// m/s.
    velocity: DVec2,
    /// Unit heading.
    direction: DVec2,
    /// kg.
    mass: f64,
}

/// The distance between the spines of two bodies centred `offset` apart
/// (m, from the first to the second) along unit headings `ha`, `hb`, with
/// spine half-length `half` (m), and the unit normal from the first toward
/// the second: parry's segment closest points (f32, relative to the first
/// body, so centimetre-scale offsets keep ~1e-7 m), the centres' line where
/// the spines cross.
fn spine_contact(offset: DVec2, ha: DVec2, hb: DVec2, half: f64) -> (f64, DVec2) {
    let (a0, a1) = ((-ha * half).as_vec2(), (ha * half).as_vec2());
    let (b0, b1) = ((offset - hb * half).as_vec2(), (offset + hb * half).as_vec2());
    let (la, lb) = closest_points_segment_segment_2d((&a0, &a1), (&b0, &b1));
    let at = |p: glam::Vec2, q: glam::Vec2, l: SegmentPointLocation| match l {
        SegmentPointLocation::OnVertex(0) => p,
        SegmentPointLocation::OnVertex(_) => q,
        SegmentPointLocation::OnEdge([u, v]) => p * u + q * v,
    };
    let d = (at(b0, b1, lb) - at(a0, a1, la)).as_dvec2();
    let len = d.length();
    if len > SPINES_CROSS {
        (len, d / len)
    } else {
        (len, offset.try_normalize().unwrap_or(ha.perp()))
    }
}

/// A moving runner as the contact model reads it, and what it writes.
#[derive(QueryData)]
#[query_data(mutable)]
pub struct ContactRunner {
    heat: &'static Heat,
    box_number: &'static BoxNumber,
    character: &'static Character,
    kinematics: &'static mut Kinematics,
    landing: &'static mut Landing,
    contact_change: &'static mut ContactChange,
    forced: &'static mut Forced,
}

/// Finds the pairs in contact after the Euler step and resolves them.
pub fn resolve_contacts(
    params: Res<RaceParams>,
    clock: Res<RaceClock>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    mut touching: ResMut<Touching>,
    mut runners: Query<ContactRunner, Moving>,
    mut scratch: Local<ContactScratch>,
) {
    let m = &params.model;
    let ContactScratch { field, pushes } = &mut *scratch;
    for list in &mut touching.0 {
        list.clear();
    }
    field.rebuild(
        runners.iter().map(
            |ContactRunnerReadOnlyItem {
                 heat: h,
                 box_number: b,
                 character: c,
                 kinematics: k,
                 ..
             }| Body {
                heat: h.0,
                box_number: b.0,
                position: k.position,
                velocity: k.velocity,
                direction: k.direction,
                mass: c.0.mass,
            },
        ),
        |f| (f.heat, f.box_number),
    );
    pushes.clear();
    for group in field.heats() {
        find_contacts(group, m, clock.dt, &mut touching.0, pushes);
    }
    let line = track.track.line();
    for ContactRunnerItem {
        heat: h,
        box_number: b,
        character: _,
        kinematics: mut k,
        mut landing,
        contact_change: mut change,
        mut forced,
    } in &mut runners
    {
        let mine = pushes.iter().filter(|p| p.0 == (h.0, b.0));
        let (dv, dp) = mine.fold((DVec2::ZERO, DVec2::ZERO), |acc, p| (acc.0 + p.1, acc.1 + p.2));
        if dv == DVec2::ZERO && dp == DVec2::ZERO {
            change.0 = DVec2::ZERO;
            continue;
        }
        change.0 = take_push(&mut k, &mut landing, &mut forced, (dv, dp), m, clock.dt, line);
    }
}

/// A push into a pair, for each runner of it: `((heat, box), Δv m/s, Δp m)`.
type Push = ((usize, usize), DVec2, DVec2);

/// The pairs of `group` (one heat's bodies) near or touching: each pair
/// within the prediction distance is recorded in `touching` (its heat's
/// list); an overlapping pair gets its impulse (restitution
/// `contact_restitution`, spread over `contact_time`) and the overlap's
/// undoing, shared by inverse mass, as one push for each runner.
fn find_contacts(group: &[Body], m: &ModelSpec, dt: f64, touching: &mut Vec<Vec<Touch>>, pushes: &mut Vec<Push>) {
    let prediction = 0.5 * m.body_width;
    let reach = m.body_length + prediction;
    let half = half_spine(m.body_length, m.body_width);
    for (i, a) in group.iter().enumerate() {
        for b in &group[i + 1..] {
            let offset = b.position - a.position;
            if offset.length_squared() > reach * reach {
                continue;
            }
            // Two capsules of one width touch where their spines come
            // within that width: the gap and the normal are the spines'
            // closest points' (exact, no iterative contact query).
            // Spines that cross are pushed apart along the centres' line.
            let (spines, n) = spine_contact(offset, a.direction, b.direction, half);
            let gap = spines - m.body_width;
            if gap >= prediction {
                continue;
            }
            let v_n = (b.velocity - a.velocity).dot(n);
            let list = heat_slot(touching, a.heat, Vec::new());
            list.push(Touch {
                a: a.box_number,
                b: b.box_number,
                gap,
                severity: if gap < 0.0 { (-v_n).max(0.0) } else { 0.0 },
                position: a.position + 0.5 * offset,
            });
            if gap >= 0.0 {
                continue;
            }
            let (wa, wb) = (1.0 / a.mass, 1.0 / b.mass);
            // A share of the impulse that resolves the approach, and of
            // the overlap, each tick of the contact's duration.
            let share = (dt / m.contact_time).min(1.0);
            let j = if v_n < 0.0 {
                -(1.0 + m.contact_restitution) * v_n / (wa + wb) * share
            } else {
                0.0
            };
            // The overlap is undone along the normal, shared by inverse mass.
            let depth = -gap * share;
            pushes.push(((a.heat, a.box_number), -n * (j * wa), -n * (depth * wa / (wa + wb))));
            pushes.push(((b.heat, b.box_number), n * (j * wb), n * (depth * wb / (wa + wb))));
        }
    }
}

/// A runner takes its pushes' sum `(Δv, Δp)`: the velocity change (less
/// `contact_speed_loss` of its size along the heading), the heading turned
/// onto the new velocity (counted as a forced swerve, the speed lost as
/// forced braking), and the position moved (its track coordinates with
/// it). Returns the change of velocity, m/s.
fn take_push(
    k: &mut Kinematics,
    landing: &mut Landing,
    forced: &mut Forced,
    (dv, dp): (DVec2, DVec2),
    m: &ModelSpec,
    dt: f64,
    line: &RunningLine,
) -> DVec2 {
    let before = k.velocity;
    let mut velocity = before + dv;
    velocity -= k.direction * (m.contact_speed_loss * dv.length()).min(velocity.dot(k.direction).max(0.0));
    let speed = velocity.length();
    if let Some((heading, direction, turn)) = turn_toward(k.heading, k.direction, velocity, f64::INFINITY) {
        k.heading = heading;
        k.direction = direction;
        k.yaw_rate += turn / dt;
        forced.swerve += turn / dt;
    }
    forced.braking += (k.speed - speed).max(0.0);
    k.speed = speed;
    k.velocity = k.direction * speed;
    if dp != DVec2::ZERO {
        k.position += dp;
        if let Some((coord, track_direction)) = line.project_near(k.position, landing.coord.s) {
            landing.coord = coord;
            landing.track_direction = track_direction;
        }
    }
    k.velocity - before
}

/// A runner as the bump log reads it, and its congestion and hazard to write.
#[derive(QueryData)]
#[query_data(mutable)]
pub struct BumpingRunner {
    heat: &'static Heat,
    box_number: &'static BoxNumber,
    kinematics: &'static Kinematics,
    race_progress: &'static RaceProgress,
    congestion: &'static mut Congestion,
    fall_hazard: &'static mut FallHazard,
}

/// Logs a bump for each pair that first overlaps this tick (in heat and
/// box order, at the lower box's place) and keeps each heat's pairs in
/// contact (within half a body width) in its log; a bump counts for both
/// runners and adds to their fall hazard.
pub fn log_bumps(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    touching: Res<Touching>,
    mut logs: ResMut<RaceLogs>,
    mut runners: Query<BumpingRunner>,
    mut scratch: Local<BumpScratch>,
) {
    let sections = track.track.sections();
    let BumpScratch { bumped, places } = &mut *scratch;
    new_bumps(&touching, &mut logs, bumped);
    if bumped.is_empty() {
        return;
    }
    places.clear();
    places.extend(runners.iter().map(|r| {
        (
            (r.heat.0, r.box_number.0),
            (r.race_progress.distance, r.race_progress.section),
        )
    }));
    for &(heat, t) in bumped.iter() {
        let Some(&(_, (distance, section))) = places.iter().find(|x| x.0 == (heat, t.a)) else {
            continue;
        };
        logs.0[heat].push(CongestionEvent {
            tick: clock.tick,
            time: clock.time,
            kind: EventKind::Bump,
            box_a: t.a,
            box_b: Some(t.b),
            position: t.position,
            distance,
            section: sections[section].name,
            severity: t.severity,
        });
    }
    let (scale, fall_speed) = (params.model.fall_bump_scale, params.model.fall_min_speed);
    for BumpingRunnerItem {
        heat: h,
        box_number: b,
        kinematics: k,
        race_progress: p,
        congestion: mut cong,
        fall_hazard: mut hazard,
    } in &mut runners
    {
        let mine = bumped
            .iter()
            .filter(|(heat, t)| *heat == h.0 && (t.a == b.0 || t.b == b.0));
        for (_, t) in mine {
            cong.bumps += 1;
            // Where the bump is logged (runner `a`'s section) for both
            // runners: a pair across a section boundary once counted it in
            // two sections, half a bump each, lost to the per-race halving.
            let section = places.iter().find(|x| x.0 == (h.0, t.a)).map_or(p.section, |x| x.1.1);
            cong.by_section[section].bumps += 1;
            // A bump can bring a runner down only at speed.
            if k.speed >= fall_speed {
                hazard.add(1.0 - (-(t.severity / scale).powi(2)).exp());
            }
        }
    }
}

/// The pairs of each heat that overlap this tick and were not in contact
/// (into `bumped`, with their heat), and each heat's pairs in contact
/// updated: a pair stays in contact while it overlaps, or stays near
/// (within half a body width) after it has overlapped.
fn new_bumps(touching: &Touching, logs: &mut RaceLogs, bumped: &mut Vec<(usize, Touch)>) {
    bumped.clear();
    for (heat, log) in logs.0.iter().enumerate() {
        let touches = touching.0.get(heat).map_or(&[][..], Vec::as_slice);
        bumped.extend(
            touches
                .iter()
                .filter(|t| t.gap < 0.0 && !log.contacts.contains(&(t.a, t.b)))
                .map(|t| (heat, *t)),
        );
    }
    for (heat, log) in logs.0.iter_mut().enumerate() {
        let touches = touching.0.get(heat).map_or(&[][..], Vec::as_slice);
        let before = std::mem::take(&mut log.contacts);
        log.contacts.extend(
            touches
                .iter()
                .filter(|t| t.gap < 0.0 || before.contains(&(t.a, t.b)))
                .map(|t| (t.a, t.b)),
        );
    }
}

/// Buffers [`log_bumps`] reuses from tick to tick.
#[derive(Debug, Default)]
pub struct BumpScratch {
    /// `(heat, pair)` of the pairs that first overlap this tick.
    bumped: Vec<(usize, Touch)>,
    /// `((heat, box), (distance m, section))` of every runner.
    places: Vec<((usize, usize), (f64, usize))>,
}

/// Buffers [`resolve_contacts`] reuses from tick to tick.
#[derive(Debug, Default)]
pub struct ContactScratch {
    field: ByHeat<Body>,
    /// `((heat, box), Δv m/s, Δp m)` for each runner in each contact.
    pushes: Vec<Push>,
}
