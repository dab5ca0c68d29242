//! `greyhound-sim validate`: N races of a scenario against the paper's
//! published figures.

use super::load_scenario;
use greyhound_sim::error::SimError;
use greyhound_sim::output::OutputDir;
use greyhound_sim::validation::{markdown, simulate_until, validate};
use std::path::PathBuf;

/// Arguments of `greyhound-sim validate`.
#[derive(clap::Args)]
pub struct ValidateArgs {
    /// Scenario file (default: the embedded 525 m race at The Meadows).
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Scenario fields overridden before validation.
    #[command(flatten)]
    set: super::SetArgs,
    /// Number of races (seeds from the scenario's seed up), 1..=100000; 200
    /// by default, as for `batch`, `compare` and `sweep`.
    #[arg(long, value_name = "N", default_value_t = 200, value_parser = super::whole_in::<u64>(1, 100_000))]
    races: u64,
    /// Output folder for validation.md and validation.json.
    #[arg(long, value_name = "DIR", default_value = "validation-out")]
    out: PathBuf,
    /// Write into a non-empty output folder.
    #[arg(long)]
    force: bool,
}

/// Runs the command; `Ok(false)` when a figure fails.
pub fn run(args: &ValidateArgs) -> Result<bool, SimError> {
    let scenario = load_scenario(args.scenario.as_deref(), &args.set.overrides()?)?;
    // SIGINT or SIGTERM: stop between races, the hidden race folder removed
    // (caught before the folder is prepared).
    let stop = super::signals::install();
    let out = OutputDir::for_run(&args.out, args.force)?;
    let figures = simulate_until(&scenario, args.races, out.path(), stop)?;
    let rows = validate(&figures);
    let title = format!(
        "{} ({} races from seed {})",
        scenario.name, args.races, scenario.simulation.seed
    );
    let md = markdown(&title, &rows);
    out!("{md}");
    out.write_with("validation.md", |w| w.write_all(md.as_bytes()))?;
    out.write_with("validation.json", |w| {
        let doc = serde_json::json!({
            "scenario": scenario.name,
            "races": args.races,
            "first_seed": scenario.simulation.seed,
            "all_pass": rows.iter().all(|r| r.pass),
            "none_failed": rows.iter().all(|r| !r.failed()),
            "rows": rows,
        });
        serde_json::to_writer_pretty(&mut *w, &doc)?;
        writeln!(w)
    })?;
    let inconclusive: Vec<&str> = rows.iter().filter(|r| r.inconclusive).map(|r| r.figure).collect();
    if !inconclusive.is_empty() {
        eprintln!(
            "inconclusive (estimate outside its range, 95 % interval reaching into it: run more races): {}",
            inconclusive.join("; ")
        );
    }
    let failed: Vec<&str> = rows.iter().filter(|r| r.failed()).map(|r| r.figure).collect();
    if failed.is_empty() {
        Ok(true)
    } else {
        eprintln!("validation failed: {}", failed.join("; "));
        Ok(false)
    }
}
