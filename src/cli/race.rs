//! `greyhound-sim race`: simulate one race and write its files.

use super::frames::FrameArgs;
use super::load_scenario;
use greyhound_sim::error::{InputError, SimError};
use greyhound_sim::output::OutputDir;
use greyhound_sim::race_files::{run_files, write_scenario, write_summary};
use greyhound_sim::render::{FrameRecorder, Replay};
use greyhound_sim::sim::{Race, RaceOutcome, Recorder, TickSnapshot};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// Arguments of `greyhound-sim race`.
#[derive(clap::Args)]
pub struct RaceArgs {
    /// Scenario file (default: the embedded 525 m race at The Meadows).
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Scenario fields overridden before validation.
    #[command(flatten)]
    set: super::SetArgs,
    /// Seed of every random stream (default: the scenario's `simulation.seed`).
    #[arg(long, value_name = "N", value_parser = super::whole_in::<u64>(0, u64::MAX))]
    seed: Option<u64>,
    /// Output folder (default: the scenario's `outputs.dir`, `race-out`).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Write into a non-empty output folder.
    #[arg(long)]
    force: bool,
    /// Skip the plots in DIR/plots/.
    #[arg(long)]
    no_plots: bool,
    /// Leave the Inspector (the interactive race view) out of report.html.
    #[arg(long)]
    no_inspector: bool,
    /// The runner highlighted in plots/yaw_rate.png (default: the winner).
    #[arg(long, value_name = "N", value_parser = super::whole_in::<usize>(1, 12))]
    focus_box: Option<usize>,
    /// Rendering while simulating: --frames for the PNGs, --video for race.mp4 (no PNG), both for both.
    #[command(flatten)]
    frame_args: FrameArgs,
}

impl RaceArgs {
    /// Whether the race renders while it runs (`--frames`, `--video`).
    pub(crate) fn renders(&self) -> bool {
        self.frame_args.asked()
    }
}

/// The scenario the command races: loaded with its overrides, its seed
/// from `--seed`, and `--focus-box` checked against its runners.
fn checked_scenario(args: &RaceArgs) -> Result<greyhound_sim::scenario::Scenario, SimError> {
    let mut scenario = load_scenario(args.scenario.as_deref(), &args.set.overrides()?)?;
    if let Some(b) = args.focus_box
        && !(1..=scenario.runners.count).contains(&b)
    {
        return Err(InputError::field(
            "command line",
            "--focus-box",
            format!("box {b} is not in the race"),
            format!("1..={}", scenario.runners.count),
        )
        .into());
    }
    if let Some(seed) = args.seed {
        scenario.simulation.seed = seed;
    }
    Ok(scenario)
}

/// Runs the command.
pub fn run(args: &RaceArgs) -> Result<(), SimError> {
    let scenario = checked_scenario(args)?;
    // Rendered only when asked for: --frames, --video or both.
    let (render, video_error) = if args.frame_args.asked() {
        let plan = args.frame_args.plan(false);
        (plan.options, plan.error)
    } else {
        (None, None)
    };
    if render.is_some() {
        // No adapter: say so before anything is written.
        greyhound_sim::render::gpu()?;
    }
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from(&scenario.outputs.dir));
    // A forced re-run clears the last run's files first: a run stopped
    // half-way never leaves a folder that mixes two races.
    // A plots/ or frames/ that is a link is refused before anything is
    // written (or removed by --force).
    if !args.no_plots {
        greyhound_sim::output::inside(&dir, &["plots"])?;
    }
    if render.as_ref().is_some_and(|o| o.pngs) {
        greyhound_sim::output::inside(&dir, &["frames"])?;
    }
    // SIGINT or SIGTERM: the race stops at the next tick, its files are
    // kept under a summary marked incomplete, and the process exits 130 or
    // 143 (`cli::signals`). Caught before the folder is touched, so a stop
    // while it is prepared leaves no temporary either.
    let stop = super::signals::install();
    let out = OutputDir::for_run(&dir, args.force)?;
    write_scenario(&out, &scenario)?;
    let mut race = Race::new(&scenario);
    race.add_recorder(Box::new(StopOnSignal(stop)))?;
    if let Some(options) = render {
        let replay = Replay::new(&out, &scenario, options, scenario.simulation.time_limit)?;
        race.add_recorder(Box::new(FrameRecorder::new(replay)))?;
    }
    let (outcome, result) = run_files(&mut race, &out, scenario.outputs.record_every)?;
    // The plots, the report and the video are promised too: summary.json
    // says complete only once they exist. The plots read the folder, so a
    // summary marked incomplete is written for them first; a run stopped
    // while plotting leaves that one.
    let pending = SimError::Runtime("stopped before the plots and report.html were written".into());
    let provisional = result.as_ref().err().or((!args.no_plots).then_some(&pending));
    write_summary(&out, &scenario, &outcome, provisional)?;
    let result = result.and_then(|()| {
        if args.no_plots {
            return Ok(());
        }
        stopped(stop)?;
        greyhound_sim::plots::write_plots(out.path(), args.focus_box)?;
        stopped(stop)?;
        // After the race, so after race.mp4 is in place (the replay's
        // recorder finishes in `run_files`): the report embeds it.
        greyhound_sim::report::write_report(out.path(), !args.no_inspector)
    });
    // A fault or a failed plot: no result table (a missing ffmpeg: the
    // table, then its error).
    let failed = result.is_err();
    let result = result.and_then(|()| video_error.map_or(Ok(()), Err));
    write_summary(&out, &scenario, &outcome, result.as_ref().err())?;
    if failed {
        return result;
    }
    print_table(&scenario.name, scenario.simulation.seed, &outcome);
    outln!("files -> {}", out.path().display());
    result
}

/// Stops the race at the tick after a signal (the race's recorders then
/// finish, so the files so far are kept, marked incomplete).
struct StopOnSignal(&'static AtomicBool);

impl Recorder for StopOnSignal {
    fn begin(&mut self, _: &[&'static str]) -> Result<(), SimError> {
        stopped(self.0)
    }

    fn record(&mut self, _: &TickSnapshot) -> Result<(), SimError> {
        stopped(self.0)
    }
}

/// An error once a signal came.
fn stopped(stop: &AtomicBool) -> Result<(), SimError> {
    if stop.load(Ordering::Relaxed) {
        return Err(SimError::Runtime("stopped by a signal".into()));
    }
    Ok(())
}

fn print_table(name: &str, seed: u64, o: &RaceOutcome) {
    outln!("{name}, seed {seed}: {} ticks, {:.2} s simulated", o.ticks, o.time_s);
    outln!(
        "{:>5} {:>4} {:>9} {:>8} {:>10} {:>6} {:>7} {:>7} {:>7}",
        "place",
        "box",
        "time s",
        "margin",
        "top m/s",
        "bumps",
        "checks",
        "crowds",
        "style"
    );
    let mut rows: Vec<_> = o.runners.iter().collect();
    rows.sort_by_key(|r| (r.place.is_none(), r.place, r.box_number));
    for r in rows {
        let place = r.place.map_or("-".to_string(), |p| p.to_string());
        let time = match r.finish_time_s {
            Some(t) => format!("{t:.3}"),
            None if r.fell => "fell".to_string(),
            None => "DNF".to_string(),
        };
        let margin = match (r.finish_time_s, o.winner_time_s) {
            (Some(t), Some(w)) => format!("+{:.3}", t - w),
            _ => "-".to_string(),
        };
        outln!(
            "{place:>5} {:>4} {time:>9} {margin:>8} {:>10.2} {:>6} {:>7} {:>7} {:>7}",
            r.box_number,
            r.top_speed_mps,
            r.bumps,
            r.checks,
            r.crowds,
            r.style.name()
        );
    }
}
