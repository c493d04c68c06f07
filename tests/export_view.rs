//! `rosa export --format mcap-json`: a recording viewers can open. Every message of the
//! exported file is validated against its channel's JSON Schema with the official Python
//! `mcap` and `jsonschema` packages; the tracks and schedule tables are checked against the
//! recording they came from.

mod common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use common::{json, python_with, rosa, stderr};
use rosa_bus::messages::{ClockTick, Header, PlanningWindow, RecommendedSchedule};
use rosa_bus::recording::{RecordingReader, RecordingWriter};
use rosa_bus::{Topic, decode, encode};

const SCENE_SBS: &str = "tests/data/iad-scene.sbs";
const MALFORMED: &str = "tests/data/iad-malformed.sbs";
const SCENE_ARGS: [&str; 4] = [
    "--utc-offset-minutes",
    "-300",
    "--aircraft-db",
    "tests/data/aircraft-db.csv",
];

/// Reads every message of an exported view with the official Python packages, validates it
/// against its schema, and prints per topic: schema name, encodings, the messages' times
/// and the documents themselves.
const VALIDATE: &str = r#"
import json, sys
import jsonschema
from mcap.reader import make_reader
out = {"topics": {}, "metadata": []}
with open(sys.argv[1], "rb") as f:
    reader = make_reader(f)
    validators = {}
    last_log = 0
    for schema, channel, message in reader.iter_messages(log_time_order=False):
        assert message.log_time >= last_log, "file not in log-time order"
        last_log = message.log_time
        if schema.id not in validators:
            document = json.loads(schema.data)
            cls = jsonschema.validators.validator_for(document)
            cls.check_schema(document)
            validators[schema.id] = cls(document)
        doc = json.loads(message.data)
        validators[schema.id].validate(doc)
        t = out["topics"].setdefault(channel.topic, {
            "schema": schema.name, "schema_encoding": schema.encoding,
            "message_encoding": channel.message_encoding, "times": [], "docs": []})
        t.setdefault("keys", list(doc.keys()))
        if doc.get("rows"):
            t.setdefault("row_keys", list(doc["rows"][0].keys()))
        t["times"].append([message.log_time, message.publish_time])
        t["docs"].append(doc)
    out["metadata"] = [m.name for m in reader.iter_metadata()]
print(json.dumps(out))
"#;

fn validated(python: &Path, view: &Path) -> serde_json::Value {
    let out = Command::new(python)
        .args(["-c", VALIDATE, view.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "a message does not match its schema: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn export(recording: &Path, view: &Path) -> serde_json::Value {
    json(&rosa(&[
        "export",
        recording.to_str().unwrap(),
        "--format",
        "mcap-json",
        "--out",
        view.to_str().unwrap(),
        "--json",
    ]))
}

/// A recording's messages per key: (log time, publish time, bytes).
type ByKey = BTreeMap<String, Vec<(u64, u64, Vec<u8>)>>;

fn recorded(file: &Path) -> ByKey {
    let mut by_key: BTreeMap<String, Vec<_>> = BTreeMap::new();
    for m in RecordingReader::open(file).unwrap() {
        let m = m.unwrap();
        by_key
            .entry(m.key)
            .or_default()
            .push((m.log_time_ns, m.publish_time_ns, m.data));
    }
    by_key
}

#[test]
fn a_feed_run_exports_to_json_every_message_matching_its_schema_with_tracks_and_tables() {
    let Some(python) = python_with(&["mcap", "jsonschema"]) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    for capture in [SCENE_SBS, MALFORMED] {
        let rec = dir.path().join("run.mcap");
        let view = dir.path().join("view.mcap");
        let mut args = vec![
            "run",
            "--sbs",
            capture,
            "--record",
            rec.to_str().unwrap(),
            "--json",
        ];
        args.extend_from_slice(&SCENE_ARGS);
        json(&rosa(&args));
        let summary = export(&rec, &view);
        let v = validated(&python, &view);
        let topics = v["topics"].as_object().unwrap();
        let original = recorded(&rec);
        // Every recorded message, on its topic, at its times, as JSON under its type's schema.
        for (key, messages) in &original {
            let t = &topics[key.as_str()];
            assert_eq!(t["schema_encoding"], "jsonschema", "{key}");
            assert_eq!(t["message_encoding"], "json", "{key}");
            assert!(
                t["schema"]
                    .as_str()
                    .unwrap()
                    .starts_with("rosa::bus::messages::")
            );
            // Fields in the order the type declares them, as a viewer lists them.
            assert_eq!(t["keys"][0], "header", "{key}");
            let mut times: Vec<(u64, u64)> = messages.iter().map(|m| (m.0, m.1)).collect();
            let mut exported: Vec<(u64, u64)> = serde_json::from_value(t["times"].clone()).unwrap();
            times.sort();
            exported.sort();
            assert_eq!(
                times, exported,
                "{key}: the same messages at the same times"
            );
        }
        assert_eq!(
            summary["messages"],
            original.values().map(Vec::len).sum::<usize>()
        );
        assert_eq!(summary["undecodable"], 0);
        assert!(
            v["metadata"]
                .as_array()
                .unwrap()
                .contains(&"rosa-config".into())
        );
        assert!(
            v["metadata"]
                .as_array()
                .unwrap()
                .contains(&"rosa-view".into())
        );
        if capture == MALFORMED {
            assert!(
                topics.contains_key("rosa/iad/errors"),
                "the bad lines are kept"
            );
            continue;
        }
        // The scene's aircraft on the map: a track per aircraft, near Dulles.
        let tracks: Vec<(&String, &serde_json::Value)> = topics
            .iter()
            .filter(|(k, _)| k.starts_with("rosa/iad/tracks/"))
            .collect();
        assert!(
            tracks.len() >= 9,
            "one track per aircraft: {}",
            tracks.len()
        );
        assert_eq!(summary["aircraft"], tracks.len());
        for (key, t) in &tracks {
            assert_eq!(t["schema"], "foxglove.LocationFix", "{key}");
            for fix in t["docs"].as_array().unwrap() {
                let (lat, lon) = (
                    fix["latitude"].as_f64().unwrap(),
                    fix["longitude"].as_f64().unwrap(),
                );
                // Within 60 NM of the airport reference point (38.9445 N, 77.4558 W).
                let (north, east) = ((lat - 38.9445) * 60.0, (lon + 77.4558) * 60.0 * 0.778);
                assert!(north.hypot(east) < 60.0, "{key}: {fix}");
            }
        }
        let united = &topics["rosa/iad/tracks/a00001"];
        let docs = united["docs"].as_array().unwrap();
        assert!(docs.len() > 20, "{}", docs.len());
        assert!(
            docs.iter().any(|d| d["frame_id"] != "a00001"),
            "named by its callsign"
        );
        // The fixes are dated by the feed (UTC; the receiver's clock is 5 h behind).
        let first_s = docs[0]["timestamp"]["sec"].as_i64().unwrap();
        let feed_start_s = first_fed_time_s(&original);
        assert!(
            (first_s - feed_start_s).abs() < 600,
            "{first_s} vs {feed_start_s}"
        );
        // Each recommended schedule as a table: one row per slot, in time order, with the
        // window's callsign and class.
        let schedules: Vec<RecommendedSchedule> = original["rosa/iad/schedule/recommended"]
            .iter()
            .map(|m| decode(&m.2).unwrap())
            .collect();
        let windows: Vec<PlanningWindow> = original["rosa/iad/horizon/window"]
            .iter()
            .map(|m| decode(&m.2).unwrap())
            .collect();
        let table_topic = &topics["rosa/iad/schedule/table"];
        assert_eq!(
            table_topic["row_keys"][0], "time_utc",
            "columns in reading order"
        );
        assert_eq!(table_topic["row_keys"][1], "runway");
        let tables = table_topic["docs"].as_array().unwrap();
        assert_eq!(tables.len(), schedules.len());
        assert_eq!(summary["tables"], schedules.len());
        let mut rows_seen = 0;
        for (table, r) in tables.iter().zip(&schedules) {
            assert_eq!(table["window_index"], r.window_index);
            let rows = table["rows"].as_array().unwrap();
            assert_eq!(rows.len(), r.slots.len());
            let w = windows.iter().find(|w| w.index == r.window_index).unwrap();
            for pair in rows.windows(2) {
                assert!(pair[0]["time_ms"].as_i64() <= pair[1]["time_ms"].as_i64());
            }
            for row in rows {
                let slot = r
                    .slots
                    .iter()
                    .find(|s| s.flight_id == row["flight_id"])
                    .unwrap();
                let flight = w
                    .flights
                    .iter()
                    .find(|f| f.flight_id == slot.flight_id)
                    .unwrap();
                assert_eq!(row["runway"], slot.runway.as_str());
                assert_eq!(row["wake_class"], flight.wake_class.as_str());
                assert_eq!(row["callsign"], serde_json::json!(flight.callsign));
                let lead = (slot.time_ms - r.header.bus_time_ms) as f64 / 1000.0;
                assert_eq!(row["lead_s"].as_f64().unwrap(), lead);
                rows_seen += 1;
            }
        }
        assert!(rows_seen >= 5, "{rows_seen}");
    }
}

/// The feed time of the first flight announced (UTC seconds).
fn first_fed_time_s(original: &ByKey) -> i64 {
    let first = &original["rosa/iad/flight-arrival"][0];
    (first.1 / 1_000_000_000) as i64
}

#[test]
fn what_does_not_decode_is_kept_with_its_reason_and_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("odd.mcap");
    let mut w = RecordingWriter::create(&rec, BTreeMap::new()).unwrap();
    let tick = encode(&ClockTick {
        header: Header::at(1_000),
        final_tick: false,
    });
    w.write("rosa/iad/clock", Some(Topic::Clock), &tick, 1, 1)
        .unwrap();
    w.write("rosa/iad/clock", Some(Topic::Clock), &[0xde, 0xad], 2, 2)
        .unwrap();
    w.write("elsewhere/thing", None, b"hello", 3, 3).unwrap();
    w.finish().unwrap();
    let view = dir.path().join("view.mcap");
    let summary = export(&rec, &view);
    assert_eq!(summary["messages"], 1);
    assert_eq!(summary["undecodable"], 2);
    // Read back with the project's own loader: nothing lost, reasons given.
    let loaded = rosa::audit::read::load(&view).unwrap();
    let odd: Vec<serde_json::Value> = loaded
        .entries
        .iter()
        .filter(|e| e.channel.topic == "rosa/iad/undecodable")
        .map(|e| serde_json::from_slice(&e.data).unwrap())
        .collect();
    assert_eq!(odd.len(), 2);
    assert_eq!(odd[0]["topic"], "rosa/iad/clock");
    assert_eq!(odd[0]["raw_hex"], "dead");
    assert!(!odd[0]["reason"].as_str().unwrap().is_empty());
    assert_eq!(odd[1]["topic"], "elsewhere/thing");
    assert_eq!(odd[1]["raw_hex"], "68656c6c6f");
    if let Some(python) = python_with(&["mcap", "jsonschema"]) {
        validated(&python, &view);
    }
}

#[test]
fn an_mcap_json_export_needs_an_output_file_and_never_overwrites_its_input() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("odd.mcap");
    RecordingWriter::create(&rec, BTreeMap::new())
        .unwrap()
        .finish()
        .unwrap();
    let r = rosa(&["export", rec.to_str().unwrap(), "--format", "mcap-json"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("--out"), "{}", stderr(&r));
    let r = rosa(&[
        "export",
        rec.to_str().unwrap(),
        "--format",
        "mcap-json",
        "--out",
        rec.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        stderr(&r).contains("the recording itself"),
        "{}",
        stderr(&r)
    );
    assert!(rosa::audit::read::load(&rec).unwrap().complete);
}
