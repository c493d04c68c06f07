//! Property tests: the timetabler and every scheduler produce schedules the independent
//! checker passes, the checker catches any broken gap, and timetabled starts are earliest.

use proptest::prelude::*;
use rosa_core::checker::{Violation, check};
use rosa_core::heuristics::{fcfs, greedy};
use rosa_core::model::*;
use rosa_core::timetable::{TIME_EPS, Timetable, TimingPolicy, timetable_sequences};
use rosa_stream::config::GreedyConfig;
use std::collections::HashSet;

/// A random instance: wake tables (not triangular) with random cross-runway rules, or a
/// per-pair matrix; random windows, occupancy and frozen operations.
fn instance_strategy() -> impl Strategy<Value = Instance> {
    (
        1usize..=3,
        1usize..=4,
        1usize..=22,
        any::<bool>(),
        any::<u64>(),
    )
        .prop_map(|(runways, classes, n, per_pair, seed)| {
            let mut rng = Lcg(seed | 1);
            let runway_list: Vec<Runway> = (0..runways)
                .map(|r| {
                    let mode = rng.below(3);
                    Runway {
                        id: format!("R{r}"),
                        arrivals: mode != 1 || r == 0,
                        departures: mode != 0 || r == 0,
                    }
                })
                .collect();
            let class_count = if per_pair { 1 } else { classes };
            let separation = if per_pair {
                let gaps = (0..n * n).map(|_| rng.below(120) as f64).collect();
                SeparationModel::PerPair { flights: n, gaps }
            } else {
                let mut table = || {
                    (0..class_count * class_count)
                        .map(|_| rng.below(200) as f64)
                        .collect::<Vec<_>>()
                };
                let tables =
                    WakeTables::new(class_count, [[table(), table()], [table(), table()]]).unwrap();
                let mut cross = vec![CrossRule::INDEPENDENT; runways * runways];
                for a in 0..runways {
                    for b in 0..runways {
                        if a < b {
                            let mut rules = [[PairRule::Independent; 2]; 2];
                            for rule in rules.iter_mut().flatten() {
                                *rule = match rng.below(3) {
                                    0 => PairRule::SameRunway,
                                    1 => PairRule::Independent,
                                    _ => PairRule::Fixed(rng.below(60) as f64),
                                };
                            }
                            cross[a * runways + b] = CrossRule { rules };
                            cross[b * runways + a] = CrossRule { rules };
                        }
                    }
                }
                SeparationModel::Wake {
                    tables,
                    runways,
                    cross,
                }
            };
            let flights: Vec<Flight> = (0..n)
                .map(|i| {
                    let operation = if rng.below(2) == 0 {
                        Operation::Arrival
                    } else {
                        Operation::Departure
                    };
                    let ready = rng.below(1500) as f64;
                    let target = ready + rng.below(300) as f64;
                    let due = target + 300.0 + rng.below(3000) as f64;
                    Flight {
                        id: format!("F{i}"),
                        callsign: None,
                        icao_type: None,
                        operation,
                        wake_class: WakeClass(rng.below(class_count as u64) as u8),
                        system_arrival_s: ready - rng.below(600) as f64,
                        ready_s: ready,
                        target_s: target,
                        due_s: due,
                        cost: Some(CostWeights {
                            early: rng.below(10) as f64,
                            late: 1.0 + rng.below(10) as f64,
                        }),
                    }
                })
                .collect();
            let occupancy = (0..n).map(|_| rng.below(70) as f64).collect();
            let frozen = if per_pair {
                Vec::new()
            } else {
                (0..rng.below(4))
                    .map(|k| FrozenOp {
                        id: format!("Z{k}"),
                        operation: if rng.below(2) == 0 {
                            Operation::Arrival
                        } else {
                            Operation::Departure
                        },
                        wake_class: WakeClass(rng.below(class_count as u64) as u8),
                        runway: rng.below(runways as u64) as usize,
                        // Before the flights or among them: frozen operations are fixed in time.
                        time_s: rng.below(1900) as f64 - 400.0,
                        occupancy_s: rng.below(60) as f64,
                    })
                    .collect()
            };
            let classes = if per_pair {
                ClassSet::unclassified()
            } else {
                ClassSet::new((0..class_count).map(|c| format!("C{c}")).collect()).unwrap()
            };
            Instance::new(
                "prop".into(),
                classes,
                runway_list,
                flights,
                frozen,
                separation,
                occupancy,
                None,
            )
            .unwrap()
        })
}

/// A tiny deterministic generator so each proptest case is one seed.
struct Lcg(u64);
impl Lcg {
    fn below(&mut self, n: u64) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 33) % n.max(1)
    }
}

/// Random runway sequences: every flight on a random runway that takes it, in random order.
fn random_sequences(instance: &Instance, seed: u64) -> Vec<Vec<usize>> {
    let mut rng = Lcg(seed | 1);
    let mut sequences = vec![Vec::new(); instance.runways().len()];
    let mut order: Vec<usize> = (0..instance.flights().len()).collect();
    for i in (1..order.len()).rev() {
        order.swap(i, rng.below(i as u64 + 1) as usize);
    }
    for f in order {
        let options: Vec<usize> = instance.runways_for(f).collect();
        sequences[options[rng.below(options.len() as u64) as usize]].push(f);
    }
    sequences
}

/// Passes the checker, apart from the due times the timetable itself reported late.
fn assert_clean(instance: &Instance, timetable: &Timetable) {
    let late: Vec<&str> = timetable
        .late
        .iter()
        .map(|l| instance.flights()[l.flight].id.as_str())
        .collect();
    let mut after_due = Vec::new();
    for v in check(instance, &timetable.schedule) {
        match v {
            Violation::AfterDue { flight, .. } => after_due.push(flight),
            other => panic!("checker found {other} in a timetabled schedule"),
        }
    }
    after_due.sort();
    let mut late_sorted: Vec<String> = late.iter().map(|s| s.to_string()).collect();
    late_sorted.sort();
    assert_eq!(
        after_due, late_sorted,
        "late flights and due-time violations differ"
    );
}

fn policy(b: bool) -> TimingPolicy {
    if b {
        TimingPolicy::Earliest
    } else {
        TimingPolicy::NotBeforeTarget
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn timetabled_sequences_pass_the_checker(instance in instance_strategy(), seed in any::<u64>(), earliest in any::<bool>()) {
        let sequences = random_sequences(&instance, seed);
        let timetable = timetable_sequences(&instance, &sequences, policy(earliest)).unwrap();
        assert_clean(&instance, &timetable);
        // The sequences are kept.
        prop_assert_eq!(timetable.schedule.sequences(instance.runways().len()), sequences);
    }

    #[test]
    fn schedulers_pass_the_checker(instance in instance_strategy(), earliest in any::<bool>()) {
        assert_clean(&instance, &fcfs(&instance, policy(earliest)));
        assert_clean(&instance, &greedy(&instance, &GreedyConfig::default(), policy(earliest)));
    }

    /// The makespan sequence search on its own (not behind the branch and bound, which closes
    /// most of these): dependent runways and frozen operations included, its schedule passes
    /// the checker, keeps every due time and puts every flight once on a runway taking it.
    /// (Its score weighs the sum of the runways' ends too, so its best may end later than
    /// its start; the deterministic optimizer returns the better of the two, checked in
    /// `search_methods_pass_the_checker`.)
    #[test]
    fn the_makespan_sequence_search_passes_the_checker(instance in instance_strategy(), seed in any::<u64>()) {
        use rosa_core::sequence_search::{Goal, search};
        let start = fcfs(&instance, TimingPolicy::Earliest);
        let budget = rosa_core::search::Budget { evaluations: 300, wall: None };
        let Some((found, evaluations)) = search(&instance, Goal::Makespan, &[&start.schedule], budget, seed) else {
            return Ok(()); // no start keeps every due time
        };
        prop_assert!(evaluations <= 300 + 2 + 2 * instance.runways().len() as u64, "{} evaluations", evaluations);
        prop_assert!(found.is_feasible());
        prop_assert_eq!(check(&instance, &found.schedule), Vec::<Violation>::new());
        // Every flight once, on a runway that takes it.
        let sequences = found.schedule.sequences(instance.runways().len());
        prop_assert!(timetable_sequences(&instance, &sequences, TimingPolicy::Earliest).is_ok());
    }

    #[test]
    fn every_start_is_as_early_as_the_rules_allow(instance in instance_strategy(), seed in any::<u64>(), earliest in any::<bool>()) {
        let timetable = timetable_sequences(&instance, &random_sequences(&instance, seed), policy(earliest)).unwrap();
        let slots = &timetable.schedule.slots;
        for slot in slots {
            let f = &instance.flights()[slot.flight];
            let base = if earliest { f.ready_s } else { f.ready_s.max(f.target_s) };
            if (slot.time_s - base).abs() <= TIME_EPS {
                continue;
            }
            // Otherwise some earlier operation holds it exactly at its start.
            let me = instance.op_ref(slot.flight, slot.runway);
            let held_by_flight = slots.iter().any(|k| {
                let lead = instance.op_ref(k.flight, k.runway);
                let before = if k.runway == slot.runway { k.position < slot.position } else { k.time_s <= slot.time_s };
                let gap = instance.separation().required_gap(&lead, &me);
                before && ((gap.is_some() || k.runway == slot.runway)
                    && ((k.time_s + gap.unwrap_or(0.0) - slot.time_s).abs() <= TIME_EPS
                        || (k.runway == slot.runway && (k.time_s + instance.occupancy_s()[k.flight] - slot.time_s).abs() <= TIME_EPS)))
            });
            let held_by_frozen = instance.frozen().iter().any(|z| {
                let zr = instance.frozen_ref(z);
                let gap = instance.separation().required_gap(&zr, &me);
                (gap.is_some() && (z.time_s + gap.unwrap_or(0.0) - slot.time_s).abs() <= TIME_EPS)
                    || (z.runway == slot.runway && (z.time_s + z.occupancy_s - slot.time_s).abs() <= TIME_EPS)
                    // It could not go just before: it waits for the frozen operation's start.
                    || ((z.time_s - slot.time_s).abs() <= TIME_EPS && instance.separation().required_gap(&me, &zr).is_some())
            });
            // The same on a dependent runway: it may not start shortly before a flight there.
            let held_by_start = slots.iter().any(|k| {
                k.runway != slot.runway
                    && (k.time_s - slot.time_s).abs() <= TIME_EPS
                    && instance.separation().required_gap(&me, &instance.op_ref(k.flight, k.runway)).is_some()
            });
            prop_assert!(held_by_flight || held_by_frozen || held_by_start, "flight {} starts at {} with nothing holding it", f.id, slot.time_s);
        }
    }

    #[test]
    fn a_broken_gap_is_always_caught(instance in instance_strategy(), seed in any::<u64>(), fraction in 0.01f64..0.99) {
        let timetable = timetable_sequences(&instance, &random_sequences(&instance, seed), TimingPolicy::Earliest).unwrap();
        let slots = &timetable.schedule.slots;
        // Every ordered pair with a positive requirement: pull the follower inside the gap.
        for a in slots {
            for b in slots {
                if a.flight == b.flight {
                    continue;
                }
                let same = a.runway == b.runway;
                let ordered = if same { a.position < b.position } else { a.time_s < b.time_s };
                let gap = instance.separation().required_gap(&instance.op_ref(a.flight, a.runway), &instance.op_ref(b.flight, b.runway));
                let occupancy = if same { instance.occupancy_s()[a.flight] } else { 0.0 };
                let required = gap.unwrap_or(0.0).max(occupancy);
                if !ordered || required <= 0.0 {
                    continue;
                }
                let mut broken = timetable.schedule.clone();
                broken.slots[b.flight].time_s = a.time_s + required * fraction;
                let violations = check(&instance, &broken);
                let (lead, follow) = (&instance.flights()[a.flight].id, &instance.flights()[b.flight].id);
                prop_assert!(
                    violations.iter().any(|v| v.pair() == Some((lead.as_str(), follow.as_str()))),
                    "moving {follow} to {:.1} s inside the {required} s gap after {lead} went unnoticed: {:?}",
                    broken.slots[b.flight].time_s, violations
                );
            }
        }
    }
}

/// Each flight exactly once, on a runway that takes its operation.
fn assert_valid_solution(instance: &Instance, s: &rosa_core::problems::runway::RunwaySolution) {
    let n = instance.flights().len();
    let mut seen = vec![false; n];
    for &f in &s.order {
        assert!(
            !std::mem::replace(&mut seen[f as usize], true),
            "flight {f} twice"
        );
    }
    assert!(
        seen.iter().all(|x| *x),
        "a flight is missing from the order"
    );
    for (f, &r) in s.runway.iter().enumerate() {
        assert!(
            instance.runways()[r as usize].takes(instance.flights()[f].operation),
            "flight {f} on a runway that does not take it"
        );
    }
}

fn search_config() -> rosa_stream::config::RosaConfig {
    let mut config = rosa_stream::config::RosaConfig::default();
    config.optimizer.search.population = 8;
    config.optimizer.search.refset = 6;
    config.optimizer.search.refset_diverse = 3;
    config
}

fn iad_laws() -> std::sync::Arc<rosa_core::sim::model::SimLaws> {
    let airport = rosa_stream::config::RosaConfig::default()
        .airport("iad", None)
        .unwrap();
    std::sync::Arc::new(rosa_core::sim::model::SimLaws::new(&airport))
}

/// IAD scenario 1 (arrivals on 19C/19L, departures on 30, all independent): two groups, and
/// a transplant of one group changes exactly that group's timetable.
#[test]
fn a_transplant_changes_only_its_own_independent_runway_group() {
    use rosa_core::problems::runway::{RunwayProblem, RunwaySettings, Scoring, Throughput};
    use rosa_core::search::Problem;
    let config = rosa_stream::config::RosaConfig::default();
    let airport = config.airport("iad", None).unwrap();
    let scenario = airport.scenario(1).unwrap().clone();
    let day = rosa_core::traffic::generate(&airport, &scenario, &config, 3, None).unwrap();
    let g = greedy(&day, &GreedyConfig::default(), TimingPolicy::Earliest);
    let f = fcfs(&day, TimingPolicy::Earliest);
    let settings = RunwaySettings {
        throughput: Throughput::Makespan,
        move_span: 3,
        max_position_shift: None,
        arrival_delay_weight: 1.0,
        penalty_s: 3600.0,
    };
    let problem = RunwayProblem::new(
        &day,
        Scoring::Deviation,
        TimingPolicy::Earliest,
        settings,
        &[&g.schedule, &f.schedule],
    );
    let group_of_flight = |s: &rosa_core::problems::runway::RunwaySolution, k: usize| {
        problem.group_of(s.runway[k] as usize)
    };
    let (greedy_s, fcfs_s) = (&problem.seed_solutions()[0], &problem.seed_solutions()[1]);
    let is_arrival = |k: usize| day.flights()[k].operation == rosa_core::model::Operation::Arrival;
    let arrivals: HashSet<usize> = (0..day.flights().len())
        .filter(|&k| is_arrival(k))
        .map(|k| group_of_flight(fcfs_s, k))
        .collect();
    let departures: HashSet<usize> = (0..day.flights().len())
        .filter(|&k| !is_arrival(k))
        .map(|k| group_of_flight(fcfs_s, k))
        .collect();
    assert_eq!(arrivals.len(), 1);
    assert_eq!(departures.len(), 1);
    assert_ne!(arrivals, departures);
    let departure_group = *departures.iter().next().unwrap();
    let child = problem
        .transplant(greedy_s, fcfs_s, departure_group)
        .expect("greedy and FCFS order departures differently");
    let times = |s: &rosa_core::problems::runway::RunwaySolution| {
        let t = problem.prepare(s).timetable;
        assert_clean(&day, &t);
        let mut by_flight = vec![0.0; day.flights().len()];
        for slot in &t.schedule.slots {
            by_flight[slot.flight] = slot.time_s;
        }
        by_flight
    };
    let (tc, tg, tf) = (times(&child), times(greedy_s), times(fcfs_s));
    for k in 0..day.flights().len() {
        let expected = if is_arrival(k) { tg[k] } else { tf[k] };
        assert_eq!(tc[k], expected, "flight {}", day.flights()[k].id);
    }
}

/// A random OR-Library-style instance (text, as the files are): `n` planes with time windows
/// around their targets, E/T weights and a non-triangular separation matrix.
fn airland_text(n: usize, seed: u64) -> String {
    airland_text_with(n, seed, false)
}

/// As [`airland_text`]; with `triangular` the separation from i to j is a_i + b_j (never
/// more than going through a third plane).
fn airland_text_with(n: usize, seed: u64, triangular: bool) -> String {
    let mut rng = Lcg(seed | 1);
    let mut text = format!("{n} 0\n");
    for i in 0..n {
        let target = 200 + rng.below(600);
        let earliest = target - rng.below(120);
        let latest = target + 200 + rng.below(600);
        text += &format!(
            "0 {earliest} {target} {latest} {} {}\n",
            1 + rng.below(9),
            1 + rng.below(9)
        );
        let part = |k: usize| (seed.wrapping_mul(31).wrapping_add(k as u64 * 7919)) % 40;
        let row: Vec<String> = (0..n)
            .map(|j| {
                if i == j {
                    "99999".to_string()
                } else if triangular {
                    (part(i) + part(j + n)).to_string()
                } else {
                    rng.below(90).to_string()
                }
            })
            .collect();
        text += &(row.join(" ") + "\n");
    }
    text
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Exact retiming of fixed sequences never costs more, keeps every flight on its runway
    /// and place, and passes the checker.
    #[test]
    fn et_cost_retiming_is_clean_and_never_worse(n in 1usize..12, runways in 1usize..3, seed in any::<u64>()) {
        let instance = rosa_core::io::airland::parse(&airland_text(n, seed), "random.txt", "random", runways).unwrap();
        let g = greedy(&instance, &GreedyConfig::default(), TimingPolicy::NotBeforeTarget);
        prop_assume!(g.is_feasible());
        let before = rosa_core::objectives::evaluate(&instance, &g.schedule).et_cost.unwrap();
        if let Some(better) = rosa_core::retime::retime_et_cost(&instance, &g) {
            let after = rosa_core::objectives::evaluate(&instance, &better.schedule).et_cost.unwrap();
            prop_assert!(after < before);
            prop_assert_eq!(better.schedule.sequences(runways), g.schedule.sequences(runways));
            let violations = check(&instance, &better.schedule);
            prop_assert!(violations.is_empty(), "{:?}", violations);
        }
    }

    /// The exact et-cost method on one or two runways is never beaten by any order and runway
    /// choice of the planes (each timed exactly), its bound never exceeds the best of them,
    /// and with triangular separations it proves the optimum.
    #[test]
    fn the_exact_et_cost_is_never_beaten_on_small_instances(n in 1usize..6, runways in 1usize..3, seed in any::<u64>(), triangular in any::<bool>()) {
        use rosa_core::solve::{Method, Objective, Request, solve};
        let instance = rosa_core::io::airland::parse(&airland_text_with(n, seed, triangular), "random.txt", "random", runways).unwrap();
        let outcome = solve(&instance, &Request::simple(Method::Exact, Objective::EtCost), &search_config()).expect("in scope");
        let exact = outcome.exact.clone().expect("an exact report");
        let mut best = f64::INFINITY;
        let mut orders = orders_of(&mut (0..n).collect::<Vec<_>>());
        while let Some(order) = orders.next_order() {
            for choice in 0..runways.pow(n as u32) {
                let runway_of = |k: usize| choice / runways.pow(k as u32) % runways;
                let sequences: Vec<Vec<usize>> = (0..runways)
                    .map(|r| order.iter().copied().filter(|&f| runway_of(f) == r).collect())
                    .collect();
                let timed = timetable_sequences(&instance, &sequences, TimingPolicy::NotBeforeTarget).unwrap();
                if !timed.is_feasible() {
                    continue;
                }
                let timed = rosa_core::retime::retime_et_cost(&instance, &timed).unwrap_or(timed);
                best = best.min(rosa_core::objectives::evaluate(&instance, &timed.schedule).et_cost.unwrap());
            }
        }
        prop_assert!(exact.lower_bound <= best + 1e-6, "bound {} above a schedule's {best}", exact.lower_bound);
        if let Some(value) = exact.value {
            assert_clean(&instance, &outcome.timetable);
            prop_assert!(value <= best + 1e-6, "{value} beaten by a schedule's {best}");
        }
        if triangular && best.is_finite() {
            prop_assert!(exact.proven, "not proven: {exact:?}");
        }
    }

    /// The deterministic et-cost method (the sequence search on these instances) returns a
    /// complete, checker-clean schedule no costlier than greedy or FCFS, within its budget.
    #[test]
    fn et_cost_sequence_search_is_clean_and_never_worse(n in 1usize..12, runways in 1usize..3, seed in any::<u64>()) {
        use rosa_core::optimizer::SearchBudget;
        use rosa_core::solve::{Method, Objective, Request, solve};
        let instance = rosa_core::io::airland::parse(&airland_text(n, seed), "random.txt", "random", runways).unwrap();
        let budget = SearchBudget { evaluations: Some(300), wall_ms: None };
        let request = Request { method: Method::Deterministic, objective: Objective::EtCost, seed, budget, laws: None, warm: None };
        let outcome = solve(&instance, &request, &search_config()).expect("the solver's result passes the checker");
        assert_clean(&instance, &outcome.timetable);
        let evaluations = outcome.search.as_ref().unwrap().evaluations;
        // Past the budget: timing the three starts (twice per runway at most) and finishing
        // one candidate (two runways, each bounded and settled).
        prop_assert!(evaluations <= 300 + 6 * runways as u64 + 4, "{evaluations} evaluations");
        let got = outcome.objectives.et_cost.unwrap();
        for s in [greedy(&instance, &GreedyConfig::default(), TimingPolicy::NotBeforeTarget), fcfs(&instance, TimingPolicy::NotBeforeTarget)] {
            if s.is_feasible() {
                let own = rosa_core::objectives::evaluate(&instance, &s.schedule).et_cost.unwrap();
                prop_assert!(got <= own + 1e-6, "{got} worse than a seed's {own}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Every move, generated and combined solution of the runway problem is a complete, legal
    /// assignment, and its timetable passes the checker apart from reported late flights.
    #[test]
    fn runway_problem_solutions_are_legal(instance in instance_strategy(), seed in any::<u64>()) {

        use rosa_core::problems::runway::{RunwayProblem, RunwaySettings, Scoring};
        use rosa_core::search::{FrequencyMemory, Problem};
        let g = greedy(&instance, &GreedyConfig::default(), TimingPolicy::Earliest);
        let f = fcfs(&instance, TimingPolicy::Earliest);
        let settings = RunwaySettings { throughput: rosa_core::problems::runway::Throughput::Makespan, move_span: 3, max_position_shift: None, arrival_delay_weight: 1.0, penalty_s: 3600.0 };
        let problem = RunwayProblem::new(&instance, Scoring::Deviation, TimingPolicy::Earliest, settings, &[&g.schedule, &f.schedule]);
        let mut rng = rosa_core::rng::seeded(seed);
        let memory = FrequencyMemory::default();
        let mut pool = Vec::new();
        for i in 0..6 {
            pool.push(problem.generate(i, &mut rng, &memory));
        }
        // The seeds come back unchanged first.
        prop_assert_eq!(pool[0].sequences(instance.runways().len()), g.schedule.sequences(instance.runways().len()));
        for s in pool.clone() {
            for (_, m) in problem.neighbours(&s, 6, &mut rng) {
                pool.push(m);
            }
        }
        let (a, b) = (pool[2].clone(), pool[pool.len() - 1].clone());
        pool.extend(problem.combine(&a, &b, &mut rng));
        // A transplant takes one independent group's runways and sequences from the donor
        // and leaves every other runway's sequence as it was.
        let runways = instance.runways().len();
        for group in 0..problem.group_count() {
            let Some(child) = problem.transplant(&a, &b, group) else {
                continue;
            };
            let (sa, sb, sc) = (a.sequences(runways), b.sequences(runways), child.sequences(runways));
            let moved: Vec<usize> = (0..runways).filter(|&r| sc[r] != sa[r]).collect();
            prop_assert!(!moved.is_empty());
            for r in 0..runways {
                let from_donor = sc[r] == sb[r];
                let kept = sc[r] == sa[r];
                prop_assert!(from_donor || kept, "runway {} mixes both parents", r);
            }
            if problem.group_count() == 1 {
                prop_assert_eq!(&sc, &sb);
            }
            pool.push(child);
        }
        for s in &pool {
            assert_valid_solution(&instance, s);
            let prepared = problem.prepare(s);
            assert_clean(&instance, &prepared.timetable);
            prop_assert_eq!(prepared.rejection.late, prepared.timetable.late.len());
        }
        // Distance is a metric on the samples: zero to itself, symmetric.
        prop_assert_eq!(problem.distance(&a, &a), 0.0);
        prop_assert_eq!(problem.distance(&a, &b), problem.distance(&b, &a));
    }

    /// The search methods return checker-clean schedules no worse than their seeds on their
    /// own objective, and never one that breaks a configured position-shift limit or starts a
    /// flight later than FCFS would plus the configured delay cap.
    #[test]
    fn search_methods_pass_the_checker(instance in instance_strategy(), seed in any::<u64>(), mps in proptest::option::of(1usize..4), cap in proptest::option::of((0.0f64..240.0, 0.0f64..240.0))) {
        use rosa_core::optimizer::SearchBudget;
        use rosa_core::solve::{Method, Objective, Request, solve};
        let mut config = search_config();
        config.optimizer.max_position_shift = mps;
        config.optimizer.max_delay_over_fcfs_s = cap.map(|(arrival, departure)| rosa_stream::horizon::PerOperation { arrival, departure });
        let budget = SearchBudget { evaluations: Some(150), wall_ms: None };
        for (method, objective) in [(Method::Deterministic, Objective::Deviation), (Method::Deterministic, Objective::Makespan), (Method::Sbo, Objective::Makespan)] {
            let request = Request { method, objective, seed, budget, laws: Some(iad_laws()), warm: None };
            let outcome = solve(&instance, &request, &config).expect("the solver's result passes the checker");
            assert_clean(&instance, &outcome.timetable);
            let search = outcome.search.as_ref().unwrap();
            // The sequence search (deterministic makespan) may finish what it started when
            // the budget ran out: a kick re-times two runways, each with the runways that
            // constrain it.
            let past = if method == Method::Deterministic && objective == Objective::Makespan { 2 + 2 * instance.runways().len() as u64 } else { 0 };
            prop_assert!(search.evaluations <= 150 + past, "{} evaluations", search.evaluations);
            if search.fell_back {
                continue;
            }
            // A late schedule only where FCFS is late too (an overloaded instance: the least
            // late plan that keeps the limits below is returned).
            if !outcome.timetable.is_feasible() {
                prop_assert!(!fcfs(&instance, objective.timing()).is_feasible(), "a late schedule was returned where FCFS is on time");
            }
            if let Some(limit) = mps {
                let shifts = rosa_core::objectives::position_shifts(&instance, &outcome.timetable.schedule);
                prop_assert!(shifts.iter().all(|s| s.unsigned_abs() as usize <= limit), "shift beyond {limit}: {shifts:?}");
            }
            if let Some((arrival_cap, departure_cap)) = cap {
                let policy = objective.timing();
                let reference = fcfs(&instance, policy).schedule;
                for s in &outcome.timetable.schedule.slots {
                    let own = reference.slot_of(s.flight).unwrap().time_s;
                    let cap = match instance.flights()[s.flight].operation { rosa_core::model::Operation::Arrival => arrival_cap, rosa_core::model::Operation::Departure => departure_cap };
                    prop_assert!(s.time_s <= own + cap + 1e-6, "{} at {} s, FCFS {} s + cap {}", instance.flights()[s.flight].id, s.time_s, own, cap);
                }
            }
            // One member recommended; none at all where no candidate kept every rule (the
            // least late plan was returned, off any front).
            let recommended = search.pareto.iter().filter(|p| p.recommended).count();
            prop_assert!(recommended == 1 || search.pareto.is_empty() && !outcome.timetable.is_feasible(), "{} recommended", recommended);
            prop_assert_eq!(search.members.len(), search.pareto.len());
            if method == Method::Deterministic && mps.is_none() && cap.is_none() {
                let policy = objective.timing();
                let score = |o: &rosa_core::objectives::Objectives| match objective {
                    Objective::Makespan => o.makespan_s,
                    _ => o.total_deviation_s,
                };
                let seeds = [greedy(&instance, &config.greedy, policy), fcfs(&instance, policy)];
                for s in seeds.iter().filter(|s| s.is_feasible()) {
                    let own = score(&rosa_core::objectives::evaluate(&instance, &s.schedule));
                    let got = score(&outcome.objectives);
                    prop_assert!(got <= own + 1e-6, "deterministic {} {got} worse than its seed {own}", objective.name());
                }
            }
        }
    }
}

/// Every schedule of a small instance the timetabler can build: each order of the flights
/// with each choice of runways, placed one after another. Returns the best value of those
/// keeping every due time on `objective` (None when none does).
fn best_placed_schedule(
    instance: &Instance,
    objective: rosa_core::solve::Objective,
) -> Option<f64> {
    use rosa_core::timetable::TimetableBuilder;
    let n = instance.flights().len();
    let options: Vec<Vec<usize>> = (0..n).map(|f| instance.runways_for(f).collect()).collect();
    let mut order: Vec<usize> = (0..n).collect();
    let mut best: Option<f64> = None;
    let mut permutations = orders_of(&mut order);
    while let Some(order) = permutations.next_order() {
        let mut choice = vec![0usize; n];
        loop {
            let mut builder = TimetableBuilder::new(instance, objective.timing());
            for &f in &order {
                builder.place(f, options[f][choice[f]]);
            }
            let timetable = builder.finish();
            if timetable.is_feasible() {
                let value = objective.value(instance, &timetable.schedule);
                best = Some(best.map_or(value, |b: f64| b.min(value)));
            }
            // Next runway choice (odometer).
            let mut k = 0;
            while k < n {
                choice[k] += 1;
                if choice[k] < options[k].len() {
                    break;
                }
                choice[k] = 0;
                k += 1;
            }
            if k == n {
                break;
            }
        }
    }
    best
}

/// Lexicographic permutations of a slice, first the sorted one.
struct Orders {
    current: Vec<usize>,
    started: bool,
}

fn orders_of(order: &mut [usize]) -> Orders {
    order.sort_unstable();
    Orders {
        current: order.to_vec(),
        started: false,
    }
}

impl Orders {
    fn next_order(&mut self) -> Option<Vec<usize>> {
        if !self.started {
            self.started = true;
            return Some(self.current.clone());
        }
        let v = &mut self.current;
        let i = (1..v.len()).rev().find(|&i| v[i - 1] < v[i])?;
        let j = (i..v.len())
            .rev()
            .find(|&j| v[j] > v[i - 1])
            .expect("a larger element");
        v.swap(i - 1, j);
        v[i..].reverse();
        Some(v.clone())
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    /// The exact method's proven optimum is no worse than any schedule the timetabler can
    /// build by placing the flights of a small instance in any order on any runways, and it
    /// passes the checker; when no such schedule keeps every due time it may prove none
    /// exists, and when one does it never claims there is none.
    #[test]
    fn the_exact_method_is_never_beaten_on_small_instances(instance in instance_strategy()) {
        use rosa_core::solve::{Method, Objective, Request, solve};
        let keep = if instance.runways().len() > 2 { 5 } else { 6 };
        let first: Vec<usize> = (0..instance.flights().len().min(keep)).collect();
        let instance = instance.subset(&first, "small".into()).unwrap();
        let config = search_config();
        for objective in [Objective::Makespan, Objective::Deviation] {
            let mut request = Request::simple(Method::Exact, objective);
            request.budget.evaluations = Some(2_000_000);
            let outcome = solve(&instance, &request, &config).expect("the exact schedule passes the checker");
            let exact = outcome.exact.as_ref().unwrap();
            prop_assert!(exact.proven, "{} not proven on {} flights", objective.name(), instance.flights().len());
            let brute = best_placed_schedule(&instance, objective);
            match (brute, exact.value) {
                (Some(b), Some(v)) => {
                    prop_assert!(v <= b + 1e-6, "exact {} {v} but a placed schedule has {b}", objective.name());
                    prop_assert!(outcome.feasible());
                    prop_assert!((objective.value(&instance, &outcome.timetable.schedule) - v).abs() < 1e-6);
                }
                (Some(b), None) => prop_assert!(false, "exact found no schedule keeping the due times, one has {b}"),
                (None, _) => {}
            }
        }
    }
}

/// `instance` as the mirror takes it (class tables only): nothing frozen, runways independent,
/// the occupancy a function of operation and class.
fn mirrorable(instance: &Instance) -> Option<Instance> {
    let SeparationModel::Wake {
        tables, runways, ..
    } = instance.separation()
    else {
        return None;
    };
    let occupancy = instance
        .flights()
        .iter()
        .map(|f| {
            10.0 * f.wake_class.index() as f64
                + if f.operation == Operation::Arrival {
                    25.0
                } else {
                    40.0
                }
        })
        .collect();
    Instance::new(
        "mirrorable".into(),
        instance.classes().clone(),
        instance.runways().to_vec(),
        instance.flights().to_vec(),
        Vec::new(),
        SeparationModel::Wake {
            tables: tables.clone(),
            runways: *runways,
            cross: vec![CrossRule::INDEPENDENT; runways * runways],
        },
        occupancy,
        None,
    )
    .ok()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The mirrored deadline test agrees with every order and runway choice of a small
    /// instance: a schedule ends by the best makespan one of them reaches (and passes the
    /// checker), none ends a hundredth of a second before it. It answers where the mirror
    /// applies: the random instances with nothing frozen, runways independent of each other
    /// and one occupancy per operation and class.
    #[test]
    fn the_mirrored_deadline_test_agrees_with_every_placed_schedule(instance in instance_strategy()) {
        use rosa_core::exact::{EndsBy, ExactBudget, ends_by};
        use rosa_core::solve::Objective;
        let Some(instance) = mirrorable(&instance) else {
            return Ok(());
        };
        let keep = if instance.runways().len() > 2 { 5 } else { 6 };
        let first: Vec<usize> = (0..instance.flights().len().min(keep)).collect();
        let instance = instance.subset(&first, "small".into()).unwrap();
        let Some(best) = best_placed_schedule(&instance, Objective::Makespan) else {
            return Ok(());
        };
        let budget = ExactBudget { nodes: Some(2_000_000), wall_ms: None };
        let Some((answer, _)) = ends_by(&instance, best, budget) else {
            return Ok(());
        };
        match answer {
            EndsBy::Yes(found) => {
                assert_clean(&instance, &found);
                prop_assert!(Objective::Makespan.value(&instance, &found.schedule) <= best + 1e-6);
            }
            other => prop_assert!(false, "no schedule by {best}: {other:?}"),
        }
        if let Some((answer, _)) = ends_by(&instance, best - 0.01, budget) {
            prop_assert!(matches!(answer, EndsBy::No), "by {}: {answer:?}", best - 0.01);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    /// The flow relaxation's makespan bound is never above a schedule the timetabler can build
    /// on a small instance (every order and runway choice), with ready times off the grid of
    /// tenths and without frozen operations (which it does not take).
    #[test]
    fn the_flow_bound_never_exceeds_a_schedule(instance in instance_strategy(), offsets in proptest::collection::vec(0u32..1000, 22)) {
        use rosa_core::exact::makespan_flow_bound;
        use rosa_core::solve::Objective;
        // Separations per pair of flights are out of its scope.
        prop_assume!(matches!(instance.separation(), SeparationModel::Wake { .. }));
        let keep = if instance.runways().len() > 2 { 5 } else { 6 };
        let flights: Vec<Flight> = instance.flights()[..instance.flights().len().min(keep)]
            .iter()
            .zip(&offsets)
            .map(|(f, &o)| {
                let shift = o as f64 / 1000.0;
                Flight { ready_s: f.ready_s + shift, target_s: f.target_s + shift, due_s: f.due_s + shift, ..f.clone() }
            })
            .collect();
        let occupancy = instance.occupancy_s()[..flights.len()].to_vec();
        let instance = Instance::new(
            "flow".into(),
            instance.classes().clone(),
            instance.runways().to_vec(),
            flights,
            Vec::new(),
            instance.separation().clone(),
            occupancy,
            None,
        )
        .unwrap();
        if let Some(best) = best_placed_schedule(&instance, Objective::Makespan) {
            if let Some(bound) = makespan_flow_bound(&instance, 0.0, best + 100.0, &mut 2_000, None) {
                prop_assert!(bound <= best + 1e-6, "bound {bound} above a schedule's {best}");
            }
        }
    }
}
