//! v9, the lure: it runs along its own path by the inside rail, at a speed
//! set by its separation from the leader (paper 2.3, the rule table).
//!
//! With `A` the current separation (along-track distance from the leader to
//! the lure, m), `B` the target and `C = |A − B|`, the rows of the table are
//! checked top-down and the first whose side (`A > B`: *ahead*, `A < B`:
//! *behind*) and threshold (`C > gap_over`) match gives the rule speed `X`;
//! no match holds the current speed.
//!
//! How the table is used (MODEL.md leaves it open; calibrated here). Read
//! literally, the paper's speeds cannot keep a lure ahead of a field that
//! tops 19.4 m/s: the fastest reachable row is 17.782 m/s, and the *behind*
//! rows (runners closing in) are slower still, so the leader would run
//! through the lure. The fastest reachable row `X_ref` is the speed the
//! table gives at the target: the pace of the paper's field (17.8 m/s is
//! also the mean speed of a 525 m race won in ~29.5 s). The simulator keeps
//! every number of the table as data and reads it in that scale:
//!
//! - *ahead* rows: `v = pace · X / X_ref`;
//! - *behind* rows, mirrored about the pace so that runners closing in make
//!   the lure go faster, not slower: `v = pace · (2 − X / X_ref)`;
//!
//! where `pace` is the mean top speed of the race's runners (m/s). A lure
//! driven by separation alone settles where the table's speed matches the
//! leader's, so as the leader tires the separation steps up and the lure
//! slows: the inverse lure-speed/separation relation of paper 4.3.3, and
//! the late rise of the separation of the paper's simulated races (Fig. 9).
//! A fallen runner is not the leader. A non-finite lure is a runtime
//! fault, as a runner's non-finite velocity is: the race stops incomplete.
//! Unreachable rows (an earlier row of the same side with a threshold at
//! or below theirs, like the paper's last row) are kept but never match and
//! do not count for `X_ref`.
//!
//! Speed changes are limited: from the box opening until the separation
//! first reaches `B` the lure speeds up at the starting acceleration (it
//! never slows in this phase); afterwards it moves toward its commanded
//! speed at no more than the maintaining acceleration. The run-up from
//! `offset_before_start` behind the boxes at `initial_speed` happens before
//! the boxes open: they open (t = 0) as the lure passes them.

use super::components::{
    Fallen, Heat, Lure, LureDrive, LurePhase, LureState, RaceClock, RaceProgress, Runner, TrackEntity, TrackGeometry,
};
use super::field::heat_slot;
use super::integrate::RuntimeFault;
use crate::scenario::{LureGap, LureRule};
use bevy_ecs::prelude::*;

/// The first matching rule for separation `a` and target `b`.
pub fn matching_rule(rules: &[LureRule], a: f64, b: f64) -> Option<&LureRule> {
    let c = (a - b).abs();
    let side = if a > b {
        LureGap::Ahead
    } else if a < b {
        LureGap::Behind
    } else {
        return None;
    };
    rules.iter().find(|r| r.when == side && c > r.gap_over)
}

/// Whether row `i` can ever match under first-match: no earlier row of the
/// same side has a threshold at or below its own.
pub fn reachable(rules: &[LureRule], i: usize) -> bool {
    let r = &rules[i];
    !rules[..i].iter().any(|e| e.when == r.when && e.gap_over <= r.gap_over)
}

/// The table's reference speed `X_ref`: its fastest reachable row, m/s.
pub fn reference_speed(rules: &[LureRule]) -> f64 {
    (0..rules.len())
        .filter(|&i| reachable(rules, i))
        .map(|i| rules[i].speed)
        .fold(f64::MIN, f64::max)
}

/// The lure's commanded speed, m/s, for separation `a` (m), target `b`
/// (m), field pace `pace` (m/s), the table's [`reference_speed`]
/// `reference` (m/s) and current lure speed `current` (m/s).
pub fn commanded_speed(rules: &[LureRule], a: f64, b: f64, pace: f64, reference: f64, current: f64) -> f64 {
    match matching_rule(rules, a, b) {
        None => current,
        Some(rule) => {
            let ratio = rule.speed / reference;
            match rule.when {
                LureGap::Ahead => pace * ratio,
                LureGap::Behind => pace * (2.0 - ratio),
            }
        }
    }
}

/// A runner still on its feet (a fallen runner is not the leader).
type Standing = (With<Runner>, Without<Fallen>);

/// Moves each heat's lure one tick.
pub fn drive_lure(
    clock: Res<RaceClock>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    runners: Query<(&Heat, &RaceProgress), Standing>,
    mut lures: Query<(&Heat, &LureDrive, &mut LureState), With<Lure>>,
    mut leaders: Local<Vec<f64>>,
    mut fault: ResMut<RuntimeFault>,
) {
    // Each heat's leader distance: a maximum, so query order cannot change it.
    leaders.clear();
    for (heat, p) in &runners {
        let leader = heat_slot(&mut leaders, heat.0, f64::MIN);
        *leader = leader.max(p.distance);
    }
    let dt = clock.dt;
    let layout = &track.layout;
    for (heat, drive, mut state) in &mut lures {
        let leader_distance = leaders.get(heat.0).copied().unwrap_or(f64::MIN);
        let spec = &drive.spec;
        let separation = state.distance - leader_distance;
        let speed = match state.phase {
            LurePhase::Starting => {
                if separation >= spec.target_separation {
                    state.phase = LurePhase::Maintaining;
                }
                state.speed + spec.starting_acceleration * dt
            }
            LurePhase::Maintaining => {
                let target = commanded_speed(
                    &spec.rules,
                    separation,
                    spec.target_separation,
                    drive.pace,
                    drive.reference_speed,
                    state.speed,
                );
                let step = spec.maintaining_acceleration * dt;
                state.speed + (target - state.speed).clamp(-step, step)
            }
        };
        state.speed = speed;
        state.distance += speed * dt;
        state.position = layout.lure_point(&track.track, layout.start_s + state.distance);
        state.separation = state.distance - leader_distance;
        // A non-finite lure stops the race, as a runner's does.
        let numbers = [state.speed, state.distance, state.position.x, state.position.y];
        if numbers.iter().any(|v| !v.is_finite()) {
            let what = format!("non-finite lure speed {} at distance {}", state.speed, state.distance);
            fault.report(clock.tick, heat.0, RuntimeFault::LURE, what);
        }
    }
}
