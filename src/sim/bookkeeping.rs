//! Race bookkeeping after the state has moved: sections, top speeds,
//! finishes, and the congestion events (bumps and checks).
//!
//! - **Finish**: a runner's finish time is interpolated linearly to the
//!   fraction of the tick at which its distance run crossed the race
//!   distance.
//! - **Bump**: two runners' collision circles overlap (parry circle-circle
//!   test). A contact is counted once, at its first tick; the pair must
//!   separate before it can bump again.
//! - **Check**: a runner whose speed fell by more than
//!   `check_speed_drop` within the last `check_window` while the avoidance
//!   factor did at least half of that braking. Counted once per episode:
//!   the runner must recover to within half the threshold of its recent
//!   speed before another check can count.
//!
//! Each heat keeps its own log; pairs are only ever formed within a heat.

use super::components::{
    BoxNumber, Character, Congestion, CongestionEvent, EventKind, Heat, Kinematics, RaceClock, RaceLogs, RaceParams,
    RaceProgress, Runner, TrackEntity, TrackGeometry,
};
use super::factors::{AvoidanceFactor, bodies_overlap};
use super::field::ByHeat;
use bevy_ecs::prelude::*;
use glam::DVec2;

/// Clears the per-tick event lists and advances the clock.
pub fn begin_tick(mut clock: ResMut<RaceClock>, mut logs: ResMut<RaceLogs>) {
    clock.tick += 1;
    clock.time = clock.tick as f64 * clock.dt;
    for log in &mut logs.0 {
        log.events.clear();
    }
}

/// Updates sections, top speeds and finish times.
pub fn track_progress(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    mut logs: ResMut<RaceLogs>,
    mut runners: Query<(&Heat, &Kinematics, &mut RaceProgress), With<Runner>>,
    mut finished: Local<Vec<Option<bool>>>,
) {
    let track = &track.track;
    // Per heat: `None` without runners (a heat already taken out), else
    // whether all of its runners have finished.
    finished.clear();
    finished.resize(logs.0.len(), None);
    for (heat, k, mut p) in &mut runners {
        p.section = track.section_index_at(p.s);
        p.top_speed = p.top_speed.max(k.speed);
        if p.finish_time.is_none() {
            p.max_abs_yaw_rate = p.max_abs_yaw_rate.max(k.yaw_rate.abs());
        }
        if p.finish_time.is_none() && p.distance >= params.distance {
            let run = p.distance - p.previous_distance;
            let frac = if run > 0.0 {
                (params.distance - p.previous_distance) / run
            } else {
                1.0
            };
            p.finish_time = Some(clock.time - clock.dt + frac.clamp(0.0, 1.0) * clock.dt);
        }
        let all = finished[heat.0].get_or_insert(true);
        *all &= p.finish_time.is_some();
    }
    for (log, all) in logs.0.iter_mut().zip(finished.iter()) {
        if *all == Some(true) && log.all_finished_at.is_none() {
            log.all_finished_at = Some(clock.time);
        }
    }
}

/// Detects bumps and checks.
#[allow(clippy::type_complexity)]
pub fn congestion(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    mut logs: ResMut<RaceLogs>,
    mut runners: Query<
        (
            &Heat,
            &BoxNumber,
            &Character,
            &Kinematics,
            &RaceProgress,
            &AvoidanceFactor,
            &mut Congestion,
        ),
        With<Runner>,
    >,
    mut scratch: Local<CongestionScratch>,
) {
    let track = &track.track;
    let CongestionScratch {
        field,
        contacts,
        bumped,
        checks,
    } = &mut *scratch;
    field.rebuild(
        runners.iter().map(|(h, b, c, k, p, _, _)| FieldEntry {
            heat: h.0,
            box_number: b.0,
            position: k.position,
            radius: c.0.body_radius,
            distance: p.distance,
            section: p.section,
        }),
        |f| (f.heat, f.box_number),
    );

    // Bumps: pairs of one heat in contact now, in box order. Pairs farther
    // apart than their radii are cut before the parry test.
    contacts.clear();
    for group in field.heats() {
        for (i, a) in group.iter().enumerate() {
            for b in &group[i + 1..] {
                let offset = b.position - a.position;
                let reach = a.radius + b.radius;
                if offset.length_squared() < reach * reach && bodies_overlap(offset, a.radius, b.radius) {
                    contacts.push((a.heat, a.box_number, b.box_number));
                }
            }
        }
    }
    bumped.clear();
    for &(heat, a, b) in contacts.iter() {
        let log = &mut logs.0[heat];
        if !log.contacts.contains(&(a, b)) {
            let find = |n: usize| field.heat(heat).iter().find(|f| f.box_number == n);
            let fa = find(a).expect("a is in the field");
            let fb = find(b).expect("b is in the field");
            log.events.push(CongestionEvent {
                tick: clock.tick,
                time: clock.time,
                kind: EventKind::Bump,
                box_a: a,
                box_b: Some(b),
                position: 0.5 * (fa.position + fb.position),
                distance: fa.distance,
                section: track.sections()[fa.section].name,
            });
            log.bumps += 1;
            bumped.extend([(heat, a), (heat, b)]);
        }
    }
    for log in &mut logs.0 {
        log.contacts.clear();
    }
    for &(heat, a, b) in contacts.iter() {
        logs.0[heat].contacts.push((a, b));
    }

    // Checks, one runner at a time, then sorted into heat and box order.
    let m = &params.model;
    let window = ((m.check_window / clock.dt).round() as usize).max(1);
    checks.clear();
    for (h, b, _, k, p, avoid, mut cong) in &mut runners {
        let new_bumps = bumped.iter().filter(|&&x| x == (h.0, b.0)).count() as u32;
        cong.bumps += new_bumps;
        cong.by_section[p.section.min(3)][0] += new_bumps;
        if !k.started {
            continue;
        }
        let braking = (-avoid.0.dot(k.direction)).max(0.0);
        cong.window.push_back((k.speed, braking));
        cong.braked += braking;
        if cong.window.len() > window
            && let Some((_, old)) = cong.window.pop_front()
        {
            cong.braked -= old;
        }
        // A check needs the avoidance factor to have braked by at least
        // half the threshold within the window; most ticks stop here.
        if !cong.in_check && cong.braked < 0.5 * m.check_speed_drop {
            continue;
        }
        let peak = cong.window.iter().map(|w| w.0).fold(0.0, f64::max);
        let drop = peak - k.speed;
        if cong.in_check {
            if drop < 0.5 * m.check_speed_drop {
                cong.in_check = false;
            }
        } else if drop > m.check_speed_drop && cong.braked >= 0.5 * drop {
            cong.in_check = true;
            cong.checks += 1;
            cong.by_section[p.section.min(3)][1] += 1;
            checks.push((
                h.0,
                CongestionEvent {
                    tick: clock.tick,
                    time: clock.time,
                    kind: EventKind::Check,
                    box_a: b.0,
                    box_b: None,
                    position: k.position,
                    distance: p.distance,
                    section: track.sections()[p.section].name,
                },
            ));
        }
    }
    checks.sort_by_key(|(heat, e)| (*heat, e.box_a));
    for (heat, event) in checks.drain(..) {
        let log = &mut logs.0[heat];
        log.checks += 1;
        log.events.push(event);
    }
}

/// One runner as the congestion detector sees it.
#[derive(Debug, Clone, Copy)]
struct FieldEntry {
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

/// Buffers [`congestion`] reuses from tick to tick.
#[derive(Debug, Default)]
pub struct CongestionScratch {
    field: ByHeat<FieldEntry>,
    /// `(heat, box_a, box_b)` of the pairs in contact now.
    contacts: Vec<(usize, usize, usize)>,
    /// `(heat, box)` of the runners in a new bump this tick.
    bumped: Vec<(usize, usize)>,
    checks: Vec<(usize, CongestionEvent)>,
}
