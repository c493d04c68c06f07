//! The simulation: deterministic mode reproduces the timetable, realised times never break
//! separation, random variables follow their parameters, antithetic pairs reduce variance,
//! results do not depend on the thread count, and packed schedules suffer more from noise.

use std::path::Path;

use rosa_core::airport::Airport;
use rosa_core::checker::check;
use rosa_core::heuristics::{fcfs, greedy};
use rosa_core::model::{Instance, Schedule, Slot};
use rosa_core::objectives::evaluate;
use rosa_core::settings::CoreConfig;
use rosa_core::sim::random::{Stream, Variable, flight_key};
use rosa_core::sim::{Scratch, SimModel, Simulator, replicate};
use rosa_core::timetable::TimingPolicy;

fn config() -> CoreConfig {
    CoreConfig::load_sections(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/rosa.toml"))
        .unwrap()
}

/// A dense IAD window (scenario 3, 50 flights) and its airport.
fn window(aircraft: usize, seed: u64) -> (Instance, Airport, Schedule) {
    rosa_core::bench::sim_window(&config(), aircraft, seed).unwrap()
}

/// The realised times of one replication as a schedule the checker can read.
fn realised(instance: &Instance, model: &SimModel, scratch: &Scratch) -> Schedule {
    let mut slots = Vec::new();
    for (r, seq) in model.sequences.iter().enumerate() {
        for (position, &f) in seq.iter().enumerate() {
            slots.push(Slot {
                flight: f,
                runway: r,
                position,
                time_s: scratch.trace().start_s[f],
            });
        }
    }
    slots.sort_by_key(|s| s.flight);
    let _ = instance;
    Schedule { slots }
}

#[test]
fn deterministic_mode_reproduces_the_timetable() {
    let (instance, airport, schedule) = window(50, 3);
    for policy in [TimingPolicy::Earliest, TimingPolicy::NotBeforeTarget] {
        for timetable in [
            fcfs(&instance, policy),
            greedy(&instance, &config().greedy, policy),
        ] {
            let model = SimModel::new(&instance, &timetable.schedule, &airport)
                .unwrap()
                .deterministic();
            let sim = Simulator::new(&instance, &model);
            let mut scratch = Scratch::default();
            let metrics = sim.run(&Stream::new(1, 0, true), &mut scratch);
            for slot in &timetable.schedule.slots {
                assert_eq!(
                    scratch.trace().start_s[slot.flight],
                    slot.time_s,
                    "flight {}",
                    instance.flights()[slot.flight].id
                );
            }
            let planned = evaluate(&instance, &timetable.schedule);
            assert_eq!(metrics.makespan_s, planned.makespan_s);
            assert!(
                (metrics.unfairness - planned.unfairness).abs()
                    <= 1e-6 * planned.unfairness.max(1.0)
            );
        }
    }
    let _ = schedule;
}

#[test]
fn realised_times_never_break_separation() {
    let (instance, airport, schedule) = window(50, 4);
    let model = SimModel::new(&instance, &schedule, &airport).unwrap();
    let sim = Simulator::new(&instance, &model);
    let mut scratch = Scratch::default();
    for rep in 0..200 {
        sim.run(&Stream::new(9, rep, true), &mut scratch);
        let realised = realised(&instance, &model, &scratch);
        // Due times may be missed under noise (that makes a replication infeasible); nothing else.
        let broken: Vec<_> = check(&instance, &realised)
            .into_iter()
            .filter(|v| {
                !matches!(
                    v,
                    rosa_core::checker::Violation::AfterDue { .. }
                        | rosa_core::checker::Violation::BeforeReady { .. }
                )
            })
            .collect();
        assert!(broken.is_empty(), "replication {rep}: {:?}", broken);
        for slot in &schedule.slots {
            assert!(
                scratch.trace().start_s[slot.flight] >= slot.time_s - 1e-9,
                "started before its planned time"
            );
        }
    }
}

/// A schedule that plans every flight very late, so nobody speeds up and every random
/// variable shows unaltered in the trace.
fn relaxed(instance: &Instance, schedule: &Schedule) -> Schedule {
    let mut s = schedule.clone();
    for slot in &mut s.slots {
        slot.time_s =
            instance.flights()[slot.flight].target_s + 5000.0 + 200.0 * slot.position as f64;
    }
    s
}

/// Mean within 4 standard errors, sd within 4 of its standard errors (≈ sd/√(2n)).
fn assert_moments(name: &str, values: &[f64], mean: f64, sd: f64) {
    let n = values.len() as f64;
    let (m, s) = rosa_core::sim::metrics::mean_sd(values);
    assert!(
        (m - mean).abs() < 4.0 * sd / n.sqrt(),
        "{name}: mean {m}, expected {mean} (n = {n})"
    );
    assert!(
        (s - sd).abs() < 4.0 * sd / (2.0 * n).sqrt(),
        "{name}: sd {s}, expected {sd} (n = {n})"
    );
}

#[test]
fn random_variables_follow_their_parameters() {
    let (instance, airport, schedule) = window(50, 5);
    let model = SimModel::new(&instance, &relaxed(&instance, &schedule), &airport).unwrap();
    let sim = Simulator::new(&instance, &model);
    let mut scratch = Scratch::default();
    let (mut arr_release, mut dep_release, mut transit) = (Vec::new(), Vec::new(), Vec::new());
    let mut rot_ratio = Vec::new();
    for rep in 0..400 {
        sim.run(&Stream::new(21, rep, false), &mut scratch);
        let t = scratch.trace();
        for (j, f) in instance.flights().iter().enumerate() {
            let release_noise = t.release_s[j] - f.system_arrival_s;
            match f.operation {
                rosa_core::model::Operation::Arrival => {
                    arr_release.push(release_noise);
                    transit.push(
                        t.at_runway_s[j] - t.release_s[j] - (f.target_s - f.system_arrival_s),
                    );
                }
                rosa_core::model::Operation::Departure => dep_release.push(release_noise),
            }
            rot_ratio.push((t.rot_s[j] / instance.occupancy_s()[j], f.wake_class));
        }
    }
    // Truncated at ±3 sd: the mean stays, the sd shrinks by √(1 − 2·3·φ(3)/(Φ(3) − Φ(−3))).
    let phi3 = (-4.5f64).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let mass = 1.0 - 2.0 * rosa_core::sim::random::normal_cdf(-3.0);
    let shrink = (1.0 - 6.0 * phi3 / mass).sqrt();
    let u = &airport.uncertainty();
    assert_moments(
        "arrival release",
        &arr_release,
        u.release[0].mean_s,
        u.release[0].sd_s * shrink,
    );
    assert_moments(
        "departure release",
        &dep_release,
        u.release[1].mean_s,
        u.release[1].sd_s * shrink,
    );
    assert_moments("transit", &transit, 0.0, u.transit.sd_s * shrink);
    assert!(
        arr_release
            .iter()
            .all(|v| v.abs() <= 3.0 * u.release[0].sd_s + 1e-9)
    );
    for class in airport.classes().iter() {
        let r = &airport.rot()[class.index()];
        let (a, b) = (r.beta_alpha, r.beta_beta);
        let mean = a / (a + b);
        let sd = (a * b / ((a + b).powi(2) * (a + b + 1.0))).sqrt();
        let ratios: Vec<f64> = rot_ratio
            .iter()
            .filter(|(_, c)| *c == class)
            .map(|(v, _)| *v)
            .collect();
        if ratios.len() > 100 {
            // ROT / mean ROT = X / E[X], X ~ Beta(α, β).
            assert_moments(
                &format!("ROT {}", airport.classes().name(class)),
                &ratios,
                1.0,
                sd / mean,
            );
        }
    }
}

#[test]
fn draws_are_keyed_by_flight() {
    let (instance, airport, schedule) = window(50, 6);
    let model = SimModel::new(&instance, &relaxed(&instance, &schedule), &airport).unwrap();
    let mut scratch = Scratch::default();
    Simulator::new(&instance, &model).run(&Stream::new(3, 7, true), &mut scratch);
    let full = scratch.trace().clone();
    // Drop flight 10: every other flight keeps its draws.
    let keep: Vec<usize> = (0..50).filter(|&i| i != 10).collect();
    let smaller = instance.subset(&keep, "smaller".into()).unwrap();
    // Positions may have gaps: only their order matters.
    let relaxed_full = relaxed(&instance, &schedule);
    let slots: Vec<Slot> = keep
        .iter()
        .enumerate()
        .map(|(n, &i)| Slot {
            flight: n,
            ..relaxed_full.slots[i]
        })
        .collect();
    let model2 = SimModel::new(&smaller, &Schedule { slots }, &airport).unwrap();
    Simulator::new(&smaller, &model2).run(&Stream::new(3, 7, true), &mut scratch);
    for (n, &i) in keep.iter().enumerate() {
        assert_eq!(scratch.trace().release_s[n], full.release_s[i]);
        assert_eq!(scratch.trace().rot_s[n], full.rot_s[i]);
    }
    assert_ne!(
        Stream::new(3, 7, true).uniform(flight_key("A001"), Variable::Release),
        Stream::new(4, 7, true).uniform(flight_key("A001"), Variable::Release)
    );
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let (instance, airport, schedule) = window(40, 7);
    let model = SimModel::new(&instance, &schedule, &airport).unwrap();
    let sim = Simulator::new(&instance, &model);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| replicate(&sim, 11, true, 64))
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(5));
    assert_ne!(
        one,
        rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(|| replicate(&sim, 12, true, 64))
    );
}

#[test]
fn antithetic_pairs_reduce_the_variance_of_the_makespan_estimate() {
    let (instance, airport, schedule) = window(20, 8);
    let model = SimModel::new(&instance, &schedule, &airport).unwrap();
    let sim = Simulator::new(&instance, &model);
    // 20 000 two-replication estimates each way: an antithetic pair, or two independent draws.
    let pair_means = |antithetic: bool| -> Vec<f64> {
        let reps = replicate(&sim, 77, antithetic, 40_000);
        reps.chunks(2)
            .map(|p| (p[0].metrics.makespan_s + p[1].metrics.makespan_s) / 2.0)
            .collect()
    };
    let (_, sd_anti) = rosa_core::sim::metrics::mean_sd(&pair_means(true));
    let (_, sd_indep) = rosa_core::sim::metrics::mean_sd(&pair_means(false));
    // Each variance is known to ±√(2/20000) = 1 %, their ratio to about ±1.4 %. The makespan is
    // a maximum over queued flights, so the pairs' correlation is modest (about −0.13 on this
    // window, a ratio near 0.87): ask for a ratio below 0.95, more than five of its sd away.
    let ratio = (sd_anti / sd_indep).powi(2);
    assert!(
        ratio < 0.95,
        "variance ratio antithetic/independent {ratio:.3}"
    );
}

#[test]
fn a_packed_schedule_degrades_more_than_one_with_slack() {
    let (instance, airport, packed) = window(50, 9);
    // The same sequences with 30 s more between consecutive operations on each runway.
    let mut slack = packed.clone();
    for slot in &mut slack.slots {
        slot.time_s += 30.0 * slot.position as f64;
    }
    let rules_ok = |s: &Schedule| {
        check(&instance, s)
            .iter()
            .all(|v| matches!(v, rosa_core::checker::Violation::AfterDue { .. }))
    };
    assert!(rules_ok(&packed) && rules_ok(&slack));
    let slip = |schedule: &Schedule| -> f64 {
        let model = SimModel::new(&instance, schedule, &airport).unwrap();
        let sim = Simulator::new(&instance, &model);
        let mut scratch = Scratch::default();
        let mut total = 0.0;
        for rep in 0..200 {
            sim.run(&Stream::new(5, rep, true), &mut scratch);
            total += schedule
                .slots
                .iter()
                .map(|s| scratch.trace().start_s[s.flight] - s.time_s)
                .sum::<f64>()
                / schedule.slots.len() as f64;
        }
        total / 200.0
    };
    let (packed_slip, slack_slip) = (slip(&packed), slip(&slack));
    assert!(
        packed_slip > slack_slip + 5.0,
        "mean slip behind plan: packed {packed_slip:.1} s, with slack {slack_slip:.1} s"
    );
}

#[test]
fn sedr_samples_until_the_estimate_is_precise_enough() {
    let (instance, airport, schedule) = window(30, 10);
    let model = SimModel::new(&instance, &schedule, &airport).unwrap();
    let sim = Simulator::new(&instance, &model);
    let mut scratch = Scratch::default();
    let objectives = |m: &rosa_core::sim::RepMetrics| vec![m.makespan_s, m.unfairness];
    let sedr = |threshold| rosa_core::sim::Sedr {
        t_min: 10,
        cap: 50,
        threshold,
        antithetic: true,
    };
    // A loose threshold stops at t_min, an impossible one at the cap.
    assert_eq!(
        sedr(10.0)
            .estimate(&sim, 1, &mut scratch, &objectives)
            .replications,
        10
    );
    let capped = sedr(1e-9).estimate(&sim, 1, &mut scratch, &objectives);
    assert_eq!(capped.replications, 50);
    assert!(capped.rel_se.iter().all(|r| *r > 1e-9));
    // In between it stops as soon as the mean relative standard error is below the threshold.
    let mid = sedr(0.02).estimate(&sim, 1, &mut scratch, &objectives);
    let mean_rel = mid.rel_se.iter().sum::<f64>() / 2.0;
    assert!(mid.replications == 50 || mean_rel <= 0.02, "{mid:?}");
    // The estimate is the mean of the replications it used.
    let reps = replicate(&sim, 1, true, mid.replications);
    let mean = reps.iter().map(|r| r.metrics.makespan_s).sum::<f64>() / reps.len() as f64;
    assert!((mid.means[0] - mean).abs() < 1e-6);
    // Without noise one sample is exact: it stops at t_min.
    let det = SimModel::new(&instance, &schedule, &airport)
        .unwrap()
        .deterministic();
    let det_sim = Simulator::new(&instance, &det);
    assert_eq!(
        sedr(1e-9)
            .estimate(&det_sim, 1, &mut scratch, &objectives)
            .replications,
        10
    );
}

#[test]
fn evaluation_reports_per_flight_means_and_five_minute_utilisation() {
    let (instance, airport, schedule) = window(50, 12);
    let model = SimModel::new(&instance, &schedule, &airport)
        .unwrap()
        .deterministic();
    let sim = Simulator::new(&instance, &model);
    let e = rosa_core::sim::evaluate(&sim, 1, true, 4);
    // Deterministic: the means are the planned times.
    for slot in &schedule.slots {
        assert!((e.mean_start_s[slot.flight] - slot.time_s).abs() < 1e-9);
        assert!(
            (e.mean_delay_s[slot.flight]
                - (slot.time_s - instance.flights()[slot.flight].target_s))
                .abs()
                < 1e-9
        );
    }
    // Occupied time per runway adds up to the runway's ROTs; no bin is over-full.
    for (r, bins) in e.utilisation.iter().enumerate() {
        let busy: f64 = bins.iter().sum::<f64>() * rosa_core::sim::runner::UTILISATION_BIN_S;
        let rots: f64 = schedule
            .slots
            .iter()
            .filter(|s| s.runway == r)
            .map(|s| instance.occupancy_s()[s.flight])
            .sum();
        assert!((busy - rots).abs() < 1e-6, "runway {r}: {busy} vs {rots}");
        assert!(bins.iter().all(|f| (0.0..=1.0 + 1e-12).contains(f)));
    }
    assert!(
        e.utilisation_origin_s
            <= schedule
                .slots
                .iter()
                .map(|s| s.time_s)
                .fold(f64::INFINITY, f64::min)
    );
}

#[test]
fn floors_depend_only_on_the_draws_and_no_plan_measures_below_them() {
    let (instance, airport, _) = window(50, 6);
    let config = config();
    // Four checker-clean plans with different sequences and timings.
    let plans: Vec<Schedule> = [TimingPolicy::Earliest, TimingPolicy::NotBeforeTarget]
        .into_iter()
        .flat_map(|policy| {
            [
                fcfs(&instance, policy).schedule,
                greedy(&instance, &config.greedy, policy).schedule,
            ]
        })
        .collect();
    let mut scratch = Scratch::default();
    for rep in 0..60 {
        let stream = Stream::new(11, rep, true);
        let runs: Vec<_> = plans
            .iter()
            .map(|plan| {
                let model = SimModel::new(&instance, plan, &airport).unwrap();
                Simulator::new(&instance, &model).run(&stream, &mut scratch)
            })
            .collect();
        for m in &runs {
            let floors = [
                (m.makespan_s, m.floor_makespan_s),
                (m.avg_landing_delay_s, m.floor_avg_landing_delay_s),
                (m.max_landing_delay_s, m.floor_max_landing_delay_s),
                (m.avg_takeoff_delay_s, m.floor_avg_takeoff_delay_s),
                (m.max_takeoff_delay_s, m.floor_max_takeoff_delay_s),
            ];
            for (k, (measured, floor)) in floors.into_iter().enumerate() {
                assert!(
                    measured >= floor - 1e-9,
                    "rep {rep} measure {k}: {measured} < {floor}"
                );
            }
            // The same draws give the same floors whatever the plan.
            assert_eq!(m.floor_makespan_s, runs[0].floor_makespan_s);
            assert_eq!(
                m.floor_max_landing_delay_s,
                runs[0].floor_max_landing_delay_s
            );
            assert_eq!(
                m.floor_avg_takeoff_delay_s,
                runs[0].floor_avg_takeoff_delay_s
            );
        }
        // The floor is not trivial: the window's traffic keeps some plan above it.
        assert!(
            runs.iter()
                .any(|m| m.avg_landing_delay_s > m.floor_avg_landing_delay_s + 1.0)
        );
    }
}

#[test]
fn the_infeasible_share_counts_the_flights_that_break_their_window() {
    let (instance, airport, schedule) = window(50, 3);
    let run = |instance: &Instance| {
        let model = SimModel::new(instance, &schedule, &airport)
            .unwrap()
            .deterministic();
        let sim = Simulator::new(instance, &model);
        sim.run(&Stream::new(1, 0, true), &mut Scratch::default())
    };
    let on_time = run(&instance);
    assert_eq!(on_time.infeasible_flight_fraction, 0.0);
    // The due times of five flights planned after their ready time tightened to one second
    // before their start: those five, and only those, break their window.
    let mut due: Vec<f64> = instance.flights().iter().map(|f| f.due_s).collect();
    let waiting = schedule
        .slots
        .iter()
        .filter(|s| s.time_s > instance.flights()[s.flight].ready_s + 2.0);
    for s in waiting.take(5) {
        due[s.flight] = s.time_s - 1.0;
    }
    let tight = instance.with_earlier_due(&due).unwrap();
    let late = run(&tight);
    assert_eq!(late.infeasible_flight_fraction, 5.0 / 50.0);
}
