//! `cargo bench --bench sim`: one replication of a generated 50-aircraft IAD window (the
//! same window as `rosa bench sim`), and the timetabling and greedy scheduling it rests on.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

use rosa_core::heuristics::greedy;
use rosa_core::sim::random::Stream;
use rosa_core::sim::{Scratch, SimModel, Simulator};
use rosa_core::timetable::{TimingPolicy, timetable_sequences};
use rosa_stream::config::RosaConfig;

fn benches(c: &mut Criterion) {
    let config = RosaConfig::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/config/rosa.toml"
    )))
    .unwrap();
    let (window, airport, schedule) = rosa_core::bench::sim_window(&config, 50, 1).unwrap();
    let model = SimModel::new(&window, &schedule, &airport).unwrap();
    let sim = Simulator::new(&window, &model);
    let mut scratch = Scratch::default();
    let mut rep = 0u64;
    c.bench_function("simulate one replication, 50 aircraft", |b| {
        b.iter(|| {
            rep += 1;
            black_box(sim.run(&Stream::new(1, rep, true), &mut scratch))
        })
    });
    let sequences = schedule.sequences(window.runways().len());
    c.bench_function("timetable 50 aircraft", |b| {
        b.iter(|| {
            black_box(timetable_sequences(&window, &sequences, TimingPolicy::Earliest).unwrap())
        })
    });
    c.bench_function("greedy 50 aircraft", |b| {
        b.iter(|| black_box(greedy(&window, &config.greedy, TimingPolicy::Earliest)))
    });
}

criterion_group!(sim, benches);
criterion_main!(sim);
