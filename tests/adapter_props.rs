//! Properties of the surveillance parsers and the tracker: no input makes them panic, SBS
//! lines round-trip, and whatever the traffic, the tracker's events form consistent flight
//! histories the horizon manager accepts.

use std::collections::{BTreeMap, BTreeSet};

use proptest::prelude::*;
use rosa_bus::messages::OperationKind;
use rosa_stream::adapters::aircraft_db::AircraftDb;
use rosa_stream::adapters::tracker::{TrackEvent, Tracker};
use rosa_stream::adapters::{Observation, jsonl, sbs, synthetic};
use rosa_stream::config::RosaConfig;

/// The tracker's events for the flights' SBS lines, swept an hour after the last.
fn track(tracker: &mut Tracker, flights: &[synthetic::Flight]) -> Vec<TrackEvent> {
    let mut events = Vec::new();
    for line in synthetic::sbs_lines(flights, 0) {
        let o = sbs::parse(&line, 0).unwrap().unwrap();
        tracker.observe(&o, &mut events);
    }
    let end = tracker.now_ms().unwrap() + 3_600_000;
    tracker.sweep(end, &mut events);
    events
}

fn observation() -> impl Strategy<Value = Observation> {
    (
        1_700_000_000_000i64..1_900_000_000_000,
        0u32..0x100_0000,
        proptest::option::of("[A-Z]{3}[0-9]{1,4}"),
        proptest::option::of(-1000i32..50_000),
        proptest::option::of(0u32..700),
        proptest::option::of(0u32..360),
        proptest::option::of((-90_00000i64..=90_00000, -180_00000i64..=180_00000)),
        proptest::option::of(-6000i32..6000),
        proptest::option::of(any::<bool>()),
    )
        .prop_map(
            |(t, icao24, callsign, alt, gs, trk, pos, vr, ground)| Observation {
                time_ms: t,
                icao24,
                callsign,
                icao_type: None,
                altitude_ft: alt.map(f64::from),
                ground_speed_kt: gs.map(f64::from),
                track_deg: trk.map(f64::from),
                lat: pos.map(|p| p.0 as f64 / 1e5),
                lon: pos.map(|p| p.1 as f64 / 1e5),
                vertical_rate_fpm: vr.map(f64::from),
                on_ground: ground,
            },
        )
}

proptest! {
    #[test]
    fn sbs_lines_round_trip(o in observation(), kind in 1u8..=8, offset in -720i32..=720) {
        let line = sbs::format(&o, kind, offset);
        let back = sbs::parse(&line, offset).unwrap().unwrap();
        // A surface position (type 2) without the flag is on the ground.
        let expected = Observation {
            on_ground: o.on_ground.or((kind == 2).then_some(true)),
            ..o
        };
        prop_assert_eq!(back, expected);
    }

    #[test]
    fn no_line_makes_the_parsers_panic(line in "\\PC{0,200}") {
        let _ = sbs::parse(&line, 0);
        let _ = jsonl::parse(&line);
    }

    #[test]
    fn damaged_sbs_lines_are_refused_or_read_never_panic(
        o in observation(),
        cut in 0usize..200,
        junk in "[,0-9A-Za-z.:/ -]{0,6}",
    ) {
        let line = sbs::format(&o, 3, 0);
        let cut = cut.min(line.len());
        let damaged = format!("{}{junk}{}", &line[..cut], &line[cut..]);
        let _ = sbs::parse(&damaged, 0);
    }

}

proptest! {
    // Each case flies half an hour of traffic: fewer cases.
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn tracker_events_form_consistent_flights(
        seed in 0u64..1000,
        arrivals in 10.0f64..60.0,
        departures in 10.0f64..60.0,
        overflights in 0.0f64..40.0,
        trigger_taxi in any::<bool>(),
    ) {
        let mut config = RosaConfig::default();
        if trigger_taxi {
            config.adapter.departure_trigger = rosa_stream::adapters::DepartureTrigger::TaxiStart;
        }
        let airport = config.airport("iad", None).unwrap();
        let geo = airport.surveillance().cloned().unwrap();
        let scenario = airport.scenario(config.horizon.scenario).unwrap();
        let flights = synthetic::busy_traffic(
            &geo,
            &scenario.arrival_runways,
            &scenario.departure_runways,
            1_797_267_000_000,
            0.5,
            [arrivals, departures, overflights],
            seed,
        );
        let mut tracker = Tracker::new(config.adapter_settings(), &airport, AircraftDb::default(), "prop").unwrap();
        let events = track(&mut tracker, &flights);

        let mut announced = BTreeMap::new();
        let mut cancelled = BTreeSet::new();
        let mut last_time = i64::MIN;
        let mut movements = 0;
        for e in &events {
            let (id, t) = match e {
                TrackEvent::Announce(a) => {
                    prop_assert!(announced.insert(a.flight_id.clone(), a.operation).is_none(), "{} twice", a.flight_id);
                    prop_assert!(a.system_arrival_ms <= a.ready_ms, "{a:?}");
                    prop_assert!(a.ready_ms <= a.target_ms, "{a:?}");
                    (a.flight_id.clone(), a.header.bus_time_ms)
                }
                TrackEvent::Update(u) => {
                    prop_assert!(u.ready_ms.zip(u.target_ms).is_some_and(|(r, t)| r <= t), "{u:?}");
                    (u.flight_id.clone(), u.header.bus_time_ms)
                }
                TrackEvent::Cancel(c) => {
                    prop_assert!(cancelled.insert(c.flight_id.clone()), "{} cancelled twice", c.flight_id);
                    (c.flight_id.clone(), c.header.bus_time_ms)
                }
                // Busy traffic keeps to the configuration in use: no flow change.
                TrackEvent::Configuration(c) => {
                    prop_assert!(false, "{c:?}");
                    unreachable!()
                }
                // The generated flights land off stabilised approaches: none goes around.
                TrackEvent::Disruption(d) => {
                    prop_assert!(false, "{d:?}");
                    unreachable!()
                }
                TrackEvent::Movement(m) => {
                    prop_assert!(m.runway.is_some(), "{m:?} on no runway");
                    movements += 1;
                    (m.flight_id.clone().unwrap_or_default(), m.header.bus_time_ms)
                }
            };
            prop_assert!(announced.contains_key(&id), "event for {id} before its announcement");
            if !matches!(e, TrackEvent::Cancel(_)) {
                prop_assert!(!cancelled.contains(&id), "{id} goes on after its cancellation");
            }
            prop_assert!(t >= last_time, "bus time goes back at {id}");
            last_time = t;
        }
        // Synthetic flights all fly their whole path: each is announced exactly once and none
        // is cancelled; overflights never are.
        let stats = tracker.stats();
        let expected_arrivals = flights.iter().filter(|f| f.path.len() == 7).count();
        let expected_departures = flights.iter().filter(|f| f.path.len() == 8).count();
        let count = |op| announced.values().filter(|o| **o == op).count();
        prop_assert_eq!(count(OperationKind::Arrival), expected_arrivals);
        prop_assert_eq!(count(OperationKind::Departure), expected_departures);
        prop_assert!(cancelled.is_empty(), "{cancelled:?}");
        prop_assert_eq!(stats.landed as usize, expected_arrivals);
        prop_assert_eq!(stats.took_off as usize, expected_departures);
        // Every landing and take-off is seen on its runway, none unannounced.
        prop_assert_eq!(movements, expected_arrivals + expected_departures);
        prop_assert_eq!(stats.unannounced_takeoffs + stats.unannounced_landings, 0);
        prop_assert_eq!(stats.movements_off_runway, 0);
    }
}

/// The tracker for scenario 1 of an IAD file edited so that it has no arrival runways (or
/// none for departures), fed busy mixed traffic: it must neither panic nor announce what no
/// active runway takes, and it counts those tracks.
#[test]
fn a_runway_configuration_without_arrivals_or_departures_tracks_without_panicking() {
    let mut config = RosaConfig::default();
    config.horizon.scenario = 1;
    // Flow detection would see the landings (or take-offs) and change to south flow.
    config.adapter.flow_detection = false;
    let shipped = config.airport("iad", None).unwrap();
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/airports/iad.toml");
    let text = std::fs::read_to_string(file).unwrap();
    let geo = shipped.surveillance().cloned().unwrap();
    let flights = synthetic::busy_traffic(
        &geo,
        &["19C".into(), "19L".into()],
        &["30".into()],
        1_797_267_000_000,
        0.5,
        [40.0, 40.0, 0.0],
        7,
    );
    let scenario_1 = "arrival_runways = [\"19C\", \"19L\"]\ndeparture_runways = [\"30\"]\narrivals_per_hour = 56\ndepartures_per_hour = 47";
    assert!(text.contains(scenario_1), "scenario 1 as the test expects");
    for (edited, kept) in [
        (
            "arrival_runways = []\ndeparture_runways = [\"30\"]\narrivals_per_hour = 0\ndepartures_per_hour = 47",
            OperationKind::Departure,
        ),
        (
            "arrival_runways = [\"19C\", \"19L\"]\ndeparture_runways = []\narrivals_per_hour = 56\ndepartures_per_hour = 0",
            OperationKind::Arrival,
        ),
    ] {
        let airport = rosa_core::airport::Airport::from_toml(
            &text.replace(scenario_1, edited),
            "edited-iad.toml",
        )
        .unwrap();
        let mut tracker = Tracker::new(
            config.adapter_settings(),
            &airport,
            AircraftDb::default(),
            "test",
        )
        .unwrap();
        let events = track(&mut tracker, &flights);
        let announced: Vec<OperationKind> = events
            .iter()
            .filter_map(|e| match e {
                TrackEvent::Announce(a) => Some(a.operation),
                _ => None,
            })
            .collect();
        assert!(
            !announced.is_empty(),
            "the other operation is still announced"
        );
        assert!(announced.iter().all(|op| *op == kept), "{announced:?}");
        assert!(tracker.stats().no_active_runway_ignored > 0);
    }
}

/// A runway configuration from the bus is used from its effective time on: scenario 1
/// departs from 30 only, so with the holding-area trigger the demo scene's N123AB, which
/// leaves from 19L, is never announced; south flow (19L among its departure runways) in
/// effect from the start announces it, the same change after its take-off does not.
#[test]
fn a_runway_configuration_from_the_bus_is_used_from_its_time_on() {
    let mut config = RosaConfig::default();
    config.horizon.scenario = 1;
    config.adapter.departure_trigger = rosa_stream::adapters::DepartureTrigger::HoldingArea;
    config.adapter.flow_detection = false;
    let airport = config.airport("iad", None).unwrap();
    let geo = airport.surveillance().cloned().unwrap();
    let start = 1_797_267_000_000;
    let flights = synthetic::demo_scene(&geo, start);
    let change = |at: i64, configuration: &str| rosa_bus::messages::RunwayConfigChange {
        header: rosa_bus::messages::Header::at(at),
        configuration: configuration.into(),
        effective_ms: at,
        reason: "set by the test".into(),
        source: "test".into(),
    };
    let new_tracker = || {
        Tracker::new(
            config.adapter_settings(),
            &airport,
            AircraftDb::default(),
            "t",
        )
        .unwrap()
    };
    let run = |effective: Option<i64>| {
        let mut tracker = new_tracker();
        if let Some(at) = effective {
            tracker
                .schedule_configuration(&change(at, "south"))
                .unwrap();
        }
        let events = track(&mut tracker, &flights);
        let n123ab = events.iter().any(
            |e| matches!(e, TrackEvent::Announce(a) if a.callsign.as_deref() == Some("N123AB")),
        );
        (n123ab, tracker.stats().clone())
    };
    let (announced, stats) = run(None);
    assert!(!announced);
    assert_eq!(stats.unannounced_takeoffs, 1);
    assert_eq!(stats.configuration, "scenario-1");
    let (announced, stats) = run(Some(start));
    assert!(announced);
    assert_eq!(stats.unannounced_takeoffs, 0);
    assert_eq!(
        (stats.configuration.as_str(), stats.configuration_changes),
        ("south", 1)
    );
    let (announced, stats) = run(Some(start + 3_600_000));
    assert!(!announced);
    assert_eq!(stats.unannounced_takeoffs, 1);
    let e = new_tracker()
        .schedule_configuration(&change(start, "west"))
        .unwrap_err();
    assert!(e.contains("unknown runway configuration \"west\""), "{e}");
}
