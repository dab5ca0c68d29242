//! `greyhound-sim race`: simulate one race and write its files.

use super::frames::FrameArgs;
use super::load_scenario;
use greyhound_sim::error::{InputError, SimError};
use greyhound_sim::output::OutputDir;
use greyhound_sim::race_files::{run_with_files, write_scenario};
use greyhound_sim::render::{FrameRecorder, Replay};
use greyhound_sim::sim::{Race, RaceOutcome};
use std::path::PathBuf;

/// Arguments of `greyhound-sim race`.
#[derive(clap::Args)]
pub struct RaceArgs {
    /// Scenario file (default: the embedded 525 m race at The Meadows).
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Seed of every random stream (default: the scenario's `simulation.seed`).
    #[arg(long, value_name = "N")]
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
    /// The runner highlighted in plots/yaw_rate.png (default: the winner).
    #[arg(long, value_name = "N")]
    focus_box: Option<usize>,
    /// Render frames while simulating, into DIR/frames/ (and DIR/race.mp4 with --video).
    #[arg(long)]
    frames: bool,
    #[command(flatten)]
    frame_args: FrameArgs,
}

/// Runs the command.
pub fn run(args: &RaceArgs) -> Result<(), SimError> {
    if args.frame_args.video && !args.frames {
        return Err(InputError::file("--video", "needs --frames (or use `greyhound-sim render DIR --video`)").into());
    }
    let mut scenario = load_scenario(args.scenario.as_deref())?;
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
    if args.frames {
        // No adapter: say so before anything is written.
        greyhound_sim::render::gpu()?;
    }
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from(&scenario.outputs.dir));
    let out = OutputDir::prepare(&dir, args.force)?;
    write_scenario(&out, &scenario)?;
    let mut race = Race::new(&scenario);
    let mut video_error = None;
    if args.frames {
        let (options, error) = args.frame_args.options();
        video_error = error;
        let replay = Replay::new(&out, &scenario, options, scenario.simulation.time_limit)?;
        race.add_recorder(Box::new(FrameRecorder::new(replay)))?;
    }
    let outcome = run_with_files(race, &scenario, &out, scenario.outputs.record_every)?;
    if !args.no_plots {
        greyhound_sim::plots::write_plots(out.path(), args.focus_box)?;
        greyhound_sim::report::write_report(out.path())?;
    }
    print_table(&scenario.name, scenario.simulation.seed, &outcome);
    outln!("files -> {}", out.path().display());
    video_error.map_or(Ok(()), Err)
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
