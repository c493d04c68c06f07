//! Surveillance adapters: SBS-1 and JSON-lines parsing, tracking into announcements, and
//! the whole pipeline fed from captures (tests/data/, made by `rosa generate feed`; the
//! malformed capture was written by hand), from a file and over TCP.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::Path;

use common::{Node, free_port, json, refused, rosa, stderr};
use rosa_bus::decode;
use rosa_bus::messages::{
    FeedBatch, FlightAnnouncement, FlightCancellation, FlightUpdate, OperationKind, PlanningWindow,
    RecommendedSchedule, Rejected, RunwayConfigChange, RunwayMovement, SlotSpec,
};
use rosa_bus::recording::RecordingReader;
use rosa_stream::adapters::{jsonl, sbs};

const SCENE_SBS: &str = "tests/data/iad-scene.sbs";
const SCENE_JSONL: &str = "tests/data/iad-scene.jsonl";
const MALFORMED: &str = "tests/data/iad-malformed.sbs";
const DB: &str = "tests/data/aircraft-db.csv";

/// The scene's flights that use IAD's runways (the overflight A00005, the ground movement at
/// National A00008 and National's arrivals A00006 and A00009, which pass over IAD at
/// 6,500–8,000 ft, are not among them).
const SCENE_FLIGHTS: [&str; 5] = [
    "A00001-A1651",
    "A00002-A1652",
    "A00003-D1652",
    "A00004-D1656",
    "A00007-A1701",
];

/// The landings and take-offs in the scene: flight, operation, runway end.
const SCENE_MOVEMENTS: [(&str, OperationKind, &str); 4] = [
    ("A00001-A1651", OperationKind::Arrival, "19C"),
    ("A00002-A1652", OperationKind::Arrival, "19L"),
    ("A00003-D1652", OperationKind::Departure, "30"),
    ("A00004-D1656", OperationKind::Departure, "19L"),
];

fn recorded(file: &Path) -> BTreeMap<String, Vec<Vec<u8>>> {
    let mut by_topic: BTreeMap<String, Vec<Vec<u8>>> = BTreeMap::new();
    for m in RecordingReader::open(file).unwrap() {
        let m = m.unwrap();
        let topic = m.key.trim_start_matches("rosa/iad/").to_owned();
        by_topic.entry(topic).or_default().push(m.data);
    }
    by_topic
}

fn all<T: rosa_bus::BusMessage>(r: &BTreeMap<String, Vec<Vec<u8>>>, topic: &str) -> Vec<T> {
    r.get(topic)
        .map(|v| v.iter().map(|b| decode(b).unwrap()).collect())
        .unwrap_or_default()
}

/// `rosa run` on a feed, recorded; returns the summary and the recording.
fn run_feed(
    flag: &str,
    feed: &str,
    extra: &[&str],
) -> (serde_json::Value, BTreeMap<String, Vec<Vec<u8>>>) {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("feed.mcap");
    let summary = run_feed_to(&rec, flag, feed, extra);
    (summary, recorded(&rec))
}

/// `rosa run` on a feed, recorded to `rec`; returns the summary.
fn run_feed_to(rec: &Path, flag: &str, feed: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "run",
        flag,
        feed,
        "--record",
        rec.to_str().unwrap(),
        "--json",
    ];
    args.extend_from_slice(extra);
    json(&rosa(&args))
}

/// The receiver clock and aircraft database of the scene captures.
const SCENE_ARGS: [&str; 4] = ["--utc-offset-minutes", "-300", "--aircraft-db", DB];

/// What the scene must become, whichever format carried it.
fn assert_scene(summary: &serde_json::Value, rec: &BTreeMap<String, Vec<Vec<u8>>>) {
    let announced: Vec<FlightAnnouncement> = all(rec, "flight-arrival");
    let ids: BTreeSet<&str> = announced.iter().map(|a| a.flight_id.as_str()).collect();
    assert_eq!(
        ids,
        SCENE_FLIGHTS.into_iter().collect(),
        "announced flights"
    );
    let by_id: BTreeMap<&str, &FlightAnnouncement> = announced
        .iter()
        .map(|a| (a.flight_id.as_str(), a))
        .collect();
    assert_eq!(by_id["A00003-D1652"].wake_class, "H", "a B772 is Heavy");
    assert!(!by_id["A00003-D1652"].wake_class_assumed);
    assert_eq!(by_id["A00001-A1651"].callsign.as_deref(), Some("UAL1234"));
    assert_eq!(by_id["A00001-A1651"].icao_type.as_deref(), Some("B738"));
    // N123AB's type is not known anywhere: the default class, flagged.
    assert_eq!(by_id["A00004-D1656"].wake_class, "L");
    assert!(by_id["A00004-D1656"].wake_class_assumed);

    // UAL1234 enters the ring 40 NM north-north-west; it lands on 19C or 19L via a gate
    // 5 NM north: about 39 NM of approach at the Large class's nominal speeds.
    let config = rosa_stream::config::RosaConfig::default();
    let airport = config.airport("iad", None).unwrap();
    let approach_s = airport.approach_s(airport.classes().lookup("L").unwrap());
    let ual = by_id["A00001-A1651"];
    let lead_s = (ual.target_ms - ual.system_arrival_ms) as f64 / 1000.0;
    assert!(
        (approach_s - 120.0..=approach_s + 30.0).contains(&lead_s),
        "UAL1234: entry to landing {lead_s:.0} s, nominal approach {approach_s:.0} s"
    );
    assert!(ual.system_arrival_ms <= ual.ready_ms && ual.ready_ms <= ual.target_ms);
    // The departure is announced when it starts to taxi (the default trigger): its holding
    // area (system arrival) is still a taxi ahead, take-off the roll-out taxi after that.
    let aal = by_id["A00003-D1652"];
    let holding_to_roll_ms = (airport.holding_to_roll_s() * 1000.0).round() as i64;
    assert_eq!(aal.ready_ms - aal.system_arrival_ms, holding_to_roll_ms);
    let taxi_ahead_ms = aal.system_arrival_ms - aal.header.bus_time_ms;
    assert!(taxi_ahead_ms > 60_000, "{taxi_ahead_ms} ms");
    // DAL567 comes from the south round to the gate north of the field: its estimate is
    // updated as the approach goes on.
    let updates: Vec<FlightUpdate> = all(rec, "flight-update");
    assert!(updates.iter().any(|u| u.flight_id == "A00002-A1652"));

    let cancelled: Vec<FlightCancellation> = all(rec, "flight-cancel");
    let reasons: BTreeMap<&str, &str> = cancelled
        .iter()
        .map(|c| (c.flight_id.as_str(), c.reason.as_str()))
        .collect();
    assert_eq!(reasons.len(), 1, "{reasons:?}");
    assert!(
        reasons["A00007-A1701"].starts_with("track lost"),
        "{reasons:?}"
    );

    // It was frozen (its slot within 10 minutes) when the cancellation came: the horizon
    // manager refused it, on record with the reason, and the flight keeps its slot (a lost
    // track near the runway may still land).
    let rejected: Vec<Rejected> = all(rec, "errors");
    let refused: BTreeMap<&str, &str> = rejected
        .iter()
        .map(|r| (r.flight_id.as_deref().unwrap_or(""), r.reason.as_str()))
        .collect();
    assert_eq!(refused.len(), 1, "{refused:?}");
    assert!(
        refused["A00007-A1701"].contains("cancellation after the flight froze"),
        "{refused:?}"
    );
    assert_eq!(summary["adapter"]["tracker"]["cancelled_after_freeze"], 1);

    // Every flight not cancelled in time is advised; no update was refused.
    let schedules: Vec<RecommendedSchedule> = all(rec, "schedule/recommended");
    let mut scheduled: Vec<String> = schedules
        .iter()
        .flat_map(|s| s.slots.iter().map(|x| x.flight_id.clone()))
        .collect();
    scheduled.sort();
    scheduled.dedup();
    assert_eq!(scheduled, SCENE_FLIGHTS);
    assert_eq!(summary["flights"], 5);
    assert_eq!(summary["rejected"], 1);
    let tracker = &summary["adapter"]["tracker"];
    assert_eq!(tracker["overflights_ignored"], 1);
    // N99DC taxiing at National, and National's two arrivals once they landed there.
    assert_eq!(tracker["ground_elsewhere_ignored"], 3);
    assert_eq!(tracker["neighbour_arrivals_ignored"]["KDCA"], 2);
    assert_eq!(tracker["took_off"], 2);
    assert_eq!(tracker["landed"], 2);
    assert_movements(tracker, rec);
}

/// Every landing and take-off of the scene is published on `feed/movements` with the runway
/// end it used, and each was announced before it happened (a take-off: before its roll).
fn assert_movements(tracker: &serde_json::Value, rec: &BTreeMap<String, Vec<Vec<u8>>>) {
    let movements: Vec<RunwayMovement> = all(rec, "feed/movements");
    let seen: Vec<(&str, OperationKind, &str)> = movements
        .iter()
        .map(|m| {
            (
                m.flight_id.as_deref().unwrap_or("unannounced"),
                m.operation,
                m.runway.as_deref().unwrap_or("none"),
            )
        })
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    assert_eq!(seen, SCENE_MOVEMENTS);
    assert_eq!(tracker["unannounced_takeoffs"], 0);
    assert_eq!(tracker["unannounced_landings"], 0);
    assert_eq!(tracker["movements_off_runway"], 0);
    let announced: Vec<FlightAnnouncement> = all(rec, "flight-arrival");
    // A take-off roll from the threshold to lift-off is well under a minute.
    for m in &movements {
        let a = announced
            .iter()
            .find(|a| Some(&a.flight_id) == m.flight_id.as_ref())
            .unwrap();
        let before_s = (m.time_ms - a.header.bus_time_ms) as f64 / 1000.0;
        assert!(before_s > 60.0, "{m:?} announced {before_s} s before");
    }
}

/// The recorded raw batches hold the capture's lines exactly, in order.
fn assert_raw_recorded(rec: &BTreeMap<String, Vec<Vec<u8>>>, file: &str) {
    let batches: Vec<FeedBatch> = all(rec, "feed/raw");
    let mut next = 1;
    let mut lines = Vec::new();
    for b in &batches {
        assert_eq!(b.first_line, next, "batches are contiguous");
        next += b.lines.len() as u64;
        lines.extend(b.lines.iter().cloned());
    }
    let text = String::from_utf8_lossy(&std::fs::read(file).unwrap()).into_owned();
    let expected: Vec<String> = text
        .lines()
        .map(|l| l.trim_end_matches('\r').to_owned())
        .collect();
    assert_eq!(lines, expected);
}

#[test]
fn an_sbs_capture_becomes_scheduled_flights() {
    let (summary, rec) = run_feed("--sbs", SCENE_SBS, &SCENE_ARGS);
    assert_scene(&summary, &rec);
    assert_raw_recorded(&rec, SCENE_SBS);
    assert_eq!(summary["adapter"]["malformed_lines"], 0);
}

/// The shipped config with `replacements` made, its airports beside it, in `dir`.
fn changed_config(dir: &Path, replacements: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string("config/rosa.toml").unwrap();
    for (from, to) in replacements {
        let changed = text.replace(from, to);
        assert_ne!(text, changed, "{from}");
        text = changed;
    }
    std::fs::write(dir.join("rosa.toml"), text).unwrap();
    std::fs::create_dir(dir.join("airports")).unwrap();
    std::fs::copy("config/airports/iad.toml", dir.join("airports/iad.toml")).unwrap();
    dir.join("rosa.toml").display().to_string()
}

const HOLDING_AREA_TRIGGER: (&str, &str) = (
    "departure_trigger = \"taxi-start\"",
    "departure_trigger = \"holding-area\"",
);

#[test]
fn the_holding_area_trigger_announces_departures_later_with_less_lead() {
    let dir = tempfile::tempdir().unwrap();
    let config = changed_config(dir.path(), &[HOLDING_AREA_TRIGGER]);
    let mut args = SCENE_ARGS.to_vec();
    args.extend(["--config", &config]);
    let (_, late) = run_feed("--sbs", SCENE_SBS, &args);
    let (_, early) = run_feed("--sbs", SCENE_SBS, &SCENE_ARGS);
    let airport = rosa_stream::config::RosaConfig::default()
        .airport("iad", None)
        .unwrap();
    let holding_to_roll_ms = (airport.holding_to_roll_s() * 1000.0).round() as i64;
    // Each departure's first recommendation: how far ahead of its slot it came.
    let first_leads = |rec: &BTreeMap<String, Vec<Vec<u8>>>| {
        let departures: Vec<FlightAnnouncement> = all(rec, "flight-arrival");
        let departures: Vec<&FlightAnnouncement> = departures
            .iter()
            .filter(|a| a.operation == OperationKind::Departure)
            .collect();
        let schedules: Vec<RecommendedSchedule> = all(rec, "schedule/recommended");
        departures
            .iter()
            .map(|d| {
                schedules
                    .iter()
                    .find_map(|s| {
                        let slot = s.slots.iter().find(|x| x.flight_id == d.flight_id)?;
                        Some(slot.time_ms - s.header.bus_time_ms)
                    })
                    .unwrap()
            })
            .collect::<Vec<i64>>()
    };
    let late_announced: Vec<FlightAnnouncement> = all(&late, "flight-arrival");
    let aal = late_announced
        .iter()
        .find(|a| a.flight_id.starts_with("A00003-D"))
        .unwrap();
    assert_eq!(
        aal.flight_id, "A00003-D1654",
        "announced at the holding area"
    );
    assert_eq!(aal.ready_ms - aal.system_arrival_ms, holding_to_roll_ms);
    assert!(aal.system_arrival_ms - aal.header.bus_time_ms < 60_000);
    let (late_leads, early_leads) = (first_leads(&late), first_leads(&early));
    assert_eq!((late_leads.len(), early_leads.len()), (2, 2));
    assert!(
        late_leads.iter().max() < early_leads.iter().min(),
        "holding area {late_leads:?}, taxi start {early_leads:?}"
    );
}

#[test]
fn a_take_off_never_announced_is_counted_and_published_with_its_runway() {
    // Scenario 1 departs from 30 only: N123AB, taxiing to 19L, never reaches an active
    // holding area, so with the holding-area trigger it is never announced.
    let dir = tempfile::tempdir().unwrap();
    let config = changed_config(
        dir.path(),
        &[HOLDING_AREA_TRIGGER, ("scenario = 2", "scenario = 1")],
    );
    let mut args = SCENE_ARGS.to_vec();
    args.extend(["--config", &config]);
    let (summary, rec) = run_feed("--sbs", SCENE_SBS, &args);
    let tracker = &summary["adapter"]["tracker"];
    assert_eq!(tracker["unannounced_takeoffs"], 1, "{tracker}");
    assert_eq!(tracker["unannounced_landings"], 0, "{tracker}");
    let movements: Vec<RunwayMovement> = all(&rec, "feed/movements");
    let unannounced: Vec<&RunwayMovement> =
        movements.iter().filter(|m| m.flight_id.is_none()).collect();
    assert_eq!(unannounced.len(), 1, "{movements:?}");
    let m = unannounced[0];
    assert_eq!(
        (
            m.icao24.as_str(),
            m.callsign.as_deref(),
            m.operation,
            m.runway.as_deref()
        ),
        (
            "a00004",
            Some("N123AB"),
            OperationKind::Departure,
            Some("19L")
        )
    );
    // AAL89 departs from 30 as planned, announced.
    assert!(movements.iter().any(
        |m| m.flight_id.as_deref() == Some("A00003-D1654") && m.runway.as_deref() == Some("30")
    ));
}

#[test]
fn the_surveyed_thresholds_give_the_published_lengths_and_courses() {
    use rosa_core::airport::surveillance::{FEET_PER_NM, bearing_deg, distance_nm};
    let airport = rosa_stream::config::RosaConfig::default()
        .airport("iad", None)
        .unwrap();
    let geo = airport.surveillance().unwrap();
    // FAA runway data (OurAirports runways.csv, 2026-08-22): ends, length, true courses.
    let published = [
        ("01R", "19L", 11_500.0, 0.7, 180.7),
        ("01C", "19C", 11_500.0, 1.0, 181.0),
        ("01L", "19R", 9_400.0, 1.0, 181.0),
        ("12", "30", 10_501.0, 110.6, 290.6),
    ];
    for (a, b, length_ft, course_a, course_b) in published {
        let (ea, eb) = (geo.end(a).unwrap(), geo.end(b).unwrap());
        let measured_ft = distance_nm(ea.threshold, eb.threshold) * FEET_PER_NM;
        assert!(
            (measured_ft - length_ft).abs() < 0.005 * length_ft,
            "{a}/{b}: {measured_ft:.0} ft between the thresholds, published {length_ft}"
        );
        for (from, to, course) in [(ea, eb, course_a), (eb, ea, course_b)] {
            let measured = bearing_deg(from.threshold, to.threshold);
            assert!(
                (measured - course).abs() < 0.5,
                "{}: course {measured:.2}°, published {course}°",
                from.id
            );
            assert_eq!(from.course_deg, measured);
        }
    }
    // Thresholds lie near the airport's reference point, at the field's elevation.
    for e in &geo.ends {
        assert!(distance_nm(e.threshold, geo.reference) < 2.5, "{}", e.id);
        assert!((e.elevation_ft - geo.elevation_ft).abs() < 60.0, "{}", e.id);
    }
}

#[test]
fn the_same_scene_as_json_lines_gives_the_same_flights() {
    let (summary, rec) = run_feed("--jsonl", SCENE_JSONL, &[]);
    assert_scene(&summary, &rec);
    // JSON lines carry the type (no aircraft database here): only N123AB's ZZZZ is unknown.
    let announced: Vec<FlightAnnouncement> = all(&rec, "flight-arrival");
    let swa = announced
        .iter()
        .find(|a| a.flight_id == "A00007-A1701")
        .unwrap();
    assert_eq!(swa.icao_type.as_deref(), Some("B737"));
    assert!(!swa.wake_class_assumed);
    assert_eq!(summary["adapter"]["tracker"]["wake_class_assumed"], 1);
}

/// The scene as snapshots, one document per line, the way a receiver's picture is polled
/// (`synthetic::snapshot_lines`): at each report time every aircraft heard in the last
/// minute, with its last report and its age, so most entries repeat an earlier snapshot.
fn scene_as_snapshots(dir: &Path, format: &str) -> String {
    let records: Vec<String> = std::fs::read_to_string(SCENE_JSONL)
        .unwrap()
        .lines()
        .map(str::to_owned)
        .collect();
    let format = match format {
        "readsb" => rosa_stream::adapters::FeedFormat::Readsb,
        _ => rosa_stream::adapters::FeedFormat::Opensky,
    };
    let lines = rosa_stream::adapters::synthetic::snapshot_lines(&records, format, None);
    let file = dir.join(format!("scene-{}.jsonl", format.name()));
    std::fs::write(&file, lines.join("\n") + "\n").unwrap();
    file.display().to_string()
}

#[test]
fn the_same_scene_as_readsb_or_opensky_snapshots_gives_the_same_flights() {
    let dir = tempfile::tempdir().unwrap();
    for (format, extra) in [("readsb", &[][..]), ("opensky", &["--aircraft-db", DB][..])] {
        let capture = scene_as_snapshots(dir.path(), format);
        let (summary, rec) = run_feed(&format!("--{format}"), &capture, extra);
        assert_scene(&summary, &rec);
        assert_raw_recorded(&rec, &capture);
        let adapter = &summary["adapter"];
        let lines = std::fs::read_to_string(&capture).unwrap().lines().count();
        assert_eq!(adapter["snapshots"], lines as u64, "{format}");
        assert_eq!(adapter["snapshot_entries_refused"], 0, "{format}");
        // Every report is tracked once, however many snapshots repeat it (a snapshot holds
        // one report per aircraft: the scene's two records of one aircraft at one instant
        // are one).
        let text = std::fs::read_to_string(SCENE_JSONL).unwrap();
        let reports: BTreeSet<(String, String)> = text
            .lines()
            .map(|l| {
                let r: serde_json::Value = serde_json::from_str(l).unwrap();
                (r["icao24"].to_string(), r["time"].to_string())
            })
            .collect();
        assert_eq!(
            adapter["tracker"]["observations"],
            reports.len(),
            "{format}"
        );
        let repeated = adapter["repeated_observations"].as_u64().unwrap();
        assert!(repeated > reports.len() as u64, "{format}: {repeated}");
    }
}

#[test]
fn a_snapshot_entry_that_cannot_be_used_is_refused_alone_with_its_line_and_index() {
    let dir = tempfile::tempdir().unwrap();
    let capture = dir.path().join("one.jsonl");
    for (format, file, reason) in [
        (
            "readsb",
            "tests/data/readsb-aircraft.json",
            "aircraft 4: lat/lon",
        ),
        (
            "opensky",
            "tests/data/opensky-states.json",
            "aircraft 3: state",
        ),
    ] {
        // One document per line, as `jq -c` writes it.
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
        std::fs::write(&capture, format!("{doc}\n")).unwrap();
        let (summary, rec) = run_feed(&format!("--{format}"), capture.to_str().unwrap(), &[]);
        let adapter = &summary["adapter"];
        assert_eq!(adapter["snapshots"], 1, "{format}");
        let refused: Vec<Rejected> = all(&rec, "errors");
        let reasons: Vec<&str> = refused.iter().map(|r| r.reason.as_str()).collect();
        assert!(
            reasons
                .iter()
                .any(|r| r.contains(&format!("line 1: {reason}"))),
            "{format}: {reasons:?}"
        );
        let expected = if format == "readsb" { 1 } else { 2 };
        assert_eq!(adapter["snapshot_entries_refused"], expected, "{format}");
        assert_eq!(
            adapter["tracker"]["observations"],
            if format == "readsb" { 4 } else { 3 }
        );
    }
}

/// `rosa run --readsb SPEC --poll 0.05` while `publish` shows one aircraft.json, then
/// another, then nothing; checks what was read, tracked and recorded.
fn polled_feed(spec: &str, publish: impl Fn(Option<&str>)) {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("polled.mcap");
    let first = std::fs::read_to_string("tests/data/readsb-aircraft.json").unwrap();
    // A second later: the same picture one second older, UAL1234 with a new position.
    let second = first
        .replace("\"now\" : 1797267000.4", "\"now\" : 1797267001.4")
        .replace("\"seen_pos\":1.9", "\"seen_pos\":2.9")
        .replace("\"seen_pos\":3.2", "\"seen_pos\":4.2")
        .replace("\"seen\":7.5", "\"seen\":8.5")
        .replace("\"lat\":39.024513", "\"lat\":39.020001");
    publish(Some(&first));
    let run = Node::start_with_log(
        &[
            "run",
            "--readsb",
            spec,
            "--poll",
            "0.05",
            "--give-up-after",
            "5",
            "--record",
            rec.to_str().unwrap(),
            "--json",
        ],
        Some("warn,rosa_nodes::source=debug"),
    );
    // Unchanged content is read once however often it is polled.
    let minute = std::time::Duration::from_secs(60);
    run.wait_for_stderr_times("new content", 1, minute);
    std::thread::sleep(std::time::Duration::from_millis(300));
    publish(Some(&second));
    run.wait_for_stderr_times("new content", 2, minute);
    std::thread::sleep(std::time::Duration::from_millis(300));
    // The receiver stops: reads fail, and five in a row end the feed.
    publish(None);
    let summary = json(&run.wait_with_output());
    let adapter = &summary["adapter"];
    assert_eq!(adapter["snapshots"], 2, "{adapter}");
    assert_eq!(adapter["source"]["lines"], 2);
    assert_eq!(adapter["source"]["failed_connects"], 5);
    // The second picture repeats three aircraft's reports; UAL1234's is new.
    assert_eq!(adapter["repeated_observations"], 3, "{adapter}");
    assert_eq!(adapter["tracker"]["observations"], 5);
    let r = recorded(&rec);
    let lines: Vec<String> = all::<FeedBatch>(&r, "feed/raw")
        .into_iter()
        .flat_map(|b| b.lines)
        .collect();
    let one_line = |t: &str| t.replace(['\n', '\r'], " ");
    assert_eq!(lines, [one_line(&first), one_line(&second)]);
}

#[test]
fn a_polled_aircraft_json_file_is_read_each_time_it_changes() {
    let dir = tempfile::tempdir().unwrap();
    let live = dir.path().join("aircraft.json");
    // As readsb does: write aside, rename over; a receiver that stops leaves no file.
    polled_feed(live.to_str().unwrap(), |text| match text {
        Some(text) => {
            let aside = dir.path().join("aircraft.json.tmp");
            std::fs::write(&aside, text).unwrap();
            std::fs::rename(&aside, &live).unwrap();
        }
        None => std::fs::remove_file(&live).unwrap(),
    });
}

#[test]
fn a_polled_aircraft_json_url_is_read_each_time_it_changes() {
    use std::io::{BufRead, BufReader};
    use std::sync::{Arc, Mutex};
    // A web server like tar1090's: the current aircraft.json, or 503 once the receiver
    // has stopped.
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!(
        "http://127.0.0.1:{}/tar1090/data/aircraft.json",
        listener.local_addr().unwrap().port()
    );
    let current: Arc<Mutex<Option<String>>> = Arc::default();
    let serving = current.clone();
    std::thread::spawn(move || {
        for stream in listener.incoming() {
            let Ok(mut stream) = stream else { continue };
            let mut request = BufReader::new(stream.try_clone().unwrap());
            let mut line = String::new();
            while request.read_line(&mut line).is_ok_and(|n| n > 2) {
                line.clear();
            }
            let response = match serving.lock().unwrap().as_deref() {
                Some(body) => format!(
                    "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
                    body.len()
                ),
                None => "HTTP/1.1 503 Service Unavailable\r\nContent-Length: 0\r\nConnection: close\r\n\r\n".into(),
            };
            let _ = stream.write_all(response.as_bytes());
        }
    });
    polled_feed(&url, |text| {
        *current.lock().unwrap() = text.map(str::to_owned)
    });
}

#[test]
fn the_receiver_clock_offset_shifts_every_time() {
    // Read as UTC, the local-time capture is five hours early.
    let (_, rec) = run_feed("--sbs", SCENE_SBS, &["--aircraft-db", DB]);
    let announced: Vec<FlightAnnouncement> = all(&rec, "flight-arrival");
    let ual = announced
        .iter()
        .find(|a| a.callsign.as_deref() == Some("UAL1234"))
        .unwrap();
    assert_eq!(ual.flight_id, "A00001-A1151");
}

#[test]
fn malformed_lines_are_reported_with_their_line_and_kept() {
    let (summary, rec) = run_feed("--sbs", MALFORMED, &["--utc-offset-minutes", "-300"]);
    let rejected: Vec<Rejected> = all(&rec, "errors");
    let reasons: Vec<&str> = rejected.iter().map(|r| r.reason.as_str()).collect();
    let expect = [
        ("line 7:", "hex ident"),
        ("line 8:", "transmission type"),
        ("line 9:", "date"),
        ("line 10:", "message type"),
        ("line 11:", "latitude/longitude"),
        ("line 14:", "at least 10"),
        ("line 15:", "ground speed"),
        ("line 16:", "not UTF-8"),
    ];
    assert_eq!(rejected.len(), expect.len(), "{reasons:#?}");
    let raw = std::fs::read(MALFORMED).unwrap();
    let raw_lines: Vec<&[u8]> = raw.split(|b| *b == b'\n').collect();
    for (r, (line, field)) in rejected.iter().zip(expect) {
        assert!(
            r.reason.contains(line) && r.reason.contains(field),
            "{}",
            r.reason
        );
        assert!(r.reason.contains(MALFORMED), "names the file: {}", r.reason);
        assert_eq!(r.node, "adapter-sbs");
        let n: usize = line[5..line.len() - 1].parse().unwrap();
        assert_eq!(
            r.raw,
            raw_lines[n - 1].strip_suffix(b"\r").unwrap(),
            "raw bytes kept"
        );
    }
    assert_eq!(summary["adapter"]["malformed_lines"], 8);
    assert_eq!(
        summary["adapter"]["other_lines"], 2,
        "the STA line and the blank one"
    );
    assert_eq!(summary["rejected"], 8);
    // The good lines around them were used.
    assert_eq!(summary["adapter"]["tracker"]["observations"], 12);
    assert_raw_recorded(&rec, MALFORMED);
}

#[test]
fn a_tcp_feed_that_drops_is_reconnected_and_nothing_is_lost() {
    let capture = std::fs::read(SCENE_SBS).unwrap();
    let lines: Vec<&[u8]> = capture.split_inclusive(|b| *b == b'\n').collect();
    let half = lines.len() / 2;
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let parts = [lines[..half].concat(), lines[half..].concat()];
    let server = std::thread::spawn(move || {
        for part in parts {
            let (mut stream, _) = listener.accept().unwrap();
            stream.write_all(&part).unwrap();
            // Closing the connection mid-feed, like a receiver restarting.
        }
        // The server is gone for good: the adapter gives up after its attempts.
    });
    let feed = format!("tcp://127.0.0.1:{port}");
    let (summary, rec) = run_feed(
        "--sbs",
        &feed,
        &[&SCENE_ARGS[..], &["--give-up-after", "2"]].concat(),
    );
    server.join().unwrap();
    let source = &summary["adapter"]["source"];
    assert_eq!(source["connections"], 2);
    assert_eq!(source["disconnects"], 2);
    assert_eq!(source["lines"], lines.len());
    assert_scene(&summary, &rec);
    assert_raw_recorded(&rec, SCENE_SBS);
}

#[test]
fn adapter_errors_are_clear() {
    let o = rosa(&["node", "adapter-sbs", "--file", "tests/data/no-such.sbs"]);
    assert_eq!(o.status.code(), Some(1), "a missing file is an I/O failure");
    assert!(stderr(&o).contains("no-such.sbs: no such feed file"));
    let e = refused(&[
        "run",
        "--sbs",
        SCENE_SBS,
        "--aircraft-db",
        "nope.csv",
        "--no-record",
    ]);
    assert!(e.contains("nope.csv: no such aircraft database"));
    let e = refused(&["run", "--sbs", "tcp://localhost", "--no-record"]);
    assert!(e.contains("expected tcp://HOST:PORT"));
}

#[test]
fn sbs_fields_parse_as_documented() {
    let line = "MSG,3,1,1,4CA2D6,1,2026/12/14,11:50:03.250,2026/12/14,11:50:03.260,,12500H,,,38.95000,-77.46000,,,,,,0\r\n";
    let o = sbs::parse(line, -300).unwrap().unwrap();
    assert_eq!(o.icao24, 0x4CA2D6);
    assert_eq!(o.altitude_ft, Some(12500.0));
    assert_eq!((o.lat, o.lon), (Some(38.95), Some(-77.46)));
    assert_eq!(o.on_ground, Some(false));
    // 11:50:03.250 EST = 16:50:03.250 UTC.
    assert_eq!(
        o.time_ms,
        jsonl::parse_time("2026-12-14T16:50:03.250Z").unwrap()
    );
    // A surface position without the flag is on the ground; other message types are not
    // aircraft data.
    let surface = "MSG,2,1,1,4CA2D6,1,2026/12/14,11:50:03.250,,,,,12,180,38.95,-77.46,,,,,,";
    assert_eq!(
        sbs::parse(surface, 0).unwrap().unwrap().on_ground,
        Some(true)
    );
    assert_eq!(sbs::parse("SEL,,1,1,4CA2D6", 0), Ok(None));
    // Format and parse are inverses on what the format writes.
    let back = sbs::parse(&sbs::format(&o, 3, -300), -300)
        .unwrap()
        .unwrap();
    assert_eq!(back, o);
}

#[test]
fn json_lines_parse_and_refuse_with_the_field() {
    let o = jsonl::parse(r#"{"time": 1797267000.5, "icao24": "a00001", "type": "b738", "lat": 38.9, "lon": -77.4, "on_ground": true, "extra": 1}"#)
        .unwrap()
        .unwrap();
    assert_eq!(o.time_ms, 1_797_267_000_500);
    assert_eq!(o.icao_type.as_deref(), Some("B738"));
    let missing = jsonl::parse(r#"{"time": 1797267000.5, "lat": 38.9, "lon": -77.4}"#).unwrap_err();
    assert!(missing.reason.contains("icao24"), "{missing}");
    let half =
        jsonl::parse(r#"{"time": 1797267000.5, "icao24": "a00001", "lat": 38.9}"#).unwrap_err();
    assert_eq!(half.field, "lat/lon");
    let time = jsonl::parse(r#"{"time": "yesterday", "icao24": "a00001"}"#).unwrap_err();
    assert_eq!(time.field, "time");
}

#[test]
fn feed_times_are_real_dates_in_years_1_to_9999() {
    let sbs_at = |date: &str| format!("MSG,3,1,1,4CA2D6,1,{date},11:50:03.250,,,,12500,,,,,,,,,,0");
    assert!(sbs::parse(&sbs_at("2024/02/29"), 0).is_ok());
    for date in ["2026/02/31", "2026/13/01", "9999999999/12/14", "0/01/01"] {
        let e = sbs::parse(&sbs_at(date), 0).unwrap_err();
        assert_eq!(e.field, "date", "{date}: {e}");
    }
    let json_at = |time: &str| format!(r#"{{"time": "{time}", "icao24": "a00001"}}"#);
    for time in [
        "2026-02-31T00:00:00Z",
        "9999999999-01-01T00:00:00Z",
        "2026-12-14T25:00:00Z",
    ] {
        let e = jsonl::parse(&json_at(time)).unwrap_err();
        assert_eq!(e.field, "time", "{time}: {e}");
    }
    // RFC 3339 with a space or another offset is the same instant.
    let utc = jsonl::parse_time("2026-12-14T16:50:03.250Z").unwrap();
    assert_eq!(jsonl::parse_time("2026-12-14 16:50:03.250Z").unwrap(), utc);
    assert_eq!(
        jsonl::parse_time("2026-12-14T11:50:03.250-05:00").unwrap(),
        utc
    );
}

#[test]
fn the_airport_geography_is_validated() {
    let text = std::fs::read_to_string("config/airports/iad.toml").unwrap();
    let broken = text.replace("\n\"30\" = {", "\n\"31\" = {");
    assert_ne!(broken, text);
    let e = rosa_core::airport::Airport::from_toml(&broken, "iad.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("surveillance.thresholds.31"), "{e}");
    // The schematic threshold of 30 the file had before, 1.5 NM from the surveyed one: its
    // course and length no longer match the published ones.
    let schematic = text.replace("[38.933601, -77.455902]", "[38.9102, -77.4452]");
    assert_ne!(schematic, text);
    let e = rosa_core::airport::Airport::from_toml(&schematic, "iad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("true_course_deg") && e.contains("misplaced"),
        "{e}"
    );
    // A spacing the thresholds contradict (the 6,700 ft the file had for 01C–01L).
    let spacing = text.replace("spacing_ft = 4300", "spacing_ft = 6700");
    let e = rosa_core::airport::Airport::from_toml(&spacing, "iad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("01C/19C / 01L/19R") && e.contains("4293 ft"),
        "{e}"
    );
    let twice = text.replace("B757 = [\"B752\", \"B753\"]", "B757 = [\"B752\", \"B738\"]");
    let e = rosa_core::airport::Airport::from_toml(&twice, "iad.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("B738 is also listed under"), "{e}");
    let airport = rosa_core::airport::Airport::from_toml(&text, "iad.toml").unwrap();
    let geo = airport.surveillance().unwrap();
    // The 01/19 runways run north-south; 19C is landed southbound.
    assert!((geo.end("19C").unwrap().course_deg - 180.0).abs() < 1.0);
    assert_eq!(
        airport.type_classes()["B752"],
        airport.classes().lookup("B757").unwrap()
    );
}

/// A window's decision: its number and (flight, runway, time) per slot.
type Decision = (i64, Vec<(String, String, i64)>);

/// The slots of every recommended schedule, in order.
fn decisions(rec: &BTreeMap<String, Vec<Vec<u8>>>) -> Vec<Decision> {
    all::<RecommendedSchedule>(rec, "schedule/recommended")
        .into_iter()
        .map(|r| {
            let slots = r
                .slots
                .iter()
                .map(|s| (s.flight_id.clone(), s.runway.clone(), s.time_ms))
                .collect();
            (r.window_index, slots)
        })
        .collect()
}

#[test]
fn a_recorded_feed_exports_to_its_input_and_replays_to_the_same_decisions() {
    let dir = tempfile::tempdir().unwrap();
    let first = dir.path().join("first.mcap");
    run_feed_to(&first, "--sbs", SCENE_SBS, &SCENE_ARGS);
    let out = rosa(&["export", first.to_str().unwrap(), "--feed"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        out.stdout,
        std::fs::read(SCENE_SBS).unwrap(),
        "the exact input"
    );
    let exported = dir.path().join("exported.sbs");
    std::fs::write(&exported, &out.stdout).unwrap();
    let second = dir.path().join("second.mcap");
    run_feed_to(&second, "--sbs", exported.to_str().unwrap(), &SCENE_ARGS);
    let (a, b) = (decisions(&recorded(&first)), decisions(&recorded(&second)));
    assert!(!a.is_empty());
    assert_eq!(
        a, b,
        "the same input, config and seed give the same decisions"
    );
}

/// The scene's lines with hostile ones inserted after line `at` of the capture; returns
/// the file and the 1-based line numbers of the inserted lines.
fn with_lines(dir: &Path, capture: &str, at: usize, extra: &[String]) -> (String, Vec<usize>) {
    let text = std::fs::read_to_string(capture).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let mut numbers = Vec::new();
    for (k, line) in extra.iter().enumerate() {
        lines.insert(at + 2 * k, line.clone());
        numbers.push(at + 2 * k + 1);
    }
    let name = Path::new(capture).file_name().unwrap().to_str().unwrap();
    let path = dir.join(format!("hostile-{name}"));
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    (path.display().to_string(), numbers)
}

#[test]
fn lines_dated_absurdly_or_far_ahead_are_refused_and_change_no_decision() {
    let dir = tempfile::tempdir().unwrap();
    // JSON lines: epoch seconds 1e300 (once an endless run), and one observation of a real
    // aircraft dated 50 years ahead (one line must not move the clock).
    let text = std::fs::read_to_string(SCENE_JSONL).unwrap();
    let at = text.lines().count() / 3;
    let line: serde_json::Value = serde_json::from_str(text.lines().nth(at).unwrap()).unwrap();
    let mut absurd = line.clone();
    absurd["time"] = serde_json::json!(1e300);
    let mut ahead = line.clone();
    ahead["time"] = serde_json::json!(line["time"].as_f64().unwrap() + 50.0 * 365.0 * 86400.0);
    let (hostile, numbers) = with_lines(
        dir.path(),
        SCENE_JSONL,
        at,
        &[absurd.to_string(), ahead.to_string()],
    );
    let clean = dir.path().join("clean.mcap");
    run_feed_to(&clean, "--jsonl", SCENE_JSONL, &[]);
    let rec = dir.path().join("hostile.mcap");
    let summary = run_feed_to(&rec, "--jsonl", &hostile, &[]);
    let recording = recorded(&rec);
    assert_eq!(decisions(&recording), decisions(&recorded(&clean)));
    assert_eq!(summary["adapter"]["malformed_lines"], 1);
    assert_eq!(summary["adapter"]["time_refused"], 1);
    let rejected: Vec<Rejected> = all(&recording, "errors");
    let feed_errors: Vec<&Rejected> = rejected
        .iter()
        .filter(|r| r.node == "adapter-jsonl")
        .collect();
    assert_eq!(feed_errors.len(), 2, "{rejected:#?}");
    let absurd_line = format!("line {}: time: epoch seconds", numbers[0]);
    assert!(
        feed_errors[0].reason.contains(&absurd_line),
        "{}",
        feed_errors[0].reason
    );
    let ahead_line = format!("line {}: dated 2076", numbers[1]);
    assert!(
        feed_errors[1].reason.contains(&ahead_line),
        "{}",
        feed_errors[1].reason
    );
    assert!(
        feed_errors[1]
            .reason
            .contains("no other observation confirmed it")
    );
    assert_eq!(
        feed_errors[1].raw,
        ahead.to_string().into_bytes(),
        "raw line kept"
    );

    // SBS: a line dated 50 years ahead is refused the same way.
    let sbs = std::fs::read_to_string(SCENE_SBS).unwrap();
    let at = sbs.lines().count() / 3;
    let mut fields: Vec<String> = sbs
        .lines()
        .nth(at)
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    fields[6] = "2076/12/14".into();
    fields[8] = "2076/12/14".into();
    let (hostile, _) = with_lines(dir.path(), SCENE_SBS, at, &[fields.join(",")]);
    let clean = dir.path().join("clean-sbs.mcap");
    run_feed_to(&clean, "--sbs", SCENE_SBS, &SCENE_ARGS);
    let rec = dir.path().join("hostile-sbs.mcap");
    let summary = run_feed_to(&rec, "--sbs", &hostile, &SCENE_ARGS);
    assert_eq!(decisions(&recorded(&rec)), decisions(&recorded(&clean)));
    assert_eq!(summary["adapter"]["time_refused"], 1);
}

#[test]
fn a_paced_feed_gives_the_same_decisions_as_full_speed() {
    let (_, max) = run_feed("--sbs", SCENE_SBS, &SCENE_ARGS);
    let (_, paced) = run_feed(
        "--sbs",
        SCENE_SBS,
        &[&SCENE_ARGS[..], &["--rate", "900"]].concat(),
    );
    assert_eq!(decisions(&max), decisions(&paced));
}

#[test]
fn the_adapter_runs_as_its_own_process() {
    // Recorder, optimizer, horizon manager and adapter each in its own process, joined over
    // loopback: the same decisions as all of them in one.
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("nodes.mcap");
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let recorder = common::recorder_node(&endpoint, &rec, &["--stop-after-last"]);
    let optimizer = Node::start(&["node", "optimizer", "--connect", &endpoint]);
    let horizon = Node::start(&["node", "horizon", "--connect", &endpoint]);
    let adapter = Node::start(&[
        "node",
        "adapter-sbs",
        "--file",
        SCENE_SBS,
        "--utc-offset-minutes",
        "-300",
        "--aircraft-db",
        DB,
        "--bus-connect",
        &endpoint,
    ]);
    let out = adapter.wait_with_output();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stats: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(stats["tracker"]["arrivals_announced"], 3);
    let rec_out = recorder.wait_with_output();
    assert!(
        rec_out.status.success(),
        "{}",
        String::from_utf8_lossy(&rec_out.stderr)
    );
    // The optimizer and horizon manager serve until killed: dropping them does it.
    drop((optimizer, horizon));
    let (_, one_process) = run_feed("--sbs", SCENE_SBS, &SCENE_ARGS);
    assert_eq!(decisions(&recorded(&rec)), decisions(&one_process));
}

#[test]
fn a_quiet_live_feed_still_has_its_windows_sealed_on_time() {
    // The capture up to 11:54:59 local (16:54:59 UTC), a pause of 5 s with the connection
    // open, then the rest: window 17:00 is sealed at 16:55:00 bus time, which a live feed
    // reaches by the wall clock during the pause, before any later line arrives.
    let capture = std::fs::read_to_string(SCENE_SBS).unwrap();
    let lines: Vec<&str> = capture.split_inclusive('\n').collect();
    let cut = lines
        .iter()
        .position(|l| l.split(',').nth(7).is_some_and(|t| t >= "11:54:59.5"))
        .unwrap();
    let (before, after) = (lines[..cut].concat(), lines[cut..].concat());
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let server = std::thread::spawn(move || {
        let (mut stream, _) = listener.accept().unwrap();
        stream.write_all(before.as_bytes()).unwrap();
        std::thread::sleep(std::time::Duration::from_secs(5));
        let resumed = rosa_bus::recording::now_ns();
        stream.write_all(after.as_bytes()).unwrap();
        resumed
    });
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("live.mcap");
    let feed = format!("tcp://127.0.0.1:{port}");
    let summary = run_feed_to(
        &rec,
        "--sbs",
        &feed,
        &[&SCENE_ARGS[..], &["--give-up-after", "1"]].concat(),
    );
    let resumed = server.join().unwrap();
    assert_eq!(summary["adapter"]["source"]["lines"], lines.len());
    let seal_ms = rosa_stream::adapters::jsonl::parse_time("2026-12-14T16:55:00Z").unwrap();
    let window = RecordingReader::open(&rec)
        .unwrap()
        .map(Result::unwrap)
        .find(|m| {
            m.key.ends_with("horizon/window")
                && decode::<rosa_bus::messages::PlanningWindow>(&m.data)
                    .is_ok_and(|w| w.header.bus_time_ms == seal_ms)
        })
        .expect("window 17:00 sealed at 16:55");
    assert!(
        window.log_time_ns < resumed,
        "sealed during the pause ({} ms before the feed resumed)",
        (resumed as i64 - window.log_time_ns as i64) / 1_000_000
    );
}

#[test]
fn an_aircraft_that_lands_turns_around_and_flies_again_makes_new_flights() {
    use rosa_stream::adapters::synthetic::{self, Flight};
    use rosa_stream::adapters::tracker::{TrackEvent, Tracker};
    let config = rosa_stream::config::RosaConfig::default();
    let airport = config.airport("iad", None).unwrap();
    let geo = airport.surveillance().cloned().unwrap();
    let mut path = synthetic::arrival(&geo, "19C", 10.0, 45.0, 12_000.0);
    // 30 minutes at the gate (transponder on), then out to 30.
    path.extend(synthetic::departure(&geo, "30", 1800.0, 30.0));
    // Out of the terminal area and straight back: a third flight.
    path.extend(synthetic::arrival(&geo, "19C", 110.0, 45.0, 12_000.0));
    let flight = Flight {
        icao24: 0xABCDEF,
        callsign: "AAL1".into(),
        icao_type: Some("B738".into()),
        start_ms: 1_797_267_000_000,
        path,
        silent_after_s: None,
    };
    let mut tracker = Tracker::new(
        config.adapter_settings(),
        &airport,
        rosa_stream::adapters::aircraft_db::AircraftDb::default(),
        "test",
    )
    .unwrap();
    let mut events = Vec::new();
    for line in synthetic::sbs_lines(&[flight], 0) {
        tracker.observe(&sbs::parse(&line, 0).unwrap().unwrap(), &mut events);
    }
    let announced: Vec<(String, String)> = events
        .iter()
        .filter_map(|e| match e {
            TrackEvent::Announce(a) => Some((a.flight_id.clone(), format!("{:?}", a.operation))),
            _ => None,
        })
        .collect();
    let kinds: Vec<&str> = announced.iter().map(|a| a.1.as_str()).collect();
    assert_eq!(kinds, ["Arrival", "Departure", "Arrival"], "{announced:?}");
    assert!(announced[1].0.starts_with("ABCDEF-D"));
    assert!(events.iter().all(|e| !matches!(e, TrackEvent::Cancel(_))));
    assert_eq!(tracker.stats().landed, 2);
    assert_eq!(tracker.stats().took_off, 1);
}

#[test]
fn an_endless_line_is_cut_reported_and_the_feed_goes_on() {
    let capture = std::fs::read_to_string(SCENE_SBS).unwrap();
    let lines: Vec<&str> = capture.split_inclusive('\n').collect();
    let huge = "X".repeat(200_000);
    let text = format!(
        "{}{huge}\r\n{}",
        lines[..20].concat(),
        lines[20..40].concat()
    );
    let dir = tempfile::tempdir().unwrap();
    let feed = dir.path().join("huge.sbs");
    std::fs::write(&feed, text).unwrap();
    let (summary, rec) = run_feed(
        "--sbs",
        feed.to_str().unwrap(),
        &["--utc-offset-minutes", "-300"],
    );
    let rejected: Vec<Rejected> = all(&rec, "errors");
    assert_eq!(rejected.len(), 1);
    let limit = rosa_nodes::source::MAX_LINE_BYTES;
    assert!(
        rejected[0].reason.contains(&format!(
            "line 21: line: longer than {limit} bytes ({} more bytes dropped)",
            200_000 - limit + 2
        )),
        "{}",
        rejected[0].reason
    );
    assert_eq!(rejected[0].raw.len(), limit);
    assert_eq!(summary["adapter"]["source"]["lines"], 41);
    assert_eq!(summary["adapter"]["tracker"]["observations"], 40);
}

#[test]
fn a_change_of_flow_is_detected_within_three_operations_and_planned_from_then_on() {
    let dir = tempfile::tempdir().unwrap();
    let capture = dir.path().join("flow-change.jsonl");
    rosa(&[
        "generate",
        "feed",
        "--scene",
        "flow-change",
        "--start",
        "2026-12-14T16:00:00Z",
        "--format",
        "jsonl",
        "--out",
        capture.to_str().unwrap(),
    ]);
    let (summary, rec) = run_feed("--jsonl", capture.to_str().unwrap(), &[]);
    let changes: Vec<RunwayConfigChange> = all(&rec, "runway-config");
    assert_eq!(changes.len(), 1, "{changes:?}");
    let change = &changes[0];
    assert_eq!(change.configuration, "north-west");
    assert_eq!(change.effective_ms, change.header.bus_time_ms);
    assert!(change.reason.starts_with("detected"), "{}", change.reason);
    // Counted from the first operation south flow (scenario 2) does not take: a landing on 30.
    let movements: Vec<RunwayMovement> = all(&rec, "feed/movements");
    let first_new = movements
        .iter()
        .position(|m| m.operation == OperationKind::Arrival && m.runway.as_deref() == Some("30"))
        .unwrap();
    let until_change = movements[first_new..]
        .iter()
        .filter(|m| m.time_ms <= change.effective_ms)
        .count();
    assert!((1..=3).contains(&until_change), "{until_change} operations");
    assert!(
        movements[first_new..]
            .iter()
            .all(|m| m.runway.as_deref() == Some("30"))
    );
    // From the change on every window plans on 30 alone.
    let windows: Vec<PlanningWindow> = all(&rec, "horizon/window");
    let after: Vec<&PlanningWindow> = windows
        .iter()
        .filter(|w| w.start_ms >= change.effective_ms)
        .collect();
    assert!(!after.is_empty());
    for w in &windows {
        let active: Vec<&str> = w
            .runways
            .iter()
            .filter(|r| r.arrivals || r.departures)
            .map(|r| r.id.as_str())
            .collect();
        if w.start_ms >= change.effective_ms {
            assert_eq!(active, ["30"], "window {}", w.index);
        } else {
            assert_eq!(active, ["19C", "19L", "30"], "window {}", w.index);
        }
    }
    let schedules: Vec<RecommendedSchedule> = all(&rec, "schedule/recommended");
    let after_ids: BTreeSet<i64> = after.iter().map(|w| w.index).collect();
    let planned_after: Vec<&SlotSpec> = schedules
        .iter()
        .filter(|s| after_ids.contains(&s.window_index))
        .flat_map(|s| &s.slots)
        .collect();
    assert!(!planned_after.is_empty());
    assert!(
        planned_after.iter().all(|s| s.runway == "30"),
        "{planned_after:?}"
    );
    let tracker = &summary["adapter"]["tracker"];
    assert_eq!(tracker["configurations_detected"], 1);
    assert_eq!(tracker["configuration"], "north-west");
    assert_eq!(tracker["unannounced_takeoffs"], 0);
    assert_eq!(tracker["unannounced_landings"], 0);
    assert_eq!(summary["horizon"]["configuration_changes"], 1);

    // Off, the flow stays what the configuration says.
    let config = changed_config(
        dir.path(),
        &[("flow_detection = true", "flow_detection = false")],
    );
    let (summary, rec) = run_feed("--jsonl", capture.to_str().unwrap(), &["--config", &config]);
    assert!(all::<RunwayConfigChange>(&rec, "runway-config").is_empty());
    assert_eq!(summary["adapter"]["tracker"]["configuration"], "scenario-2");
}
