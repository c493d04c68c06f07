//! The horizon manager's rules without a bus, and the codec: windows by target time, sealing
//! by bus time, late flights moved on (never dropped), duplicates, updates, cancellations,
//! frozen tails, and what the codec refuses.

use rosa::bus::messages::*;
use rosa::bus::{CodecError, decode, encode};
use rosa::config::RosaConfig;
use rosa::horizon::{Accepted, Horizon, frozen_tail};

const W: i64 = 1_200_000; // 20 min
const L: i64 = 300_000; // 5 min look-ahead

fn horizon() -> Horizon {
    let config = RosaConfig::default();
    let airport = config.airport("iad", None).unwrap();
    let (template, classes) = rosa::nodes::run::window_template(
        &config,
        &airport,
        "iad",
        BudgetSpec {
            evaluations: Some(100),
            wall_ms: None,
        },
    )
    .unwrap();
    Horizon::new(config.horizon.clone(), template, classes)
}

fn arrival(id: &str, now: i64, target: i64) -> FlightAnnouncement {
    FlightAnnouncement {
        header: Header::at(now),
        flight_id: id.into(),
        callsign: None,
        icao_type: Some("A320".into()),
        operation: OperationKind::Arrival,
        wake_class: "L".into(),
        wake_class_assumed: false,
        system_arrival_ms: now,
        ready_ms: target - 60_000,
        target_ms: target,
        due_ms: None,
        source: "test".into(),
    }
}

/// Window 10 of the day: [10 W, 11 W), sealed at 10 W − L.
fn w(k: i64) -> i64 {
    k * W
}

#[test]
fn flights_go_to_the_window_of_their_target_and_late_ones_to_the_next_open_one() {
    let mut h = horizon();
    let t0 = w(10) - L - 60_000; // one minute before window 10 seals
    h.advance(t0);
    assert_eq!(
        h.on_announcement(&arrival("A1", t0, w(10) + 100_000)),
        Ok(Accepted::New {
            window: 10,
            late: false
        })
    );
    assert_eq!(
        h.on_announcement(&arrival("A2", t0, w(11) + 5_000)),
        Ok(Accepted::New {
            window: 11,
            late: false
        })
    );
    // Window 10 seals; A3 targets window 10 but comes after: it goes to window 11, flagged.
    assert_eq!(h.advance(w(10) - L), 1);
    let t1 = w(10) - L + 1;
    assert_eq!(
        h.on_announcement(&arrival("A3", t1, w(10) + 600_000)),
        Ok(Accepted::New {
            window: 11,
            late: true
        })
    );
    let first = h.seal_next(false).expect("window 10 is due");
    assert_eq!(first.index, 10);
    assert_eq!(first.start_ms, w(10));
    assert_eq!(first.flights.len(), 1);
    assert_eq!(first.flights[0].flight_id, "A1");
    assert_eq!(first.flights[0].due_ms, w(10) + 100_000 + 600_000);
    // Window 11 is not due yet, and would wait for window 10's decision anyway.
    assert!(h.seal_next(false).is_none());
    h.advance(w(11) - L);
    assert!(
        !h.can_seal(),
        "window 11 must wait for window 10's decision"
    );
    let decision = RecommendedSchedule {
        header: Header::at(first.header.bus_time_ms),
        window_index: 10,
        window_start_ms: w(10),
        method: "greedy".into(),
        slots: vec![SlotSpec {
            flight_id: "A1".into(),
            operation: OperationKind::Arrival,
            runway: "19C".into(),
            position: 1,
            time_ms: w(10) + 100_000,
        }],
        objectives: ObjectivesSpec {
            makespan_s: 100.0,
            unfairness: 0.0,
            total_deviation_s: 0.0,
            mean_delay_s: 0.0,
        },
        fcfs_objectives: ObjectivesSpec {
            makespan_s: 100.0,
            unfairness: 0.0,
            total_deviation_s: 0.0,
            mean_delay_s: 0.0,
        },
        pareto: vec![],
        stats: SolverStats {
            evaluations: 0,
            candidates: 0,
            sim_replications: 0,
            compute_ms: 1.0,
            deadline_met: true,
            fell_back: false,
        },
        provenance: Provenance {
            code_version: "t".into(),
            config_digest: "d".into(),
            seed: 0,
            budget: first.budget,
            reproducible: true,
            checker_passed: true,
        },
        late_flights: vec![],
        late_announced: vec![],
        last: false,
    };
    h.on_decision(&decision);
    let second = h
        .seal_next(false)
        .expect("window 11 is sealed once 10 is decided");
    assert!(!second.previous_decision_missing);
    let ids: Vec<&str> = second
        .flights
        .iter()
        .map(|f| f.flight_id.as_str())
        .collect();
    assert_eq!(ids, ["A2", "A3"]);
    assert!(second.flights[1].late && !second.flights[0].late);
    // The frozen tail holds window 10's operation.
    assert_eq!(second.frozen.len(), 1);
    assert_eq!(second.frozen[0].flight_id, "A1");
    assert_eq!(second.frozen[0].wake_class, "L");
    assert_eq!(h.stats().late, 1);
    assert_eq!(h.stats().flights, 3);
}

#[test]
fn duplicates_are_idempotent_and_updates_apply_until_sealing() {
    let mut h = horizon();
    let t0 = w(20) - 2 * W;
    h.advance(t0);
    let a = arrival("B1", t0, w(20) + 60_000);
    assert!(matches!(h.on_announcement(&a), Ok(Accepted::New { .. })));
    let mut again = a.clone();
    again.header.bus_time_ms += 5;
    again.source = "another feed".into();
    assert_eq!(h.on_announcement(&again), Ok(Accepted::Duplicate));
    // A changed announcement before sealing is an update (and may move windows).
    let mut moved = a.clone();
    moved.target_ms = w(21) + 60_000;
    moved.ready_ms = moved.target_ms - 60_000;
    assert_eq!(
        h.on_announcement(&moved),
        Ok(Accepted::Updated {
            window: 21,
            late: false
        })
    );
    let u = FlightUpdate {
        header: Header::at(t0 + 10),
        flight_id: "B1".into(),
        ready_ms: Some(w(20) + 10_000),
        target_ms: Some(w(20) + 30_000),
        due_ms: None,
        source: "test".into(),
    };
    assert_eq!(
        h.on_update(&u),
        Ok(Accepted::Updated {
            window: 20,
            late: false
        })
    );
    let unknown = FlightUpdate {
        flight_id: "NOPE".into(),
        ..u.clone()
    };
    assert!(
        h.on_update(&unknown)
            .unwrap_err()
            .reason
            .contains("never announced")
    );
    // Cancel another flight before sealing.
    let c1 = arrival("B2", t0, w(20) + 90_000);
    h.on_announcement(&c1).unwrap();
    let cancel = FlightCancellation {
        header: Header::at(t0 + 20),
        flight_id: "B2".into(),
        reason: "diverted".into(),
        source: "test".into(),
    };
    assert_eq!(h.on_cancel(&cancel), Ok(Accepted::Cancelled));
    h.advance(w(20) - L);
    let sealed = h.seal_next(false).unwrap();
    // Windows 19.. before were empty and sealed first in order; find window 20.
    let mut all = vec![sealed];
    while let Some(s) = h.seal_next(true) {
        all.push(s);
    }
    let w20 = all.iter().find(|s| s.index == 20).unwrap();
    assert_eq!(w20.flights.len(), 1);
    assert_eq!(w20.flights[0].target_ms, w(20) + 30_000);
    // After sealing: updates, cancellations and changed announcements are refused with the reason.
    assert!(h.on_update(&u).unwrap_err().reason.contains("sealed"));
    let cancel_b1 = FlightCancellation {
        flight_id: "B1".into(),
        ..cancel
    };
    assert!(
        h.on_cancel(&cancel_b1)
            .unwrap_err()
            .reason
            .contains("sealed")
    );
    assert!(
        h.on_announcement(&moved)
            .unwrap_err()
            .reason
            .contains("sealed")
    );
    assert_eq!(h.stats().rejected, 4);
}

#[test]
fn bad_announcements_are_refused_with_the_flight_and_the_reason() {
    let mut h = horizon();
    let t0 = w(30) - 2 * W;
    h.advance(t0);
    let mut unknown_class = arrival("C1", t0, w(30));
    unknown_class.wake_class = "SUPER".into();
    let r = h.on_announcement(&unknown_class).unwrap_err();
    assert_eq!(r.flight_id.as_deref(), Some("C1"));
    assert!(r.reason.contains("wake_class \"SUPER\""), "{}", r.reason);
    let mut times = arrival("C2", t0, w(30));
    times.ready_ms = times.target_ms + 700_000;
    assert!(
        h.on_announcement(&times)
            .unwrap_err()
            .reason
            .contains("ready_ms is after the due time")
    );
    let mut empty = arrival(" ", t0, w(30));
    empty.flight_id = "  ".into();
    assert!(
        h.on_announcement(&empty)
            .unwrap_err()
            .reason
            .contains("flight_id is empty")
    );
    assert_eq!(h.stats().rejected, 3);
    assert_eq!(h.stats().flights, 0);
}

#[test]
fn finishing_seals_every_window_with_flights_and_marks_the_last() {
    let mut h = horizon();
    let t0 = w(40) - 2 * W;
    h.advance(t0);
    h.on_announcement(&arrival("D1", t0, w(40) + 1_000))
        .unwrap();
    h.on_announcement(&arrival("D2", t0, w(42) + 1_000))
        .unwrap();
    h.finish(t0 + 1);
    let mut sealed = Vec::new();
    while let Some(s) = h.seal_next(true) {
        sealed.push(s);
    }
    let with_flights: Vec<i64> = sealed
        .iter()
        .filter(|s| !s.flights.is_empty())
        .map(|s| s.index)
        .collect();
    assert_eq!(with_flights, [40, 42]);
    assert!(sealed.last().unwrap().last);
    assert_eq!(sealed.iter().filter(|s| s.last).count(), 1);
    // Forced seals say the previous decision was missing.
    assert!(sealed[1..].iter().all(|s| s.previous_decision_missing));
}

#[test]
fn the_frozen_tail_keeps_recent_operations_and_each_runways_last() {
    // (runway, time): runway 1's only op is old but is its last.
    let ops = [(0, 0.0), (0, 500.0), (1, 10.0), (0, 900.0)];
    assert_eq!(frozen_tail(&ops, 1000.0, 200.0), vec![2, 3]);
    assert_eq!(frozen_tail(&ops, 1000.0, 600.0), vec![1, 2, 3]);
}

#[test]
fn the_codec_round_trips_and_refuses_what_it_cannot_read() {
    let a = arrival("E1", 1_000, 900_000);
    let bytes = encode(&a);
    assert_eq!(decode::<FlightAnnouncement>(&bytes), Ok(a.clone()));
    // An unknown schema version is named.
    let mut future = a.clone();
    future.header.schema = 99;
    match decode::<FlightAnnouncement>(&encode(&future)) {
        Err(CodecError::UnknownSchema {
            found: 99,
            expected: SCHEMA_VERSION,
        }) => {}
        other => panic!("{other:?}"),
    }
    // Garbage, truncation and trailing bytes.
    assert!(matches!(
        decode::<FlightAnnouncement>(b"\x01"),
        Err(CodecError::Malformed { .. })
    ));
    assert!(matches!(
        decode::<FlightAnnouncement>(&bytes[..bytes.len() - 3]),
        Err(CodecError::Malformed { .. })
    ));
    let mut longer = bytes.clone();
    longer.push(0);
    assert_eq!(
        decode::<FlightAnnouncement>(&longer),
        Err(CodecError::Trailing(1))
    );
    // A length prefix of 256 TB (what fuzzing found) is refused, not allocated.
    let mut huge = encode(&Header::at(5));
    huge.push(253);
    huge.extend_from_slice(&0xFFFF_FFFF_FFFFu64.to_le_bytes());
    huge.extend_from_slice(b"abc");
    assert!(matches!(
        decode::<FlightAnnouncement>(&huge),
        Err(CodecError::Malformed { .. })
    ));
    // Another type's bytes do not pass for this one.
    let tick = encode(&ClockTick {
        header: Header::at(5),
        final_tick: true,
    });
    assert!(decode::<FlightAnnouncement>(&tick).is_err());
    assert_eq!(rosa::bus::codec::header(&tick).unwrap().bus_time_ms, 5);
}

#[test]
fn a_study_job_carries_the_shipped_config_and_airport_exactly() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut config = RosaConfig::load(&root.join("config/rosa.toml")).unwrap();
    config.optimizer.recommend_weights = [0.6, 0.4];
    let (airport_toml, airport_file) = config.airport_text("iad", None).unwrap();
    let airport = rosa::airport::Airport::from_toml(&airport_toml, &airport_file).unwrap();
    let job = StudyJob {
        header: Header::at(5),
        job: 3,
        config: config.clone(),
        airport_toml,
        airport_file,
        config_digest: rosa::decide::config_digest(&config, &airport),
        scenario: 2,
        seed: 4,
        replications: 50,
        budget: rosa::optimizer::SearchBudget {
            evaluations: None,
            wall_ms: Some(5000),
        },
    };
    let back: StudyJob = decode(&encode(&job)).unwrap();
    // Only where the config was read from stays behind; the worker needs none of it.
    let mut expected = job.clone();
    expected.config.dir = None;
    assert_eq!(back, expected);
    // What a worker rebuilds from the job is what the coordinator loaded.
    let rebuilt =
        rosa::airport::Airport::from_toml(&back.airport_toml, &back.airport_file).unwrap();
    let loaded = config.airport("iad", None).unwrap();
    assert_eq!(format!("{rebuilt:?}"), format!("{loaded:?}"));
    assert_eq!(
        rosa::decide::config_digest(&back.config, &rebuilt),
        job.config_digest
    );
}
