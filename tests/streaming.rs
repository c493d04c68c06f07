//! The streaming system end to end: `rosa run` and `rosa node` processes over real zenoh
//! sessions on loopback, real MCAP files, and real Python clients (the official `mcap`
//! reader and an `eclipse-zenoh` subscriber).

mod common;
use common::*;

use std::collections::{BTreeMap, HashMap};
use std::path::Path;
use std::process::{Command, Stdio};

use rosa_bus::messages::*;
use rosa_bus::recording::{RecordingReader, RecordingWriter};
use rosa_bus::{Keys, Topic, decode, encode};

const DAY: &str = "replay/iad-day.mcap";

fn path(dir: &tempfile::TempDir, name: &str) -> String {
    dir.path().join(name).display().to_string()
}

/// `rosa run` on the first `until` bus seconds of a file, at full speed, with a small
/// evaluation budget; returns the JSON summary.
fn run(replay: &str, record: &str, until: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "run",
        "--replay",
        replay,
        "--until",
        until,
        "--budget-evals",
        "300",
        "--record",
        record,
        "--json",
    ];
    args.extend_from_slice(extra);
    json(&rosa(&args))
}

struct Recorded {
    by_topic: HashMap<String, Vec<Vec<u8>>>,
}

impl Recorded {
    fn read(file: &str) -> Recorded {
        let mut by_topic: HashMap<String, Vec<Vec<u8>>> = HashMap::new();
        for m in RecordingReader::open(Path::new(file)).unwrap() {
            let m = m.unwrap();
            let topic = m.key.trim_start_matches("rosa/iad/").to_owned();
            by_topic.entry(topic).or_default().push(m.data);
        }
        Recorded { by_topic }
    }

    fn all<T: rosa_bus::BusMessage>(&self, topic: &str) -> Vec<T> {
        self.by_topic
            .get(topic)
            .map(|v| v.iter().filter_map(|b| decode(b).ok()).collect())
            .unwrap_or_default()
    }

    fn count(&self, topic: &str) -> usize {
        self.by_topic.get(topic).map_or(0, Vec::len)
    }
}

/// Every recommendation passes the independent checker against its recorded window.
fn assert_checker_clean(rec: &Recorded) {
    let config = rosa_stream::config::RosaConfig::default();
    let airport = config.airport("iad", None).unwrap();
    let windows: HashMap<i64, PlanningWindow> = rec
        .all::<PlanningWindow>("horizon/window")
        .into_iter()
        .map(|w| (w.index, w))
        .collect();
    for r in rec.all::<RecommendedSchedule>("schedule/recommended") {
        let w = &windows[&r.window_index];
        let instance = rosa_stream::decide::window_instance(w, &airport).unwrap();
        let slots = r
            .slots
            .iter()
            .map(|s| rosa_core::model::Slot {
                flight: instance.flight_index(&s.flight_id).unwrap(),
                runway: instance.runway_index(&s.runway).unwrap(),
                position: s.position as usize - 1,
                time_s: (s.time_ms - w.start_ms) as f64 / 1000.0,
            })
            .collect();
        let mut schedule = rosa_core::model::Schedule { slots };
        schedule.slots.sort_by_key(|s| s.flight);
        let violations = rosa_core::checker::check(&instance, &schedule);
        let unexplained: Vec<_> = violations
            .iter()
            .filter(|v| !matches!(v, rosa_core::checker::Violation::AfterDue { flight, .. } if r.late_flights.contains(flight)))
            .collect();
        assert!(
            unexplained.is_empty(),
            "window {}: {unexplained:?}",
            r.window_index
        );
        assert!(r.provenance.checker_passed && r.provenance.reproducible);
    }
}

#[test]
fn every_flight_is_advised_ahead_of_time_and_frozen_slots_never_move() {
    let dir = tempfile::tempdir().unwrap();
    let record = path(&dir, "run.mcap");
    // The whole shipped day.
    let summary = run(DAY, &record, "100000", &[]);
    let rec = Recorded::read(&record);
    let announced: Vec<FlightAnnouncement> = rec.all("flight-arrival");
    assert_eq!(announced.len(), 1799);
    let windows: HashMap<i64, PlanningWindow> = rec
        .all::<PlanningWindow>("horizon/window")
        .into_iter()
        .map(|w| (w.index, w))
        .collect();
    let decisions: Vec<RecommendedSchedule> = rec.all("schedule/recommended");
    // Read from the messages themselves: every slot a recommendation gives for the first
    // time or changes lies at least the minimum lead after the recommendation; a flight
    // waits for its first advice at most one cadence step (60 s) once its target is within
    // the 20-minute horizon; frozen slots are the last advice given and never move.
    let first_seen: HashMap<&str, i64> = announced
        .iter()
        .rev()
        .map(|a| (a.flight_id.as_str(), a.header.bus_time_ms))
        .collect();
    let target: HashMap<&str, i64> = announced
        .iter()
        .map(|a| (a.flight_id.as_str(), a.target_ms))
        .collect();
    let mut last: HashMap<&str, (&str, i64)> = HashMap::new();
    let mut frozen: HashMap<&str, (&str, i64)> = HashMap::new();
    let mut judged = 0;
    // Big changes (another runway, or over a minute), by the state of the slot they left:
    // unstable, stable, super-stable as the shipped horizons set them.
    let states = rosa_stream::horizon::StatesConfig::default();
    let mut big = [0u64; 3];
    for d in &decisions {
        let w = &windows[&d.window_index];
        assert_eq!(d.header.bus_time_ms, w.header.bus_time_ms);
        for z in &w.frozen {
            let key = (z.runway.as_str(), z.time_ms);
            assert_eq!(
                last.get(z.flight_id.as_str()),
                Some(&key),
                "frozen {} moved",
                z.flight_id
            );
            assert!(frozen.insert(&z.flight_id, key).is_none_or(|k| k == key));
        }
        let now = d.header.bus_time_ms;
        for s in &d.slots {
            let id = s.flight_id.as_str();
            assert!(
                !frozen.contains_key(id),
                "frozen {id} advised again in window {}",
                d.window_index
            );
            let key = (s.runway.as_str(), s.time_ms);
            if let Some(&(runway, time)) = last.get(id)
                && (runway != key.0 || (time - key.1).abs() > 60_000)
            {
                let ahead = time - now;
                let (stable, super_stable) = (
                    states.stable_s.ms(s.operation),
                    states.super_stable_s.ms(s.operation),
                );
                big[if ahead > stable {
                    0
                } else if ahead > super_stable {
                    1
                } else {
                    2
                }] += 1;
            }
            if last.get(id) != Some(&key) {
                judged += 1;
                assert!(
                    s.time_ms - now >= w.min_lead.of(s.operation),
                    "{id}: slot {} ms after its advice",
                    s.time_ms - now
                );
            }
            if !last.contains_key(id) {
                let plannable_from = first_seen[id].max(target[id] - 1_200_000);
                assert!(
                    now - plannable_from <= 60_000,
                    "{id} waited {} ms for its first advice",
                    now - plannable_from
                );
            }
            last.insert(id, key);
        }
    }
    assert!(judged >= announced.len());
    for a in &announced {
        assert!(
            last.contains_key(a.flight_id.as_str()),
            "{} never advised",
            a.flight_id
        );
    }
    assert_checker_clean(&rec);
    // The summary agrees with the recording.
    let advice = &summary["advice"];
    assert_eq!(advice["planned_before_decision"], 0);
    assert_eq!(advice["below_min_lead"], 0);
    assert_eq!(advice["frozen_changes"], 0);
    assert_eq!(advice["judged_slots"], judged);
    assert_eq!(advice["never_advised"], 0);
    let by = &advice["big_changes_by_state"];
    assert_eq!(
        [&by["unstable"], &by["stable"], &by["super_stable"]],
        big.map(serde_json::Value::from).each_ref(),
        "{advice}"
    );
    assert_eq!(advice["revisions_over_60_s"], big.iter().sum::<u64>());
    assert_eq!(summary["flights"], announced.len());
    assert_eq!(summary["schedules_published"], decisions.len());
    assert_eq!(summary["windows"], rec.count("horizon/window"));
    assert_eq!(summary["rejected"], 0);
    assert_eq!(summary["recording"], record);
    assert_eq!(rec.count("schedule/pareto"), decisions.len());
    assert!(rec.count("clock") > 0);
    assert!(
        rec.count("flight-update") > 0,
        "departure estimates are updated at pushback"
    );
    assert_eq!(decisions.iter().filter(|d| d.last).count(), 1);
    let total: usize = rec.by_topic.values().map(Vec::len).sum();
    assert_eq!(summary["recorded_messages"], total);
    // Decisions are in window order, each window once.
    let idx: Vec<i64> = decisions.iter().map(|d| d.window_index).collect();
    let mut sorted = idx.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(idx, sorted);
}

#[test]
fn the_same_replay_gives_identical_decisions_at_any_speed() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (path(&dir, "a.mcap"), path(&dir, "b.mcap"));
    run(DAY, &a, "3600", &[]);
    // 3600 bus seconds per wall second: the hour plays in about a second.
    run(DAY, &b, "3600", &["--rate", "3600"]);
    let slots = |file: &str| -> Vec<(i64, Vec<SlotSpec>, Vec<ParetoSpec>)> {
        Recorded::read(file)
            .all::<RecommendedSchedule>("schedule/recommended")
            .into_iter()
            .map(|r| (r.window_index, r.slots, r.pareto))
            .collect()
    };
    let (sa, sb) = (slots(&a), slots(&b));
    assert!(sa.iter().any(|s| !s.1.is_empty()));
    assert_eq!(sa, sb);
    // A recording replays like a generated day: its inputs only, the same decisions.
    let c = path(&dir, "c.mcap");
    run(&a, &c, "3600", &[]);
    assert_eq!(slots(&c), sa);
}

#[test]
fn the_official_python_mcap_reader_sees_every_channel_and_message() {
    let Some(python) = python_with(&["mcap"]) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let record = path(&dir, "py.mcap");
    run(DAY, &record, "2400", &[]);
    let rec = Recorded::read(&record);
    let script = r#"
import json, sys
from mcap.reader import make_reader
with open(sys.argv[1], "rb") as f:
    reader = make_reader(f)
    summary = reader.get_summary()
    counts = {}
    for schema, channel, message in reader.iter_messages():
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
        assert channel.message_encoding == "bincode"
        assert schema is None or schema.name.startswith("rosa::bus::messages::")
    stats = {summary.channels[c].topic: n for c, n in summary.statistics.channel_message_counts.items()}
    meta = [m for m in reader.iter_metadata()]
    print(json.dumps({"counts": counts, "stats": stats, "meta": [m.name for m in meta]}))
"#;
    let out = Command::new(python)
        .args(["-c", script, &record])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for (topic, messages) in &rec.by_topic {
        let key = format!("rosa/iad/{topic}");
        assert_eq!(v["counts"][&key], messages.len(), "{key}");
        assert_eq!(
            v["stats"][&key],
            messages.len(),
            "{key} (summary statistics)"
        );
    }
    assert_eq!(v["counts"].as_object().unwrap().len(), rec.by_topic.len());
    assert_eq!(v["meta"][0], "rosa");
}

#[test]
fn a_python_zenoh_subscriber_receives_the_published_schedules() {
    let Some(python) = python_with(&["zenoh"]) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    // The Python peer listens; rosa connects to it.
    let script = r#"
import json, sys, time, zenoh
conf = zenoh.Config()
conf.insert_json5("mode", '"peer"')
conf.insert_json5("scouting/multicast/enabled", "false")
conf.insert_json5("listen/endpoints", json.dumps([sys.argv[1]]))
got = []
with zenoh.open(conf) as session:
    sub = session.declare_subscriber("rosa/iad/schedule/recommended")
    print("ready", flush=True)
    deadline = time.time() + 120
    while time.time() < deadline and len(got) < int(sys.argv[2]):
        sample = sub.try_recv()
        if sample is None:
            time.sleep(0.01)
            continue
        got.append(len(bytes(sample.payload.to_bytes())))
print(json.dumps({"received": len(got), "min_bytes": min(got) if got else 0}), flush=True)
"#;
    let mut child = Command::new(&python)
        .args(["-c", script, &endpoint, "3"])
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let mut stdout = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    std::io::BufRead::read_line(&mut stdout, &mut line).unwrap();
    assert_eq!(line.trim(), "ready");
    let record = path(&dir, "z.mcap");
    let summary = run(
        DAY,
        &record,
        "3600",
        &[
            "--connect",
            &endpoint,
            "--listen",
            "tcp/127.0.0.1:0",
            "--wait-remote",
            "20",
        ],
    );
    let published = summary["schedules_published"].as_u64().unwrap();
    assert!(published >= 3);
    line.clear();
    std::io::BufRead::read_line(&mut stdout, &mut line).unwrap();
    let v: serde_json::Value =
        serde_json::from_str(line.trim()).unwrap_or_else(|e| panic!("{e}: {line}"));
    assert_eq!(v["received"], 3, "{line}");
    assert!(v["min_bytes"].as_u64().unwrap() > 50);
    assert!(child.wait().unwrap().success());
}

/// Writes an MCAP of announcements (and raw junk) on the flight-arrival channel.
fn write_inputs(file: &str, records: &[(Topic, Vec<u8>, i64)]) {
    let keys = Keys::new("iad");
    let mut w = RecordingWriter::create(Path::new(file), BTreeMap::new()).unwrap();
    for (topic, data, t) in records {
        let ns = rosa_bus::recording::ms_to_ns(*t);
        w.write(&keys.key(*topic), Some(*topic), data, ns, ns)
            .unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn bad_input_is_rejected_with_the_reason_and_kept_raw_while_good_flights_are_scheduled() {
    let dir = tempfile::tempdir().unwrap();
    // The first hour of the shipped day, plus bad records in the middle of it.
    let day: Vec<FlightAnnouncement> = Recorded::read(DAY).all("flight-arrival");
    let t0 = day[0].header.bus_time_ms;
    let good: Vec<&FlightAnnouncement> = day
        .iter()
        .take_while(|a| a.header.bus_time_ms < t0 + 3_600_000)
        .collect();
    let mut records: Vec<(Topic, Vec<u8>, i64)> = good
        .iter()
        .map(|a| (Topic::FlightArrival, encode(*a), a.header.bus_time_ms))
        .collect();
    let t = good[10].header.bus_time_ms;
    let template = good[10];
    // Schema 1, then an invalid varint: not a message at all.
    let junk = [&[1u8, 255][..], b"junk"].concat();
    let mut future = (*template).clone();
    future.header.schema = 7;
    future.flight_id = "X-FUTURE".into();
    let mut bad_times = (*template).clone();
    bad_times.flight_id = "X-TIMES".into();
    bad_times.ready_ms = bad_times.target_ms + 3_600_000;
    let mut bad_class = (*template).clone();
    bad_class.flight_id = "X-CLASS".into();
    bad_class.wake_class = "J".into();
    let duplicate = (*template).clone(); // same data again: accepted once, no error
    let mut conflicting = (*template).clone(); // same id, other data, after it froze
    conflicting.header.bus_time_ms = t0 + 3_000_000;
    conflicting.target_ms += 60_000;
    conflicting.ready_ms += 60_000;
    conflicting.due_ms = conflicting.due_ms.map(|d| d + 60_000);
    for (bytes, at) in [
        (junk.clone(), t),
        (encode(&future), t),
        (encode(&bad_times), t),
        (encode(&bad_class), t),
        (encode(&duplicate), t + 1),
        (encode(&conflicting), t0 + 3_000_000),
    ] {
        records.push((Topic::FlightArrival, bytes, at));
    }
    records.sort_by_key(|r| r.2);
    let input = path(&dir, "bad.mcap");
    write_inputs(&input, &records);
    let record = path(&dir, "rec.mcap");
    let summary = run(&input, &record, "7200", &[]);
    assert_eq!(summary["rejected"], 5, "{summary}");
    let rec = Recorded::read(&record);
    let errors: Vec<Rejected> = rec.all("errors");
    assert_eq!(errors.len(), 5);
    let reason = |needle: &str| {
        errors
            .iter()
            .find(|e| e.reason.contains(needle))
            .unwrap_or_else(|| panic!("no error with {needle:?}: {errors:?}"))
    };
    assert_eq!(reason("does not decode").raw, junk);
    assert!(reason("schema version 7").raw == encode(&future));
    let text = b"this is not bincode".to_vec();
    assert!(
        rosa_bus::decode::<FlightAnnouncement>(&text)
            .unwrap_err()
            .to_string()
            .contains("not a rosa message")
    );
    assert_eq!(
        reason("inconsistent times").flight_id.as_deref(),
        Some("X-TIMES")
    );
    assert_eq!(
        reason("wake_class \"J\"").flight_id.as_deref(),
        Some("X-CLASS")
    );
    assert_eq!(
        reason("announced again with new data after the flight froze")
            .flight_id
            .as_deref(),
        Some(template.flight_id.as_str())
    );
    assert!(
        errors
            .iter()
            .all(|e| e.node == "horizon" && e.topic == "rosa/iad/flight-arrival")
    );
    // The raw bad samples are on their channel too.
    let raw = &rec.by_topic["flight-arrival"];
    assert!(raw.contains(&junk));
    // Every good flight is advised.
    let mut slots: HashMap<String, usize> = HashMap::new();
    for d in rec.all::<RecommendedSchedule>("schedule/recommended") {
        for s in d.slots {
            *slots.entry(s.flight_id).or_default() += 1;
        }
    }
    for a in &good {
        assert!(
            slots.get(&a.flight_id).is_some_and(|n| *n >= 1),
            "{}",
            a.flight_id
        );
    }
    assert_eq!(slots.len(), good.len());
}

#[test]
fn a_truncated_replay_keeps_what_it_read_and_a_non_mcap_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(DAY).unwrap();
    let cut = path(&dir, "cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
    let record = path(&dir, "rec.mcap");
    let summary = run(&cut, &record, "100000", &[]);
    assert!(summary["flights"].as_u64().unwrap() > 100);
    assert!(
        summary["replay"]["truncated"]
            .as_str()
            .unwrap()
            .contains("truncated")
    );
    assert_eq!(summary["rejected"], 1);
    let not_mcap = path(&dir, "day.json");
    std::fs::write(&not_mcap, "{\"flights\": []}").unwrap();
    let e = refused(&["run", "--replay", &not_mcap, "--no-record"]);
    assert!(e.contains("not an MCAP file"), "{e}");
    // A file that is not there is an I/O failure (exit 1), not bad input.
    let o = rosa(&["run", "--replay", "/nonexistent.mcap", "--no-record"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("/nonexistent.mcap: no such replay file"));
}

/// Runs the shipped day's first 40 minutes through the nodes as separate processes joined
/// at `hub` (each also given `bus`), checks the recording against one `rosa run`'s.
fn the_nodes_as_processes_match_one_run(hub: &str, bus: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let record = path(&dir, "distributed.mcap");
    let own = hub.rsplit_once(':').unwrap().0.to_owned() + ":0";
    let node = |args: &[&str]| Node::start(&[args, bus].concat());
    let recorder = node(&[
        "node",
        "recorder",
        "--listen",
        hub,
        "--out",
        &record,
        "--stop-after-last",
    ]);
    // The recorder subscribes before it says so; the replay then waits for the horizon
    // manager and optimizer itself (`--wait-for-subscribers`).
    recorder.wait_for_stderr("recording ", std::time::Duration::from_secs(60));
    let optimizer = node(&["node", "optimizer", "--connect", hub, "--listen", &own]);
    let horizon = node(&[
        "node",
        "horizon",
        "--connect",
        hub,
        "--listen",
        &own,
        "--budget-evals",
        "300",
    ]);
    let replay = node(&[
        "node",
        "replay",
        "--connect",
        hub,
        "--listen",
        &own,
        "--replay",
        DAY,
        "--until",
        "2400",
    ]);
    for (name, child) in [
        ("replay", replay),
        ("horizon", horizon),
        ("optimizer", optimizer),
        ("recorder", recorder),
    ] {
        let out = child.wait_with_output();
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // The same decisions as in one process.
    let single = path(&dir, "single.mcap");
    run(DAY, &single, "2400", &[]);
    let decisions = |file: &str| -> Vec<(i64, Vec<SlotSpec>)> {
        Recorded::read(file)
            .all::<RecommendedSchedule>("schedule/recommended")
            .into_iter()
            .map(|r| (r.window_index, r.slots))
            .collect()
    };
    let (d, s) = (decisions(&record), decisions(&single));
    assert!(!d.is_empty());
    assert_eq!(d, s);
    let rec = Recorded::read(&record);
    assert_checker_clean(&rec);
    assert_eq!(
        rec.count("flight-arrival"),
        Recorded::read(&single).count("flight-arrival")
    );
}

#[test]
fn the_nodes_as_separate_processes_give_the_same_recording() {
    the_nodes_as_processes_match_one_run(&format!("tcp/127.0.0.1:{}", free_port()), &[]);
}

#[test]
fn the_nodes_on_the_secure_bus_give_the_same_decisions() {
    let certs = tempfile::tempdir().unwrap();
    let dir = common::certificates(certs.path());
    the_nodes_as_processes_match_one_run(
        &format!("tls/localhost:{}", free_port()),
        &["--secure", &dir],
    );
}

/// A `rosa node study-worker` that has said it is ready, with its zenoh id and the rest of
/// its log as it comes.
struct StudyWorker {
    child: std::process::Child,
    id: String,
    log: std::sync::mpsc::Receiver<String>,
}

fn study_worker(bus: &[&str]) -> StudyWorker {
    let mut child = spawn(&[&["node", "study-worker"][..], bus].concat());
    let mut stderr = std::io::BufReader::new(child.stderr.take().unwrap());
    // zenoh may log a warning first (e.g. its scouting delay on a loaded machine); the
    // ready line comes among the first few.
    let mut seen = Vec::new();
    let id = loop {
        let mut line = String::new();
        let read = std::io::BufRead::read_line(&mut stderr, &mut line).unwrap();
        let ready = line
            .trim()
            .strip_prefix("study worker ")
            .and_then(|l| l.strip_suffix(" ready"));
        if let Some(id) = ready {
            break id.to_owned();
        }
        seen.push(line);
        assert!(read > 0 && seen.len() < 20, "no ready line: {seen:?}");
    };
    // Keep draining its log so it never blocks on a full pipe.
    let (tx, log) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::BufRead::lines(stderr) {
            let Ok(line) = line else { break };
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    StudyWorker { child, id, log }
}

impl StudyWorker {
    /// Gone at once (SIGKILL), as a crashed machine.
    fn kill(self) {
        drop(self);
    }

    /// Ctrl-C, then what it reports of its jobs.
    fn stop(mut self) -> serde_json::Value {
        let pid = self.child.id().to_string();
        assert!(
            Command::new("kill")
                .args(["-INT", &pid])
                .status()
                .unwrap()
                .success()
        );
        let mut out = String::new();
        std::io::Read::read_to_string(&mut self.child.stdout.take().unwrap(), &mut out).unwrap();
        assert!(
            self.child.wait().unwrap().success(),
            "the worker did not stop cleanly"
        );
        serde_json::from_str(&out).unwrap()
    }
}

/// A test that fails leaves no worker behind.
impl Drop for StudyWorker {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// `rosa bench study` as the coordinator (`STUDY` and `extra`): `on_line` sees each line of
/// its log as it comes. Returns the whole log and the output.
fn coordinate(extra: &[&str], mut on_line: impl FnMut(&str)) -> (String, std::process::Output) {
    let mut coordinator = spawn(&[&STUDY[..], extra].concat());
    let mut log = std::io::BufReader::new(coordinator.stderr.take().unwrap());
    let (mut said, mut line) = (String::new(), String::new());
    while std::io::BufRead::read_line(&mut log, &mut line).unwrap() > 0 {
        said.push_str(&line);
        on_line(line.trim());
        line.clear();
    }
    (said, coordinator.wait_with_output().unwrap())
}

const STUDY: [&str; 11] = [
    "bench",
    "study",
    "--scenarios",
    "1,3",
    "--seeds",
    "2",
    "--budget-evals",
    "2000",
    "--reps",
    "10",
    "--json",
];

#[test]
fn the_study_shared_by_workers_on_the_bus_is_the_study_run_here_even_when_one_dies() {
    let hub = format!("tcp/127.0.0.1:{}", free_port());
    let mut workers = vec![study_worker(&["--listen", &hub])];
    for _ in 0..2 {
        workers.push(study_worker(&["--connect", &hub]));
    }
    // Kill the worker given the first job as soon as it is handed out.
    let mut killed = None;
    let (said, out) = coordinate(&["--workers", "3", "--connect", &hub], |line| {
        if let Some(id) = line.strip_prefix("scenario 1 seed 1 → ")
            && killed.is_none()
        {
            let k = workers.iter().position(|w| w.id == id).unwrap();
            workers.remove(k).kill();
            killed = Some(id.to_owned());
        }
    });
    let shared = study_rows(&out);
    let killed = killed.expect("the first job was handed out");
    assert!(
        said.contains(&format!("worker {killed} lost"))
            && said.contains("scenario 1 seed 1 goes to another"),
        "{said}"
    );
    // Every job was done by a survivor, and both survivors worked.
    let done: Vec<&str> = said.lines().filter(|l| l.contains(" done by ")).collect();
    assert_eq!(done.len(), 4, "{said}");
    assert!(done.iter().all(|l| !l.contains(&killed)), "{said}");
    let reports: Vec<serde_json::Value> = workers.into_iter().map(StudyWorker::stop).collect();
    assert_eq!(
        reports
            .iter()
            .map(|r| r["done"].as_u64().unwrap())
            .sum::<u64>(),
        4
    );
    assert!(
        reports.iter().all(|r| r["done"].as_u64().unwrap() >= 1),
        "{reports:?}"
    );
    // The same numbers as the study run in this process.
    assert_eq!(shared, study_rows(&rosa(&STUDY)));
}

#[test]
fn the_study_on_the_secure_bus_is_the_study_run_here() {
    let certs = tempfile::tempdir().unwrap();
    let dir = common::certificates(certs.path());
    let hub = format!("tls/localhost:{}", free_port());
    let worker = study_worker(&["--listen", &hub, "--secure", &dir]);
    let (said, out) = coordinate(
        &[
            "--workers",
            "1",
            "--connect",
            &hub,
            "--listen",
            "tls/localhost:0",
            "--secure",
            &dir,
        ],
        |_| {},
    );
    assert_eq!(said.matches(" done by ").count(), 4, "{said}");
    assert_eq!(worker.stop()["done"].as_u64(), Some(4));
    assert_eq!(study_rows(&out), study_rows(&rosa(&STUDY)));
}

#[test]
fn a_study_left_without_workers_waits_for_the_next_one_to_come_up() {
    let (first_hub, hub) = (
        format!("tcp/127.0.0.1:{}", free_port()),
        format!("tcp/127.0.0.1:{}", free_port()),
    );
    let mut first = Some(study_worker(&["--listen", &first_hub]));
    let mut second = None;
    let (said, out) = coordinate(
        &["--workers", "1", "--connect", &first_hub, "--listen", &hub],
        |line| {
            if line.contains(" → ")
                && let Some(w) = first.take()
            {
                w.kill();
                second = Some(study_worker(&["--connect", &hub]));
            }
        },
    );
    let second = second.expect("a job was handed out");
    assert!(
        said.contains(&format!("study worker {} joined", second.id)),
        "{said}"
    );
    let done: Vec<&str> = said.lines().filter(|l| l.contains(" done by ")).collect();
    assert_eq!(done.len(), 4, "{said}");
    let by_second = format!("done by {} in", second.id);
    assert!(done.iter().all(|l| l.contains(&by_second)), "{said}");
    assert_eq!(second.stop()["done"], 4);
    assert_eq!(study_rows(&out), study_rows(&rosa(&STUDY)));
}

#[test]
fn a_study_worker_stopped_mid_job_leaves_it_at_once() {
    let hub = format!("tcp/127.0.0.1:{}", free_port());
    let worker = study_worker(&["--listen", &hub]);
    // A job of half a minute or more: stopping must not wait for it.
    let mut coordinator = spawn(&[
        "bench",
        "study",
        "--scenarios",
        "1",
        "--seeds",
        "1",
        "--budget-evals",
        "100000",
        "--reps",
        "10",
        "--workers",
        "1",
        "--connect",
        &hub,
    ]);
    let mut log = std::io::BufReader::new(coordinator.stderr.take().unwrap());
    let mut line = String::new();
    while !line.contains(" → ") {
        line.clear();
        assert!(std::io::BufRead::read_line(&mut log, &mut line).unwrap() > 0);
    }
    // Once the worker has the job in hand.
    let started = worker
        .log
        .recv_timeout(std::time::Duration::from_secs(60))
        .unwrap();
    assert!(started.contains("scenario 1 seed 1 started"), "{started}");
    let report = worker.stop();
    assert_eq!(report["abandoned"], 1, "{report}");
    assert_eq!(report["done"], 0, "{report}");
    // The coordinator saw its worker go.
    line.clear();
    std::io::BufRead::read_line(&mut log, &mut line).unwrap();
    assert!(line.contains("lost"), "{line}");
    coordinator.kill().unwrap();
    coordinator.wait().unwrap();
}

#[test]
fn a_study_worker_refuses_bad_jobs_with_the_reason_and_keeps_serving() {
    use rosa_bus::messages::{Header, StudyJob, StudyRefused};
    let hub = format!("tcp/127.0.0.1:{}", free_port());
    let worker = study_worker(&["--listen", &hub]);
    let config = rosa_stream::config::RosaConfig::default();
    let keys = Keys::new(&config.traffic.airport);
    let (airport_toml, airport_file) = config.airport_text("iad", None).unwrap();
    let job = StudyJob {
        header: Header::at(0),
        job: 7,
        config: config.core.clone(),
        airport_toml,
        airport_file,
        config_digest: "0000000000000000".into(),
        scenario: 1,
        seed: 1,
        replications: 10,
        budget: rosa_core::optimizer::SearchBudget {
            evaluations: Some(100),
            wall_ms: None,
        },
    };
    let refusals = tokio::runtime::Runtime::new().unwrap().block_on(async {
        let bus = rosa_bus::BusConfig {
            connect: vec![hub.clone()],
            ..Default::default()
        };
        let session = rosa_nodes::session::open(&bus, "study").await.unwrap();
        let mut refusals = Vec::new();
        for payload in [b"not a job".to_vec(), encode(&job)] {
            let replies = session
                .get(keys.study_worker(&worker.id).as_str())
                .payload(payload)
                .timeout(std::time::Duration::from_secs(60))
                .await
                .unwrap();
            let reply = replies.recv_async().await.unwrap();
            let err = reply.result().expect_err("the job is refused");
            refusals.push(decode::<StudyRefused>(&err.payload().to_bytes()).unwrap());
        }
        session.close().await.unwrap();
        refusals
    });
    assert_eq!(refusals[0].job, None);
    assert!(
        refusals[0].reason.contains("not a study job"),
        "{:?}",
        refusals[0]
    );
    assert_eq!(refusals[1].job, Some(7));
    assert!(
        refusals[1].reason.contains("did not arrive intact"),
        "{:?}",
        refusals[1]
    );
    assert!(refusals.iter().all(|r| r.worker == worker.id));
    // And its log says so.
    let logged: Vec<String> = (0..3)
        .map(|_| {
            worker
                .log
                .recv_timeout(std::time::Duration::from_secs(10))
                .unwrap()
        })
        .collect();
    assert!(
        logged[0].starts_with("a request refused: not a study job"),
        "{logged:?}"
    );
    assert!(
        logged[1].starts_with("job 7: scenario 1 seed 1 started"),
        "{logged:?}"
    );
    assert!(
        logged[2].starts_with("job 7 refused: the job's configuration did not arrive intact"),
        "{logged:?}"
    );
    // Still serving: a real study goes through it.
    let out = rosa(&[
        "bench",
        "study",
        "--scenarios",
        "2",
        "--seeds",
        "1",
        "--budget-evals",
        "100",
        "--reps",
        "4",
        "--json",
        "--workers",
        "1",
        "--connect",
        &hub,
    ]);
    assert_eq!(json(&out).as_array().unwrap().len(), 7);
    // Asking for more workers than there are says so.
    let e = refused_or_failed(&[
        "bench",
        "study",
        "--seeds",
        "1",
        "--workers",
        "2",
        "--wait-for-workers",
        "1",
        "--connect",
        &hub,
    ]);
    assert!(e.contains("1 of the 2 study workers"), "{e}");
    let report = worker.stop();
    assert_eq!(report["done"], 1);
    assert_eq!(report["refused"], 2);
}

/// Runs the binary expecting failure; returns what it said.
fn refused_or_failed(args: &[&str]) -> String {
    let o = rosa(args);
    assert!(!o.status.success(), "{args:?} succeeded");
    stderr(&o)
}

#[test]
fn a_recorder_dropped_without_stop_still_finishes_its_file() {
    // A node that ends early (an error, a panic unwinding) drops its recorder: the file
    // must still have its summary and index, and what was received.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("dropped.mcap");
    let keys = Keys::new(&format!("drop{}", std::process::id()));
    tokio::runtime::Runtime::new().unwrap().block_on(async {
        let session = rosa_nodes::session::open(&rosa_bus::BusConfig::default(), "recorder")
            .await
            .unwrap();
        let recorder = rosa_nodes::recorder::Recorder::start(
            &session,
            &keys,
            &file,
            BTreeMap::new(),
            std::time::Duration::from_secs(60),
        )
        .await
        .unwrap();
        for k in 0..5 {
            let tick = ClockTick {
                header: Header::at(k),
                final_tick: false,
            };
            rosa_nodes::session::publish(&session, &keys.key(Topic::Clock), encode(&tick))
                .await
                .unwrap();
        }
        drop(recorder);
        // Complete at once: the drop finished the file (not a writer thread left behind,
        // which a process exiting now would cut off).
        let bytes = std::fs::read(&file).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
        assert_eq!(summary.stats.unwrap().message_count, 5);
        session.close().await.unwrap();
    });
    let info = json(&rosa(&["info", file.to_str().unwrap(), "--json"]));
    assert_eq!(info["complete"], true, "{info}");
    assert_eq!(info["messages"], 5);
}

#[test]
fn the_recorder_takes_everything_a_publisher_in_another_process_sends() {
    // The recorder's queue is bounded: a publisher faster than the disk is held back over
    // the link (blocking congestion control), and nothing is lost.
    let dir = tempfile::tempdir().unwrap();
    let out = path(&dir, "bench.mcap");
    let o = rosa(&[
        "bench",
        "recorder",
        "--remote",
        "--messages",
        "50000",
        "--out",
        &out,
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = json(&o);
    assert_eq!(r["sent"], 50_000);
    assert_eq!(r["recorded"], 50_000);
    assert_eq!(r["lost"], 0);
    let info = json(&rosa(&["info", &out, "--json"]));
    assert_eq!(info["messages"], 50_000);
    assert_eq!(info["complete"], true);
}

#[test]
fn a_supervisor_sets_the_runway_configuration_on_the_bus_and_it_is_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("flow.mcap");
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let recorder = recorder_node(&endpoint, &rec, &[]);
    let sent = json(&rosa(&[
        "runway-config",
        "north-west",
        "--at",
        "2026-12-14T17:30:00Z",
        "--reason",
        "wind 310/18",
        "--connect",
        &endpoint,
    ]));
    assert_eq!(sent["configuration"], "north-west");
    recorder.interrupt();
    let out = recorder.wait_with_output();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let changes: Vec<RunwayConfigChange> = RecordingReader::open(&rec)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.key == "rosa/iad/runway-config")
        .map(|m| decode(&m.data).unwrap())
        .collect();
    assert_eq!(changes.len(), 1);
    assert_eq!(changes[0].configuration, "north-west");
    assert_eq!(changes[0].effective_ms, 1_797_269_400_000);
    assert_eq!(changes[0].reason, "wind 310/18");
    assert_eq!(changes[0].source, "supervisor");
    // What the nodes would refuse is refused before the bus (exit 2, saying why).
    let said = refused(&["runway-config", "west", "--at", "2026-12-14T17:30:00Z"]);
    assert!(
        said.contains("no such configuration") && said.contains("north-west"),
        "{said}"
    );
    let said = refused(&["runway-config", "north", "--at", "half past five"]);
    assert!(said.contains("--at half past five"), "{said}");
}

#[test]
fn a_supervisor_reports_a_disruption_on_the_bus_and_it_is_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("closed.mcap");
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let recorder = recorder_node(&endpoint, &rec, &[]);
    let sent = json(&rosa(&[
        "disrupt",
        "--connect",
        &endpoint,
        "close",
        "19C",
        "--from",
        "2026-12-14T17:30:00Z",
        "--until",
        "2026-12-14T17:50:00Z",
        "--reason",
        "snow clearing",
    ]));
    assert_eq!(sent["event"]["runway-closure"]["runway"], "19C");
    recorder.interrupt();
    let out = recorder.wait_with_output();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let recorded: Vec<rosa_bus::messages::Disruption> = RecordingReader::open(&rec)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.key == "rosa/iad/disruptions")
        .map(|m| decode(&m.data).unwrap())
        .collect();
    assert_eq!(recorded.len(), 1);
    assert_eq!(
        recorded[0].event,
        rosa_bus::messages::DisruptionEvent::RunwayClosure {
            runway: "19C".into(),
            from_ms: 1_797_269_400_000,
            until_ms: 1_797_270_600_000,
        }
    );
    assert_eq!(
        (recorded[0].reason.as_str(), recorded[0].source.as_str()),
        ("snow clearing", "supervisor")
    );
    // What can be known wrong here is refused before the bus (exit 2, saying why).
    let said = refused(&[
        "disrupt",
        "close",
        "19X",
        "--from",
        "2026-12-14T17:30:00Z",
        "--until",
        "2026-12-14T17:50:00Z",
    ]);
    assert!(said.contains("no such runway end"), "{said}");
    let said = refused(&[
        "disrupt",
        "close",
        "19C",
        "--from",
        "2026-12-14T17:30:00Z",
        "--until",
        "2026-12-14T17:00:00Z",
    ]);
    assert!(said.contains("before --from"), "{said}");
    let said = refused(&["disrupt", "priority", "A0001", "--level", "vip"]);
    assert!(said.contains("vip"), "{said}");
}
