//! `cargo bench -p rosa-core --bench exact`: `--method exact` in the release profile on the
//! windows that take it longest to prove (the sequence search for the incumbent included, as
//! `rosa optimize --method exact` runs it), under the default node budget:
//! - IAD scenario 3 seed 4 window 0 (66 flights): the tree's first stage, then the flow bound;
//! - scenario 3 seed 5 window 1 (64 flights): the tree, the flow bound, then the deadline
//!   tests on the mirrored window (its latest flights first) prove it;
//! - scenario 3 seed 2 window 2 (65 flights): the tree alone, its most nodes on an IAD window;
//! - scenario 1 seed 1 window 0 (32 flights): a typical window;
//! - airland8 on one runway (50 flights, et-cost).
//!
//! Each iteration asserts the proof, so a regression in what is proven fails the bench
//! instead of timing something else.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;

use rosa_core::io::{Format, load_instance};
use rosa_core::model::Instance;
use rosa_core::objectives::Objective;
use rosa_core::settings::CoreConfig;
use rosa_core::solve::{Method, Request, solve};

fn config() -> CoreConfig {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    CoreConfig::load_sections(&root.join("config/rosa.toml")).expect("the shipped rosa.toml")
}

fn iad_window(config: &CoreConfig, scenario: u32, seed: u64, window: u32) -> Instance {
    let airport = config
        .airport("iad", None)
        .expect("the shipped IAD airport");
    let traffic = airport
        .scenario(scenario)
        .expect("a shipped scenario")
        .clone();
    rosa_core::traffic::generate(&airport, &traffic, config, seed, Some(window)).unwrap()
}

fn benches(c: &mut Criterion) {
    let config = config();
    let mut group = c.benchmark_group("exact");
    group.sample_size(10);
    let mut cases: Vec<(String, Instance, Objective, f64)> = [
        (3, 4, 0, 1154.1),
        (3, 5, 1, 2310.7),
        (3, 2, 2, 3614.5),
        (1, 1, 0, 1158.6),
    ]
    .into_iter()
    .map(|(scenario, seed, window, optimum)| {
        (
            format!("makespan s{scenario} seed {seed} w{window}"),
            iad_window(&config, scenario, seed, window),
            Objective::Makespan,
            optimum,
        )
    })
    .collect();
    let airland = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/airland");
    match load_instance(
        &airland.join("airland8.txt"),
        Format::Airland,
        Some(1),
        &config,
    ) {
        Ok(instance) => cases.push((
            "et-cost airland8 1 runway".into(),
            instance,
            Objective::EtCost,
            1950.0,
        )),
        Err(e) => eprintln!("airland8 left out: {e}"),
    }
    for (name, instance, objective, optimum) in &cases {
        // No budget: the default node budget, as `rosa optimize --method exact`.
        let request = Request::simple(Method::Exact, *objective);
        group.bench_function(name.as_str(), |b| {
            b.iter(|| {
                let outcome = solve(black_box(instance), &request, &config).unwrap();
                let report = outcome.exact.as_ref().expect("the exact method reports");
                assert!(report.proven, "{name}: not proven ({report:?})");
                let value = report.value.unwrap();
                assert!(
                    (value - optimum).abs() < 1e-6,
                    "{name}: {value} ≠ {optimum}"
                );
                outcome
            })
        });
    }
    group.finish();
}

criterion_group!(exact, benches);
criterion_main!(exact);
