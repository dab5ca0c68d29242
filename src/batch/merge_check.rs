//! What `merge` checks of each folder beyond the types of its fields: the
//! batch it says it belongs to (`summary.json`: first seed, races of the
//! whole batch, shard I/K) and the build that ran it (`build`: version,
//! commit, target CPU features) agreeing with the other folders', and its rows
//! agreeing with that batch and with the scenario: boxes and places of the
//! race (a place `1..=N`, or empty with an empty time for a runner that did
//! not finish), as many rows per seed as the scenario has runners, one row
//! per section, and exactly the shard's own seeds, in order (all of them
//! when the folder says it is complete, the first ones when it was
//! stopped). Every refusal is an [`InputError`] (exit 2) naming the file,
//! line:column and field, or both folders and the field.

use super::{BatchSummary, Build, EventRow, ResultRow, SectionRow, Seeds};
use crate::error::{InputError, SimError};
use crate::race_folder::Located;
use crate::track::SECTION_NAMES;
use std::path::Path;

/// The batch a folder's `summary.json` says it belongs to, and whether it
/// ran all of its seeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Batch {
    /// The batch's seeds (every shard's) and this folder's shard.
    pub(super) seeds: Seeds,
    /// `complete`.
    pub(super) complete: bool,
}

/// What the fields of a batch's `summary.json` that `merge` reads must be
/// (the others are checked by their types).
const SUMMARY_ALLOWED: [(&str, &str); 5] = [
    ("first_seed", "a whole number >= 0"),
    ("races_requested", "a whole number >= 0"),
    ("complete", "true or false"),
    ("shard", SHARD_ALLOWED),
    (
        "build",
        "an object with the strings version, commit, target and target_features",
    ),
];

const SHARD_ALLOWED: &str = "null or [I, K] with 1 <= I <= K <= races_requested";

/// The folder `dir`'s `summary.json` (its `text`), typed: an error names
/// the field (`shard`, `build.commit`, `boxes[2].win_share.lo`), what it
/// is, and what a batch of this version writes there.
pub(super) fn read_batch_summary(dir: &Path, text: &str) -> Result<BatchSummary, SimError> {
    let file = dir.join("summary.json").display().to_string();
    Ok(crate::json_file::parse(
        &file,
        text,
        "a batch of this version",
        &SUMMARY_ALLOWED,
    )?)
}

/// The batch recorded in the folder `dir`'s `summary`: its shard within
/// the batch's races, and its seeds within 64 bits.
pub(super) fn batch_of(dir: &Path, summary: &BatchSummary) -> Result<Batch, SimError> {
    let file = dir.join("summary.json").display().to_string();
    let refuse = |field: &str, value: String, allowed: &str| -> SimError {
        InputError::field(
            &file,
            field,
            format!("is {value}, not what a batch of this version writes"),
            allowed,
        )
        .into()
    };
    let (first, races) = (summary.first_seed, summary.races_requested);
    let shard = summary.shard;
    if let Some((i, k)) = shard
        && !((1..=k).contains(&i) && k <= races)
    {
        return Err(refuse("shard", format!("[{i}, {k}]"), SHARD_ALLOWED));
    }
    super::check_seed_range(first, races)
        .map_err(|_| refuse("races_requested", races.to_string(), "seeds that fit in 64 bits"))?;
    Ok(Batch {
        seeds: Seeds { races, first, shard },
        complete: summary.complete,
    })
}

/// Every folder of the same batch as the first: first seed, races of the
/// whole batch, and the number of shards.
pub(super) fn same_batch(dirs: &[&Path], batches: &[Batch]) -> Result<(), SimError> {
    let (Some(d0), Some(b0)) = (dirs.first(), batches.first()) else {
        return Ok(());
    };
    let shards = |b: &Batch| b.seeds.shard.map_or("none".to_string(), |(_, k)| format!("K = {k}"));
    for (dir, b) in dirs.iter().zip(batches).skip(1) {
        let differs = [
            ("first_seed", b0.seeds.first.to_string(), b.seeds.first.to_string()),
            ("races_requested", b0.seeds.races.to_string(), b.seeds.races.to_string()),
            ("shard", shards(b0), shards(b)),
        ];
        if let Some((field, a, here)) = differs.into_iter().find(|(_, a, b)| a != b) {
            return Err(InputError::field(
                dir.join("summary.json").display().to_string(),
                field,
                format!(
                    "{here} here but {a} in {}: folders of different batches",
                    d0.join("summary.json").display()
                ),
                "folders of one batch: the same first_seed, races_requested and shard count K in every folder",
            )
            .into());
        }
    }
    Ok(())
}

/// Every folder run by the same build as the first: the same version,
/// commit, target and target CPU features (cluster nodes may hold
/// different builds of the program, whose races need not agree).
pub(super) fn same_build(dirs: &[&Path], builds: &[Build]) -> Result<(), SimError> {
    let (Some(d0), Some(b0)) = (dirs.first(), builds.first()) else {
        return Ok(());
    };
    for (dir, b) in dirs.iter().zip(builds).skip(1) {
        if let Some(((field, a), (_, here))) = b0.fields().into_iter().zip(b.fields()).find(|((_, a), (_, b))| a != b) {
            return Err(InputError::field(
                dir.join("summary.json").display().to_string(),
                format!("build.{field}"),
                format!(
                    "`{here}` here but `{a}` in {}: shards run by different builds",
                    d0.join("summary.json").display()
                ),
                "folders of one build: the same version, commit, target and target_features in every folder (rerun the odd shards with one build)",
            )
            .into());
        }
    }
    Ok(())
}

/// An error at field `i` of `row` of `file`.
fn at<R>(file: &str, row: &Located<R>, i: usize, name: &str, what: String, allowed: String) -> SimError {
    InputError::field(file, name, what, allowed)
        .at(row.line, row.column(i))
        .into()
}

/// A finish time as the message gives it: as written for a time in the
/// race's range, in powers of ten past it.
fn seconds(t: f64) -> String {
    if t.abs() < 1e9 {
        format!("{t}")
    } else {
        format!("{t:e}")
    }
}

/// What the rows of `results.csv` are checked against: the file, the
/// race's runners and its time limit.
struct ResultsRules {
    file: String,
    runners: usize,
    /// `1..=runners`, for the messages.
    in_race: String,
    time_limit: f64,
}

/// The rows of one seed read so far: its first row, the boxes seen and
/// the places given.
struct SeedRows<'r> {
    first: &'r Located<ResultRow>,
    seen: Vec<bool>,
    places: Vec<usize>,
}

impl ResultsRules {
    /// One row's box, place and finish time, adding them to its seed's.
    fn check_row(&self, located: &Located<ResultRow>, seed: &mut SeedRows) -> Result<(), SimError> {
        let (file, runners, in_race) = (&self.file, self.runners, &self.in_race);
        let r = &located.row;
        let b = r.box_number;
        if !(1..=runners).contains(&b) {
            let what = format!("box {b} is not in the race");
            return Err(at(file, located, 1, "box", what, in_race.clone()));
        }
        if std::mem::replace(&mut seed.seen[b - 1], true) {
            let what = format!("box {b} twice for seed {}", r.seed);
            let allowed = format!("each box of {in_race} once per seed");
            return Err(at(file, located, 1, "box", what, allowed));
        }
        if let Some(p) = r.place
            && !(1..=runners).contains(&p)
        {
            let what = format!("place {p} is not a place of the race");
            let allowed = format!("{in_race}, or empty for a runner that did not finish");
            return Err(at(file, located, 2, "place", what, allowed));
        }
        if r.place.is_none() != r.finish_time_s.is_none() {
            let what = "a place without a finish time, or a time without a place".to_string();
            let allowed = "both given, or both empty for a runner that did not finish".to_string();
            return Err(at(file, located, 3, "finish_time_s", what, allowed));
        }
        if let Some(place) = r.place {
            seed.places.push(place);
        }
        if let Some(t) = r.finish_time_s
            && !(0.0..=self.time_limit).contains(&t)
        {
            let what = format!("{} s is not a finish time of the race", seconds(t));
            let allowed = format!("0..={} s (the scenario's simulation.time_limit)", self.time_limit);
            return Err(at(file, located, 3, "finish_time_s", what, allowed));
        }
        Ok(())
    }

    /// A seed's rows, complete: every box once, the finishers placed
    /// `1..=n` once each (the error at its first row).
    fn close(&self, seed: SeedRows) -> Result<(), SimError> {
        let (file, runners, first) = (&self.file, self.runners, seed.first);
        let n = seed.seen.iter().filter(|s| **s).count();
        let number = first.row.seed;
        if n != runners {
            let what = format!("seed {number} has {n} rows, the race {runners} runners");
            let allowed = format!("{runners} rows per seed, boxes {} once each", self.in_race);
            return Err(at(file, first, 0, "seed", what, allowed));
        }
        let mut places = seed.places;
        places.sort_unstable();
        if places.iter().enumerate().any(|(i, &p)| p != i + 1) {
            let what = format!("the places of seed {number} are {places:?}");
            let allowed = format!("the finishers placed 1..={} once each", places.len());
            return Err(at(file, first, 2, "place", what, allowed));
        }
        Ok(())
    }
}

/// The rows of `results.csv`: boxes and places of a race of `runners`,
/// `runners` rows per seed, and the seeds those of the folder's shard.
pub(super) fn check_results(
    dir: &Path,
    batch: &Batch,
    runners: usize,
    time_limit: f64,
    rows: &[Located<ResultRow>],
) -> Result<(), SimError> {
    let rules = ResultsRules {
        file: dir.join("results.csv").display().to_string(),
        runners,
        in_race: format!("1..={runners}"),
        time_limit,
    };
    let mut expected = batch.seeds.iter();
    let shard = batch
        .seeds
        .shard
        .map_or(String::new(), |(i, k)| format!(" of shard {i}/{k}"));
    let describe = format!(
        "the seeds{shard} of the batch of {} races from seed {}",
        batch.seeds.races, batch.seeds.first
    );
    let mut current: Option<SeedRows> = None;
    for located in rows {
        let seed = located.row.seed;
        if current.as_ref().is_none_or(|c| c.first.row.seed != seed) {
            if let Some(done) = current.take() {
                rules.close(done)?;
            }
            let next = expected.next();
            if next != Some(seed) {
                let what = match next {
                    Some(n) => format!("seed {seed} where {describe} go on with {n}"),
                    None => format!("seed {seed} is past {describe}"),
                };
                return Err(at(
                    &rules.file,
                    located,
                    0,
                    "seed",
                    what,
                    format!("{describe}, in order"),
                ));
            }
            current = Some(SeedRows {
                first: located,
                seen: vec![false; runners],
                places: Vec::with_capacity(runners),
            });
        }
        rules.check_row(located, current.as_mut().expect("opened above"))?;
    }
    if let Some(done) = current {
        rules.close(done)?;
    }
    if batch.complete
        && let Some(next) = expected.next()
    {
        return Err(InputError::field(
            &rules.file,
            "seed",
            format!("summary.json says complete, but seed {next} and those after it have no rows"),
            describe,
        )
        .into());
    }
    Ok(())
}

/// The rows of `sections.csv`: one row per section of the track for each
/// race of `results.csv` (`seeds`, in order; rows of other seeds are
/// refused before this).
pub(super) fn check_sections(dir: &Path, seeds: &[u64], rows: &[Located<SectionRow>]) -> Result<(), SimError> {
    let file = dir.join("sections.csv").display().to_string();
    let allowed = || format!("one row per section ({}) per seed", SECTION_NAMES.join(", "));
    let mut rows_of = std::collections::BTreeMap::<u64, Vec<&str>>::new();
    for located in rows {
        let (seed, name) = (located.row.seed, located.row.section.as_str());
        let names = rows_of.entry(seed).or_default();
        if !SECTION_NAMES.contains(&name) || names.contains(&name) {
            let what = format!("`{name}` is not a section, or twice for seed {seed}");
            return Err(at(&file, located, 1, "section", what, allowed()));
        }
        names.push(name);
    }
    for seed in seeds {
        let n = rows_of.get(seed).map_or(0, Vec::len);
        if n != SECTION_NAMES.len() {
            return Err(InputError::field(&file, "section", format!("seed {seed} has {n} rows"), allowed()).into());
        }
    }
    Ok(())
}

/// The rows of `events.csv`: boxes of the race.
pub(super) fn check_events(dir: &Path, runners: usize, rows: &[Located<EventRow>]) -> Result<(), SimError> {
    let file = dir.join("events.csv").display().to_string();
    for located in rows {
        let e = &located.row;
        for (i, name, b) in [(4, "box_a", Some(e.box_a)), (5, "box_b", e.box_b)] {
            if let Some(b) = b
                && !(1..=runners).contains(&b)
            {
                let what = format!("box {b} is not in the race");
                let allowed = format!("1..={runners}{}", if i == 5 { ", or empty" } else { "" });
                return Err(at(&file, located, i, name, what, allowed));
            }
        }
    }
    Ok(())
}

/// One race's bumps (once per pair), checks, crowds and falls.
type Counts = [u64; 4];

/// Each race's counts in `results.csv` (bumps summed over both runners,
/// halved), `sections.csv` and `events.csv` agree, or the merge is refused
/// naming the file and the line of the race's first row there.
pub(super) fn check_counts(
    dir: &Path,
    results: &[Located<ResultRow>],
    sections: &[Located<SectionRow>],
    events: &[Located<EventRow>],
) -> Result<(), SimError> {
    use crate::sim::components::EventKind;
    use std::collections::BTreeMap;
    // Per seed: the counts and the line of its first row.
    let mut from_results: BTreeMap<u64, (Counts, usize)> = BTreeMap::new();
    for Located { line, row: r, .. } in results {
        let e = from_results.entry(r.seed).or_insert(([0; 4], *line));
        e.0[0] += r.bumps;
        e.0[1] += r.checks;
        e.0[2] += r.crowds;
        e.0[3] += u64::from(r.fell);
    }
    let mut from_sections: BTreeMap<u64, (Counts, usize)> = BTreeMap::new();
    for Located { line, row, .. } in sections {
        let e = from_sections.entry(row.seed).or_insert(([0; 4], *line));
        for (sum, n) in e.0.iter_mut().zip(row.events) {
            *sum += n;
        }
    }
    let mut from_events: BTreeMap<u64, (Counts, usize)> = BTreeMap::new();
    let kinds = [EventKind::Bump, EventKind::Check, EventKind::Crowd, EventKind::Fall];
    for Located { line, row, .. } in events {
        let e = from_events.entry(row.seed).or_insert(([0; 4], *line));
        if let Some(k) = kinds.iter().position(|k| *k == row.kind) {
            e.0[k] += 1;
        }
    }
    let names = ["bumps", "checks", "crowds", "falls"];
    for (seed, (mut counts, line)) in from_results {
        let file = dir.join("results.csv").display().to_string();
        if counts[0] % 2 == 1 {
            return Err(InputError::field(
                &file,
                "bumps",
                format!("seed {seed}: the runners' bumps sum to {}, an odd number", counts[0]),
                "each bump in both runners' counts: an even sum per race",
            )
            .at(line, 1)
            .into());
        }
        counts[0] /= 2;
        for (name, other) in [("sections.csv", &from_sections), ("events.csv", &from_events)] {
            let (theirs, at_line) = other.get(&seed).copied().unwrap_or(([0; 4], 0));
            if let Some(k) = (0..4).find(|&k| theirs[k] != counts[k]) {
                let what = format!(
                    "seed {seed} has {} {} here but {} in {file}:{line}",
                    theirs[k], names[k], counts[k]
                );
                let file = dir.join(name).display().to_string();
                let err = InputError::field(
                    &file,
                    names[k],
                    what,
                    "the same per-race counts in results.csv, sections.csv and events.csv",
                );
                return Err(if at_line > 0 { err.at(at_line, 1) } else { err }.into());
            }
        }
    }
    Ok(())
}
