//! `rosa export FILE --format jsonl|csv`: decoded messages for people who use other tools.
//! JSONL: one object per message (`topic`, `log_time_ns`, `publish_time_ns`, `message`);
//! CSV: one row per message (`topic`, times, `type`, `flight_id`, `window`, `json`) — and one
//! row per slot for recommended schedules, so a spreadsheet gets the schedule directly.

use serde_json::{Value, json};

use crate::audit::read::Loaded;
use crate::bus::Keys;
use crate::bus::keys::Topic;
use crate::bus::messages::*;

fn decoded(topic: Topic, data: &[u8]) -> Result<Value, String> {
    fn as_json<T: serde::de::DeserializeOwned + serde::Serialize>(
        data: &[u8],
    ) -> Result<Value, String> {
        crate::bus::decode::<T>(data)
            .map(|m| serde_json::to_value(m).expect("messages serialise"))
            .map_err(|e| e.to_string())
    }
    match topic {
        Topic::FlightArrival => as_json::<FlightAnnouncement>(data),
        Topic::FlightUpdate => as_json::<FlightUpdate>(data),
        Topic::FlightCancel => as_json::<FlightCancellation>(data),
        Topic::Window => as_json::<SealedWindow>(data),
        Topic::Recommended => as_json::<RecommendedSchedule>(data),
        Topic::Pareto => as_json::<ParetoSet>(data),
        Topic::Errors => as_json::<Rejected>(data),
        Topic::Clock => as_json::<ClockTick>(data),
        Topic::Feed => as_json::<FeedBatch>(data),
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

/// Writes the export to `out`; `topics` (suffixes) filters, empty = all.
pub fn export(
    loaded: &Loaded,
    csv: bool,
    topics: &[String],
    out: &mut dyn std::io::Write,
) -> std::io::Result<usize> {
    let keys = Keys::new(crate::audit::airport_of(loaded).as_deref().unwrap_or("iad"));
    let mut n = 0;
    if csv {
        writeln!(
            out,
            "topic,log_time_ns,publish_time_ns,type,flight_id,window,runway,position,time_ms,json"
        )?;
    }
    for e in &loaded.entries {
        let topic = keys.topic_of(&e.channel.topic);
        if !topics.is_empty() && !topic.is_some_and(|t| topics.iter().any(|x| x == t.suffix())) {
            continue;
        }
        let message = match topic {
            Some(t) => decoded(t, &e.data).unwrap_or_else(|err| {
                json!({ "undecodable": err, "raw_hex": e.data.iter().map(|b| format!("{b:02x}")).collect::<String>() })
            }),
            None => json!({ "raw_hex": e.data.iter().map(|b| format!("{b:02x}")).collect::<String>() }),
        };
        n += 1;
        if !csv {
            let line = json!({
                "topic": e.channel.topic,
                "log_time_ns": e.log_time_ns,
                "publish_time_ns": e.publish_time_ns,
                "message": message,
            });
            writeln!(out, "{line}")?;
            continue;
        }
        let ty = topic.map_or("unknown", |t| {
            t.type_name().rsplit("::").next().unwrap_or("")
        });
        let window = message
            .get("window_index")
            .or_else(|| message.get("index"))
            .map(|v| v.to_string())
            .unwrap_or_default();
        let flight = message
            .get("flight_id")
            .and_then(Value::as_str)
            .unwrap_or_default()
            .to_owned();
        let head = format!(
            "{},{},{},{ty}",
            csv_field(&e.channel.topic),
            e.log_time_ns,
            e.publish_time_ns
        );
        match message.get("slots").and_then(Value::as_array) {
            Some(slots) if topic == Some(Topic::Recommended) => {
                for s in slots {
                    writeln!(
                        out,
                        "{head},{},{window},{},{},{},",
                        csv_field(s["flight_id"].as_str().unwrap_or_default()),
                        csv_field(s["runway"].as_str().unwrap_or_default()),
                        s["position"],
                        s["time_ms"]
                    )?;
                }
            }
            _ => writeln!(
                out,
                "{head},{},{window},,,,{}",
                csv_field(&flight),
                csv_field(&message.to_string())
            )?,
        }
    }
    Ok(n)
}
