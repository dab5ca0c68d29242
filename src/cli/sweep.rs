//! `greyhound-sim sweep`: a grid of scenario settings on common seeds, one
//! batch folder per point, and the response curves.

use super::load_scenario;
use greyhound_sim::batch::parse_shard;
use greyhound_sim::error::{InputError, SimError};
use greyhound_sim::output::OutputDir;
use greyhound_sim::output::manifest::Manifest;
use greyhound_sim::sweep::{PLAN_FILE, PointRun, Sweep, SweepBuild, cluster, plan, run_sweep};
use std::path::{Path, PathBuf};

/// Arguments of `greyhound-sim sweep`.
#[derive(clap::Args)]
pub struct SweepArgs {
    /// Scenario file (default: the embedded 525 m race at The Meadows).
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Scenario fields overridden at every point, before the varied ones.
    #[command(flatten)]
    set: super::SetArgs,
    /// A field and its values: a list (0,10,20) or a range a:b:step (b
    /// included when it falls on a step); several make a grid, the first
    /// slowest.
    #[arg(long = "vary", value_name = "FIELD=VALUES", required = true)]
    vary: Vec<String>,
    /// A field that moves in step with the --vary before it (as many
    /// values): --vary track.easement_length=0,10,20 --with track.straight_length=60,50,40.
    #[arg(long = "with", value_name = "FIELD=VALUES")]
    with: Vec<String>,
    /// Races per point, the same seeds at every point, 1..=10000000; 200 by
    /// default, as for `batch`, `compare` and `validate`.
    #[arg(long, value_name = "N", default_value_t = 200, value_parser = super::whole_in::<u64>(1, 10_000_000))]
    races: u64,
    /// First seed (default: the scenario's).
    #[arg(long, value_name = "S", value_parser = super::whole_in::<u64>(0, u64::MAX))]
    seed: Option<u64>,
    /// Worker threads (default: all cores), 1..=1024.
    #[arg(long, value_name = "T", value_parser = super::whole_in::<u64>(1, 1024))]
    threads: Option<u64>,
    /// Output folder: points/ (a batch folder per point), sweep.csv, .json, .md, .png, .html.
    #[arg(long, value_name = "DIR", default_value = "sweep-out")]
    out: PathBuf,
    /// Replace what an earlier run of another sweep wrote in the output folder.
    #[arg(long)]
    force: bool,
    /// Cluster step 1 (deploy/slurm/submit-sweep.sh): write the plan and
    /// the folders for K shards per point, print the point count.
    #[arg(long, value_name = "K", value_parser = super::whole_in::<u64>(1, 1_000_000), conflicts_with_all = ["point", "summarise"])]
    prepare_shards: Option<u64>,
    /// Cluster step 2 or 3: the point (0-based) a --shard or --merge is of.
    #[arg(long, value_name = "P", value_parser = super::whole_in::<u64>(0, 9_999), conflicts_with = "summarise")]
    point: Option<u64>,
    /// Cluster step 2: run shard I of K of --point into shards/<point>/shard-I/.
    #[arg(long, value_name = "I/K", requires = "point", conflicts_with = "merge")]
    shard: Option<String>,
    /// Cluster step 3: merge the K shards of --point into points/<point>/.
    #[arg(long, value_name = "K", requires = "point", value_parser = super::whole_in::<u64>(1, 1_000_000))]
    merge: Option<u64>,
    /// Cluster step 4: the summary files of a sweep whose points are all complete.
    #[arg(long)]
    summarise: bool,
    /// The --vary and --with arguments in command-line order (from clap's indices).
    #[arg(skip)]
    pub(crate) order: Vec<(&'static str, String)>,
}

impl SweepArgs {
    /// Records the order of `--vary` and `--with` from `m`, the
    /// subcommand's matches.
    pub(crate) fn record_order(&mut self, m: &clap::ArgMatches) {
        let mut order: Vec<(usize, &'static str, String)> = Vec::new();
        for (id, flag) in [("vary", "--vary"), ("with", "--with")] {
            if let (Some(idx), Some(vals)) = (m.indices_of(id), m.get_many::<String>(id)) {
                order.extend(idx.zip(vals).map(|(i, v)| (i, flag, v.clone())));
            }
        }
        order.sort_by_key(|o| o.0);
        self.order = order.into_iter().map(|(_, f, v)| (f, v)).collect();
    }
}

/// Whether `dir`'s sweep plan is the program's own and reads `plan`.
fn same_sweep(dir: &Path, plan: &str) -> bool {
    Manifest::read_only(dir).is_some_and(|m| m.is_own_file(PLAN_FILE))
        && std::fs::read_to_string(dir.join(PLAN_FILE)).is_ok_and(|t| t == plan)
}

/// The output folder: resumed when it holds this sweep, replaced with
/// `--force` when it holds another, refused otherwise when not empty.
fn output(args: &SweepArgs, plan: &str) -> Result<OutputDir, SimError> {
    let non_empty = std::fs::read_dir(&args.out).is_ok_and(|mut d| d.next().is_some());
    if non_empty && same_sweep(&args.out, plan) {
        return OutputDir::prepare(&args.out, true);
    }
    if non_empty && !args.force {
        return Err(InputError::file(
            args.out.display().to_string(),
            "output folder is not empty and holds no run of this sweep (same scenario name, \
             --set, --vary, --with, --races and --seed); pass --force to replace what greyhound-sim wrote there",
        )
        .into());
    }
    OutputDir::for_run(&args.out, args.force)
}

/// Runs `sweep`.
pub fn run(args: &SweepArgs) -> Result<(), SimError> {
    let set = args.set.overrides()?;
    let order: Vec<(&'static str, &str)> = args.order.iter().map(|(f, v)| (*f, v.as_str())).collect();
    let axes = plan::axes(&order)?;
    let load = |o: &[greyhound_sim::scenario::Override]| match load_scenario(args.scenario.as_deref(), o) {
        Ok(s) => Ok(s),
        Err(SimError::Input(e)) => Err(e),
        Err(e) => Err(InputError::file("scenario", e.to_string())),
    };
    let sweep = Sweep::new(axes, &set, args.races, args.seed, &load)?;
    let build = SweepBuild::current()?;
    let plan_text = sweep.plan_json();
    if args.point.is_some() || args.summarise {
        return cluster_step(args, &sweep, &build, &plan_text);
    }
    // Caught before the folder is prepared: a stop while it is leaves no
    // temporary.
    let stop = super::signals::install();
    let out = output(args, &plan_text)?;
    out.write_with(PLAN_FILE, |w| w.write_all(plan_text.as_bytes()))?;
    if let Some(k) = args.prepare_shards {
        cluster::prepare(&sweep, &out, k)?;
        outln!("points {}", sweep.points.len());
        outln!("tasks {}", sweep.points.len() as u64 * k);
        return Ok(());
    }
    let started = std::time::Instant::now();
    let total = sweep.points.len() as u64 * sweep.seeds.races;
    let threads = super::batch::threads(args.threads);
    let run = super::batch::with_progress(total, |progress| {
        run_sweep(&sweep, &out, &build, threads, stop, progress)
    })?;
    let secs = started.elapsed().as_secs_f64();
    outln!(
        "{} points ({} run, {} reused from an earlier run) x {} races in {secs:.1} s{}",
        sweep.points.len(),
        run.ran,
        run.reused,
        sweep.seeds.races,
        if run.stopped {
            " - stopped early: re-run the same command to finish"
        } else {
            ""
        }
    );
    if !run.stopped {
        outln!("files -> {}", out.path().display());
    }
    Ok(())
}

/// `--point P --shard I/K`, `--point P --merge K` or `--summarise`, in a
/// folder prepared for this sweep.
fn cluster_step(args: &SweepArgs, sweep: &Sweep, build: &SweepBuild, plan: &str) -> Result<(), SimError> {
    if !same_sweep(&args.out, plan) {
        return Err(InputError::file(
            args.out.display().to_string(),
            "holds no prepared run of this sweep: run it with --prepare-shards K first, with the same arguments",
        )
        .into());
    }
    let stop = super::signals::install();
    let threads = super::batch::threads(args.threads);
    let done = match (args.point, &args.shard, args.merge) {
        (Some(p), Some(shard), None) => {
            let (i, k) = parse_shard(shard)?;
            cluster::run_shard(sweep, &args.out, build, p as usize, (i, k), threads, stop)?
        }
        (Some(p), None, Some(k)) => cluster::merge_point(sweep, &args.out, build, p as usize, k, stop)?,
        (Some(_), _, _) => {
            return Err(InputError::field(
                "command line",
                "--point",
                "needs --shard I/K or --merge K",
                "--point P with --shard I/K or with --merge K",
            )
            .into());
        }
        (None, ..) => {
            let out = OutputDir::prepare(&args.out, true)?;
            cluster::summarise_points(sweep, &out, build, stop)?;
            outln!("files -> {}", out.path().display());
            return Ok(());
        }
    };
    outln!(
        "point {}: {}",
        args.point.unwrap_or_default(),
        match done {
            PointRun::Reused => "complete already, reused",
            PointRun::Ran => "done",
            PointRun::Stopped => "stopped early: re-run to finish",
        }
    );
    Ok(())
}
