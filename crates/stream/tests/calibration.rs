//! Calibration on a synthetic feed recovers the speeds it was made with: arrivals flown at
//! IAD by the synthetic generator (260 kt at entry, 200 kt 10 NM before the final gate, 170 kt
//! at the gate 5 NM out, 135 kt over the threshold, each linear in time between) and a
//! departure taxiing straight to its runway.

use rosa_stream::adapters::calibrate::Calibrator;
use rosa_stream::adapters::jsonl;
use rosa_stream::adapters::synthetic::{self, Flight};
use rosa_stream::config::RosaConfig;

#[test]
fn calibration_on_a_synthetic_feed_recovers_its_approach_speeds() {
    let config = RosaConfig::default();
    let airport = config.airport("iad", None).unwrap();
    let geo = airport.surveillance().cloned().unwrap();
    let start_ms = 1_797_267_000_000;
    let mut flights: Vec<Flight> = (0..4)
        .map(|i| Flight {
            icao24: 0xA00010 + i,
            callsign: format!("TST{i}"),
            icao_type: Some("B738".into()),
            start_ms: start_ms + i as i64 * 600_000,
            path: synthetic::arrival(
                &geo,
                if i % 2 == 0 { "19C" } else { "19L" },
                10.0 + 20.0 * i as f64,
                45.0,
                12_000.0,
            ),
            silent_after_s: None,
        })
        .collect();
    flights.push(Flight {
        icao24: 0xA00020,
        callsign: "TST9".into(),
        icao_type: Some("B738".into()),
        start_ms,
        path: synthetic::departure(&geo, "30", 120.0, 0.0),
        silent_after_s: None,
    });
    let mut calibrator = Calibrator::new(config.adapter_settings(), &airport).unwrap();
    for line in synthetic::jsonl_lines(&flights) {
        calibrator.observe(&jsonl::parse(&line).unwrap().unwrap());
    }
    let r = calibrator.finish();
    assert_eq!((r.landings, r.takeoffs), (4, 1), "{r:?}");
    let segment = |key: &str| {
        r.approach
            .iter()
            .find(|s| s.segment == key)
            .and_then(|s| s.median_kt)
            .unwrap_or_else(|| panic!("{key}: {r:?}"))
    };
    let final_kt = r.final_approach_kt.unwrap();
    assert!((133.0..=141.0).contains(&final_kt), "{final_kt}");
    // 0–3 NM: from 135 kt up to about 156 kt; 3–5 NM: about 156–170 kt; 5–15 NM: 170–200 kt.
    let near = segment("saf_to_threshold");
    assert!((140.0..=152.0).contains(&near), "{near}");
    let gate = segment("faf_to_saf");
    assert!((156.0..=170.0).contains(&gate), "{gate}");
    let out = segment("iaf_to_faf");
    assert!((175.0..=195.0).contains(&out), "{out}");
    let taxi = r.taxi.as_ref().unwrap();
    assert_eq!(taxi.samples, 1);
    assert!((1.0..1.6).contains(&taxi.taxi_route_factor), "{taxi:?}");
    // One departure: it is its own median and its own 20th percentile.
    assert_eq!(taxi.unimpeded_factor, taxi.taxi_route_factor);
    // The fitted values come out as airport-file lines.
    let toml = r.toml(airport.classes().len());
    assert!(
        toml.contains(&format!(
            "saf_to_threshold = [{near:.0}, {near:.0}, {near:.0}, {near:.0}]"
        )),
        "{toml}"
    );
}
