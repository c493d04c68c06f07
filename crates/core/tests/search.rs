//! The hybrid Tabu/Scatter Search on benchmark functions: it finds the front region of
//! noise-free problems, its archive and memories keep their invariants, and a seeded,
//! evaluation-budgeted run is reproducible.

use proptest::prelude::*;
use std::collections::HashSet;
use std::sync::Mutex;

use rosa_core::problems::benchmarks::{BenchmarkProblem, Function, Quality};
use rosa_core::search::pareto::dominates;
use rosa_core::search::{Archive, Budget, FrequencyMemory, Member, Problem, SearchParams, run};

fn budget(evaluations: u64) -> Budget {
    Budget {
        evaluations,
        wall: None,
    }
}

fn truth(function: &Function, archive: &[Member<Vec<f64>>]) -> Vec<Vec<f64>> {
    archive
        .iter()
        .map(|m| function.evaluate(&m.solution).to_vec())
        .collect()
}

#[test]
fn small_budgets_find_the_front_of_noise_free_problems() {
    for (name, margin) in [("zdt1-2", 0.9), ("zdt3-2", 0.9)] {
        let f = Function::parse(name).unwrap();
        let quality = Quality::new(&f);
        for seed in 0..3 {
            let outcome = run(
                &BenchmarkProblem::new(f, 0.0, seed),
                &SearchParams::default(),
                budget(3000),
                seed,
            );
            let ratio = quality.ratio(&truth(&f, &outcome.archive));
            assert!(ratio > margin, "{name} seed {seed}: HV ratio {ratio:.3}");
        }
    }
}

/// The benchmark tuning shipped in `config/rosa.toml` (`[search]`).
fn shipped_params() -> SearchParams {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/rosa.toml");
    rosa_core::settings::CoreConfig::load_sections(&path)
        .unwrap()
        .search
}

#[test]
fn the_shipped_tuning_finds_the_zdt3_front_in_30_dimensions() {
    // Only SBX-style mixing of coordinates, a short tabu search and no local search on every
    // child reach g ≈ 1 in 30 variables within 10 000 evaluations.
    let f = Function::parse("zdt3-30").unwrap();
    let quality = Quality::new(&f);
    for seed in 0..2 {
        let outcome = run(
            &BenchmarkProblem::new(f, 0.0, seed),
            &shipped_params(),
            budget(10_000),
            seed,
        );
        let ratio = quality.ratio(&truth(&f, &outcome.archive));
        assert!(ratio > 0.9, "zdt3-30 seed {seed}: HV ratio {ratio:.3}");
    }
}

#[test]
fn elite_resampling_samples_only_would_be_archive_members_further() {
    let spy = Spy::new("ff2", 0.1, 8);
    let params = SearchParams {
        sedr: Some(rosa_core::search::SedrParams {
            t_min: 1,
            cap: 1,
            threshold: 0.05,
            elite_cap: Some(12),
        }),
        ..shipped_params()
    };
    let outcome = run(&spy, &params, budget(3000), 8);
    let evaluated = spy.evaluated.lock().unwrap();
    assert_eq!(evaluated.len() as u64, outcome.evaluations);
    assert!(outcome.evaluations <= 3000);
    // An archive member was admitted on all 12 samples (only the very last solution can be
    // cut short by the budget).
    let short = outcome.archive.iter().filter(|m| m.samples != 12).count();
    assert!(short <= 1, "{short} members with fewer than 12 samples");
    // Most solutions were dominated at once and kept their single sample.
    let mut per_solution: std::collections::HashMap<u64, u32> = Default::default();
    for h in evaluated.iter() {
        *per_solution.entry(*h).or_default() += 1;
    }
    let single = per_solution.values().filter(|&&n| n == 1).count();
    assert!(
        single * 2 > per_solution.len(),
        "{single} of {} solutions had one sample",
        per_solution.len()
    );
    assert!(
        per_solution.values().any(|&n| (2..12).contains(&n)),
        "none dropped out midway"
    );
    // Without noise one sample tells all.
    let exact = run(
        &BenchmarkProblem::new(Function::parse("ff2").unwrap(), 0.0, 8),
        &params,
        budget(1000),
        8,
    );
    assert_eq!(exact.evaluations, exact.solutions_evaluated);
    assert!(exact.archive.iter().all(|m| m.samples == 1));
}

/// Records every evaluated solution and every combination.
struct Spy {
    inner: BenchmarkProblem,
    evaluated: Mutex<Vec<u64>>,
    /// Ask the engine to prepare batches on the thread pool.
    parallel: bool,
}

impl Spy {
    fn new(function: &str, noise_var: f64, seed: u64) -> Spy {
        Spy {
            inner: BenchmarkProblem::new(Function::parse(function).unwrap(), noise_var, seed),
            evaluated: Mutex::new(Vec::new()),
            parallel: false,
        }
    }
}

impl Problem for Spy {
    type Solution = Vec<f64>;
    fn objectives(&self) -> usize {
        2
    }
    fn generate(
        &self,
        i: usize,
        rng: &mut rosa_core::rng::SeededRng,
        m: &FrequencyMemory,
    ) -> Vec<f64> {
        self.inner.generate(i, rng, m)
    }
    fn attributes(&self, s: &Vec<f64>) -> Vec<u64> {
        self.inner.attributes(s)
    }
    fn distance(&self, a: &Vec<f64>, b: &Vec<f64>) -> f64 {
        self.inner.distance(a, b)
    }
    fn combine(
        &self,
        a: &Vec<f64>,
        b: &Vec<f64>,
        rng: &mut rosa_core::rng::SeededRng,
    ) -> Vec<Vec<f64>> {
        self.inner.combine(a, b, rng)
    }
    fn neighbours(
        &self,
        s: &Vec<f64>,
        n: usize,
        rng: &mut rosa_core::rng::SeededRng,
    ) -> Vec<(u64, Vec<f64>)> {
        self.inner.neighbours(s, n, rng)
    }
    fn hash(&self, s: &Vec<f64>) -> u64 {
        self.inner.hash(s)
    }
    type Prepared = Vec<f64>;
    fn prepare(&self, s: &Vec<f64>) -> Vec<f64> {
        s.clone()
    }
    fn prepare_in_parallel(&self) -> bool {
        self.parallel
    }
    /// Records every sample drawn.
    fn sample(&self, s: &Vec<f64>, sample: rosa_core::search::Sample) -> Vec<f64> {
        self.evaluated.lock().unwrap().push(self.inner.hash(s));
        self.inner.sample(s, sample)
    }
}

/// Preparing neighbours and children in parallel batches changes nothing: the same samples
/// of the same solutions in the same order, the same archive, on any pool.
#[test]
fn parallel_preparation_draws_the_same_samples_in_the_same_order() {
    let go = |parallel: bool, threads: usize| {
        let spy = Spy {
            parallel,
            ..Spy::new("zdt3-2", 0.05, 6)
        };
        let outcome = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run(&spy, &shipped_params(), budget(4000), 6));
        let archive: Vec<Vec<f64>> = outcome
            .archive
            .iter()
            .map(|m| m.objectives.clone())
            .collect();
        (spy.evaluated.into_inner().unwrap(), archive)
    };
    let serial = go(false, 2);
    assert_eq!(serial.0.len(), 4000);
    assert_eq!(serial, go(true, 2));
    assert_eq!(serial, go(true, 3));
}

#[test]
fn no_solution_is_evaluated_twice_and_no_pair_combined_twice() {
    let spy = Spy::new("zdt3-2", 0.05, 4);
    let outcome = run(
        &spy,
        &SearchParams {
            sedr: None,
            ..SearchParams::default()
        },
        budget(4000),
        4,
    );
    let evaluated = spy.evaluated.lock().unwrap();
    assert_eq!(evaluated.len() as u64, outcome.evaluations);
    assert_eq!(
        evaluated.iter().collect::<HashSet<_>>().len(),
        evaluated.len(),
        "a solution was evaluated twice"
    );
    assert!(outcome.pair_log.len() > 10);
    assert_eq!(
        outcome.pair_log.iter().collect::<HashSet<_>>().len(),
        outcome.pair_log.len(),
        "a pair was combined twice"
    );
    assert!(outcome.evaluations <= 4000);
}

#[test]
fn with_resampling_every_sample_counts_against_the_budget() {
    let spy = Spy::new("ff2", 0.1, 5);
    let params = SearchParams {
        sedr: Some(rosa_core::search::SedrParams {
            t_min: 3,
            cap: 10,
            threshold: 0.05,
            elite_cap: None,
        }),
        ..SearchParams::default()
    };
    let outcome = run(&spy, &params, budget(2000), 5);
    let evaluated = spy.evaluated.lock().unwrap();
    assert_eq!(evaluated.len() as u64, outcome.evaluations);
    assert!(outcome.evaluations <= 2000 + 10, "{}", outcome.evaluations);
    // Each solution took between t_min and cap samples (the last may be cut by the budget).
    assert!(outcome.solutions_evaluated * 3 <= outcome.evaluations + 3);
    assert!(
        outcome
            .archive
            .iter()
            .all(|m| (1..=10).contains(&m.samples))
    );
}

#[test]
fn the_archive_of_a_run_is_bounded_and_non_dominated() {
    let params = SearchParams {
        archive: 25,
        ..SearchParams::default()
    };
    let outcome = run(
        &BenchmarkProblem::new(Function::parse("zdt1-2").unwrap(), 0.0, 6),
        &params,
        budget(3000),
        6,
    );
    assert!(outcome.archive.len() <= 25 && !outcome.archive.is_empty());
    for a in &outcome.archive {
        for b in &outcome.archive {
            assert!(!dominates(&a.objectives, &b.objectives));
        }
    }
}

#[test]
fn a_seeded_budgeted_run_is_reproducible() {
    let f = Function::parse("ff2").unwrap();
    let go = |seed| {
        run(
            &BenchmarkProblem::new(f, 0.05, seed),
            &SearchParams::default(),
            budget(3000),
            seed,
        )
    };
    let objectives = |o: &rosa_core::search::Outcome<Vec<f64>>| {
        o.archive
            .iter()
            .map(|m| m.objectives.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(objectives(&go(9)), objectives(&go(9)));
    assert_ne!(objectives(&go(9)), objectives(&go(10)));
    // The benchmark runs in parallel across runs; the numbers do not depend on the pool.
    let rows = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                rosa_core::bench::moo(&[f], &[0.05], 1500, 4, 3, &SearchParams::default())
                    .iter()
                    .map(|r| r.hv_ratio_mean)
                    .collect::<Vec<_>>()
            })
    };
    assert_eq!(rows(1), rows(3));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn the_archive_never_holds_a_dominated_member_or_exceeds_capacity(
        points in proptest::collection::vec((0u8..40, 0u8..40), 1..200),
        capacity in 1usize..20,
    ) {
        let mut archive: Archive<()> = Archive::new(capacity);
        let mut reached_capacity = false;
        for (i, (x, y)) in points.iter().enumerate() {
            let candidate = Member { solution: (), objectives: vec![*x as f64, *y as f64], samples: 1, hash: i as u64 };
            let dominated_before = archive.members().iter().any(|m| dominates(&m.objectives, &candidate.objectives));
            let kept = archive.offer(&candidate);
            prop_assert!(!(kept && dominated_before));
            prop_assert!(archive.len() <= capacity);
            reached_capacity |= archive.len() == capacity;
            for a in archive.members() {
                for b in archive.members() {
                    prop_assert!(!dominates(&a.objectives, &b.objectives));
                }
            }
        }
        // Without crowding truncation (the archive never filled up) it holds exactly the
        // non-dominated points offered.
        let all: Vec<Vec<f64>> = points.iter().map(|(x, y)| vec![*x as f64, *y as f64]).collect();
        let front: HashSet<(u8, u8)> = points.iter().copied().filter(|p| !all.iter().any(|q| dominates(q, &[p.0 as f64, p.1 as f64]))).collect();
        if !reached_capacity {
            let held: HashSet<(u8, u8)> = archive.members().iter().map(|m| (m.objectives[0] as u8, m.objectives[1] as u8)).collect();
            prop_assert_eq!(held, front);
        }
    }
}
