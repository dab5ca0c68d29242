//! Rendering a replay from a race folder's own files (`scenario.toml`,
//! `runners.csv`, `lure.csv`, `events.csv`) without re-simulating. The CSVs
//! are streamed tick by tick, so memory does not grow with the race.

use super::frames::{RenderOptions, Replay};
use super::scene::RunnerPose;
use crate::error::{InputError, SimError};
use crate::output::OutputDir;
use crate::scenario::load_file;
use glam::DVec2;
use std::collections::HashMap;
use std::io::{BufRead, BufReader};
use std::path::Path;

fn open(dir: &Path, name: &str) -> Result<std::io::Lines<BufReader<std::fs::File>>, SimError> {
    let path = dir.join(name);
    let file = std::fs::File::open(&path).map_err(|e| {
        SimError::Input(InputError::file(
            path.display().to_string(),
            format!("cannot read the race folder's {name}: {e}"),
        ))
    })?;
    Ok(BufReader::new(file).lines())
}

fn bad(dir: &Path, name: &str, line: usize, what: &str) -> SimError {
    SimError::Input(InputError::file(
        format!("{}:{line}", dir.join(name).display()),
        format!("not a race file written by greyhound-sim: {what}"),
    ))
}

/// Column positions by header name.
fn columns(header: &str) -> HashMap<String, usize> {
    header.split(',').enumerate().map(|(i, c)| (c.to_string(), i)).collect()
}

/// Renders the race in `dir` into `dir/frames/` (and `dir/race.mp4`).
/// Returns the number of frames written.
pub fn replay_folder(dir: &Path, options: RenderOptions) -> Result<u64, SimError> {
    let scenario = load_file(&dir.join("scenario.toml"))?;
    let count = scenario.runners.count;
    let mut runners = open(dir, "runners.csv")?;
    let mut lure = open(dir, "lure.csv")?;
    let mut events = open(dir, "events.csv")?;
    let io = |name: &'static str| move |e: std::io::Error| SimError::io(&dir.join(name), e);
    let rc = columns(
        &runners
            .next()
            .transpose()
            .map_err(io("runners.csv"))?
            .unwrap_or_default(),
    );
    let lc = columns(&lure.next().transpose().map_err(io("lure.csv"))?.unwrap_or_default());
    let ec = columns(&events.next().transpose().map_err(io("events.csv"))?.unwrap_or_default());
    let need = |cols: &HashMap<String, usize>, name: &str, file: &str| {
        cols.get(name)
            .copied()
            .ok_or_else(|| bad(dir, file, 1, &format!("no `{name}` column")))
    };
    let r = [
        need(&rc, "tick", "runners.csv")?,
        need(&rc, "t", "runners.csv")?,
        need(&rc, "box", "runners.csv")?,
        need(&rc, "x", "runners.csv")?,
        need(&rc, "y", "runners.csv")?,
        need(&rc, "heading", "runners.csv")?,
        need(&rc, "speed", "runners.csv")?,
        need(&rc, "distance", "runners.csv")?,
    ];
    let l = [
        need(&lc, "tick", "lure.csv")?,
        need(&lc, "x", "lure.csv")?,
        need(&lc, "y", "lure.csv")?,
    ];
    let e = [
        need(&ec, "tick", "events.csv")?,
        need(&ec, "kind", "events.csv")?,
        need(&ec, "x", "events.csv")?,
        need(&ec, "y", "events.csv")?,
    ];
    // Bumps by tick (events are few).
    let mut bumps: HashMap<u64, Vec<DVec2>> = HashMap::new();
    for (i, line) in events.enumerate() {
        let line = line.map_err(io("events.csv"))?;
        let f: Vec<&str> = line.split(',').collect();
        if f.len() <= e[3] {
            return Err(bad(dir, "events.csv", i + 2, "short row"));
        }
        if f[e[1]] == "bump" {
            let num = |k: usize| {
                f[k].parse::<f64>()
                    .map_err(|_| bad(dir, "events.csv", i + 2, "not a number"))
            };
            let tick = f[e[0]].parse().map_err(|_| bad(dir, "events.csv", i + 2, "bad tick"))?;
            bumps.entry(tick).or_default().push(DVec2::new(num(e[2])?, num(e[3])?));
        }
    }
    let expected = scenario.simulation.time_limit;
    let out = OutputDir::prepare(dir, true)?;
    let mut replay = Replay::new(&out, &scenario, options, expected)?;
    let mut line_no = 1;
    let mut lure_no = 1;
    let mut poses = Vec::with_capacity(count);
    let result = (|| {
        loop {
            poses.clear();
            let mut tick_time = None;
            let mut tick = 0;
            for _ in 0..count {
                let Some(line) = runners.next() else { break };
                line_no += 1;
                let line = line.map_err(io("runners.csv"))?;
                let f: Vec<&str> = line.split(',').collect();
                let num = |k: usize| {
                    f.get(k)
                        .and_then(|v| v.parse::<f64>().ok())
                        .ok_or_else(|| bad(dir, "runners.csv", line_no, "missing or non-numeric field"))
                };
                tick = num(r[0])? as u64;
                tick_time = Some(num(r[1])?);
                poses.push(RunnerPose {
                    box_number: num(r[2])? as usize,
                    position: DVec2::new(num(r[3])?, num(r[4])?),
                    heading: num(r[5])?,
                    speed: num(r[6])?,
                    distance: num(r[7])?,
                });
            }
            let Some(time) = tick_time else { break };
            if poses.len() != count {
                return Err(bad(dir, "runners.csv", line_no, "a tick with too few runners"));
            }
            let lure_pos = loop {
                let Some(line) = lure.next() else {
                    return Err(bad(dir, "lure.csv", lure_no, "ends before runners.csv"));
                };
                lure_no += 1;
                let line = line.map_err(io("lure.csv"))?;
                let f: Vec<&str> = line.split(',').collect();
                let num = |k: usize| {
                    f.get(k)
                        .and_then(|v| v.parse::<f64>().ok())
                        .ok_or_else(|| bad(dir, "lure.csv", lure_no, "missing or non-numeric field"))
                };
                if num(l[0])? as u64 == tick {
                    break DVec2::new(num(l[1])?, num(l[2])?);
                }
            };
            let new_bumps = bumps.remove(&tick).unwrap_or_default();
            replay.push_tick(time, poses.clone(), lure_pos, &new_bumps)?;
        }
        Ok(())
    })();
    let frames = replay.finish();
    result?;
    frames
}
