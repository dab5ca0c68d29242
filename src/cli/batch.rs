//! `greyhound-sim batch`, `merge` and `compare`: many races, shards, and
//! design comparisons on common random numbers.

use super::load_scenario;
use greyhound_sim::batch::{CompareRow, Seeds, check_seed_range, compare, merge, parse_shard, run_batch};
use greyhound_sim::error::{InputError, SimError};
use greyhound_sim::output::OutputDir;
use greyhound_sim::track::GeometryChange;
use std::io::IsTerminal;
use std::path::PathBuf;

/// Arguments of `greyhound-sim batch`.
#[derive(clap::Args)]
pub struct BatchArgs {
    /// Scenario file (default: the embedded 525 m race at The Meadows).
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Scenario fields overridden before validation.
    #[command(flatten)]
    set: super::SetArgs,
    /// Number of races, 1..=100000000 (seeds S, S+1, ...); 200 by default,
    /// as for `compare`, `sweep` and `validate`.
    #[arg(long, value_name = "N", default_value_t = 200, value_parser = super::whole_in::<u64>(1, 100_000_000))]
    races: u64,
    /// First seed (default: the scenario's).
    #[arg(long, value_name = "S", value_parser = super::whole_in::<u64>(0, u64::MAX))]
    seed: Option<u64>,
    /// Worker threads (default: all cores), 1..=1024.
    #[arg(long, value_name = "T", value_parser = super::whole_in::<u64>(1, 1024))]
    threads: Option<u64>,
    /// Run only the I-th of K interleaved slices of the seeds (1 <= I <= K).
    #[arg(long, value_name = "I/K")]
    shard: Option<String>,
    /// Output folder for results.csv, sections.csv, events.csv, scenario.toml, summary.json.
    #[arg(long, value_name = "DIR", default_value = "batch-out")]
    out: PathBuf,
    /// Write into a non-empty output folder.
    #[arg(long)]
    force: bool,
    /// Print the summary as JSON on stdout (the document the folder's
    /// file holds) instead of the text table, for scripts and notebooks.
    #[arg(long)]
    json: bool,
}

pub(crate) fn threads(t: Option<u64>) -> usize {
    t.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |t| t as usize,
    )
}

/// Runs `work` with a progress callback (races done) that drives a bar
/// with races/s and ETA over `total` races on a terminal (cleared when
/// `work` returns); with stderr redirected (a log, a scheduler's output
/// file) a plain line instead at each tenth of the work, so a long run
/// says how far it is without filling its log (stdout stays clean).
pub(crate) fn with_progress<T>(total: u64, work: impl FnOnce(&dyn Fn(u64)) -> T) -> T {
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(total);
        b.set_style(
            indicatif::ProgressStyle::with_template("races {pos}/{len} {wide_bar} {per_sec} eta {eta}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let started = std::time::Instant::now();
    // The last tenth logged (without a terminal).
    let logged = std::sync::atomic::AtomicU64::new(0);
    let result = work(&|done| {
        if let Some(b) = &bar {
            b.set_position(done);
            return;
        }
        let tenth = (done * 10).checked_div(total).unwrap_or(10).min(10);
        if tenth > logged.fetch_max(tenth, std::sync::atomic::Ordering::Relaxed) {
            eprintln!("{}", progress_line(done, total, started.elapsed().as_secs_f64()));
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    result
}

/// A progress line for a log: `progress: races 300/1000 (30 %), 41.2 races/s, eta 17 s`.
fn progress_line(done: u64, total: u64, elapsed_s: f64) -> String {
    let rate = if elapsed_s > 0.0 { done as f64 / elapsed_s } else { 0.0 };
    let eta = if rate > 0.0 {
        format!("{:.0} s", (total - done.min(total)) as f64 / rate)
    } else {
        "-".into()
    };
    format!(
        "progress: races {done}/{total} ({} %), {rate:.1} races/s, eta {eta}",
        (done * 100).checked_div(total).unwrap_or(100)
    )
}

/// Runs `batch`.
pub fn run(args: &BatchArgs) -> Result<(), SimError> {
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
    let scenario = load_scenario(args.scenario.as_deref(), &args.set.overrides()?)?;
    let seeds = Seeds {
        races: args.races,
        first: args.seed.unwrap_or(scenario.simulation.seed),
        shard,
    };
    check_seed_range(seeds.first, seeds.races)?;
    if let Some((i, k)) = shard
        && k > args.races
    {
        return Err(InputError::field(
            "command line",
            "--shard",
            format!("shard {i}/{k} of {} races would run none", args.races),
            format!("I/K with K <= --races ({})", args.races),
        )
        .into());
    }
    // SIGINT or SIGTERM: the races finished are written, then exit 130 or 143.
    let stop = super::signals::install();
    let out = OutputDir::for_run(&args.out, args.force)?;
    let started = std::time::Instant::now();
    let run = with_progress(seeds.iter().count() as u64, |progress| {
        run_batch(&scenario, seeds, threads(args.threads), &out, stop, progress)
    })?;
    let secs = started.elapsed().as_secs_f64();
    if args.json {
        print_json(&run.summary)?;
        return Ok(());
    }
    outln!(
        "{} races in {secs:.1} s ({:.0} races/s){}",
        run.races,
        run.races as f64 / secs.max(1e-9),
        if run.interrupted {
            " - stopped early, summary covers these"
        } else {
            ""
        }
    );
    outln!("{:>4} {:>20} {:>20}", "box", "win share (95% CI)", "mean place");
    for b in &run.summary.boxes {
        outln!(
            "{:>4} {:>6.3} {:<14} {:>6.2} {}",
            b.box_number,
            b.win_share.value,
            interval(&b.win_share, 3),
            b.mean_place.value,
            interval(&b.mean_place, 2)
        );
    }
    let i = &run.summary.interfered.share;
    outln!(
        "runners interfered with (bump, check, crowd, fence or fall): {:.3} {}",
        i.value,
        interval(i, 3)
    );
    for s in &run.summary.sections {
        outln!(
            "  in {:<14} {:.3} {}",
            s.section,
            s.interfered_share.value,
            interval(&s.interfered_share, 3)
        );
    }
    outln!("intervals: {}", run.summary.intervals);
    outln!("files -> {}", out.path().display());
    Ok(())
}

/// `doc` as pretty JSON on stdout (`--json`).
fn print_json(doc: &impl serde::Serialize) -> Result<(), SimError> {
    let text = serde_json::to_string_pretty(doc).map_err(|e| SimError::Runtime(format!("--json: {e}")))?;
    outln!("{text}");
    Ok(())
}

/// `[lo, hi]` to `digits` decimals, or `[-]` where there is none.
fn interval(e: &greyhound_sim::batch::Estimate, digits: usize) -> String {
    if e.lo.is_nan() || e.hi.is_nan() {
        "[-]".to_string()
    } else {
        format!("[{:.digits$}, {:.digits$}]", e.lo, e.hi)
    }
}

/// Arguments of `greyhound-sim merge`.
#[derive(clap::Args)]
pub struct MergeArgs {
    /// Shard folders written by `batch --shard`.
    #[arg(value_name = "DIR", required = true)]
    dirs: Vec<PathBuf>,
    /// Output folder for the merged results.
    #[arg(long, value_name = "DIR", default_value = "batch-merged")]
    out: PathBuf,
    /// Write into a non-empty output folder.
    #[arg(long)]
    force: bool,
}

/// Runs `merge`.
pub fn run_merge(args: &MergeArgs) -> Result<(), SimError> {
    for d in &args.dirs {
        if !d.is_dir() {
            return Err(InputError::file(d.display().to_string(), "no such batch folder").into());
        }
    }
    // Each folder read is locked for reading before the output is made: one
    // being written is refused (exit 2, naming it and its writer) with
    // nothing created.
    let _reading = args
        .dirs
        .iter()
        .map(|d| greyhound_sim::output::lock::lock(d, false))
        .collect::<Result<Vec<_>, _>>()?;
    // SIGINT or SIGTERM: stop before the next file, no summary, exit 130 or 143.
    let stop = super::signals::install();
    let out = OutputDir::for_run(&args.out, args.force)?;
    let dirs: Vec<&std::path::Path> = args.dirs.iter().map(PathBuf::as_path).collect();
    // A failure part-way (a full disk, a stop) leaves nothing new.
    let merged = merge(&dirs, &out, stop).inspect_err(|_| {
        let _ = out.roll_back();
    })?;
    outln!(
        "{} races from {} folders -> {}",
        merged.summary.races,
        dirs.len(),
        out.path().display()
    );
    for why in &merged.missing {
        outln!("incomplete (summary.json says complete: false): {why}");
    }
    Ok(())
}

/// Arguments of `greyhound-sim compare`.
#[derive(clap::Args)]
pub struct CompareArgs {
    /// Scenario A (default: the embedded 525 m race at The Meadows).
    #[arg(value_name = "A.toml")]
    a: Option<PathBuf>,
    /// Scenario B (default: A again, so `compare --set-b FIELD=VALUE` is
    /// one scenario against itself with one change).
    #[arg(value_name = "B.toml")]
    b: Option<PathBuf>,
    /// Races per scenario (the same seeds for both), 1..=10000000.
    #[arg(long, value_name = "N", default_value_t = 200, value_parser = super::whole_in::<u64>(1, 10_000_000))]
    races: u64,
    /// Override a field of both scenarios before validation, by its TOML
    /// path (repeatable; as `race --set`).
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    set: Vec<String>,
    /// Override a field of scenario A only (repeatable; after --set).
    #[arg(long = "set-a", value_name = "FIELD=VALUE")]
    set_a: Vec<String>,
    /// Override a field of scenario B only (repeatable; after --set).
    #[arg(long = "set-b", value_name = "FIELD=VALUE")]
    set_b: Vec<String>,
    /// First seed (default: A's).
    #[arg(long, value_name = "S", value_parser = super::whole_in::<u64>(0, u64::MAX))]
    seed: Option<u64>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "T", value_parser = super::whole_in::<u64>(1, 1024))]
    threads: Option<u64>,
    /// Output folder for compare.md, compare.json, compare.png.
    #[arg(long, value_name = "DIR", default_value = "compare-out")]
    out: PathBuf,
    /// Write into a non-empty output folder.
    #[arg(long)]
    force: bool,
    /// Print the summary as JSON on stdout (the document the folder's
    /// file holds) instead of the text table, for scripts and notebooks.
    #[arg(long)]
    json: bool,
}

fn table(rows: &[CompareRow]) -> String {
    let mut s = String::from("| metric | A | B | B - A | 95 % CI |\n|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {:.4} | {:.4} | {:+.4} | [{:+.4}, {:+.4}] |\n",
            r.metric, r.a, r.b, r.difference.value, r.difference.lo, r.difference.hi
        ));
    }
    s
}

/// A side's overrides for `compare.md`: ` with --set X --set-b Y`, or
/// nothing.
fn settings(both: &[String], own: &[String], flag: &str) -> String {
    let all: Vec<String> = both
        .iter()
        .map(|x| format!("`--set {x}`"))
        .chain(own.iter().map(|x| format!("`{flag} {x}`")))
        .collect();
    if all.is_empty() {
        String::new()
    } else {
        format!(" with {}", all.join(" "))
    }
}

/// Writes `compare.md`, `compare.json` and `compare.png` of a comparison
/// of the scenarios named `names` (A, B) from seed `first`: each side
/// labelled with its scenario and every override it got.
fn write_compare(
    out: &OutputDir,
    args: &CompareArgs,
    names: (&str, &str),
    first: u64,
    rows: &[CompareRow],
    geometry: &[GeometryChange],
) -> Result<(), SimError> {
    let (a_name, b_name) = names;
    // Each side as run: its scenario and every override it got, so two
    // sides of one name (a `--set-b` study) are told apart everywhere.
    let side = |name: &str, own: &[String], flag: &str| {
        let mut sets: Vec<String> = args.set.iter().map(|x| format!("--set {x}")).collect();
        sets.extend(own.iter().map(|x| format!("{flag} {x}")));
        if sets.is_empty() {
            name.to_string()
        } else {
            format!("{name}, {}", sets.join(" "))
        }
    };
    let (label_a, label_b) = (
        side(a_name, &args.set_a, "--set-a"),
        side(b_name, &args.set_b, "--set-b"),
    );
    let md = format!(
        "# {label_a} (A) vs {label_b} (B)\n\n- A: `{}`{}\n- B: `{}`{}\n\n{} races each on seeds {first}..{} (common random numbers).\n\n{}\n{}",
        file_name(args.a.as_deref()),
        settings(&args.set, &args.set_a, "--set-a"),
        file_name(b_file(args)),
        settings(&args.set, &args.set_b, "--set-b"),
        args.races,
        first + args.races - 1,
        table(rows),
        geometry_table(geometry)
    );
    if !args.json {
        out!("{md}");
    }
    out.write_with("compare.md", |w| w.write_all(md.as_bytes()))?;
    let doc = serde_json::json!({
            "a": a_name,
            "b": b_name,
            "a_label": label_a,
            "b_label": label_b,
            "a_file": file_name(args.a.as_deref()),
            "b_file": file_name(b_file(args)),
            "set": args.set,
            "set_a": args.set_a,
            "set_b": args.set_b,
            "races": args.races,
            "first_seed": first,
            "rows": rows,
            "geometry": geometry
    });
    out.write_with("compare.json", |w| {
        serde_json::to_writer_pretty(&mut *w, &doc)?;
        writeln!(w)
    })?;
    if args.json {
        print_json(&doc)?;
    }
    // The figure's title fits its width: a long list of overrides is cut
    // there (compare.md and compare.json hold it whole).
    let short = |l: &str| short_line(l, 70);
    let title = format!("A: {} vs B: {}", short(&label_a), short(&label_b));
    let moved = format!(
        "derived geometry B - A: {}",
        greyhound_sim::track::changes_line(geometry)
    );
    greyhound_sim::plots::write_compare_plot(out.path(), (&title, &short_line(&moved, 150)), rows)?;
    Ok(())
}

/// The scenario file B is read from: B's, else A's (`None`: the embedded
/// default).
fn b_file(args: &CompareArgs) -> Option<&std::path::Path> {
    args.b.as_deref().or(args.a.as_deref())
}

/// A scenario file's name as the outputs give it; the embedded default's.
fn file_name(path: Option<&std::path::Path>) -> String {
    path.map_or_else(
        || "(embedded default: The Meadows 525 m)".to_string(),
        |p| p.display().to_string(),
    )
}

/// `line` cut to `max` characters (with `…`).
fn short_line(line: &str, max: usize) -> String {
    if line.chars().count() > max {
        format!("{}…", line.chars().take(max - 1).collect::<String>())
    } else {
        line.to_string()
    }
}

/// `compare.md`'s table of what the two sides' fields set together: every
/// derived quantity, A, B and B − A, or "held" where it did not move.
pub(crate) fn geometry_table(geometry: &[GeometryChange]) -> String {
    let mut t = String::from(
        "## Derived geometry of each side\n\nWhat the fields set together (a design change named in one field \
         may move these with it):\n\n| quantity | A | B | B - A |\n|---|---|---|---|\n",
    );
    for g in geometry {
        let moved = if g.changed {
            format!("{:+.3}", g.difference)
        } else {
            "held".into()
        };
        t.push_str(&format!("| {} | {:.3} | {:.3} | {moved} |\n", g.quantity, g.a, g.b));
    }
    t
}

/// Runs `compare`.
pub fn run_compare(args: &CompareArgs) -> Result<(), SimError> {
    let both = super::overrides("--set", &args.set)?;
    let a_only = [both.clone(), super::overrides("--set-a", &args.set_a)?].concat();
    let b_only = [both, super::overrides("--set-b", &args.set_b)?].concat();
    let a = load_scenario(args.a.as_deref(), &a_only)?;
    let b = load_scenario(b_file(args), &b_only)?;
    if a.runners.count != b.runners.count {
        return Err(InputError::field(
            file_name(b_file(args)),
            "runners.count",
            format!(
                "{} runners against {} in {}",
                b.runners.count,
                a.runners.count,
                file_name(args.a.as_deref())
            ),
            "the same number of runners in both scenarios",
        )
        .into());
    }
    let first = args.seed.unwrap_or(a.simulation.seed);
    check_seed_range(first, args.races)?;
    // SIGINT or SIGTERM: stop before the next chunk, nothing written, exit 130 or 143.
    let stop = super::signals::install();
    let out = OutputDir::for_run(&args.out, args.force)?;
    let rows = with_progress(args.races, |progress| {
        compare(&a, &b, args.races, first, threads(args.threads), progress, stop)
    })?;
    let geometry = greyhound_sim::track::geometry_changes(&a, &b);
    write_compare(&out, args, (&a.name, &b.name), first, &rows, &geometry)?;
    if !args.json {
        outln!("files -> {}", out.path().display());
    }
    Ok(())
}
