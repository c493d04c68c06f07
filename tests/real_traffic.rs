//! Real traffic through the binary: the checked-in excerpt of the Paris ADS-B sample
//! (tests/data/README.md) converted, tracked on LFPG's airport file, and the recording set
//! beside what really happened; flight plans decide whose arrival a track is.

mod common;

use common::{json, rosa, stderr, stdout};
use serde_json::Value;
use std::collections::BTreeMap;

const EXCERPT: &str = "tests/data/paris-excerpt.json.gz";

/// What really happened to the excerpt's LFPG flights (from
/// ../shared/data/paris-2021-10-07/movements.json, made without rosa): callsign, icao24,
/// operation, runway, epoch seconds.
const LFPG_TRUTH: [(&str, &str, &str, &str, f64); 7] = [
    ("AFR982", "3949ea", "takeoff", "26R", 1633608212.0),
    ("AFR47LG", "3944ee", "takeoff", "26R", 1633608791.1),
    ("EJU5677", "44039e", "landing", "27L", 1633608993.4),
    ("AFR15XV", "398567", "landing", "26L", 1633609041.4),
    ("CCA574", "7810bc", "takeoff", "27L", 1633609243.0),
    ("AFR53HM", "3944e1", "landing", "26L", 1633609249.1),
    ("AFR16NN", "39856c", "landing", "27L", 1633609354.0),
];

/// Converts the excerpt and runs it through every node at LFPG; returns the recording's
/// messages on the topics asked for, in order.
fn tracked(dir: &std::path::Path, topics: &str) -> (std::path::PathBuf, Vec<Value>) {
    let (record, messages, _) = tracked_with(dir, topics, &[]);
    (record, messages)
}

/// As [`tracked`], with more options for `rosa run`; also returns the run's report.
fn tracked_with(
    dir: &std::path::Path,
    topics: &str,
    options: &[&str],
) -> (std::path::PathBuf, Vec<Value>, Value) {
    let feed = dir.join("paris.jsonl");
    let converted = rosa(&[
        "convert",
        "traffic",
        EXCERPT,
        "--out",
        feed.to_str().unwrap(),
        "--json",
    ]);
    let report = json(&converted);
    assert_eq!(report["records"], 11021);
    assert_eq!(report["written"], 11021);
    assert_eq!(report["aircraft"], 11);
    let record = dir.join("paris.mcap");
    let mut args = vec![
        "--config",
        "config/lfpg.toml",
        "run",
        "--jsonl",
        feed.to_str().unwrap(),
        "--record",
        record.to_str().unwrap(),
        "--budget-evals",
        "200",
        "--json",
    ];
    args.extend_from_slice(options);
    let run = rosa(&args);
    assert!(run.status.success(), "{}", stderr(&run));
    let report = json(&run);
    let export = rosa(&[
        "export",
        record.to_str().unwrap(),
        "--format",
        "jsonl",
        "--topics",
        topics,
    ]);
    assert!(export.status.success(), "{}", stderr(&export));
    let messages = stdout(&export)
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap())
        .collect();
    (record, messages, report)
}

/// The icao24 of each announced arrival, with its announcement's bus time.
fn arrivals_announced(messages: &[Value]) -> BTreeMap<String, i64> {
    messages
        .iter()
        .map(|m| &m["message"])
        .filter(|a| a["operation"] == "arrival")
        .map(|a| {
            let icao24 = a["flight_id"].as_str().unwrap()[..6].to_ascii_lowercase();
            (icao24, a["header"]["bus_time_ms"].as_i64().unwrap())
        })
        .collect()
}

fn suffix(m: &Value) -> &str {
    m["topic"].as_str().unwrap().splitn(3, '/').nth(2).unwrap()
}

#[test]
fn lfpg_movements_are_told_from_the_approach_and_the_climb_out_on_the_runway_used() {
    let dir = tempfile::tempdir().unwrap();
    let (_, messages) = tracked(dir.path(), "feed/movements,runway-config");
    let movements: Vec<&Value> = messages
        .iter()
        .filter(|m| suffix(m) == "feed/movements")
        .map(|m| &m["message"])
        .collect();
    // The feed has no position over LFPG's runways, yet every LFPG movement is there once,
    // on its runway, near its time: landings within 10 s (the touchdown extrapolated from
    // the last positions on final), take-offs within 30 s (the climb traced back).
    for (callsign, icao24, kind, runway, at) in LFPG_TRUTH {
        let seen: Vec<&&Value> = movements.iter().filter(|m| m["icao24"] == icao24).collect();
        assert_eq!(seen.len(), 1, "{callsign}: {seen:?}");
        let m = seen[0];
        let operation = if kind == "landing" {
            "arrival"
        } else {
            "departure"
        };
        assert_eq!(m["operation"], operation, "{callsign}");
        assert_eq!(m["runway"], runway, "{callsign}");
        let error_s = m["time_ms"].as_f64().unwrap() / 1000.0 - at;
        let tolerance = if kind == "landing" { 10.0 } else { 30.0 };
        assert!(error_s.abs() <= tolerance, "{callsign}: {error_s:.1} s off");
    }
    // Le Bourget's and Orly's traffic never lands or takes off at LFPG.
    assert_eq!(movements.len(), LFPG_TRUTH.len(), "{movements:?}");
    // 27L took landings as well as take-offs: the flow with 27R closed, detected.
    let flows: Vec<&Value> = messages
        .iter()
        .filter(|m| suffix(m) == "runway-config")
        .map(|m| &m["message"]["configuration"])
        .collect();
    assert_eq!(flows, [&Value::from("west-north-mixed")]);
}

#[test]
fn the_audit_sets_each_announcement_beside_what_happened_and_checks_every_runway_period() {
    let dir = tempfile::tempdir().unwrap();
    let (record, messages) = tracked(dir.path(), "flight-arrival");
    let truth = serde_json::json!({
        "events": LFPG_TRUTH.iter().map(|(callsign, icao24, kind, runway, at)| serde_json::json!({
            "time_unix": at, "type": kind, "airport": "LFPG", "runway": runway,
            "icao24": icao24, "callsign": callsign,
        })).collect::<Vec<_>>(),
    });
    let truth_file = dir.path().join("truth.json");
    std::fs::write(&truth_file, truth.to_string()).unwrap();
    let csv = dir.path().join("movements.csv");
    let audit = rosa(&[
        "audit",
        record.to_str().unwrap(),
        "--no-kpis",
        "--verify",
        "--against",
        truth_file.to_str().unwrap(),
        "--movements-csv",
        csv.to_str().unwrap(),
        "--json",
    ]);
    let report = json(&audit);
    // The runway configuration changed (27L for 27R): each period is checked on its runways.
    assert_eq!(report["separation_violations"], 0, "{}", report["findings"]);
    let v = &report["validation"];
    // By hand from the recording: each landing's first announcement, its lead and the error
    // of its estimate; the announcements of aircraft that did not land or take off here.
    let announced: BTreeMap<String, &Value> = messages
        .iter()
        .map(|m| &m["message"])
        .map(|a| {
            (
                a["flight_id"].as_str().unwrap()[..6].to_ascii_lowercase(),
                a,
            )
        })
        .collect();
    let landings: Vec<_> = LFPG_TRUTH.iter().filter(|t| t.2 == "landing").collect();
    assert_eq!(v["arrivals"]["movements"], landings.len());
    assert_eq!(v["departures"]["movements"], 3);
    assert_eq!(v["departures"]["announced_before"], 0);
    for (callsign, icao24, _, _, at) in &landings {
        let a = announced
            .get(*icao24)
            .unwrap_or_else(|| panic!("{callsign} announced"));
        let row = v["movements"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["icao24"] == *icao24)
            .unwrap();
        let at_ms = (at * 1000.0).round();
        let lead = (at_ms - a["header"]["bus_time_ms"].as_f64().unwrap()) / 1000.0;
        let error = (a["target_ms"].as_f64().unwrap() - at_ms) / 1000.0;
        assert!(
            (row["lead_s"].as_f64().unwrap() - lead).abs() < 1e-6,
            "{callsign}"
        );
        assert!(
            (row["estimate_error_at_announcement_s"].as_f64().unwrap() - error).abs() < 1e-6,
            "{callsign}"
        );
        assert_eq!(row["flight_id"], a["flight_id"]);
        // Both delays are from the same estimate: they differ by where the slot was.
        let (planned, flown) = (&row["planned_delay_s"], &row["flown_delay_s"]);
        if let (Some(p), Some(f)) = (planned.as_f64(), flown.as_f64()) {
            let slot_error = row["last_slot_error_s"].as_f64().unwrap();
            assert!((f - p + slot_error).abs() < 1e-6, "{callsign}");
        }
    }
    let rows = v["movements"].as_array().unwrap();
    let planned: Vec<f64> = rows
        .iter()
        .filter(|m| m["operation"] == "arrival")
        .filter_map(|m| m["planned_delay_s"].as_f64())
        .collect();
    assert!(!planned.is_empty());
    let mean = planned.iter().sum::<f64>() / planned.len() as f64;
    let summary = &v["arrivals"]["delay_planned"];
    assert_eq!(summary["n"], planned.len());
    assert!((summary["mean_s"].as_f64().unwrap() - mean).abs() <= 0.05 + 1e-9);
    let real: Vec<&str> = LFPG_TRUTH.iter().map(|t| t.1).collect();
    let mut phantoms: Vec<&str> = v["phantoms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["flight_id"].as_str().unwrap())
        .collect();
    phantoms.sort_unstable();
    let mut expected: Vec<&str> = announced
        .iter()
        .filter(|(icao24, _)| !real.contains(&icao24.as_str()))
        .map(|(_, a)| a["flight_id"].as_str().unwrap())
        .collect();
    expected.sort_unstable();
    assert_eq!(phantoms, expected);
    let rows = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(rows.lines().count(), 1 + LFPG_TRUTH.len());
    assert!(rows.starts_with("icao24,callsign,operation,runway,actual_utc,flight_id,lead_s"));
}

#[test]
fn a_traffic_export_with_bad_records_names_them_and_keeps_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.json");
    std::fs::write(
        &file,
        r#"[{"timestamp": 1633608774000, "icao24": "0101de", "latitude": 48.4, "longitude": 3.8},
            {"timestamp": 1633608775000, "icao24": "0101de", "latitude": 148.4, "longitude": 3.8},
            {"timestamp": 1633608773000, "icao24": "39b002", "altitude": "high"}]"#,
    )
    .unwrap();
    let out = rosa(&["convert", "traffic", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(stdout(&out).lines().count(), 1);
    let err = stderr(&out);
    assert!(
        err.contains("record 1 (icao24 0101de): latitude/longitude"),
        "{err}"
    );
    assert!(err.contains("record 2 (icao24 39b002): record"), "{err}");
    assert!(err.contains("3 records, 1 written"), "{err}");
    let not_json = rosa(&["convert", "traffic", "Cargo.toml"]);
    assert_eq!(not_json.status.code(), Some(2), "{}", stderr(&not_json));
    assert!(stderr(&not_json).contains("Cargo.toml: not a JSON array"));
}

#[test]
fn a_flight_plan_decides_whether_a_track_is_an_arrival_here() {
    let dir = tempfile::tempdir().unwrap();
    let (_, without, _) = tracked_with(dir.path(), "flight-arrival", &[]);
    let without = arrivals_announced(&without);
    // Both landed at LFPG; by its geometry each is announced.
    assert!(without.contains_key("398567") && without.contains_key("39856c"));
    let plans = dir.path().join("plans.csv");
    std::fs::write(
        &plans,
        "callsign,origin,destination\nAFR15XV,LFML,LFPO\nAFR16NN ,,lfpg\n",
    )
    .unwrap();
    let (_, with, report) = tracked_with(
        dir.path(),
        "flight-arrival",
        &["--flight-plans", plans.to_str().unwrap()],
    );
    let with = arrivals_announced(&with);
    // Planned for Orly: not announced here, whatever its way in looks like.
    assert!(!with.contains_key("398567"), "{with:?}");
    // Planned here: announced no later than its geometry alone allowed.
    assert!(with["39856c"] <= without["39856c"]);
    let tracker = &report["adapter"]["tracker"];
    assert_eq!(tracker["flight_plans"], 2);
    assert_eq!(tracker["planned_elsewhere_ignored"], 1);
    assert_eq!(tracker["planned_arrivals_announced"], 1);
    // The others are judged as before.
    let others = |a: &BTreeMap<String, i64>| -> Vec<String> {
        a.keys()
            .filter(|k| !["398567", "39856c"].contains(&k.as_str()))
            .cloned()
            .collect()
    };
    assert_eq!(others(&with), others(&without));
}

#[test]
fn a_flight_plan_file_with_a_bad_airport_is_refused_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let plans = dir.path().join("plans.csv");
    std::fs::write(&plans, "callsign,destination\nAFR15XV,LFPG\nAFR16NN,CDG\n").unwrap();
    let feed = dir.path().join("feed.jsonl");
    std::fs::write(&feed, "").unwrap();
    let run = rosa(&[
        "--config",
        "config/lfpg.toml",
        "run",
        "--jsonl",
        feed.to_str().unwrap(),
        "--flight-plans",
        plans.to_str().unwrap(),
    ]);
    assert!(!run.status.success());
    let err = stderr(&run);
    assert!(err.contains("plans.csv, line 3"), "{err}");
    assert!(err.contains("AFR16NN") && err.contains("\"CDG\""), "{err}");
}
