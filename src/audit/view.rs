//! `rosa export FILE --format mcap-json --out VIEW.mcap`: a recording that Foxglove and other
//! MCAP viewers can open. rosa records bincode, which no viewer decodes; the view holds
//!
//! - every recorded message on its own topic, JSON-encoded, with the JSON Schema of its type
//!   (`jsonschema` schema encoding, generated from the Rust types), same log and publish
//!   times and sequence numbers;
//! - `rosa/<airport>/tracks/<icao24>`: every aircraft position of the recorded surveillance
//!   feed (`feed/raw`) as a `foxglove.LocationFix`, so a map panel draws the traffic;
//! - `rosa/<airport>/schedule/table`: each recommended schedule as rows a table panel shows
//!   (flight, callsign, class, runway, slot time in UTC, lead, delay against target);
//! - `rosa/<airport>/undecodable`: what did not decode (recorded bad input, other
//!   programs' messages), with the reason and the raw bytes in hex, so nothing is lost;
//! - the recording's metadata records, and a `rosa-view` record saying what it was made from.
//!
//! Derived messages (tracks, tables) take the log time of the message they come from. The
//! file is written in log-time order.

use std::collections::{BTreeMap, HashMap};
use std::io::BufWriter;
use std::path::Path;

use serde::Serialize;
use serde_json::{Value, json};

use crate::audit::read::{Entry, Loaded};
use rosa_bus::Keys;
use rosa_bus::keys::Topic;
use rosa_bus::messages::{FeedBatch, PlanningWindow, RecommendedSchedule};
use rosa_core::utc::format_utc;
use rosa_stream::adapters::snapshot::RepeatFilter;
use rosa_stream::adapters::{FeedFormat, Observation, Parsed, icao_hex};

/// What the view holds.
#[derive(Debug, Clone, Default, Serialize)]
pub struct ViewExport {
    pub input: String,
    pub output: String,
    /// Recorded messages written as JSON.
    pub messages: usize,
    pub channels: usize,
    /// Aircraft positions on `tracks/…`, and the aircraft that have one.
    pub track_points: usize,
    pub aircraft: usize,
    /// Recommended schedules written as tables.
    pub tables: usize,
    /// Messages kept on `undecodable` (recorded bad input, unknown topics).
    pub undecodable: usize,
    /// Feed lines no position came from (status lines, refused lines).
    pub feed_lines_without_position: u64,
    /// The SBS clock offset the feed lines were read with, and where it came from.
    pub sbs_utc_offset_minutes: i32,
    pub sbs_offset_from: &'static str,
    /// The input was damaged: what was exported precedes this.
    pub damage: Option<String>,
}

/// The view could not be written (an I/O failure; the MCAP writer's errors included).
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct ViewError {
    pub path: String,
    pub source: std::io::Error,
}

/// A channel of the view.
struct ViewChannel {
    topic: String,
    schema_name: String,
    schema: Value,
    metadata: BTreeMap<String, String>,
}

/// One message of the view on channel `channel` (an index into the channel list).
struct ViewMessage {
    channel: usize,
    log_time_ns: u64,
    publish_time_ns: u64,
    sequence: u32,
    /// The JSON text.
    data: Vec<u8>,
}

#[derive(Default)]
struct View {
    channels: Vec<ViewChannel>,
    by_topic: HashMap<String, usize>,
    messages: Vec<ViewMessage>,
}

impl View {
    fn channel(&mut self, topic: &str, make: impl FnOnce() -> ViewChannel) -> usize {
        if let Some(&i) = self.by_topic.get(topic) {
            return i;
        }
        self.channels.push(make());
        self.by_topic
            .insert(topic.to_owned(), self.channels.len() - 1);
        self.channels.len() - 1
    }

    /// A message (JSON text) at the times of `e`.
    fn push(&mut self, channel: usize, e: &Entry, data: Vec<u8>) {
        self.messages.push(ViewMessage {
            channel,
            log_time_ns: e.log_time_ns,
            publish_time_ns: e.publish_time_ns,
            sequence: e.sequence,
            data,
        });
    }
}

/// JSON text of a value, its fields in the order its type declares them.
fn json_of<T: Serialize>(value: &T) -> Vec<u8> {
    serde_json::to_vec(value).expect("view messages serialise")
}

/// Writes the view of `loaded` to `output`; `topics` (suffixes) filters the recorded topics,
/// empty = all (tracks come with `feed/raw`, tables with `schedule/recommended`).
pub fn export_view(
    loaded: &Loaded,
    topics: &[String],
    output: &Path,
) -> Result<ViewExport, ViewError> {
    let airport = crate::audit::airport_of(loaded).unwrap_or_else(|| "iad".into());
    let keys = Keys::new(&airport);
    let (sbs_offset, offset_from) = sbs_offset(loaded);
    let mut summary = ViewExport {
        input: loaded.path.clone(),
        output: output.display().to_string(),
        sbs_utc_offset_minutes: sbs_offset,
        sbs_offset_from: offset_from,
        damage: loaded.damage.clone(),
        ..ViewExport::default()
    };
    let mut view = View::default();
    let mut tracks = Tracks::new(sbs_offset);
    let mut windows: HashMap<i64, PlanningWindow> = HashMap::new();
    let wanted = |t: Topic| topics.is_empty() || topics.iter().any(|x| x == t.suffix());
    for e in &loaded.entries {
        let topic = keys.topic_of(&e.channel.topic);
        if topic.is_some_and(|t| !wanted(t)) {
            continue;
        }
        let Some(t) = topic else {
            undecodable(&mut view, &keys, e, "not a rosa topic of this airport");
            summary.undecodable += 1;
            continue;
        };
        // Decoded once: the topics views are derived from as their types, the rest as JSON.
        let decoded = match t {
            Topic::Feed => rosa_bus::decode::<FeedBatch>(&e.data).map(|batch| {
                tracks.batch(&batch, e, &keys, &mut view);
                json_of(&batch)
            }),
            Topic::Window => rosa_bus::decode::<PlanningWindow>(&e.data).map(|w| {
                let json = json_of(&w);
                windows.insert(w.index, w);
                json
            }),
            Topic::Recommended => rosa_bus::decode::<RecommendedSchedule>(&e.data).map(|r| {
                let table = schedule_table(&r, windows.get(&r.window_index));
                let topic = keys.under("schedule/table");
                let ch = view.channel(&topic, || table_channel(&topic));
                view.push(ch, e, json_of(&table));
                summary.tables += 1;
                json_of(&r)
            }),
            _ => rosa_bus::json::json_bytes(t, &e.data),
        };
        match decoded {
            Ok(message) => {
                let ch = view.channel(&e.channel.topic, || recorded_channel(t, e));
                view.push(ch, e, message);
                summary.messages += 1;
            }
            Err(err) => {
                undecodable(&mut view, &keys, e, &err.to_string());
                summary.undecodable += 1;
            }
        }
    }
    summary.track_points = tracks.points;
    summary.aircraft = view
        .channels
        .iter()
        .filter(|c| c.schema_name == LOCATION_FIX)
        .count();
    summary.feed_lines_without_position = tracks.lines_without_position;
    summary.channels = view.channels.len();
    write(loaded, &view, output, &summary)?;
    Ok(summary)
}

/// The SBS clock's offset from UTC the recording's adapter used (its recorded config), else 0.
fn sbs_offset(loaded: &Loaded) -> (i32, &'static str) {
    match rosa_stream::recorded_config::load(&loaded.metadata) {
        Some(Ok(recorded)) => (
            recorded.config.adapter.sbs_utc_offset_minutes,
            "the recorded configuration",
        ),
        _ => (0, "no recorded configuration: UTC assumed"),
    }
}

fn recorded_channel(topic: Topic, e: &Entry) -> ViewChannel {
    let mut metadata = e.channel.metadata.clone();
    metadata.insert(
        "recorded_encoding".into(),
        e.channel.message_encoding.clone(),
    );
    ViewChannel {
        topic: e.channel.topic.clone(),
        schema_name: topic.type_name().to_owned(),
        schema: rosa_bus::json::json_schema(topic),
        metadata,
    }
}

fn undecodable(view: &mut View, keys: &Keys, e: &Entry, reason: &str) {
    let topic = keys.under("undecodable");
    let ch = view.channel(&topic, || ViewChannel {
        topic: topic.clone(),
        schema_name: "rosa.Undecodable".into(),
        schema: json!({
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": "rosa.Undecodable",
            "description": "A recorded message that does not decode: where it was recorded, why, and its bytes.",
            "type": "object",
            "properties": {
                "topic": { "type": "string", "description": "The topic it was recorded on." },
                "schema": { "type": ["string", "null"], "description": "The schema the recording named." },
                "reason": { "type": "string" },
                "raw_hex": { "type": "string", "pattern": "^([0-9a-f]{2})*$" }
            },
            "required": ["topic", "schema", "reason", "raw_hex"],
            "additionalProperties": false
        }),
        metadata: BTreeMap::new(),
    });
    let raw_hex: String = e.data.iter().map(|b| format!("{b:02x}")).collect();
    let schema = e.channel.schema.as_ref().map(|s| s.name.clone());
    view.push(
        ch,
        e,
        json_of(&Undecodable {
            topic: &e.channel.topic,
            schema,
            reason,
            raw_hex,
        }),
    );
}

#[derive(Serialize)]
struct Undecodable<'a> {
    topic: &'a str,
    schema: Option<String>,
    reason: &'a str,
    raw_hex: String,
}

/// `{sec, nsec}` of epoch milliseconds (Foxglove's time).
#[derive(Serialize)]
struct Stamp {
    sec: i64,
    nsec: i64,
}

impl Stamp {
    fn of(ms: i64) -> Stamp {
        Stamp {
            sec: ms.div_euclid(1000),
            nsec: ms.rem_euclid(1000) * 1_000_000,
        }
    }
}

#[derive(Serialize)]
struct LocationFix {
    timestamp: Stamp,
    frame_id: String,
    latitude: f64,
    longitude: f64,
    altitude: f64,
    position_covariance: [f64; 9],
    position_covariance_type: u8,
}

/// The aircraft positions of the recorded feed batches.
struct Tracks {
    sbs_offset: i32,
    repeats: RepeatFilter,
    /// Per aircraft: its last callsign and altitude (SBS lines carry them apart from positions).
    aircraft: HashMap<u32, (Option<String>, Option<f64>)>,
    points: usize,
    lines_without_position: u64,
}

const METRES_PER_FOOT: f64 = 0.3048;

impl Tracks {
    fn new(sbs_offset: i32) -> Tracks {
        Tracks {
            sbs_offset,
            repeats: RepeatFilter::default(),
            aircraft: HashMap::new(),
            points: 0,
            lines_without_position: 0,
        }
    }

    fn batch(&mut self, batch: &FeedBatch, e: &Entry, keys: &Keys, view: &mut View) {
        let format = FeedFormat::of_adapter(&batch.adapter);
        let Some(format) = format else {
            self.lines_without_position += batch.lines.len() as u64;
            return;
        };
        for line in &batch.lines {
            let observations = match format.parse(line, self.sbs_offset) {
                Ok(Parsed::Observation(o)) => vec![o],
                Ok(Parsed::Snapshot(s)) => self.repeats.new_reports(s).0,
                Ok(Parsed::Nothing) | Err(_) => Vec::new(),
            };
            let mut positions = 0;
            for o in &observations {
                positions += usize::from(self.observe(o, e, keys, view));
            }
            if positions == 0 {
                self.lines_without_position += 1;
            }
        }
    }

    /// Writes `o` as a location fix if it has a position.
    fn observe(&mut self, o: &Observation, e: &Entry, keys: &Keys, view: &mut View) -> bool {
        let known = self.aircraft.entry(o.icao24).or_default();
        if o.callsign.is_some() {
            known.0.clone_from(&o.callsign);
        }
        if o.altitude_ft.is_some() {
            known.1 = o.altitude_ft;
        }
        let (Some(lat), Some(lon)) = (o.lat, o.lon) else {
            return false;
        };
        let hex = icao_hex(o.icao24);
        let frame = known.0.clone().unwrap_or_else(|| hex.clone());
        let altitude_m = known.1.unwrap_or(0.0) * METRES_PER_FOOT;
        let topic = keys.under(&format!("tracks/{hex}"));
        let ch = view.channel(&topic, || ViewChannel {
            topic: topic.clone(),
            schema_name: LOCATION_FIX.into(),
            schema: location_fix_schema(),
            metadata: BTreeMap::from([("icao24".to_owned(), hex.clone())]),
        });
        let fix = LocationFix {
            timestamp: Stamp::of(o.time_ms),
            frame_id: frame,
            latitude: lat,
            longitude: lon,
            altitude: altitude_m,
            position_covariance: [0.0; 9],
            position_covariance_type: 0,
        };
        view.push(ch, e, json_of(&fix));
        self.points += 1;
        true
    }
}

/// The schema name viewers know a position by.
const LOCATION_FIX: &str = "foxglove.LocationFix";

/// Foxglove's `foxglove.LocationFix`, as its published JSON Schema describes it.
fn location_fix_schema() -> Value {
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "foxglove.LocationFix",
        "description": "An aircraft position from the recorded surveillance feed (altitude: the last barometric altitude it reported, in metres).",
        "type": "object",
        "properties": {
            "timestamp": {
                "type": "object",
                "properties": {
                    "sec": { "type": "integer", "minimum": 0 },
                    "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
                },
                "required": ["sec", "nsec"]
            },
            "frame_id": { "type": "string", "description": "The callsign, else the ICAO 24-bit address." },
            "latitude": { "type": "number", "description": "Degrees" },
            "longitude": { "type": "number", "description": "Degrees" },
            "altitude": { "type": "number", "description": "Metres" },
            "position_covariance": {
                "type": "array", "items": { "type": "number" }, "minItems": 9, "maxItems": 9
            },
            "position_covariance_type": { "type": "integer", "enum": [0, 1, 2, 3] }
        },
        "required": ["timestamp", "frame_id", "latitude", "longitude", "altitude",
                     "position_covariance", "position_covariance_type"]
    })
}

/// A recommended schedule as rows in slot-time order, with what the window said of each
/// flight (callsign, type, class, target).
fn schedule_table(r: &RecommendedSchedule, window: Option<&PlanningWindow>) -> ScheduleTable {
    let flights: HashMap<&str, _> = window
        .map(|w| {
            w.flights
                .iter()
                .map(|f| (f.flight_id.as_str(), f))
                .collect()
        })
        .unwrap_or_default();
    let late: HashMap<&str, &str> = r
        .late
        .iter()
        .map(|l| (l.flight_id.as_str(), l.reason.as_str()))
        .collect();
    let mut slots: Vec<_> = r.slots.iter().collect();
    slots.sort_by(|a, b| (a.time_ms, &a.runway).cmp(&(b.time_ms, &b.runway)));
    let rows = slots
        .iter()
        .map(|s| {
            let f = flights.get(s.flight_id.as_str());
            TableRow {
                time_utc: format_utc(s.time_ms),
                runway: s.runway.clone(),
                position: s.position,
                flight_id: s.flight_id.clone(),
                callsign: f.and_then(|f| f.callsign.clone()),
                icao_type: f.and_then(|f| f.icao_type.clone()),
                wake_class: f.map(|f| f.wake_class.clone()),
                operation: s.operation,
                lead_s: (s.time_ms - r.header.bus_time_ms) as f64 / 1000.0,
                target_utc: f.map(|f| format_utc(f.target_ms)),
                delay_s: f.map(|f| (s.time_ms - f.target_ms) as f64 / 1000.0),
                late: late.get(s.flight_id.as_str()).map(|r| r.to_string()),
                time_ms: s.time_ms,
            }
        })
        .collect();
    let t = r.header.bus_time_ms;
    ScheduleTable {
        timestamp: Stamp::of(t),
        published_utc: format_utc(t),
        window_index: r.window_index,
        method: r.method.clone(),
        flights: r.slots.len(),
        makespan_s: r.objectives.makespan_s,
        fcfs_makespan_s: r.fcfs_objectives.makespan_s,
        revisions: r.revisions,
        rows,
    }
}

/// A recommended schedule as a table (`rosa.ScheduleTable`), columns in reading order.
#[derive(Serialize)]
struct ScheduleTable {
    timestamp: Stamp,
    published_utc: String,
    window_index: i64,
    method: String,
    flights: usize,
    makespan_s: f64,
    fcfs_makespan_s: f64,
    revisions: u32,
    rows: Vec<TableRow>,
}

#[derive(Serialize)]
struct TableRow {
    time_utc: String,
    runway: String,
    position: u32,
    flight_id: String,
    callsign: Option<String>,
    icao_type: Option<String>,
    wake_class: Option<String>,
    operation: rosa_bus::messages::OperationKind,
    lead_s: f64,
    target_utc: Option<String>,
    delay_s: Option<f64>,
    late: Option<String>,
    time_ms: i64,
}

fn table_channel(topic: &str) -> ViewChannel {
    let nullable = |ty: &str| json!({ "type": [ty, "null"] });
    ViewChannel {
        topic: topic.to_owned(),
        schema_name: "rosa.ScheduleTable".into(),
        schema: json!({
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": "rosa.ScheduleTable",
            "description": "A recommended schedule as a table: one row per slot, in slot-time order. Flight details come from the planning window of the same index (null when it is not in the recording).",
            "type": "object",
            "properties": {
                "timestamp": {
                    "type": "object",
                    "properties": { "sec": { "type": "integer" }, "nsec": { "type": "integer" } },
                    "required": ["sec", "nsec"]
                },
                "published_utc": { "type": "string" },
                "window_index": { "type": "integer" },
                "method": { "type": "string" },
                "flights": { "type": "integer", "minimum": 0 },
                "makespan_s": { "type": ["number", "null"] },
                "fcfs_makespan_s": { "type": ["number", "null"] },
                "revisions": { "type": "integer", "minimum": 0 },
                "rows": {
                    "type": "array",
                    "items": {
                        "type": "object",
                        "properties": {
                            "time_utc": { "type": "string" },
                            "runway": { "type": "string" },
                            "position": { "type": "integer", "minimum": 1 },
                            "flight_id": { "type": "string" },
                            "callsign": nullable("string"),
                            "icao_type": nullable("string"),
                            "wake_class": nullable("string"),
                            "operation": { "type": "string", "enum": ["arrival", "departure"] },
                            "lead_s": { "type": "number", "description": "Slot time minus the publication's bus time." },
                            "target_utc": nullable("string"),
                            "delay_s": { "type": ["number", "null"], "description": "Slot time minus the target." },
                            "late": { "type": ["string", "null"], "description": "Why it cannot be served in time, if so." },
                            "time_ms": { "type": "integer" }
                        },
                        "required": ["time_utc", "runway", "position", "flight_id", "callsign",
                                     "icao_type", "wake_class", "operation", "lead_s",
                                     "target_utc", "delay_s", "late", "time_ms"],
                        "additionalProperties": false
                    }
                }
            },
            "required": ["timestamp", "published_utc", "window_index", "method", "flights",
                         "makespan_s", "fcfs_makespan_s", "revisions", "rows"]
        }),
        metadata: BTreeMap::new(),
    }
}

fn write(
    loaded: &Loaded,
    view: &View,
    output: &Path,
    summary: &ViewExport,
) -> Result<(), ViewError> {
    let path = output.display().to_string();
    let werr = |e: String| ViewError {
        path: path.clone(),
        source: std::io::Error::other(e),
    };
    let file = std::fs::File::create(output).map_err(|e| werr(e.to_string()))?;
    let mut writer = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0)
        .profile("")
        .library(format!("rosa {}", env!("CARGO_PKG_VERSION")))
        .create(BufWriter::new(file))
        .map_err(|e| werr(e.to_string()))?;
    loaded
        .write_metadata(&mut writer)
        .map_err(|e| werr(e.to_string()))?;
    let about = BTreeMap::from([
        ("source".to_owned(), loaded.path.clone()),
        ("message_encoding".to_owned(), "json".to_owned()),
        ("schema_encoding".to_owned(), "jsonschema".to_owned()),
        (
            "sbs_utc_offset_minutes".to_owned(),
            format!(
                "{} ({})",
                summary.sbs_utc_offset_minutes, summary.sbs_offset_from
            ),
        ),
        (
            "code_version".to_owned(),
            env!("CARGO_PKG_VERSION").to_owned(),
        ),
    ]);
    writer
        .write_metadata(&mcap::records::Metadata {
            name: "rosa-view".into(),
            metadata: about,
        })
        .map_err(|e| werr(e.to_string()))?;
    let mut ids = Vec::with_capacity(view.channels.len());
    for c in &view.channels {
        let schema = serde_json::to_vec(&c.schema).expect("schemas serialise");
        let schema_id = writer
            .add_schema(&c.schema_name, "jsonschema", &schema)
            .map_err(|e| werr(e.to_string()))?;
        let id = writer
            .add_channel(schema_id, &c.topic, "json", &c.metadata)
            .map_err(|e| werr(e.to_string()))?;
        ids.push(id);
    }
    let mut order: Vec<&ViewMessage> = view.messages.iter().collect();
    order.sort_by_key(|m| m.log_time_ns);
    for m in order {
        writer
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: ids[m.channel],
                    sequence: m.sequence,
                    log_time: m.log_time_ns,
                    publish_time: m.publish_time_ns,
                },
                &m.data,
            )
            .map_err(|e| werr(e.to_string()))?;
    }
    writer.finish().map_err(|e| werr(e.to_string()))?;
    Ok(())
}
