//! `rosa export FILE --format jsonl|csv`: decoded messages for people who use other tools.
//! JSONL: one object per message (`topic`, `log_time_ns`, `publish_time_ns`, `message`);
//! CSV: one row per message (`topic`, times, `type`, `flight_id`, `window`, `json`) — and one
//! row per slot for recommended schedules, so a spreadsheet gets the schedule directly.

use serde_json::{Value, json};

use crate::audit::read::Loaded;
use rosa_bus::Keys;
use rosa_bus::keys::Topic;
use rosa_bus::messages::*;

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
            Some(t) => rosa_bus::json::decode_json(t, &e.data).unwrap_or_else(|err| {
                json!({ "undecodable": err.to_string(), "raw_hex": e.data.iter().map(|b| format!("{b:02x}")).collect::<String>() })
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

/// What `export_feed` wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FeedExport {
    pub lines: u64,
    /// Line-number ranges missing between recorded batches (none in a complete recording).
    pub gaps: Vec<(u64, u64)>,
}

/// Why the feed lines cannot be exported.
#[derive(Debug, thiserror::Error)]
pub enum FeedExportError {
    #[error("{path}: a feed batch does not decode: {error}")]
    Undecodable {
        path: String,
        error: rosa_bus::CodecError,
    },
    #[error(
        "{path}: batches of {count} feeds ({feeds}); export one at a time is not supported yet"
    )]
    SeveralFeeds {
        path: String,
        count: usize,
        feeds: String,
    },
    #[error("{0}: no feed/raw messages (not a surveillance feed's recording)")]
    NoFeed(String),
    #[error("writing the feed lines: {0}")]
    Write(#[from] std::io::Error),
}

/// Writes the raw surveillance lines recorded on `feed/raw` back out, in feed order, one per
/// line (`\r\n`-terminated, as SBS servers send them): the adapter's exact input, to run it
/// again. A recording with batches of several feeds names them and writes nothing.
pub fn export_feed(
    loaded: &Loaded,
    out: &mut dyn std::io::Write,
) -> Result<FeedExport, FeedExportError> {
    let keys = Keys::new(crate::audit::airport_of(loaded).as_deref().unwrap_or("iad"));
    let mut batches: Vec<FeedBatch> = Vec::new();
    for e in &loaded.entries {
        if keys.topic_of(&e.channel.topic) == Some(Topic::Feed) {
            let b: FeedBatch =
                rosa_bus::decode(&e.data).map_err(|error| FeedExportError::Undecodable {
                    path: loaded.path.clone(),
                    error,
                })?;
            batches.push(b);
        }
    }
    let feeds: std::collections::BTreeSet<(&str, &str)> = batches
        .iter()
        .map(|b| (b.adapter.as_str(), b.source.as_str()))
        .collect();
    if feeds.len() > 1 {
        return Err(FeedExportError::SeveralFeeds {
            path: loaded.path.clone(),
            count: feeds.len(),
            feeds: feeds
                .iter()
                .map(|(a, s)| format!("{a} from {s}"))
                .collect::<Vec<_>>()
                .join(", "),
        });
    }
    if batches.is_empty() {
        return Err(FeedExportError::NoFeed(loaded.path.clone()));
    }
    batches.sort_by_key(|b| b.first_line);
    let mut next = 1u64;
    let mut gaps = Vec::new();
    let mut lines = 0u64;
    for b in &batches {
        if b.first_line > next {
            gaps.push((next, b.first_line - 1));
        }
        for line in &b.lines {
            write!(out, "{line}\r\n")?;
            lines += 1;
        }
        next = b.first_line + b.lines.len() as u64;
    }
    Ok(FeedExport { lines, gaps })
}
