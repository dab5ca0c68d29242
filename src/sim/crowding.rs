//! Crowding: a runner squeezed, between the rail and another runner or
//! between two runners, with less lateral room than its body needs.
//!
//! The room a runner needs across the track is its body's width,
//! `needed = body_width`: less, and it cannot run on without touching what
//! is beside it. (Not the avoidance margin as well: runners settle at that
//! margin from each other, so a runner between two would be "crowded" by
//! centimetres of noise at the spacing the avoidance itself keeps.) For each running runner,
//! the others level with it (their distances run within
//! `model.body_length`, nose to tail) bound its room: the nearest inside it
//! (or the inside rail, `n = 0`) from the left, the nearest outside it (or
//! the fence) from the right, each taking its own half width. With
//! `room = (n_out − w/2) − (n_in + w/2)`, the runner is **crowded** when
//! `room < needed` and at least one side is another runner (the rail and
//! the fence are 7 m apart); the event's severity is the room lacking,
//! `needed − room` (m), and `box_b` the nearer of the runners squeezing
//! it. One event per episode: the episode ends once the runner has had its
//! room for `model.check_window`.

use super::components::{
    BoxNumber, Congestion, CongestionEvent, EventKind, Heat, RaceClock, RaceLogs, RaceParams, RaceProgress, Runner,
    Running, TrackEntity, TrackGeometry,
};
use super::field::ByHeat;
use bevy_ecs::prelude::*;
use bevy_ecs::query::QueryData;

/// One runner as the crowding test sees it.
#[derive(Debug, Clone, Copy)]
struct Lane {
    heat: usize,
    box_number: usize,
    /// Rail offset, m.
    n: f64,
    /// Distance run, m.
    distance: f64,
}

/// A runner as crowding reads it, and its congestion record to write.
#[derive(QueryData)]
#[query_data(mutable)]
pub struct CrowdingRunner {
    heat: &'static Heat,
    box_number: &'static BoxNumber,
    race_progress: &'static RaceProgress,
    running: Has<Running>,
    congestion: &'static mut Congestion,
}

/// Finds the crowded runners and logs each new crowding episode.
pub fn detect_crowding(
    clock: Res<RaceClock>,
    params: Res<RaceParams>,
    track: Single<&TrackGeometry, With<TrackEntity>>,
    mut logs: ResMut<RaceLogs>,
    mut runners: Query<CrowdingRunner, With<Runner>>,
    mut scratch: Local<CrowdScratch>,
) {
    let m = &params.model;
    let width = track.track.width();
    let sections = track.track.sections();
    let CrowdScratch { field, crowds } = &mut *scratch;
    field.rebuild(
        runners.iter().map(
            |CrowdingRunnerReadOnlyItem {
                 heat: h,
                 box_number: b,
                 race_progress: p,
                 ..
             }| Lane {
                heat: h.0,
                box_number: b.0,
                n: p.rail_offset,
                distance: p.distance,
            },
        ),
        |l| (l.heat, l.box_number),
    );
    crowds.clear();
    let half = 0.5 * m.body_width;
    for CrowdingRunnerItem {
        heat: h,
        box_number: b,
        race_progress: p,
        running,
        congestion: mut cong,
    } in &mut runners
    {
        if !running || p.finish_time.is_some() {
            continue;
        }
        let room = Room::around(field.heat(h.0), b.0, p, half, m.body_length, width);
        if !starts_episode(&mut cong, &room, m.body_width, clock.time, m.check_window) {
            continue;
        }
        let (inside, outside) = (room.inside, room.outside);
        let needed = m.body_width;
        let room = outside.0 - inside.0;
        cong.in_crowd = true;
        cong.crowds += 1;
        cong.by_section[p.section].crowds += 1;
        // The nearer squeezing runner (the rail and fence are not runners).
        let gap_in = p.rail_offset - inside.0;
        let gap_out = outside.0 - p.rail_offset;
        let box_b = match (inside.1, outside.1) {
            (Some(i), Some(o)) => Some(if gap_in <= gap_out { i } else { o }),
            (i, o) => i.or(o),
        };
        let event = CongestionEvent {
            tick: clock.tick,
            time: clock.time,
            kind: EventKind::Crowd,
            box_a: b.0,
            box_b,
            position: track.track.to_world(crate::track::TrackCoord {
                s: p.s,
                n: p.rail_offset,
            }),
            distance: p.distance,
            section: sections[p.section].name,
            severity: needed - room,
        };
        crowds.push((h.0, event));
    }
    crowds.sort_by_key(|(heat, e)| (*heat, e.box_a));
    for (heat, event) in crowds.drain(..) {
        logs.0[heat].push(event);
    }
}

/// The lateral room a runner has among those level with it: each edge
/// (rail offset, m) and the runner making it (none: the rail or fence).
struct Room {
    inside: (f64, Option<usize>),
    outside: (f64, Option<usize>),
}

impl Room {
    /// The room of the runner in box `me` at `p` among `others` of its
    /// heat: those within `body_length` m along the track, each `half` m
    /// wide either side of its line, on a track `width` m wide.
    fn around(others: &[Lane], me: usize, p: &RaceProgress, half: f64, body_length: f64, width: f64) -> Self {
        let mut inside = (0.0_f64, None);
        let mut outside = (width, None);
        for o in others {
            if o.box_number == me || (o.distance - p.distance).abs() >= body_length {
                continue;
            }
            if o.n <= p.rail_offset {
                let edge = o.n + half;
                if edge > inside.0 {
                    inside = (edge, Some(o.box_number));
                }
            } else {
                let edge = o.n - half;
                if edge < outside.0 {
                    outside = (edge, Some(o.box_number));
                }
            }
        }
        Self { inside, outside }
    }
}

/// Whether a new crowding episode starts for `cong` with `room` this tick
/// (at `time` s): less room than `needed` m, squeezed by a runner, and not
/// already in an episode; one ends after a whole `window` s with room.
fn starts_episode(cong: &mut Congestion, room: &Room, needed: f64, time: f64, window: f64) -> bool {
    if room.outside.0 - room.inside.0 >= needed {
        if cong.in_crowd {
            if cong.roomy_since.is_nan() {
                cong.roomy_since = time;
            } else if time - cong.roomy_since >= window {
                cong.in_crowd = false;
            }
        }
        return false;
    }
    cong.roomy_since = f64::NAN;
    !(cong.in_crowd || (room.inside.1.is_none() && room.outside.1.is_none()))
}

/// Buffers [`detect_crowding`] reuses from tick to tick.
#[derive(Debug, Default)]
pub struct CrowdScratch {
    field: ByHeat<Lane>,
    crowds: Vec<(usize, CongestionEvent)>,
}
