//! The race data the Inspector embeds: every recorded tick of every runner
//! (the columns of `runners.csv`, a user's own factors included, read from
//! its header), the lure, the track's rails and the incidents, packed
//! compactly.
//!
//! Each number is stored as the whole number of micro-units `runners.csv`
//! writes (`round(v x 1e6)`, an `i32`; every column is written to 6
//! decimals), so the page shows exactly the file's numbers; each column of
//! each runner is stored as its first value and then the change from row
//! to row (smooth series give small changes, which deflate packs well),
//! (the `perceived` column, a bit mask of boxes, is stored as the mask
//! itself), and the whole is compressed with zlib, which the browser's own
//! `DecompressionStream("deflate")` reads. A race whose rows would exceed
//! [`MAX_VALUES`] keeps every k-th recorded row, and says so.

use crate::race_folder::RaceFolder;
use crate::track::{RailKind, Track};
use serde::Serialize;

/// The most numbers the page embeds (before compression, 4 bytes each):
/// the default race needs ~1 million.
pub const MAX_VALUES: usize = 6_000_000;

/// The per-row columns before the factors, in storage order.
pub const STATE_COLUMNS: [&str; 14] = [
    "x",
    "y",
    "vx",
    "vy",
    "speed",
    "heading",
    "yaw_rate",
    "distance",
    "rail_offset",
    "lateral_jerk",
    "section",
    "finished",
    "fell",
    "perceived",
];

/// What the page reads before the packed numbers.
#[derive(Debug, Serialize)]
pub struct Meta {
    /// Recorded rows kept (after thinning).
    pub rows: usize,
    /// Every k-th recorded row kept (1: all).
    pub every: usize,
    /// `outputs.record_every`: ticks between recorded rows.
    pub record_every: u32,
    /// The time step, s.
    pub dt: f64,
    /// Each kept row's tick.
    pub ticks: Vec<u64>,
    /// Each kept row's time, s.
    pub times: Vec<f64>,
    /// Box numbers, in storage order.
    pub boxes: Vec<usize>,
    /// Each box's rug colour and number colour.
    pub rugs: Vec<(String, String)>,
    /// The runners' names.
    pub names: Vec<String>,
    /// The runners' styles.
    pub styles: Vec<String>,
    /// Each runner's place, if it finished.
    pub places: Vec<Option<usize>>,
    /// Column names: [`STATE_COLUMNS`] then `<factor>_x`, `<factor>_y`.
    pub columns: Vec<String>,
    /// The factors and corrections, in summation order (their columns).
    pub factors: Vec<String>,
    /// Section names, indexed by the `section` column.
    pub sections: Vec<String>,
    /// The inside rail and the fence, each a closed polyline of `[x, y]`, m.
    pub rails: [Vec<[f32; 2]>; 2],
    /// The lure's position per kept row, `[x, y]`, m.
    pub lure: Vec<[f32; 2]>,
    /// The incidents: tick, time, kind, boxes.
    pub events: Vec<Event>,
    /// Each incident kind's colour, as every plot and frame draws it.
    pub kind_colours: Vec<(&'static str, String)>,
    /// The runners' mean body radius, m (their drawn size).
    pub radius: f64,
    /// `model.perception_delay`, s: a perceived runner is drawn where it
    /// was that long ago, carried forward at its velocity then.
    pub perception_delay: f64,
}

/// One incident, for the timeline.
#[derive(Debug, Serialize)]
pub struct Event {
    /// Tick it was logged at.
    pub tick: u64,
    /// Time, s.
    pub t: f64,
    /// `bump`, `check`, `crowd` or `fall`.
    pub kind: &'static str,
    /// The runners involved.
    pub boxes: Vec<usize>,
}

/// The packed race: its metadata and its numbers, laid out
/// `[column][runner][row]`, each run of rows as first value then changes.
#[derive(Debug)]
pub struct Packed {
    /// What the numbers are.
    pub meta: Meta,
    /// zlib-compressed little-endian `i32`s.
    pub data: Vec<u8>,
}

/// `v` in micro-units, as `runners.csv` writes it (NaN: 0).
fn micro(v: f64) -> i32 {
    if v.is_finite() {
        (v * 1e6).round().clamp(i32::MIN as f64, i32::MAX as f64) as i32
    } else {
        0
    }
}

/// The rail `kind` of `track` in order along it.
fn rail(track: &Track, kind: RailKind) -> Vec<[f32; 2]> {
    let mut pts: Vec<_> = track.rails().points().iter().filter(|p| p.rail == kind).collect();
    pts.sort_by(|a, b| a.along.total_cmp(&b.along));
    pts.iter().map(|p| [p.position.x as f32, p.position.y as f32]).collect()
}

/// The number of column `c` of `row`.
fn value(row: &crate::race_folder::RunnerRecord, c: usize) -> f64 {
    let r = &row.row;
    let flag = |b: bool| if b { 1.0 } else { 0.0 };
    match c {
        0 => r.position.x,
        1 => r.position.y,
        2 => r.velocity.x,
        3 => r.velocity.y,
        4 => r.speed,
        5 => r.heading,
        6 => r.yaw_rate,
        7 => r.distance,
        8 => r.rail_offset,
        9 => r.lateral_jerk.unwrap_or(f64::NAN),
        10 => crate::track::SECTION_NAMES
            .iter()
            .position(|s| *s == r.section)
            .unwrap_or(0) as f64,
        11 => flag(r.finished),
        12 => flag(r.fallen),
        // The boxes perceived, a bit mask: stored as the whole number
        // itself (its micro-units are the mask), not a million times it.
        13 => r.perceived.map_or(0.0, |m| m as f64 * 1e-6),
        _ => {
            let f = (c - STATE_COLUMNS.len()) / 2;
            let v = r.factors.get(f).copied().unwrap_or_default();
            if (c - STATE_COLUMNS.len()).is_multiple_of(2) {
                v.x
            } else {
                v.y
            }
        }
    }
}

/// Packs `folder`'s race for the Inspector, within [`MAX_VALUES`].
pub fn pack(folder: &RaceFolder) -> Packed {
    pack_within(folder, MAX_VALUES)
}

/// Packs `folder`'s race keeping at most about `max_values` numbers: every
/// k-th recorded row, k the least that fits.
pub fn pack_within(folder: &RaceFolder, max_values: usize) -> Packed {
    let rows = folder.runners.iter().map(|r| r.rows.len()).min().unwrap_or(0);
    let columns: Vec<String> = STATE_COLUMNS
        .iter()
        .map(|c| c.to_string())
        .chain(
            folder
                .factor_names
                .iter()
                .flat_map(|f| [format!("{f}_x"), format!("{f}_y")]),
        )
        .collect();
    let per_row = columns.len() * folder.runners.len();
    let every = (rows * per_row).div_ceil(max_values.max(1)).max(1);
    let kept: Vec<usize> = (0..rows).step_by(every).collect();
    let data = compress(&numbers(folder, columns.len(), &kept));
    let track = Track::new(&folder.scenario.track);
    let first = &folder.runners[0].rows;
    let meta = Meta {
        rows: kept.len(),
        every,
        record_every: folder.scenario.outputs.record_every,
        dt: folder.scenario.simulation.dt,
        ticks: kept.iter().map(|&i| first[i].tick).collect(),
        times: kept.iter().map(|&i| first[i].t).collect(),
        boxes: folder.runners.iter().map(|r| r.box_number).collect(),
        rugs: folder
            .runners
            .iter()
            .map(|r| {
                let rug = &folder.scenario.render.rugs[(r.box_number - 1) % folder.scenario.render.rugs.len()];
                (rug.colour.clone(), rug.number.clone())
            })
            .collect(),
        names: by_box(folder, |r| r.name.clone()),
        styles: by_box(folder, |r| r.style.name().to_string()),
        places: by_box(folder, |r| r.place),
        columns,
        factors: folder.factor_names.clone(),
        sections: crate::track::SECTION_NAMES.iter().map(|s| s.to_string()).collect(),
        rails: [rail(&track, RailKind::Inside), rail(&track, RailKind::Fence)],
        lure: kept
            .iter()
            .map(|&i| {
                folder
                    .lure
                    .get(i)
                    .map_or([f32::NAN; 2], |l| [l.position.x as f32, l.position.y as f32])
            })
            .collect(),
        events: folder
            .events
            .iter()
            .map(|e| Event {
                tick: e.tick,
                t: e.time,
                kind: e.kind.name(),
                boxes: std::iter::once(e.box_a).chain(e.box_b).collect(),
            })
            .collect(),
        kind_colours: crate::sim::components::EventKind::EVERY
            .iter()
            .map(|&k| {
                let [r, g, b] = crate::render::event_colour(k);
                (k.name(), format!("#{r:02x}{g:02x}{b:02x}"))
            })
            .collect(),
        radius: folder.scenario.runners.body_radius.mean,
        perception_delay: folder.scenario.model.perception_delay,
    };
    Packed { meta, data }
}

/// The numbers of the `kept` rows, `[column][runner][row]`, each run of
/// rows as its first value then the changes, as little-endian bytes.
fn numbers(folder: &RaceFolder, columns: usize, kept: &[usize]) -> Vec<u8> {
    let mut out: Vec<u8> = Vec::with_capacity(kept.len() * columns * folder.runners.len() * 4);
    for c in 0..columns {
        for runner in &folder.runners {
            let mut last = 0i32;
            for &i in kept {
                let v = micro(value(&runner.rows[i], c));
                out.extend(v.wrapping_sub(last).to_le_bytes());
                last = v;
            }
        }
    }
    out
}

/// `value` of each stored runner's result, in storage order.
fn by_box<T: Default>(folder: &RaceFolder, value: impl Fn(&crate::sim::RunnerResult) -> T) -> Vec<T> {
    folder
        .runners
        .iter()
        .map(|r| {
            folder
                .summary
                .runners
                .iter()
                .find(|s| s.box_number == r.box_number)
                .map_or_else(T::default, &value)
        })
        .collect()
}

/// `bytes` zlib-compressed.
fn compress(bytes: &[u8]) -> Vec<u8> {
    use std::io::Write as _;
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::new(6));
    // Writing into a Vec cannot fail.
    let _ = z.write_all(bytes);
    z.finish().unwrap_or_default()
}
