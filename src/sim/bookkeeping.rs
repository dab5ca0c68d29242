//! Race bookkeeping after the state has moved: sections, top speeds,
//! finishes, and the checks (bumps are found with the contacts, in
//! `sim::contact`).
//!
//! - **Finish**: a runner's finish time is interpolated linearly to the
//!   fraction of the tick at which its distance run crossed the race
//!   distance.
//! - **Check**: a runner whose speed fell by more than
//!   `check_speed_drop` within the last `check_window` while its own
//!   braking (the [`Braking`] its avoidance published) did at least
//!   `check_braking_share` of that drop. Counted once per episode: the
//!   runner must recover to within `check_recovery_share` of the threshold
//!   of its recent speed before another check can count.
//!
//! Each heat keeps its own log.

use super::components::{
    BoxNumber, Braking, Congestion, CongestionEvent, EventKind, Heat, Kinematics, RaceClock, RaceLogs, RaceParams,
    RaceProgress, Runner, Running, TrackEntity, TrackGeometry,
};
use bevy_ecs::prelude::*;

/// Clears the per-tick event lists and advances the clock.
pub fn begin_tick(mut clock: ResMut<RaceClock>, mut logs: ResMut<RaceLogs>) {
    clock.tick += 1;
    clock.time = clock.tick as f64 * clock.dt;
    for log in &mut logs.0 {
        log.events.clear();
    }
}

/// Updates sections, top speeds and finish times.
pub fn sections_and_finishes(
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

/// Detects checks: sustained speed drops the runner's own braking caused.
#[allow(clippy::type_complexity)]
pub fn detect_checks(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    mut logs: ResMut<RaceLogs>,
    mut runners: Query<(&Heat, &BoxNumber, &Kinematics, &RaceProgress, &Braking, &mut Congestion), With<Running>>,
    mut checks: Local<Vec<(usize, CongestionEvent)>>,
) {
    let sections = track.track.sections();
    let m = &params.model;
    let window = ((m.check_window / clock.dt).round() as usize).max(1);
    let recovered = m.check_recovery_share * m.check_speed_drop;
    // One runner at a time, then sorted into heat and box order.
    checks.clear();
    for (h, b, k, p, braking, mut cong) in &mut runners {
        cong.window.push_back((k.speed, braking.0));
        cong.braked += braking.0;
        if cong.window.len() > window
            && let Some((_, old)) = cong.window.pop_front()
        {
            cong.braked -= old;
        }
        // A check needs the runner's braking to reach its share of the
        // threshold within the window; most ticks stop here.
        if !cong.in_check && cong.braked < m.check_braking_share * m.check_speed_drop {
            continue;
        }
        let peak = cong.window.iter().map(|w| w.0).fold(0.0, f64::max);
        let drop = peak - k.speed;
        if cong.in_check {
            if drop < recovered {
                cong.in_check = false;
            }
        } else if drop > m.check_speed_drop && cong.braked >= m.check_braking_share * drop {
            cong.in_check = true;
            cong.checks += 1;
            cong.by_section[p.section].checks += 1;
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
                    section: sections[p.section].name,
                    severity: drop,
                },
            ));
        }
    }
    checks.sort_by_key(|(heat, e)| (*heat, e.box_a));
    for (heat, event) in checks.drain(..) {
        logs.0[heat].push(event);
    }
}
