//! The snapshot feed parsers on synthetic captures in the formats' documented shapes
//! (tests/data/readsb-aircraft.json, tests/data/opensky-states.json): what each aircraft
//! becomes, unit conversions, and entries refused alone with their field.

use rosa_stream::adapters::Observation;
use rosa_stream::adapters::snapshot::{NON_ICAO, Snapshot, opensky, readsb};

fn capture(name: &str) -> String {
    let path = format!("{}/../../tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn by_address(s: &Snapshot, icao24: u32) -> &Observation {
    s.observations
        .iter()
        .find(|o| o.icao24 == icao24)
        .unwrap_or_else(|| panic!("{icao24:06x} missing from {s:?}"))
}

const NOW_MS: i64 = 1_797_267_000_000;

#[test]
fn readsb_aircraft_json_becomes_observations_dated_by_their_age() {
    let s = readsb(&capture("readsb-aircraft.json")).unwrap();
    assert_eq!(s.time_ms, NOW_MS + 400);
    assert_eq!(s.observations.len(), 4, "{s:?}");
    let ual = by_address(&s, 0xa00001);
    assert_eq!(ual.time_ms, NOW_MS, "now − seen_pos");
    assert_eq!(ual.callsign.as_deref(), Some("UAL1234"));
    assert_eq!(ual.icao_type.as_deref(), Some("B738"));
    assert_eq!(
        (ual.altitude_ft, ual.ground_speed_kt, ual.track_deg),
        (Some(3200.0), Some(158.2), Some(185.3))
    );
    assert_eq!(ual.vertical_rate_fpm, Some(-704.0));
    assert_eq!((ual.lat, ual.lon), (Some(39.024513), Some(-77.46892)));
    assert_eq!(ual.on_ground, Some(false));
    let aal = by_address(&s, 0xa00003);
    assert_eq!((aal.on_ground, aal.altitude_ft), (Some(true), None));
    assert_eq!(aal.icao_type.as_deref(), Some("B772"));
    assert_eq!(aal.time_ms, NOW_MS + 400 - 1900);
    // A non-ICAO address is not the ICAO address with the same digits.
    let tisb = by_address(&s, 0x2c4f1a | NON_ICAO);
    assert_eq!(tisb.callsign, None);
    assert!(s.observations.iter().all(|o| o.icao24 != 0x2c4f1a));
    // No position: dated by the last message.
    let modes = by_address(&s, 0xa0beef);
    assert_eq!(modes.time_ms, NOW_MS + 400 - 7500);
    assert_eq!((modes.lat, modes.lon), (None, None));
    assert_eq!(s.refused.len(), 1);
    assert_eq!(s.refused[0].0, 4);
    assert_eq!(s.refused[0].1.field, "lat/lon");
}

#[test]
fn opensky_state_vectors_are_converted_to_feet_knots_and_feet_per_minute() {
    let s = opensky(&capture("opensky-states.json")).unwrap();
    assert_eq!(s.time_ms, NOW_MS);
    assert_eq!(s.observations.len(), 3, "{s:?}");
    let ual = by_address(&s, 0xa00001);
    assert_eq!(ual.time_ms, NOW_MS - 1000, "time_position");
    let close = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() < 0.05;
    assert!(close(ual.altitude_ft, 3200.0), "{:?}", ual.altitude_ft);
    assert!(
        close(ual.ground_speed_kt, 158.2),
        "{:?}",
        ual.ground_speed_kt
    );
    assert!(
        close(ual.vertical_rate_fpm, -704.7),
        "{:?}",
        ual.vertical_rate_fpm
    );
    assert_eq!((ual.lat, ual.lon), (Some(39.024513), Some(-77.46892)));
    assert_eq!(ual.callsign.as_deref(), Some("UAL1234"));
    let aal = by_address(&s, 0xa00003);
    assert_eq!((aal.on_ground, aal.altitude_ft), (Some(true), None));
    // Neither position nor time_position: dated by last_contact; an empty callsign is none.
    let quiet = by_address(&s, 0xa0beef);
    assert_eq!(quiet.time_ms, NOW_MS - 7000);
    assert_eq!((quiet.lat, quiet.callsign.as_deref()), (None, None));
    let refused: Vec<(usize, &str)> = s
        .refused
        .iter()
        .map(|(i, e)| (*i, e.field.as_str()))
        .collect();
    assert_eq!(refused, [(3, "state"), (4, "icao24")]);
}

#[test]
fn snapshots_that_are_not_such_documents_are_refused_naming_the_field() {
    for (text, field) in [
        ("not json", "json"),
        ("[1, 2]", "json"),
        ("{\"aircraft\": []}", "now"),
        ("{\"now\": 1e300, \"aircraft\": []}", "now"),
        ("{\"now\": 1797267000, \"aircraft\": 3}", "aircraft"),
    ] {
        assert_eq!(readsb(text).unwrap_err().field, field, "{text}");
    }
    for (text, field) in [
        ("{\"states\": []}", "time"),
        ("{\"time\": \"soon\", \"states\": []}", "time"),
        ("{\"time\": 1797267000, \"states\": {}}", "states"),
    ] {
        assert_eq!(opensky(text).unwrap_err().field, field, "{text}");
    }
    // OpenSky says `states: null` when the box is empty.
    let empty = opensky("{\"time\": 1797267000, \"states\": null}").unwrap();
    assert!(empty.observations.is_empty() && empty.refused.is_empty());
    // An aircraft dated more than a day before the snapshot is refused alone.
    let stale =
        readsb("{\"now\": 1797267000, \"aircraft\": [{\"hex\": \"a00001\", \"seen\": 90000}]}")
            .unwrap();
    assert_eq!(stale.refused[0].1.field, "seen");
}

#[test]
fn an_opensky_state_with_nulls_in_every_optional_field_is_accepted_field_by_field() {
    let text = r#"{"time": 1797267000, "states": [
        ["a00001", null, null, null, 1797266990, null, null, null, null, null, null, null,
         null, null, null, null, null]
    ]}"#;
    let s = opensky(text).unwrap();
    assert!(s.refused.is_empty(), "{s:?}");
    let o = &s.observations[0];
    assert_eq!(o.time_ms, NOW_MS - 10_000);
    assert_eq!(
        (o.callsign.as_deref(), o.altitude_ft, o.on_ground, o.lat),
        (None, None, None, None)
    );
    // Without any time it cannot be placed: refused alone.
    let timeless = text.replace("1797266990", "null");
    assert_eq!(
        opensky(&timeless).unwrap().refused[0].1.field,
        "last_contact"
    );
}
