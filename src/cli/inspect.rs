//! `greyhound-sim inspect`: re-simulate to a tick and print every component
//! of the chosen entities (the race is deterministic, so it is the same race
//! as `greyhound-sim race` with that seed).

use super::load_scenario;
use greyhound_sim::error::{InputError, SimError};
use greyhound_sim::sim::inspect::WatchRow;
use greyhound_sim::sim::{EntitySelector, Race};
use serde_json::Value;
use std::path::PathBuf;

/// Arguments of `greyhound-sim inspect`.
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("when").args(["tick", "time", "watch"]).required(true)))]
pub struct InspectArgs {
    /// Scenario file (default: the embedded 525 m race at The Meadows).
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Scenario fields overridden before validation.
    #[command(flatten)]
    set: super::SetArgs,
    /// Seed (default: the scenario's).
    #[arg(long, value_name = "N", value_parser = super::whole_in::<u64>(0, u64::MAX))]
    seed: Option<u64>,
    /// The tick to stop at (0 = the boxes opening), a whole number.
    #[arg(long, value_name = "N", value_parser = super::whole_in::<u64>(0, u64::MAX))]
    tick: Option<u64>,
    /// The race time to stop at, s (rounded to the nearest tick).
    #[arg(long, value_name = "T")]
    time: Option<f64>,
    /// Which entities: `box:N`, `lure` or `all`.
    #[arg(long, value_name = "ENTITY", default_value = "all")]
    entity: String,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Print one line per tick for this entity (`box:N` or `lure`) between --from and --to.
    #[arg(long, value_name = "ENTITY", requires_all = ["from", "to"])]
    watch: Option<String>,
    /// Start of the watch window, s.
    #[arg(long, value_name = "T1")]
    from: Option<f64>,
    /// End of the watch window, s.
    #[arg(long, value_name = "T2")]
    to: Option<f64>,
}

fn selector(text: &str, runners: usize, flag: &str) -> Result<EntitySelector, SimError> {
    let bad = || {
        SimError::Input(InputError::field(
            "command line",
            flag,
            format!("`{text}` is not an entity"),
            format!("box:1..=box:{runners}, lure, all"),
        ))
    };
    match text {
        "lure" => Ok(EntitySelector::Lure),
        "all" => Ok(EntitySelector::All),
        _ => {
            let n: usize = text.strip_prefix("box:").and_then(|n| n.parse().ok()).ok_or_else(bad)?;
            if (1..=runners).contains(&n) {
                Ok(EntitySelector::Box(n))
            } else {
                Err(bad())
            }
        }
    }
}

/// The last tick a race of time limit `time_limit` (s) in steps of `dt`
/// (s) can reach: every race has ended by then.
fn last_tick(time_limit: f64, dt: f64) -> u64 {
    (time_limit / dt).ceil() as u64
}

/// The tick of race time `time` (s), refused (naming `flag`) outside
/// `[0, time_limit]`: a time past it is past every race, and `1e308 / dt`
/// saturated to tick 18446744073709551615.
fn tick_of(time: f64, dt: f64, time_limit: f64, flag: &str) -> Result<u64, SimError> {
    if !(0.0..=time_limit).contains(&time) {
        let why = if time > time_limit {
            "after the scenario's time limit"
        } else {
            "not a race time"
        };
        return Err(InputError::field(
            "command line",
            flag,
            format!("{time:?} s is {why}"),
            format!("0 to {time_limit} s (simulation.time_limit)"),
        )
        .into());
    }
    Ok(((time / dt).round() as u64).min(last_tick(time_limit, dt)))
}

/// Steps `race` to `tick`; an error naming `flag` when the race ends first
/// (in seconds for a time flag, in ticks for `--tick`).
fn run_to(race: &mut Race, tick: u64, flag: &str) -> Result<(), SimError> {
    while race.tick() < tick {
        if !race.step()? && race.tick() < tick {
            let dt = race.time() / race.tick().max(1) as f64;
            let (what, allowed) = if flag == "--tick" {
                (
                    format!("tick {tick} is after the end of the race"),
                    format!("0..={} (the race ends at t = {:.2} s)", race.tick(), race.time()),
                )
            } else {
                (
                    format!("{:.2} s is after the end of the race", tick as f64 * dt),
                    format!("0 to {:.2} s (the race ends at tick {})", race.time(), race.tick()),
                )
            };
            return Err(InputError::field("command line", flag, what, allowed).into());
        }
    }
    Ok(())
}

fn flatten(prefix: &str, v: &Value, out: &mut Vec<(String, String)>) {
    match v {
        Value::Object(map) => {
            for (k, v) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, v, out);
            }
        }
        Value::Array(items) if items.iter().all(|i| !i.is_object() && !i.is_array()) => {
            let parts: Vec<String> = items.iter().map(scalar).collect();
            out.push((prefix.to_string(), format!("[{}]", parts.join(", "))));
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                flatten(&format!("{prefix}[{i}]"), v, out);
            }
        }
        other => out.push((prefix.to_string(), scalar(other))),
    }
}

fn scalar(v: &Value) -> String {
    match v {
        Value::Number(n) if n.is_f64() => format!("{:.6}", n.as_f64().unwrap_or(f64::NAN)),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Runs the command.
pub fn run(args: &InspectArgs) -> Result<(), SimError> {
    let mut scenario = load_scenario(args.scenario.as_deref(), &args.set.overrides()?)?;
    if let Some(seed) = args.seed {
        scenario.simulation.seed = seed;
    }
    let dt = scenario.simulation.dt;
    let limit = scenario.simulation.time_limit;
    let runners = scenario.runners.count;
    let mut race = Race::new(&scenario);
    if let Some(watch) = &args.watch {
        let who = selector(watch, runners, "--watch")?;
        let (from, to) = (args.from.unwrap_or(0.0), args.to.unwrap_or(0.0));
        let (t1, t2) = (tick_of(from, dt, limit, "--from")?, tick_of(to, dt, limit, "--to")?);
        if t2 < t1 {
            return Err(InputError::field(
                "command line",
                "--to",
                format!("{to} s is before --from"),
                format!(">= {from} s"),
            )
            .into());
        }
        run_to(&mut race, t1, "--from")?;
        outln!("{}", WatchRow::HEADER);
        loop {
            for row in race.watch(who) {
                outln!("{row}");
            }
            if race.tick() >= t2 {
                break;
            }
            let next = race.tick() + 1;
            run_to(&mut race, next, "--to")?;
        }
        return Ok(());
    }
    let who = selector(&args.entity, runners, "--entity")?;
    let tick = match (args.tick, args.time) {
        (Some(t), _) => {
            let last = last_tick(limit, dt);
            if t > last {
                return Err(InputError::field(
                    "command line",
                    "--tick",
                    format!("tick {t} is after the scenario's time limit"),
                    format!("0..={last} (simulation.time_limit {limit} s / dt {dt} s)"),
                )
                .into());
            }
            t
        }
        (None, Some(time)) => tick_of(time, dt, limit, "--time")?,
        (None, None) => 0,
    };
    run_to(&mut race, tick, if args.tick.is_some() { "--tick" } else { "--time" })?;
    let found = race.inspect(who);
    if args.json {
        let map: serde_json::Map<String, Value> = found.into_iter().collect();
        outln!(
            "{}",
            serde_json::to_string_pretty(&Value::Object(map)).unwrap_or_default()
        );
        return Ok(());
    }
    for (label, v) in found {
        outln!("{label} at tick {} (t = {:.2} s)", race.tick(), race.time());
        let mut rows = Vec::new();
        flatten("", &v, &mut rows);
        let width = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
        for (k, v) in rows {
            outln!("  {k:<width$}  {v}");
        }
    }
    Ok(())
}
