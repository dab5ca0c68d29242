//! The record set: an immutable snapshot of the tick for recorders.
//!
//! [`snapshot`] runs last in the schedule and copies what recorders (the
//! CSV writers, a renderer, a user's own) may read into [`TickSnapshot`]:
//! every runner's state and factor contributions (through the
//! [`FactorRegistry`], so user factors appear like built-in ones), the
//! lure, the race-level figures and the tick's events. Recorders see only
//! the snapshot, so they cannot change the simulation.

use super::components::{
    BoxNumber, CongestionEvent, Fallen, Kinematics, Lure, LureState, RaceClock, RaceLog, RaceLogs, RaceProgress,
    Runner, Senses, TrackEntity, TrackGeometry,
};
use super::factor::FactorRegistry;
use super::jerk::LateralJerk;
use bevy_ecs::prelude::*;
use glam::DVec2;

/// One runner in a snapshot.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunnerRow {
    /// Box number.
    pub box_number: usize,
    /// Position, m.
    pub position: DVec2,
    /// Velocity, m/s.
    pub velocity: DVec2,
    /// Speed, m/s.
    pub speed: f64,
    /// Heading, rad (unwrapped).
    pub heading: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate: f64,
    /// Distance run from the start line, m.
    pub distance: f64,
    /// Lateral offset from the inside rail, m.
    pub rail_offset: f64,
    /// Track section name.
    pub section: &'static str,
    /// Whether it has finished.
    pub finished: bool,
    /// Whether it has fallen (it then leaves the race-level figures).
    pub fallen: bool,
    /// Lateral jerk, m/s³ (`sim::jerk`: the stride-centred derivative of
    /// `v·ω`, for the moment half a stride before this tick). Always there
    /// in a snapshot; `None` only in a row read back from a race folder
    /// written before the column existed.
    pub lateral_jerk: Option<f64>,
    /// Who the runner perceived this tick (`Senses::neighbours`: within its
    /// avoidance radius and field of view, as seen a perception delay ago),
    /// one bit per box: bit `b − 1` for box `b`. `None` only in a row read
    /// back from a race folder written before the column existed.
    pub perceived: Option<u64>,
    /// Every recorded column's change of velocity this tick, m/s, in
    /// registry order: the factors, then the integrator's corrections.
    pub factors: Vec<DVec2>,
}

/// The lure in a snapshot.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LureRow {
    /// Position, m.
    pub position: DVec2,
    /// Speed, m/s.
    pub speed: f64,
    /// Distance from the start line along the running line, m.
    pub distance: f64,
    /// Along-track distance from the leader to the lure, m.
    pub separation: f64,
}

/// Race-level figures in a snapshot.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RaceRow {
    /// Box of the runner with the most distance run.
    pub leader_box: usize,
    /// Mean distance of the runners from the field's centroid, m (the
    /// whole field at every tick).
    pub centroid_mean_dist: f64,
    /// Mean straight-line distance of the runners from the lure, m.
    pub lure_mean_dist: f64,
    /// Bumps so far.
    pub bumps: u32,
    /// Checks so far.
    pub checks: u32,
    /// Crowding episodes so far.
    pub crowds: u32,
    /// Falls so far.
    pub falls: u32,
}

/// Everything recorders may read about one tick.
#[derive(Resource, Debug, Clone, Default)]
pub struct TickSnapshot {
    /// Tick number (0 = the boxes opening).
    pub tick: u64,
    /// Race time, s.
    pub time: f64,
    /// Runners in box order.
    pub runners: Vec<RunnerRow>,
    /// The lure.
    pub lure: LureRow,
    /// Race-level figures.
    pub race: RaceRow,
    /// Congestion events of this tick.
    pub events: Vec<CongestionEvent>,
}

/// The boxes of `neighbours` as a mask, bit `b − 1` for box `b` (boxes
/// 1..=64; validation allows at most 12).
pub fn perceived_mask(neighbours: &[super::components::Neighbour]) -> u64 {
    neighbours
        .iter()
        .filter(|n| (1..=64).contains(&n.box_number))
        .fold(0, |mask, n| mask | 1 << (n.box_number - 1))
}

/// Whether the record set fills the snapshot every tick (on while any
/// recorder is attached; a race without recorders builds it on demand).
#[derive(Resource, Debug, Clone, Copy, Default)]
pub struct SnapshotEveryTick(pub bool);

/// Fills the [`TickSnapshot`] resource from the world (the record-set
/// system, scheduled only when a recorder is attached; otherwise called on
/// demand by [`Race::snapshot`](super::Race::snapshot)).
pub fn snapshot(world: &mut World) {
    let mut snap = world.remove_resource::<TickSnapshot>().unwrap_or_default();
    let clock = *world.resource::<RaceClock>();
    snap.tick = clock.tick;
    snap.time = clock.time;
    let registry = world.resource::<FactorRegistry>().clone();
    let track = world
        .query_filtered::<&TrackGeometry, With<TrackEntity>>()
        .single(world)
        .map(|t| std::sync::Arc::clone(&t.track))
        .ok();
    let sections = track.as_ref().map_or(&[][..], |t| t.sections());
    let mut entities: Vec<(usize, Entity)> = world
        .query_filtered::<(Entity, &BoxNumber), With<Runner>>()
        .iter(world)
        .map(|(e, b)| (b.0, e))
        .collect();
    entities.sort_unstable();
    snap.runners.resize_with(entities.len(), RunnerRow::default);
    for (row, &(box_number, e)) in snap.runners.iter_mut().zip(&entities) {
        fill_runner_row(row, box_number, world.entity(e), sections, &registry);
    }
    let lure = world
        .query_filtered::<&LureState, With<Lure>>()
        .single(world)
        .copied()
        .unwrap_or_default();
    snap.lure = LureRow {
        position: lure.position,
        speed: lure.speed,
        distance: lure.distance,
        separation: lure.separation,
    };
    // A recorded race is one heat.
    let none = RaceLog::default();
    let log = world.resource::<RaceLogs>().0.first().unwrap_or(&none);
    snap.events.clone_from(&log.events);
    // A fallen runner leaves the leader, the pack and the lure figures.
    let standing = || snap.runners.iter().filter(|r| !r.fallen);
    let leader = standing()
        .fold(None::<&RunnerRow>, |best, r| match best {
            Some(b) if b.distance >= r.distance => Some(b),
            _ => Some(r),
        })
        .map_or(0, |r| r.box_number);
    // The pack is the whole (standing) field at every tick, as in the
    // paper's Figs. 10-11: a runner leaving its box or finishing does not
    // make the figure jump.
    let n = standing().count().max(1) as f64;
    let centroid = standing().map(|r| r.position).sum::<DVec2>() / n;
    let lure_mean = standing().map(|r| r.position.distance(lure.position)).sum::<f64>() / n;
    let centroid_mean_dist = standing().map(|r| r.position.distance(centroid)).sum::<f64>() / n;
    snap.race = RaceRow {
        leader_box: leader,
        centroid_mean_dist,
        lure_mean_dist: lure_mean,
        bumps: log.totals.bumps,
        checks: log.totals.checks,
        crowds: log.totals.crowds,
        falls: log.totals.falls,
    };
    world.insert_resource(snap);
}

/// `row` from the runner `entity` in box `box_number`: its state, section
/// (named from the track's `sections`), flags, jerk, whom it perceived and
/// every registered factor column.
fn fill_runner_row(
    row: &mut RunnerRow,
    box_number: usize,
    entity: EntityRef<'_>,
    sections: &[crate::track::Section],
    registry: &FactorRegistry,
) {
    let k = entity.get::<Kinematics>().copied().unwrap_or_default();
    let p = entity.get::<RaceProgress>().copied().unwrap_or_default();
    row.box_number = box_number;
    row.position = k.position;
    row.velocity = k.velocity;
    row.speed = k.speed;
    row.heading = k.heading;
    row.yaw_rate = k.yaw_rate;
    row.distance = p.distance;
    row.rail_offset = p.rail_offset;
    row.section = sections.get(p.section).map_or("", |s| s.name);
    row.finished = p.finish_time.is_some();
    row.fallen = entity.contains::<Fallen>();
    row.lateral_jerk = Some(entity.get::<LateralJerk>().map_or(0.0, |j| j.value));
    row.perceived = Some(entity.get::<Senses>().map_or(0, |s| perceived_mask(&s.neighbours)));
    row.factors.clear();
    row.factors
        .extend(registry.columns().map(|f| (f.read)(&entity).unwrap_or(DVec2::ZERO)));
}

/// Something that consumes every tick's snapshot (a file writer, a
/// renderer, a user's own analysis).
pub trait Recorder {
    /// Called once before the first tick with the factor names in column
    /// order.
    fn begin(&mut self, factor_names: &[&'static str]) -> Result<(), crate::error::SimError>;
    /// Called for tick 0 (the boxes opening) and after every tick.
    fn record(&mut self, snapshot: &TickSnapshot) -> Result<(), crate::error::SimError>;
    /// Called once when the race ends, also after a runtime fault (the
    /// files written so far are kept).
    fn finish(&mut self) -> Result<(), crate::error::SimError> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, parse_str};
    use crate::sim::Race;

    #[test]
    fn the_pack_figure_moves_no_faster_than_the_runners() {
        let s = parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME).expect("default is valid");
        let mut race = Race::new(&s);
        let mut last = race.snapshot().race.centroid_mean_dist;
        let mut largest_jump: f64 = 0.0;
        while race.step().expect("the race runs") {
            let snap = race.snapshot();
            let now = snap.race.centroid_mean_dist;
            // Each runner moves at most v·dt and so does the centroid: a
            // runner's distance from it changes by at most 2·v_max·dt.
            let v_max = snap.runners.iter().map(|r| r.speed).fold(0.0, f64::max);
            let bound = 2.0 * v_max * s.simulation.dt + 1e-9;
            assert!(
                (now - last).abs() <= bound,
                "tick {}: {last} -> {now} m (bound {bound} m)",
                snap.tick
            );
            largest_jump = largest_jump.max((now - last).abs());
            last = now;
        }
        assert!(largest_jump > 0.0, "the figure never moved");
    }
}
