//! The race as a broadcast tells it, from the frames' own poses: the
//! running order with each runner's margin to the leader in lengths, the
//! finish order and times, the leader's split times at the first bend and
//! the back straight, and the distance to go.
//!
//! A margin is `(d_leader − d) / L` lengths, `d` the distance run along
//! the running line (m) and `L` a greyhound's length, the model's
//! `body_length` (m). A finished runner keeps the margin it was beaten by:
//! the winner's distance past the post as it crossed the line
//! (interpolated), as a result is read; it is placed by its finish time, interpolated between
//! the frames either side of the line, and a fallen runner is placed last.

use super::pose::RunnerPose;
use crate::track::{BACK_STRAIGHT, FIRST_BEND, RaceLayout, Track};

/// One runner's line on the board.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardRow {
    /// Box number.
    pub box_number: usize,
    /// Lengths behind the leader (0 for the leader).
    pub margin: f64,
    /// Where the runner is in the race.
    pub status: RowStatus,
}

/// A runner's state on the board.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RowStatus {
    /// Still racing.
    Running,
    /// Past the finish post at this race time, s.
    Finished(f64),
    /// Fell.
    Fell,
}

/// The leader's time at a named point of the race.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Split {
    /// What the point is, as a viewer reads it.
    pub name: &'static str,
    /// Race time the first runner reached it, s.
    pub time: f64,
    /// That runner's box.
    pub box_number: usize,
}

/// Everything the board and the heads-up text show at one instant.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Board {
    /// The running order, first place first.
    pub rows: Vec<BoardRow>,
    /// Splits reached so far, in race order.
    pub splits: Vec<Split>,
    /// The leader's distance to the finish post, m (0 once it is past).
    pub to_go: f64,
    /// The leader's box and speed, m/s (none when every runner fell).
    pub leader: Option<(usize, f64)>,
}

/// Follows the race frame by frame to fill the [`Board`].
#[derive(Debug, Clone)]
pub struct Standings {
    /// Race distance, m.
    distance: f64,
    /// One length, m.
    length: f64,
    /// The split points: name and distance from the start, m, in order.
    marks: Vec<(&'static str, f64)>,
    /// The previous frame: its time (s) and each runner's distance (m).
    previous: Option<(f64, Vec<f64>)>,
    /// Per runner (box order): finish time (s) and margin (lengths).
    finished: Vec<Option<(f64, f64)>>,
    /// The first runner past the post (index in box order).
    winner: Option<usize>,
    board: Board,
}

impl Standings {
    /// For a race of `layout` on `track`, a length being `length` m.
    pub fn new(track: &Track, layout: &RaceLayout, length: f64) -> Self {
        let lap = track.lap();
        let mut marks: Vec<(&'static str, f64)> = [(FIRST_BEND, "First bend"), (BACK_STRAIGHT, "Back straight")]
            .into_iter()
            .filter_map(|(section, name)| {
                let sec = track.sections().iter().find(|s| s.name == section)?;
                let d = (sec.start - layout.start_s).rem_euclid(lap);
                (d > 0.0 && d < layout.distance).then_some((name, d))
            })
            .collect();
        marks.sort_by(|a, b| a.1.total_cmp(&b.1));
        Self {
            distance: layout.distance,
            length,
            marks,
            previous: None,
            finished: Vec::new(),
            winner: None,
            board: Board::default(),
        }
    }

    /// The split points: name and distance from the start, m.
    pub fn split_points(&self) -> &[(&'static str, f64)] {
        &self.marks
    }

    /// The split marks and the finish crossed between the previous frame
    /// (at `t0` s, runners at distances `before`) and this one: each mark's
    /// first runner over it, and each finisher's time and margin behind
    /// the winner, interpolated between the frames.
    fn crossings(&mut self, t0: f64, before: &[f64], time: f64, runners: &[RunnerPose], fallen: &[bool]) {
        let n = runners.len();
        let is_fallen = |i: usize| fallen.get(i).copied().unwrap_or(false);
        // Where between the frames `d` was crossed by runner `i`.
        let crossing = |i: usize, d: f64| {
            let (a, b) = (before[i], runners[i].distance);
            (a < d && b >= d).then(|| if b > a { (d - a) / (b - a) } else { 1.0 })
        };
        let lerp = |i: usize, w: f64| before[i] + (runners[i].distance - before[i]) * w;
        for &(name, d) in &self.marks {
            if self.board.splits.iter().any(|s| s.name == name) {
                continue;
            }
            let first = (0..n)
                .filter(|&i| !is_fallen(i))
                .filter_map(|i| crossing(i, d).map(|w| (w, i)))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((w, i)) = first {
                self.board.splits.push(Split {
                    name,
                    time: t0 + (time - t0) * w,
                    box_number: runners[i].box_number,
                });
            }
        }
        let mut crossed: Vec<(f64, usize)> = (0..n)
            .filter(|&i| self.finished[i].is_none() && !is_fallen(i))
            .filter_map(|i| crossing(i, self.distance).map(|w| (w, i)))
            .collect();
        crossed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (w, i) in crossed {
            // Behind the winner, where the winner was as this one crossed.
            let margin = match self.winner {
                None => {
                    self.winner = Some(i);
                    0.0
                }
                Some(first) => (lerp(first, w).max(self.distance) - self.distance) / self.length,
            };
            self.finished[i] = Some((t0 + (time - t0) * w, margin));
        }
    }

    /// Takes in the frame at `time` (s): `runners` in box order, `fallen`
    /// per runner. Returns the board as it stands.
    pub fn update(&mut self, time: f64, runners: &[RunnerPose], fallen: &[bool]) -> &Board {
        let n = runners.len();
        self.finished.resize(n, None);
        let is_fallen = |i: usize| fallen.get(i).copied().unwrap_or(false);
        let leader = (0..n)
            .filter(|&i| !is_fallen(i))
            .max_by(|&a, &b| runners[a].distance.total_cmp(&runners[b].distance).then(b.cmp(&a)));
        if let Some((t0, before)) = self.previous.take()
            && before.len() == n
        {
            self.crossings(t0, &before, time, runners, fallen);
        }
        let lead_distance = leader.map_or(0.0, |l| runners[l].distance);
        let mut rows: Vec<(usize, BoardRow)> = (0..n)
            .map(|i| {
                let (status, margin) = match (is_fallen(i), self.finished[i]) {
                    (true, _) => (RowStatus::Fell, f64::INFINITY),
                    (false, Some((t, m))) => (RowStatus::Finished(t), m),
                    (false, None) => (RowStatus::Running, (lead_distance - runners[i].distance) / self.length),
                };
                (
                    i,
                    BoardRow {
                        box_number: runners[i].box_number,
                        margin: margin.max(0.0),
                        status,
                    },
                )
            })
            .collect();
        // Finished by time, then running by distance, then the fallen.
        let key = |(i, r): &(usize, BoardRow)| match r.status {
            RowStatus::Finished(t) => (0, t, *i),
            RowStatus::Running => (1, -runners[*i].distance, *i),
            RowStatus::Fell => (2, 0.0, *i),
        };
        rows.sort_by(|a, b| {
            let (ka, kb) = (key(a), key(b));
            ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1)).then(ka.2.cmp(&kb.2))
        });
        self.board.rows = rows.into_iter().map(|(_, r)| r).collect();
        self.board.to_go = (self.distance - lead_distance).max(0.0);
        self.board.leader = leader.map(|l| (runners[l].box_number, runners[l].speed));
        self.previous = Some((time, runners.iter().map(|r| r.distance).collect()));
        &self.board
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, parse_str};
    use glam::DVec2;

    fn standings() -> Standings {
        let scenario = parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME).unwrap();
        let track = Track::new(&scenario.track);
        let layout = RaceLayout::new(&track, scenario.race.distance, &scenario.boxes, &scenario.lure);
        Standings::new(&track, &layout, 1.0)
    }

    fn pose(box_number: usize, distance: f64) -> RunnerPose {
        RunnerPose {
            box_number,
            position: DVec2::ZERO,
            heading: 0.0,
            speed: 16.0,
            distance,
        }
    }

    #[test]
    fn splits_margins_and_the_finish_order() {
        let mut s = standings();
        let marks = s.split_points().to_vec();
        // The default 525 m start: the first bend, then the back straight.
        assert_eq!(
            marks.iter().map(|m| m.0).collect::<Vec<_>>(),
            ["First bend", "Back straight"]
        );
        let fb = marks[0].1;
        // Box 3 leads by 2.5 lengths of box 1, box 2 fell.
        let at = |d3: f64, d1: f64| [pose(1, d1), pose(2, 40.0), pose(3, d3)];
        s.update(4.0, &at(fb - 1.0, fb - 3.5), &[false, true, false]);
        let b = s.update(4.1, &at(fb + 1.0, fb - 1.5), &[false, true, false]).clone();
        // Box 3 crossed the split half-way through the 0.1 s.
        assert_eq!(b.splits.len(), 1);
        assert!((b.splits[0].time - 4.05).abs() < 1e-9 && b.splits[0].box_number == 3);
        let order: Vec<_> = b.rows.iter().map(|r| (r.box_number, r.margin)).collect();
        assert_eq!(order[..2], [(3, 0.0), (1, 2.5)]);
        assert_eq!(b.rows[2].status, RowStatus::Fell);
        assert_eq!(b.leader, Some((3, 16.0)));
        // To the line: box 3 crosses at 30.02 s; box 1 in the next frame,
        // 0.4/8.4 of the way, box 3 then 4.095 m past the line: box 1 is
        // beaten 4.095 lengths, placed 2nd though it runs faster after.
        let d = 525.0;
        s.update(30.0, &at(d - 1.0, d - 4.0), &[false, true, false]);
        s.update(30.1, &at(d + 4.0, d - 0.4), &[false, true, false]);
        let b = s.update(30.2, &at(d + 6.0, d + 8.0), &[false, true, false]).clone();
        match (b.rows[0].status, b.rows[1].status) {
            (RowStatus::Finished(t3), RowStatus::Finished(t1)) => {
                assert!(
                    (t3 - 30.02).abs() < 1e-9 && (t1 - 30.1 - 0.1 * 0.4 / 8.4).abs() < 1e-9,
                    "{t3} {t1}"
                );
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(b.rows[0].box_number, 3);
        assert!(
            (b.rows[1].margin - (4.0 + 0.4 / 8.4 * 2.0)).abs() < 1e-9,
            "{}",
            b.rows[1].margin
        );
        assert_eq!(b.to_go, 0.0);
    }
}
