//! `race_525`: one full default race (the embedded 525 m scenario), no
//! rendering and no per-tick files. Target on the 2-core reference machine:
//! at most 10 ms of CPU per race at dt = 0.01 s.
//!
//! `heats_525`: the same race for [`HEATS`] seeds as heats of one world, as
//! `batch` runs them (criterion reports the time per race as throughput).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use greyhound_sim::batch::HEATS;
use greyhound_sim::scenario::{DEFAULT_SCENARIO_NAME, DEFAULT_SCENARIO_TOML, parse_str};
use greyhound_sim::sim::Race;
use greyhound_sim::track::Track;
use std::hint::black_box;
use std::sync::Arc;

fn race_525(c: &mut Criterion) {
    let scenario = parse_str(DEFAULT_SCENARIO_TOML, DEFAULT_SCENARIO_NAME).expect("default scenario");
    let mut group = c.benchmark_group("race");
    group.sample_size(20);
    group.bench_function("race_525", |b| {
        b.iter(|| {
            let mut race = Race::new(black_box(&scenario));
            black_box(race.run().expect("the default race runs"))
        });
    });
    group.bench_function("build_only", |b| b.iter(|| black_box(Race::new(black_box(&scenario)))));
    group.finish();

    let track = Arc::new(Track::new(&scenario.track));
    let seeds: Vec<u64> = (0..HEATS as u64).map(|k| 525 + k).collect();
    let mut group = c.benchmark_group("heats");
    group.sample_size(10);
    group.throughput(Throughput::Elements(HEATS as u64));
    group.bench_function("heats_525", |b| {
        b.iter(|| black_box(Race::run_heats(&scenario, Arc::clone(&track), black_box(&seeds)).expect("the heats run")));
    });
    group.finish();
}

criterion_group!(benches, race_525);
criterion_main!(benches);
