//! Contacts between runners: which bodies overlap now, and the **bump**
//! events (two runners' bodies first overlap).
//!
//! A body is a circle of the runner's body radius; the overlap test is
//! parry's circle-circle contact. A contact is counted once, at its first
//! tick; the pair must separate before it can bump again. Each heat's pairs
//! in contact are published in its [`RaceLog`] (`contacts`, `box_a < box_b`),
//! which is what the congestion detectors and a contact response read.
//! Pairs are only ever formed within a heat.

use super::components::{
    BoxNumber, Character, Congestion, CongestionEvent, EventKind, Heat, Kinematics, RaceClock, RaceLogs, RaceProgress,
    Runner, TrackEntity, TrackGeometry,
};
use super::field::ByHeat;
use bevy_ecs::prelude::*;
use glam::DVec2;
use parry2d::math::Pose;
use parry2d::query::details::contact_ball_ball;
use parry2d::shape::Ball;

/// Whether two bodies overlap now: parry circle-circle test on the centres'
/// offset `offset` (m) with radii `ra`, `rb` (m).
pub fn bodies_overlap(offset: DVec2, ra: f64, rb: f64) -> bool {
    let pose = Pose::translation(offset.x as f32, offset.y as f32);
    contact_ball_ball(&pose, &Ball::new(ra as f32), &Ball::new(rb as f32), 0.0).is_some_and(|c| c.dist < 0.0)
}

/// Finds the pairs in contact, logs each new contact as a bump and counts
/// it for both runners (in total and in the section each is in).
#[allow(clippy::type_complexity)]
pub fn detect_contacts(
    clock: Res<RaceClock>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    mut logs: ResMut<RaceLogs>,
    mut runners: Query<
        (
            &Heat,
            &BoxNumber,
            &Character,
            &Kinematics,
            &RaceProgress,
            &mut Congestion,
        ),
        With<Runner>,
    >,
    mut scratch: Local<ContactScratch>,
) {
    let sections = track.track.sections();
    let ContactScratch {
        field,
        contacts,
        bumped,
    } = &mut *scratch;
    field.rebuild(
        runners.iter().map(|(h, b, c, k, p, _)| Body {
            heat: h.0,
            box_number: b.0,
            position: k.position,
            radius: c.0.body_radius,
            distance: p.distance,
            section: p.section,
        }),
        |f| (f.heat, f.box_number),
    );
    // Pairs of one heat in contact now, in box order. Pairs farther apart
    // than their radii are cut before the parry test.
    contacts.clear();
    for group in field.heats() {
        for (i, a) in group.iter().enumerate() {
            for b in &group[i + 1..] {
                let offset = b.position - a.position;
                let reach = a.radius + b.radius;
                if offset.length_squared() < reach * reach && bodies_overlap(offset, a.radius, b.radius) {
                    contacts.push((a.heat, *a, *b));
                }
            }
        }
    }
    bumped.clear();
    for &(heat, a, b) in contacts.iter() {
        let log = &mut logs.0[heat];
        if !log.contacts.contains(&(a.box_number, b.box_number)) {
            log.push(CongestionEvent {
                tick: clock.tick,
                time: clock.time,
                kind: EventKind::Bump,
                box_a: a.box_number,
                box_b: Some(b.box_number),
                position: 0.5 * (a.position + b.position),
                distance: a.distance,
                section: sections[a.section].name,
                severity: 0.0,
            });
            bumped.extend([(heat, a.box_number), (heat, b.box_number)]);
        }
    }
    for log in &mut logs.0 {
        log.contacts.clear();
    }
    for &(heat, a, b) in contacts.iter() {
        logs.0[heat].contacts.push((a.box_number, b.box_number));
    }
    if bumped.is_empty() {
        return;
    }
    for (h, b, _, _, p, mut cong) in &mut runners {
        let new_bumps = bumped.iter().filter(|&&x| x == (h.0, b.0)).count() as u32;
        if new_bumps > 0 {
            cong.bumps += new_bumps;
            cong.by_section[p.section].bumps += new_bumps;
        }
    }
}

/// One runner's body as the contact test sees it.
#[derive(Debug, Clone, Copy)]
struct Body {
    heat: usize,
    box_number: usize,
    /// m.
    position: DVec2,
    /// Body radius, m.
    radius: f64,
    /// Distance run, m.
    distance: f64,
    section: usize,
}

/// Buffers [`detect_contacts`] reuses from tick to tick.
#[derive(Debug, Default)]
pub struct ContactScratch {
    field: ByHeat<Body>,
    /// `(heat, a, b)` of the pairs in contact now.
    contacts: Vec<(usize, Body, Body)>,
    /// `(heat, box)` of the runners in a new bump this tick.
    bumped: Vec<(usize, usize)>,
}
