//! Stepping a race and reading the world between ticks: run the default
//! race to 10 s, then print every component of the runner from box 3 (its
//! kinematic state, each velocity factor's contribution, what it senses),
//! the same view as `greyhound-sim inspect --time 10 --entity box:3`.
//!
//! Run: `cargo run --example step_and_inspect`.

use greyhound_sim::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, parse_str};
use greyhound_sim::sim::{EntitySelector, Race};

/// Steps the default race to `time` (s) and returns box `box_number`'s
/// components as JSON.
pub fn run(time: f64, box_number: usize) -> serde_json::Value {
    let scenario = parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME).expect("default scenario");
    let mut race = Race::new(&scenario);
    while race.time() + 1e-9 < time {
        if !race.step().expect("the race runs") {
            break;
        }
    }
    race.inspect(EntitySelector::Box(box_number))
        .pop()
        .map(|(_, v)| v)
        .unwrap_or_default()
}

#[allow(dead_code)]
fn main() {
    let v = run(10.0, 3);
    println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
}
