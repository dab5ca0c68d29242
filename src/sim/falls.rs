//! Falls: a severe bump, or a hard check at speed on a bend, can bring a
//! runner down.
//!
//! The contact and check detectors add each such event's probability to
//! the runner's [`FallHazard`] (a bump of severity `s`: `1 − exp(−(s/s_b)²)`
//! with `s_b` = `model.fall_bump_scale`; a check on a bend at
//! `model.fall_min_speed` or more that cost `d` m/s: `1 − exp(−(d/s_c)²)`
//! with `s_c` = `model.fall_check_scale`: rising with severity, near zero
//! for light touches). [`falls`] then draws once from the runner's own
//! [`FallRng`] for each tick with a hazard, so a race stays reproducible
//! bit for bit. A runner that falls loses its `Running` marker and gets
//! [`Fallen`]: it slides to a stop (`sim::integrate`), does not finish
//! (no place, `fell` true) and stays on the track, an obstacle the others
//! must avoid or run into. A **fall** event (severity: its speed at the
//! fall, m/s) is logged; the bump that caused it was counted too.
//!
//! The two scales are the calibrated constants of the fall model: they
//! set how often races have a fall (REAL-RACES.md: 5.5 % of races in a year
//! of Australian racing).

use super::components::{
    BoxNumber, Congestion, CongestionEvent, EventKind, FallHazard, FallRng, Fallen, Heat, Kinematics, RaceClock,
    RaceLogs, RaceProgress, Running, TrackEntity, TrackGeometry,
};
use super::factor::FactorRegistry;
use bevy_ecs::prelude::*;
use bevy_ecs::query::QueryData;
use rand::RngExt;

/// Random stream of the per-runner fall draws; box `k` uses word position
/// `k·2^32` of it.
pub const FALL_STREAM: u64 = 3;

/// A running runner as the fall draw reads it, and what a fall writes.
#[derive(QueryData)]
#[query_data(mutable)]
pub struct FallingRunner {
    entity: Entity,
    heat: &'static Heat,
    box_number: &'static BoxNumber,
    kinematics: &'static Kinematics,
    race_progress: &'static RaceProgress,
    fall_hazard: &'static mut FallHazard,
    rng: &'static mut FallRng,
    congestion: &'static mut Congestion,
}

/// Draws the falls of this tick and resets every hazard.
pub fn falls(
    clock: Res<RaceClock>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    mut commands: Commands,
    mut logs: ResMut<RaceLogs>,
    mut runners: Query<FallingRunner, With<Running>>,
    mut fallen: Local<Vec<(usize, CongestionEvent)>>,
) {
    let sections = track.track.sections();
    fallen.clear();
    for FallingRunnerItem {
        entity,
        heat: h,
        box_number: b,
        kinematics: k,
        race_progress: p,
        fall_hazard: mut hazard,
        mut rng,
        congestion: mut cong,
    } in &mut runners
    {
        if hazard.survive >= 1.0 {
            continue;
        }
        let u: f64 = rng.0.random();
        let survive = std::mem::take(&mut hazard.survive);
        hazard.survive = 1.0;
        if u < survive {
            continue;
        }
        cong.fell = true;
        cong.by_section[p.section].falls += 1;
        // No factor acts on it any more: its columns read zero from the
        // next tick on (`clear_fallen_factors`); this tick's still add up
        // to the change of velocity they made.
        commands
            .entity(entity)
            .remove::<Running>()
            .insert(Fallen { time: clock.time });
        fallen.push((
            h.0,
            CongestionEvent {
                tick: clock.tick,
                time: clock.time,
                kind: EventKind::Fall,
                box_a: b.0,
                box_b: None,
                position: k.position,
                distance: p.distance,
                section: sections[p.section].name,
                severity: k.speed,
            },
        ));
    }
    fallen.sort_by_key(|(heat, e)| (*heat, e.box_a));
    for (heat, event) in fallen.drain(..) {
        logs.0[heat].push(event);
    }
}

/// At the start of the tick after a fall, zeroes the factors of the runners
/// that fell (no factor acts on a fallen runner: its slide is its `limits`
/// column). Not in the tick of the fall itself, whose recorded factors
/// made that tick's change of velocity.
pub fn clear_fallen_factors(
    mut commands: Commands,
    fallen: Query<Entity, Added<Fallen>>,
    registry: Res<FactorRegistry>,
) {
    for entity in &fallen {
        let mut e = commands.entity(entity);
        for f in registry.factors() {
            (f.clear)(&mut e);
        }
    }
}
