//! `greyhound-sim track`: build the scenario's track and write it as files.

use super::load_scenario;
use greyhound_sim::error::SimError;
use greyhound_sim::export::write_track_files;
use greyhound_sim::output::OutputDir;
use greyhound_sim::track::{RaceLayout, Track};
use std::path::PathBuf;

/// Arguments of `greyhound-sim track`.
#[derive(clap::Args)]
pub struct TrackArgs {
    /// Scenario file (default: the embedded 525 m race at The Meadows).
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Scenario fields overridden before validation.
    #[command(flatten)]
    set: super::SetArgs,
    /// Output folder for track.json, rails.csv and surface.obj.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Write into a non-empty output folder.
    #[arg(long)]
    force: bool,
}

/// Runs the command.
pub fn run(args: &TrackArgs) -> Result<(), SimError> {
    let scenario = load_scenario(args.scenario.as_deref(), &args.set.overrides()?)?;
    let out = OutputDir::for_run(&args.out, args.force)?;
    let track = Track::new(&scenario.track);
    let race = RaceLayout::new(&track, scenario.race.distance, &scenario.boxes, &scenario.lure);
    // A failure part-way (a full disk) leaves nothing new, not a partial set.
    if let Err(e) = write_track_files(&out, &track, &race) {
        let _ = out.roll_back();
        return Err(e);
    }
    outln!(
        "{}: lap {:.2} m at the running line, {} surface triangles, {} rail points -> {}",
        track.name(),
        track.lap(),
        track.surface().triangles().len(),
        track.rails().points().len(),
        out.path().display()
    );
    Ok(())
}
