//! `merge`: batch folders (usually the shards of one batch) combined into
//! the files and summary one run of all their seeds would have written.
//!
//! Everything is read and checked before anything is written: the folders
//! must hold the same scenario (`scenario.toml`, byte for byte), no seed
//! may appear twice (the same shard given twice, or overlapping runs), and
//! every row must parse: each field of `results.csv`, `sections.csv` and
//! `events.csv` is checked against its column's type, an error naming the
//! file, line, column and field; and the folders must be of one batch, each
//! row agreeing with it, and run by one build of the program (its
//! version, commit and target CPU features: cluster nodes differ)
//! ([`super::merge_check`]). A merge that covers less than a whole batch (a
//! shard missing, or a shard stopped by Ctrl-C) is written but marked
//! `complete: false`, and [`Merged::missing`] says what is missing.

use super::merge_check::{
    Batch, batch_of, check_counts, check_events, check_results, check_sections, read_batch_summary, same_batch,
    same_build,
};
use super::rows::{EVENTS_FIELDS, Field, RESULTS_FIELDS, SECTIONS_FIELDS};
use super::summary::{Accumulator, BatchSummary, Build};
use super::{EVENTS_HEADER, RESULTS_HEADER, SCENARIO_FILE, SECTIONS_HEADER};
use crate::error::{InputError, SimError};
use crate::output::OutputDir;
use crate::scenario::parse_str;
use std::collections::{BTreeMap, BTreeSet};
use std::io::Read;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// What a merge wrote.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The merged summary (also in `summary.json`).
    pub summary: BatchSummary,
    /// Why the merge is not a whole batch: missing shards, folders stopped
    /// early. Empty when complete.
    pub missing: Vec<String>,
}

/// One folder's files, checked.
struct Folder {
    summary: BatchSummary,
    /// The batch it says it belongs to.
    batch: Batch,
    /// The build that ran it.
    build: Build,
    scenario: String,
    /// `(seed, box, line)`.
    results: Vec<(u64, u64, String)>,
    /// `(seed, section name, line)`.
    sections: Vec<(u64, String, String)>,
    /// `(seed, line)`, in the folder's order (each race's in the order logged).
    events: Vec<(u64, String)>,
}

fn read(dir: &Path, name: &str) -> Result<String, SimError> {
    let p = dir.join(name);
    let label = p.display().to_string();
    let what = format!("the batch folder's {name}");
    // A regular file, read whole but not bounded: a shard's results.csv
    // grows with its races.
    let mut text = String::new();
    crate::input_file::open(&p, &label, &what)?
        .read_to_string(&mut text)
        .map_err(|e| InputError::file(&label, format!("cannot read {what}: {e}")))?;
    Ok(text)
}

/// Rows of a CSV file after its header, split into fields, each checked
/// against its column's type (`fields`, in header order); a header other
/// than `header`, a row with another number of fields or a field that does
/// not parse is an error naming the file, line and column (1-based, in
/// characters) and the column's name.
fn rows<'a>(
    dir: &Path,
    name: &str,
    text: &'a str,
    header: &str,
    fields: &[Field],
) -> Result<Vec<(usize, Vec<&'a str>)>, SimError> {
    let file = dir.join(name).display().to_string();
    let mut lines = text.lines();
    if lines.next() != Some(header) {
        return Err(InputError::field(file, "header", "is not a batch file's header", header).into());
    }
    let names: Vec<&str> = header.split(',').collect();
    let width = names.len();
    lines
        .enumerate()
        .map(|(i, line)| {
            let fields_here: Vec<&str> = line.split(',').collect();
            if fields_here.len() != width {
                return Err(
                    InputError::file(file.clone(), format!("{} fields, not {width}", fields_here.len()))
                        .at(i + 2, 1)
                        .into(),
                );
            }
            let mut column = 1;
            for ((text, field), name) in fields_here.iter().zip(fields).zip(&names) {
                if let Err(allowed) = field.check(text) {
                    return Err(
                        InputError::field(file.clone(), *name, format!("`{text}` does not parse"), allowed)
                            .at(i + 2, column)
                            .into(),
                    );
                }
                column += text.chars().count() + 1;
            }
            Ok((i + 2, fields_here))
        })
        .collect()
}

/// A field [`rows`] checked to be a whole number.
fn whole(text: &str) -> u64 {
    text.parse().unwrap_or_default()
}

/// An error naming `name`:`line` of `dir`: a row of a race the folder's
/// `results.csv` does not have.
fn stray(dir: &Path, name: &str, line: usize, seed: u64) -> SimError {
    InputError::field(
        dir.join(name).display().to_string(),
        "seed",
        format!("seed {seed} has no rows in results.csv"),
        "the seeds of the folder's results.csv",
    )
    .at(line, 1)
    .into()
}

fn load(dir: &Path) -> Result<Folder, SimError> {
    let summary = read_batch_summary(dir, &read(dir, "summary.json")?)?;
    let batch = batch_of(dir, &summary)?;
    let build = summary.build.clone();
    let scenario = read(dir, SCENARIO_FILE)?;
    let parsed = parse_str(&scenario, &dir.join(SCENARIO_FILE).display().to_string())?;
    let runners = parsed.runners.count;
    let text = read(dir, "results.csv")?;
    let result_rows = rows(dir, "results.csv", &text, RESULTS_HEADER, &RESULTS_FIELDS)?;
    check_results(dir, &batch, runners, parsed.simulation.time_limit, &result_rows)?;
    let results: Vec<(u64, u64, String)> = result_rows
        .iter()
        .map(|(_, f)| (whole(f[0]), whole(f[1]), format!("{}\n", f.join(","))))
        .collect();
    let seeds: BTreeSet<u64> = results.iter().map(|r| r.0).collect();
    let text = read(dir, "sections.csv")?;
    let section_rows = rows(dir, "sections.csv", &text, SECTIONS_HEADER, &SECTIONS_FIELDS)?;
    let mut sections = Vec::new();
    for (line, f) in &section_rows {
        let seed = whole(f[0]);
        if !seeds.contains(&seed) {
            return Err(stray(dir, "sections.csv", *line, seed));
        }
        sections.push((seed, f[1].to_string(), format!("{}\n", f.join(","))));
    }
    check_sections(dir, &seeds.iter().copied().collect::<Vec<_>>(), &section_rows)?;
    let text = read(dir, "events.csv")?;
    let event_rows = rows(dir, "events.csv", &text, EVENTS_HEADER, &EVENTS_FIELDS)?;
    check_events(dir, runners, &event_rows)?;
    let mut events = Vec::new();
    for (line, f) in &event_rows {
        let seed = whole(f[0]);
        if !seeds.contains(&seed) {
            return Err(stray(dir, "events.csv", *line, seed));
        }
        events.push((seed, format!("{}\n", f.join(","))));
    }
    check_counts(dir, &result_rows, &section_rows, &event_rows)?;
    Ok(Folder {
        summary,
        batch,
        build,
        scenario,
        results,
        sections,
        events,
    })
}

/// What is missing for `folders` to be one whole batch: folders stopped
/// early, and the shards of a sharded batch that were not given.
fn missing(dirs: &[&Path], folders: &[Folder]) -> Vec<String> {
    let mut why: Vec<String> = dirs
        .iter()
        .zip(folders)
        .filter(|(_, f)| !f.summary.complete)
        .map(|(d, _)| format!("{} was stopped before its last race", d.display()))
        .collect();
    let shard = |f: &Folder| f.summary.shard.map(|(i, k)| (i, k, f.summary.first_seed));
    let shards: Vec<Option<(u64, u64, u64)>> = folders.iter().map(shard).collect();
    if let Some(Some((_, k, first))) = shards.first()
        && shards
            .iter()
            .all(|s| s.is_some_and(|(_, k2, f2)| k2 == *k && f2 == *first))
    {
        let given: Vec<u64> = shards.iter().flatten().map(|s| s.0).collect();
        let absent: Vec<String> = (1..=*k)
            .filter(|i| !given.contains(i))
            .map(|i| format!("{i}/{k}"))
            .collect();
        if !absent.is_empty() {
            why.push(format!("shard {} not given", absent.join(", ")));
        }
    }
    why
}

/// Combines batch folders into `out`: their rows in seed order, the
/// scenario, and the summary of all of them (identical to one run of the
/// same seeds). Once `stop` is set (a signal) it stops before the next
/// file, with the files so far under their names and no `summary.json`:
/// a folder without it is incomplete to every reader.
pub fn merge(dirs: &[&Path], out: &OutputDir, stop: &AtomicBool) -> Result<Merged, SimError> {
    let stopped = || -> Result<(), SimError> {
        if stop.load(Ordering::Relaxed) {
            return Err(SimError::Runtime(
                "merge stopped by a signal: no summary.json written".into(),
            ));
        }
        Ok(())
    };
    let folders: Vec<Folder> = dirs.iter().map(|d| load(d)).collect::<Result<_, _>>()?;
    let Some(first) = folders.first() else {
        return Err(InputError::file("command line", "no batch folder to merge").into());
    };
    for (dir, f) in dirs.iter().zip(&folders).skip(1) {
        if f.scenario != first.scenario {
            // A survey file's hash (`rail_sha256`, `camber_sha256`) is the
            // only difference when the same path held different files.
            let differing = f.scenario.lines().zip(first.scenario.lines()).find(|(a, b)| a != b);
            let why = match differing {
                Some((line, _)) if line.contains("_sha256") => format!(
                    "differs from {}: a survey file was edited, or differs between machines \
                     (`{}`: its SHA-256 as each shard read it)",
                    dirs[0].join(SCENARIO_FILE).display(),
                    line.split('=').next().unwrap_or(line).trim()
                ),
                _ => format!("differs from {}", dirs[0].join(SCENARIO_FILE).display()),
            };
            return Err(InputError::field(
                dir.join(SCENARIO_FILE).display().to_string(),
                "scenario",
                why,
                "folders of one batch: the same scenario in every folder",
            )
            .into());
        }
    }
    let batches: Vec<Batch> = folders.iter().map(|f| f.batch).collect();
    same_batch(dirs, &batches)?;
    let builds: Vec<Build> = folders.iter().map(|f| f.build.clone()).collect();
    same_build(dirs, &builds)?;
    let mut owner: BTreeMap<u64, usize> = BTreeMap::new();
    for (i, f) in folders.iter().enumerate() {
        for &(seed, _, _) in &f.results {
            if let Some(&j) = owner.get(&seed)
                && j != i
            {
                return Err(InputError::field(
                    dirs[i].join("results.csv").display().to_string(),
                    "seed",
                    format!("seed {seed} is also in {}", dirs[j].display()),
                    "folders with no seed in common (each shard once)",
                )
                .into());
            }
            owner.insert(seed, i);
        }
    }
    let mut results: Vec<&(u64, u64, String)> = folders.iter().flat_map(|f| &f.results).collect();
    results.sort_by_key(|r| (r.0, r.1));
    let mut names: Vec<&str> = Vec::new();
    for f in &folders {
        for (_, name, _) in &f.sections {
            if !names.contains(&name.as_str()) {
                names.push(name);
            }
        }
    }
    let mut sections: Vec<(u64, usize, &str)> = folders
        .iter()
        .flat_map(|f| &f.sections)
        .map(|(seed, name, line)| (*seed, names.iter().position(|n| n == name).unwrap_or(0), line.as_str()))
        .collect();
    sections.sort_by_key(|r| (r.0, r.1));
    // A stable sort: each race's events keep the order it logged them.
    let mut events: Vec<&(u64, String)> = folders.iter().flat_map(|f| &f.events).collect();
    events.sort_by_key(|e| e.0);
    let runners = folders.iter().map(|f| f.summary.boxes.len()).max().unwrap_or(0);
    let missing = missing(dirs, &folders);

    let mut acc = Accumulator::new(runners, &names);
    for (_, _, line) in &results {
        acc.add_results(line);
    }
    for (_, _, line) in &sections {
        acc.add_sections(line);
    }
    for (_, line) in &events {
        acc.add_events(line);
    }
    let scenario_name = first.summary.scenario.as_str();
    let seeds = super::Seeds {
        shard: None,
        ..first.batch.seeds
    };
    let mut summary = acc.summary(scenario_name, seeds, missing.is_empty());
    // The races are the shards' (one build, checked above), not this merge's.
    summary.build = first.build.clone();
    summary.missing.clone_from(&missing);
    stopped()?;
    out.write_with("results.csv", |w| {
        writeln!(w, "{RESULTS_HEADER}")?;
        results.iter().try_for_each(|(_, _, line)| w.write_all(line.as_bytes()))
    })?;
    stopped()?;
    out.write_with("sections.csv", |w| {
        writeln!(w, "{SECTIONS_HEADER}")?;
        sections
            .iter()
            .try_for_each(|(_, _, line)| w.write_all(line.as_bytes()))
    })?;
    stopped()?;
    out.write_with("events.csv", |w| {
        writeln!(w, "{EVENTS_HEADER}")?;
        events.iter().try_for_each(|(_, line)| w.write_all(line.as_bytes()))
    })?;
    out.write_with(SCENARIO_FILE, |w| w.write_all(first.scenario.as_bytes()))?;
    stopped()?;
    summary.write(out)?;
    Ok(Merged { summary, missing })
}
