//! Hand-worked cases: non-triangular separations, dependent runways, frozen operations,
//! infeasibility reasons, the FCFS order, and the objectives' arithmetic.

use rosa_core::airport::Airport;
use rosa_core::checker::{Violation, check};
use rosa_core::model::*;
use rosa_core::objectives::{evaluate, position_shifts};
use rosa_core::timetable::{Cause, OpId, TimingPolicy, timetable_sequences};
use std::path::Path;

fn iad() -> Airport {
    Airport::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/airports/iad.toml"))
        .unwrap()
}

/// `(id, op, class, ready, target)` flights on IAD runways `ends` (each taking both
/// operations where the airport allows).
fn iad_instance(
    ends: &[&str],
    flights: &[(&str, Operation, &str, f64, f64)],
    frozen: Vec<FrozenOp>,
) -> Instance {
    iad_instance_edited(ends, flights, frozen, |_| {})
}

/// `iad_instance` with the flights edited before the instance is built (and validated).
fn iad_instance_edited(
    ends: &[&str],
    flights: &[(&str, Operation, &str, f64, f64)],
    frozen: Vec<FrozenOp>,
    edit: impl FnOnce(&mut [Flight]),
) -> Instance {
    let a = iad();
    let runways: Vec<Runway> = ends
        .iter()
        .map(|e| {
            let (_, end) = a.find_end(e).unwrap();
            Runway {
                id: e.to_string(),
                arrivals: end.arrivals,
                departures: end.departures,
            }
        })
        .collect();
    let separation = a.separation_for(&runways).unwrap();
    let mut flights: Vec<Flight> = flights
        .iter()
        .map(|(id, op, class, ready, target)| Flight {
            id: id.to_string(),
            callsign: None,
            icao_type: None,
            operation: *op,
            wake_class: a.classes().lookup(class).unwrap(),
            system_arrival_s: *ready,
            ready_s: *ready,
            target_s: *target,
            due_s: target + 600.0,
            cost: None,
        })
        .collect();
    edit(&mut flights);
    let occupancy = flights
        .iter()
        .map(|f| a.rot_mean_s(f.operation, f.wake_class))
        .collect();
    Instance::new(
        "hand".into(),
        a.classes().clone(),
        runways,
        flights,
        frozen,
        separation,
        occupancy,
        None,
    )
    .unwrap()
}

use Operation::{Arrival as A, Departure as D};

#[test]
fn a_follower_is_separated_from_every_earlier_operation_not_only_the_last() {
    // Heavy arrival, small departure, small arrival on one runway: A→D 75 s, D→A 65 s, but
    // heavy→small arrivals need 196 s, so the small arrival waits for the heavy, not the departure.
    let inst = iad_instance(
        &["19L"],
        &[
            ("H1", A, "H", 0.0, 0.0),
            ("S1", D, "S", 0.0, 0.0),
            ("S2", A, "S", 0.0, 0.0),
        ],
        vec![],
    );
    let tt = timetable_sequences(&inst, &[vec![0, 1, 2]], TimingPolicy::Earliest).unwrap();
    let times: Vec<f64> = tt.schedule.slots.iter().map(|s| s.time_s).collect();
    assert_eq!(times, vec![0.0, 75.0, 196.0]);
    assert!(check(&inst, &tt.schedule).is_empty());
    // A checker that looked only at the previous operation would pass 75 + 65 = 140 s: ours does not.
    let mut short = tt.schedule.clone();
    short.slots[2].time_s = 140.0;
    let v = check(&inst, &short);
    assert_eq!(
        v,
        vec![Violation::Separation {
            leader: "H1".into(),
            follower: "S2".into(),
            required_s: 196.0,
            actual_s: 140.0
        }]
    );
}

#[test]
fn occupancy_holds_the_runway() {
    // D→D small-small needs 60 s; a departure holds the runway 30 s: separation binds.
    // An inline per-pair instance with zero separation shows occupancy alone.
    let inst = Instance::new(
        "rot".into(),
        ClassSet::unclassified(),
        vec![Runway {
            id: "1".into(),
            arrivals: true,
            departures: false,
        }],
        (0..2)
            .map(|i| Flight {
                id: format!("f{i}"),
                callsign: None,
                icao_type: None,
                operation: A,
                wake_class: WakeClass(0),
                system_arrival_s: 0.0,
                ready_s: 0.0,
                target_s: 0.0,
                due_s: 1000.0,
                cost: None,
            })
            .collect(),
        vec![],
        SeparationModel::PerPair {
            flights: 2,
            gaps: vec![0.0; 4],
        },
        vec![45.0, 45.0],
        None,
    )
    .unwrap();
    let tt = timetable_sequences(&inst, &[vec![1, 0]], TimingPolicy::Earliest).unwrap();
    assert_eq!(tt.schedule.slots[0].time_s, 45.0);
    let mut broken = tt.schedule.clone();
    broken.slots[0].time_s = 20.0;
    assert!(
        matches!(&check(&inst, &broken)[..], [Violation::Occupancy { required_s, .. }] if *required_s == 45.0)
    );
}

#[test]
fn dependent_parallels_interleave_in_either_order_safely() {
    // Close parallels (2000 ft): D→A counts as same runway, A→D is independent.
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/airports/iad.toml"),
    )
    .unwrap()
    .replace("spacing_ft = 6680", "spacing_ft = 2000");
    // Without the surveyed thresholds, which would contradict the hypothetical spacing.
    let text = text[..text.find("\n[surveillance]").unwrap()].to_owned();
    let a = Airport::from_toml(&text, "close.toml").unwrap();
    let runways = vec![
        Runway {
            id: "19L".into(),
            arrivals: true,
            departures: false,
        },
        Runway {
            id: "19C".into(),
            arrivals: false,
            departures: true,
        },
    ];
    let separation = a.separation_for(&runways).unwrap();
    let l = a.classes().lookup("L").unwrap();
    let flight = |id: &str, op, ready: f64| Flight {
        id: id.into(),
        callsign: None,
        icao_type: None,
        operation: op,
        wake_class: l,
        system_arrival_s: ready,
        ready_s: ready,
        target_s: ready,
        due_s: ready + 600.0,
        cost: None,
    };
    // Arrival at 100 on 19L; a departure ready at 80 on 19C must not leave within 55 s
    // (D→A, L follower) before the arrival, and is free right after it (A→D independent).
    let inst = Instance::new(
        "close".into(),
        a.classes().clone(),
        runways,
        vec![flight("ARR", A, 100.0), flight("DEP", D, 80.0)],
        vec![],
        separation,
        vec![35.0, 40.0],
        None,
    )
    .unwrap();
    let tt = timetable_sequences(&inst, &[vec![0], vec![1]], TimingPolicy::Earliest).unwrap();
    // The departure heads its runway at 80, before the arrival: it goes first, the arrival waits 55 s.
    assert_eq!(tt.schedule.slots[1].time_s, 80.0);
    assert_eq!(tt.schedule.slots[0].time_s, 135.0);
    assert!(check(&inst, &tt.schedule).is_empty());
    let mut broken = tt.schedule.clone();
    broken.slots[0].time_s = 100.0;
    assert_eq!(check(&inst, &broken).len(), 1);
}

#[test]
fn frozen_operations_constrain_the_next_window() {
    let a = iad();
    let frozen = vec![FrozenOp {
        id: "PREV".into(),
        operation: A,
        wake_class: a.classes().lookup("H").unwrap(),
        runway: 0,
        time_s: -20.0,
        occupancy_s: 40.0,
    }];
    let inst = iad_instance(&["19L"], &[("S1", A, "S", 0.0, 0.0)], frozen);
    let tt = timetable_sequences(&inst, &[vec![0]], TimingPolicy::Earliest).unwrap();
    assert_eq!(tt.schedule.slots[0].time_s, 176.0); // −20 + 196
    let mut broken = tt.schedule.clone();
    broken.slots[0].time_s = 100.0;
    assert!(
        check(&inst, &broken)
            .iter()
            .any(|v| v.pair() == Some(("frozen PREV", "S1")))
    );
}

#[test]
fn a_closed_runway_takes_no_operation_until_it_reopens() {
    let inst = iad_instance(
        &["19L", "19C"],
        &[("L1", A, "L", 100.0, 100.0), ("L2", A, "L", 0.0, 0.0)],
        Vec::new(),
    );
    let rot = inst.occupancy_s()[1];
    // 19L closed from half L2's runway occupancy until 300 s: L2, which would hold the
    // runway into the closure, and L1 behind it wait for the reopening.
    let closed = inst
        .clone()
        .with_closures(vec![Closure {
            runway: 0,
            from_s: rot / 2.0,
            until_s: 300.0,
        }])
        .unwrap();
    let tt = timetable_sequences(&closed, &[vec![1, 0], vec![]], TimingPolicy::Earliest).unwrap();
    assert_eq!(
        tt.schedule.slot_of(1).unwrap().time_s,
        300.0,
        "L2 after the reopening"
    );
    assert!(tt.schedule.slot_of(0).unwrap().time_s > 300.0);
    assert!(check(&closed, &tt.schedule).is_empty());
    // The same times with the closure moved over L2's slot break it, by name.
    let over_l2 = inst
        .clone()
        .with_closures(vec![Closure {
            runway: 0,
            from_s: 290.0,
            until_s: 310.0,
        }])
        .unwrap();
    let v = check(&over_l2, &tt.schedule);
    assert!(
        matches!(&v[..], [Violation::Closed { flight, .. }] if flight == "L2"),
        "{v:?}"
    );
    // The greedy rule sends L1 to the open runway instead of waiting.
    let greedy = rosa_core::heuristics::greedy(
        &closed,
        &rosa_core::settings::GreedyConfig::default(),
        TimingPolicy::Earliest,
    );
    assert!(check(&closed, &greedy.schedule).is_empty());
    let l1 = greedy.schedule.slot_of(0).unwrap();
    assert!(l1.runway == 1 || l1.time_s >= 300.0, "{l1:?}");
    // A closure that ends before it starts, or on no runway, is refused.
    for bad in [
        Closure {
            runway: 0,
            from_s: 10.0,
            until_s: 5.0,
        },
        Closure {
            runway: 7,
            from_s: 0.0,
            until_s: 5.0,
        },
    ] {
        assert!(inst.clone().with_closures(vec![bad]).is_err());
    }
}

#[test]
fn infeasibility_names_the_flight_the_pair_and_the_gaps() {
    let inst = iad_instance_edited(
        &["19L"],
        &[("H1", A, "H", 0.0, 0.0), ("S2", A, "S", 0.0, 0.0)],
        vec![],
        |f| f[1].due_s = 150.0,
    );
    let tt = timetable_sequences(&inst, &[vec![0, 1]], TimingPolicy::Earliest).unwrap();
    assert!(!tt.is_feasible());
    let late = &tt.late[0];
    assert_eq!(
        late.placement.cause,
        Cause::Separation {
            leader: OpId::Flight(0),
            required_s: 196.0
        }
    );
    let text = late.describe(&inst);
    for needle in [
        "flight S2",
        "19L",
        "due time 150.0",
        "earliest is 196.0",
        "after flight H1 requires 196.0 s",
        "only 150.0 s remain",
    ] {
        assert!(text.contains(needle), "`{needle}` missing from: {text}");
    }
    assert!(
        check(&inst, &tt.schedule)
            .iter()
            .any(|v| matches!(v, Violation::AfterDue { flight, .. } if flight == "S2"))
    );
}

#[test]
fn not_before_target_waits_for_the_estimate() {
    let inst = iad_instance(&["19L"], &[("L1", A, "L", 0.0, 50.0)], vec![]);
    let early = timetable_sequences(&inst, &[vec![0]], TimingPolicy::Earliest).unwrap();
    let on_time = timetable_sequences(&inst, &[vec![0]], TimingPolicy::NotBeforeTarget).unwrap();
    assert_eq!(
        (
            early.schedule.slots[0].time_s,
            on_time.schedule.slots[0].time_s
        ),
        (0.0, 50.0)
    );
}

#[test]
fn fcfs_order_merges_the_two_queues_by_target() {
    // Arrivals queue by entry time, departures by holding-area time; the queues merge by target.
    // A2 entered after A1 (it flies faster), D2 reached the holding area before D1.
    let entries = [10.0, 20.0, 5.0, 1.0];
    let inst = iad_instance_edited(
        &["19L"],
        &[
            ("A1", A, "L", 0.0, 300.0),
            ("A2", A, "L", 0.0, 200.0),
            ("D1", D, "L", 0.0, 250.0),
            ("D2", D, "L", 0.0, 100.0),
        ],
        vec![],
        |flights| {
            for (f, t) in flights.iter_mut().zip(entries) {
                f.system_arrival_s = t;
            }
        },
    );
    // Queues: arrivals A1, A2; departures D2, D1. Merge by the heads' targets:
    // D2 (100) < A1 (300) → D2; D1 (250) < A1 (300) → D1; then A1, A2.
    assert_eq!(inst.fcfs_order(), vec![3, 2, 0, 1]);
}

#[test]
fn objectives_follow_their_definitions() {
    let inst = iad_instance(
        &["19L", "30"],
        &[
            ("A1", A, "L", 0.0, 100.0),
            ("A2", A, "L", 0.0, 110.0),
            ("D1", D, "L", 0.0, 120.0),
        ],
        vec![],
    );
    // FCFS order A1, A2, D1. Realised: A2 at 100, A1 at 169, D1 at 120 (runway 30).
    let schedule = Schedule {
        slots: vec![
            Slot {
                flight: 0,
                runway: 0,
                position: 1,
                time_s: 169.0,
            },
            Slot {
                flight: 1,
                runway: 0,
                position: 0,
                time_s: 100.0,
            },
            Slot {
                flight: 2,
                runway: 1,
                position: 0,
                time_s: 120.0,
            },
        ],
    };
    assert!(check(&inst, &schedule).is_empty());
    // Realised order A2 (100), D1 (120), A1 (169): shifts A1 +2, A2 −1, D1 −1.
    assert_eq!(position_shifts(&inst, &schedule), vec![2, -1, -1]);
    let o = evaluate(&inst, &schedule);
    assert_eq!(o.makespan_s, 169.0);
    // D1 is on time, so its shift costs nothing.
    assert_eq!(
        o.unfairness,
        2.0 * 69.0f64.powi(2) + 1.0 * 10.0f64.powi(2) + 1.0 * 0.0
    );
    assert_eq!(o.total_deviation_s, 69.0 + 10.0 + 0.0);
    assert_eq!(o.et_cost, None);
}

#[test]
fn library_calls_with_arguments_out_of_range_are_errors_not_panics() {
    use rosa_core::solve::{Method, Objective, Request, SolveError, solve};
    // SbO without the airport's simulation laws.
    let inst = iad_instance(&["19L"], &[("A1", A, "L", 0.0, 100.0)], vec![]);
    let config = rosa_core::settings::CoreConfig::default();
    let r = solve(
        &inst,
        &Request::simple(Method::Sbo, Objective::Makespan),
        &config,
    );
    assert!(matches!(r, Err(SolveError::NoLaws)), "{r:?}");
    // More runways than the searches can index: refused when the instance is built.
    let runways: Vec<Runway> = (0..=MAX_RUNWAYS)
        .map(|k| Runway {
            id: format!("R{k}"),
            arrivals: true,
            departures: true,
        })
        .collect();
    let e = Instance::new(
        "wide".into(),
        ClassSet::unclassified(),
        runways,
        Vec::new(),
        Vec::new(),
        SeparationModel::PerPair {
            flights: 0,
            gaps: Vec::new(),
        },
        Vec::new(),
        None,
    )
    .unwrap_err();
    assert_eq!(e.field, "runways");
    assert!(e.reason.contains("at most 256 runways"), "{e}");
}

/// IAD with its parallels moved close (01R–01C 2 000 ft: departures and arrivals on 19L and
/// 19C separated as on one runway; 01C–01L 3 000 ft: arrivals 40 s apart), and the traffic
/// of scenario 3, seed 2, window 1 on it (55 flights).
fn close_parallels_window() -> Instance {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/airports/iad.toml"),
    )
    .unwrap()
    .replace("spacing_ft = 6680", "spacing_ft = 2000")
    .replace("spacing_ft = 4300\n", "spacing_ft = 3000\n");
    // Without the surveyed thresholds, which would contradict the hypothetical spacings.
    let text = text[..text.find("\n[surveillance]").unwrap()].to_owned();
    let airport = Airport::from_toml(&text, "close.toml").unwrap();
    let scenario = airport.scenario(3).unwrap().clone();
    let config = rosa_core::settings::CoreConfig::default();
    rosa_core::traffic::generate(&airport, &scenario, &config, 2, Some(1)).unwrap()
}

/// On runways that constrain each other the makespan sequence search times them together:
/// its schedule passes the checker, improves on its starts (FCFS and greedy), and is the same
/// on a second run. With the
/// exact method's incumbent budget (100 000 evaluations) it reaches the optimum the branch
/// and bound proves (2241.2 s).
#[test]
fn the_makespan_search_times_close_parallels_together() {
    use rosa_core::exact::{ExactBudget, exact};
    use rosa_core::objectives::Objective;
    use rosa_core::search::Budget;
    use rosa_core::sequence_search::{Goal, applies, search};
    let instance = close_parallels_window();
    let linked = (0..instance.runways().len())
        .filter(|&r| !instance.dependent_runways(r).is_empty())
        .count();
    assert!(
        linked >= 2,
        "the case needs runways that constrain each other"
    );
    assert!(applies(&instance, Goal::Makespan));
    let fcfs = rosa_core::heuristics::fcfs(&instance, TimingPolicy::Earliest);
    let greedy =
        rosa_core::heuristics::greedy(&instance, &Default::default(), TimingPolicy::Earliest);
    let starts = [&fcfs.schedule, &greedy.schedule];
    let budget = Budget {
        evaluations: 100_000,
        wall: None,
    };
    let (found, evaluations) =
        search(&instance, Goal::Makespan, &starts, budget, 1).expect("in scope");
    assert!(evaluations <= 100_000 + 4 * instance.runways().len() as u64);
    assert!(found.is_feasible());
    assert_eq!(check(&instance, &found.schedule), Vec::<Violation>::new());
    let makespan = |s: &Schedule| Objective::Makespan.value(&instance, s);
    // Its merge of the dependent runways' sequences is no later here than the timetabler's.
    let sequences = found.schedule.sequences(instance.runways().len());
    let retimed = timetable_sequences(&instance, &sequences, TimingPolicy::Earliest).unwrap();
    assert!(makespan(&found.schedule) <= makespan(&retimed.schedule) + 1e-6);
    assert!(
        starts
            .iter()
            .all(|s| makespan(&found.schedule) < makespan(s))
    );
    let nodes = ExactBudget {
        nodes: Some(ExactBudget::DEFAULT_NODES),
        wall_ms: None,
    };
    let (_, proof) = exact(&instance, Objective::Makespan, None, nodes).unwrap();
    assert!(proof.proven, "{proof:?}");
    assert!(
        (makespan(&found.schedule) - proof.value.unwrap()).abs() < 1e-6,
        "{} against the optimum {:?}",
        makespan(&found.schedule),
        proof.value
    );
    let (again, _) = search(&instance, Goal::Makespan, &starts, budget, 1).expect("in scope");
    assert_eq!(again.schedule, found.schedule);
}

/// The flow relaxation closes a congested IAD window the branch and bound leaves open
/// (scenario 3 seed 2 window 2, 65 flights: 3587.7 s after 2 000 000 nodes): 3614.5 s, the
/// best schedule known (rosa's and CP-SAT's), is optimal. From a bound only a little lower
/// it proves the same; from the schedule's own value it adds nothing.
#[test]
fn the_flow_bound_proves_a_window_the_tree_leaves_open() {
    use rosa_core::exact::makespan_flow_bound;
    let airport = iad();
    let scenario = airport.scenario(3).unwrap().clone();
    let config = rosa_core::settings::CoreConfig::default();
    let instance = rosa_core::traffic::generate(&airport, &scenario, &config, 2, Some(2)).unwrap();
    assert_eq!(instance.flights().len(), 65);
    assert_eq!(
        makespan_flow_bound(&instance, 3587.7, 3614.5, &mut 2_000, None),
        Some(3614.5)
    );
    assert_eq!(
        makespan_flow_bound(&instance, 3614.5, 3614.5, &mut 2_000, None),
        None
    );
    // Seed 4 window 0 (66 flights): with consecutive gaps the flow holds every flight by
    // 1148.0 s; the gap two back on 19L (arrivals and departures) proves 1154.1, the best
    // schedule known (rosa's and CP-SAT's; its bound is 1096.7), optimal.
    let instance = rosa_core::traffic::generate(&airport, &scenario, &config, 4, Some(0)).unwrap();
    assert_eq!(instance.flights().len(), 66);
    let mut rounds = 2_000;
    assert_eq!(
        makespan_flow_bound(&instance, 1148.0, 1154.1, &mut rounds, None),
        Some(1154.1)
    );
    // 25 rounds: the test with the gap two back starts from the columns of the one with
    // consecutive gaps that keep it too (42 from nothing).
    let used = 2_000 - rounds;
    assert!((1..=30).contains(&used), "{used} rounds");
}

/// The deadline test on the mirrored window: on windows the tree proves (scenario 1 seed 1
/// window 0, 32 flights, optimum 1158.6 s; scenario 3 seed 1 window 2, 51 flights with
/// arrivals and departures sharing 19L, optimum 3537.4 s), no schedule ends a tenth of a
/// second before the optimum, and one ends by it — a schedule of the window itself that the
/// checker passes.
#[test]
fn the_mirrored_window_ends_by_its_optimum_and_not_before() {
    use rosa_core::exact::{EndsBy, ExactBudget, ends_by};
    use rosa_core::objectives::Objective;
    let airport = iad();
    let config = rosa_core::settings::CoreConfig::default();
    let budget = ExactBudget {
        nodes: Some(2_000_000),
        wall_ms: None,
    };
    for (scenario, seed, window, optimum) in [(1, 1, 0, 1158.6), (3, 1, 2, 3537.4)] {
        let spec = airport.scenario(scenario).unwrap().clone();
        let instance =
            rosa_core::traffic::generate(&airport, &spec, &config, seed, Some(window)).unwrap();
        let (early, _) = ends_by(&instance, optimum - 0.1, budget).expect("the mirror applies");
        assert!(
            matches!(early, EndsBy::No),
            "s{scenario} seed {seed}: {early:?}"
        );
        let (on_time, nodes) = ends_by(&instance, optimum, budget).unwrap();
        let EndsBy::Yes(found) = on_time else {
            panic!("s{scenario} seed {seed}: no schedule by the optimum ({nodes} nodes)");
        };
        assert_eq!(check(&instance, &found.schedule), Vec::<Violation>::new());
        let makespan = Objective::Makespan.value(&instance, &found.schedule);
        assert!(makespan <= optimum + 1e-6, "{makespan}");
    }
}

/// Scenario 3 seed 5 window 1 (64 flights), where the tree and the flow bound stop at
/// 2296.6 s against 2310.7: its 34 latest-ready flights alone cannot all start by 2310.69999 s,
/// which the mirror of those few proves in about 140 000 nodes (of all 64 it does not finish
/// in 10 000 000), so 2310.7 is optimal (`tests/optimizer.rs` has `--method exact` prove it;
/// CP-SAT finds no schedule by 2308.1 in 84 s).
#[test]
fn the_latest_flights_alone_prove_that_no_schedule_ends_sooner() {
    use rosa_core::exact::{EndsBy, ExactBudget, ends_by};
    let airport = iad();
    let config = rosa_core::settings::CoreConfig::default();
    let spec = airport.scenario(3).unwrap().clone();
    let instance = rosa_core::traffic::generate(&airport, &spec, &config, 5, Some(1)).unwrap();
    assert_eq!(instance.flights().len(), 64);
    let budget = ExactBudget {
        nodes: Some(300_000),
        wall_ms: None,
    };
    let (answer, nodes) = ends_by(&instance, 2310.7 - 1e-5, budget).unwrap();
    assert!(
        matches!(answer, EndsBy::No),
        "{answer:?} after {nodes} nodes"
    );
}

/// The flow bound from 1 s up is at or below the optimum of every IAD window rosa proves
/// (scenarios 1–3, seeds 1–5, windows 0–2; the optima `rosa bench exact` proves, the same as
/// CP-SAT's on the 39 it closes), and says how close it gets. About 7 minutes:
/// `cargo test -p rosa-core --test scheduling -- --ignored --nocapture`.
#[test]
#[ignore]
fn the_flow_bound_stays_at_or_below_the_proven_iad_optima() {
    use rosa_core::exact::makespan_flow_bound;
    let airport = iad();
    let config = rosa_core::settings::CoreConfig::default();
    let mut equal = 0;
    let optima = [
        (1, 1, 0, 1158.6),
        (1, 1, 1, 2304.0),
        (1, 1, 2, 3475.9),
        (1, 2, 0, 1327.8),
        (1, 2, 1, 2291.8),
        (1, 2, 2, 3562.0),
        (1, 3, 0, 1102.3),
        (1, 3, 1, 2630.7),
        (1, 3, 2, 3516.0),
        (1, 4, 0, 1151.1),
        (1, 4, 1, 2436.1),
        (1, 4, 2, 3657.2),
        (1, 5, 0, 1106.9),
        (1, 5, 1, 2318.0),
        (1, 5, 2, 3479.9),
        (2, 1, 0, 1126.5),
        (2, 1, 1, 2330.9),
        (2, 1, 2, 3485.4),
        (2, 2, 0, 1050.9),
        (2, 2, 1, 2335.5),
        (2, 2, 2, 3485.9),
        (2, 3, 0, 1072.5),
        (2, 3, 1, 2326.5),
        (2, 3, 2, 3457.1),
        (2, 4, 0, 1020.7),
        (2, 4, 1, 2313.8),
        (2, 4, 2, 3580.7),
        (2, 5, 0, 1089.7),
        (2, 5, 1, 2258.1),
        (2, 5, 2, 3523.6),
        (3, 1, 0, 1169.4),
        (3, 1, 1, 2198.1),
        (3, 1, 2, 3537.4),
        (3, 2, 0, 958.9),
        (3, 2, 1, 2241.2),
        (3, 2, 2, 3614.5),
        (3, 3, 0, 1139.6),
        (3, 3, 2, 3484.8),
        (3, 4, 1, 2324.7),
        (3, 4, 2, 3520.7),
        (3, 5, 0, 1106.7),
        (3, 5, 2, 3473.7),
    ];
    for (scenario, seed, window, optimum) in optima {
        let scenario_spec = airport.scenario(scenario).unwrap().clone();
        let instance =
            rosa_core::traffic::generate(&airport, &scenario_spec, &config, seed, Some(window))
                .unwrap();
        let bound = makespan_flow_bound(&instance, 1.0, optimum + 30.0, &mut 2_000, None)
            .expect("a bound above 1 s");
        eprintln!(
            "scenario {scenario} seed {seed} window {window}: optimum {optimum}, flow {bound}"
        );
        assert!(
            bound <= optimum + 1e-6,
            "{bound} above the optimum {optimum}"
        );
        equal += usize::from(bound >= optimum - 1e-6);
    }
    eprintln!(
        "the flow bound is the optimum on {equal} of {}",
        optima.len()
    );
}

#[test]
fn a_new_flight_goes_where_the_held_advice_keeps_every_cap() {
    use rosa_core::problems::runway::{RunwayProblem, RunwaySettings, Scoring, Throughput};
    use std::sync::Arc;
    // Two advised departures on runway 30 with room between them, and a new one whose
    // target lies between theirs: merged by time behind both, it passes its FCFS cap.
    let flights = [
        ("D1", D, "L", 0.0, 0.0),
        ("D2", D, "L", 200.0, 200.0),
        ("N", D, "L", 10.0, 10.0),
    ];
    let advised = |id: &str, time_s: f64| {
        let state = AdviceState::Stable;
        let runway = "30".to_string();
        (
            id.to_string(),
            Anchor {
                runway,
                time_s,
                state,
            },
        )
    };
    let costs = ChangeCosts {
        max_move_s: 60.0,
        unstable_s: 30.0,
        stable_s: 120.0,
        super_stable_s: 1800.0,
    };
    let anchors = Anchors::new([advised("D1", 0.0), advised("D2", 200.0)], costs);
    let plain = iad_instance(&["30"], &flights, vec![]);
    let instance = plain.clone().with_anchors(Some(Arc::new(anchors)));
    let timed = |inst: &Instance, order: Vec<usize>| {
        timetable_sequences(inst, &[order], TimingPolicy::Earliest).unwrap()
    };
    let warm = timed(&instance, vec![0, 1, 2]);
    let fcfs = timed(&instance, vec![0, 2, 1]);
    let settings = RunwaySettings {
        throughput: Throughput::MeanDelay,
        move_span: 4,
        max_position_shift: None,
        arrival_delay_weight: 1.0,
        penalty_s: 3600.0,
    };
    let problem = |inst| {
        RunwayProblem::new(
            inst,
            Scoring::Makespan,
            TimingPolicy::Earliest,
            settings,
            &[&warm.schedule],
        )
        .with_delay_cap_over_fcfs(&fcfs.schedule, |_| 30.0)
    };
    let held = problem(&instance);
    assert_eq!(held.assess(warm.clone()).rejection.over_fcfs, 1);
    let placed = held.with_new_flights_placed(&warm);
    let assessed = held.assess(placed.clone());
    assert_eq!(assessed.rejection.count(), 0, "{:?}", placed.schedule);
    assert_eq!(
        assessed.change_cost, 0.0,
        "the advised flights keep their slots"
    );
    assert_eq!(placed.schedule.realised_order(), vec![0, 2, 1]);
    // Without previous advice there is nothing to hold: the warm start stays as it is.
    assert_eq!(problem(&plain).with_new_flights_placed(&warm), warm);
}
