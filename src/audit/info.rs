//! `rosa info FILE.mcap`: what `mcap info` tells (duration, time range, channels with message
//! counts, schemas, compression, chunks, whether the summary is there) and what rosa knows of
//! it (airport, windows, flights, decisions, rejects, config digests, code versions).

use std::collections::BTreeMap;

use serde::Serialize;

use crate::audit::read::Loaded;

#[derive(Debug, Clone, Serialize)]
pub struct ChannelInfo {
    pub topic: String,
    pub schema: Option<String>,
    pub message_encoding: String,
    pub messages: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct Info {
    pub file: String,
    pub bytes: u64,
    pub complete: bool,
    pub damage: Option<String>,
    pub summary_present: bool,
    pub messages: usize,
    pub start_ns: Option<u64>,
    pub end_ns: Option<u64>,
    pub duration_s: f64,
    pub chunks: Option<usize>,
    pub compression: Vec<String>,
    pub channels: Vec<ChannelInfo>,
    pub schemas: Vec<String>,
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    pub rosa: RosaInfo,
}

#[derive(Debug, Clone, Serialize)]
pub struct RosaInfo {
    pub airport: Option<String>,
    pub windows: usize,
    pub flights: usize,
    pub decisions: usize,
    pub rejects: usize,
    pub undecodable: BTreeMap<String, usize>,
    pub config_digests: Vec<String>,
    pub code_versions: Vec<String>,
    pub methods: Vec<String>,
    /// The bus schema versions its rosa channels name.
    pub schema_versions: Vec<String>,
}

pub fn info(loaded: &Loaded) -> Info {
    let mut channels: BTreeMap<String, ChannelInfo> = BTreeMap::new();
    for e in &loaded.entries {
        channels
            .entry(e.channel.topic.clone())
            .or_insert_with(|| ChannelInfo {
                topic: e.channel.topic.clone(),
                schema: e.channel.schema.as_ref().map(|s| s.name.clone()),
                message_encoding: e.channel.message_encoding.clone(),
                messages: 0,
            })
            .messages += 1;
    }
    let start = loaded.entries.iter().map(|e| e.log_time_ns).min();
    let end = loaded.entries.iter().map(|e| e.log_time_ns).max();
    let mut schemas: Vec<String> = channels.values().filter_map(|c| c.schema.clone()).collect();
    schemas.sort();
    schemas.dedup();
    let mut compression: Vec<String> = loaded
        .summary
        .iter()
        .flat_map(|s| s.chunk_indexes.iter().map(|c| c.compression.clone()))
        .map(|c| if c.is_empty() { "none".into() } else { c })
        .collect();
    compression.sort();
    compression.dedup();
    let c = crate::audit::contents(loaded);
    let sorted = |mut v: Vec<String>| {
        v.sort();
        v.dedup();
        v
    };
    let flights: std::collections::HashSet<&str> = c
        .announcements
        .iter()
        .map(|a| a.flight_id.as_str())
        .collect();
    Info {
        file: loaded.path.clone(),
        bytes: loaded.bytes,
        complete: loaded.complete,
        damage: loaded.damage.clone(),
        summary_present: loaded.summary.is_some(),
        messages: loaded.entries.len(),
        start_ns: start,
        end_ns: end,
        duration_s: match (start, end) {
            (Some(a), Some(b)) => (b - a) as f64 / 1e9,
            _ => 0.0,
        },
        chunks: loaded.summary.as_ref().map(|s| s.chunk_indexes.len()),
        compression,
        channels: channels.into_values().collect(),
        schemas,
        metadata: loaded.metadata.clone(),
        rosa: RosaInfo {
            airport: c.airport.clone(),
            windows: c.windows.len(),
            flights: flights.len(),
            decisions: c.decisions.len(),
            rejects: c.rejects.len(),
            undecodable: c.undecodable.clone(),
            config_digests: sorted(
                c.windows
                    .iter()
                    .map(|w| w.config_digest.clone())
                    .chain(
                        c.decisions
                            .iter()
                            .map(|d| d.provenance.config_digest.clone()),
                    )
                    .collect(),
            ),
            code_versions: sorted(
                c.decisions
                    .iter()
                    .map(|d| d.provenance.code_version.clone())
                    .chain(
                        loaded
                            .metadata
                            .get("rosa")
                            .and_then(|m| m.get("code_version").cloned()),
                    )
                    .collect(),
            ),
            methods: sorted(c.decisions.iter().map(|d| d.method.clone()).collect()),
            schema_versions: loaded
                .entries
                .iter()
                .filter_map(|e| e.channel.metadata.get("schema_version").map(String::as_str))
                .collect::<std::collections::BTreeSet<&str>>()
                .into_iter()
                .map(str::to_owned)
                .collect(),
        },
    }
}

pub fn info_text(i: &Info) -> String {
    let time = |ns: Option<u64>| {
        ns.map_or("—".to_string(), |n| {
            rosa_core::utc::format_utc((n / 1_000_000) as i64)
        })
    };
    let mut out = format!(
        "file:        {} ({} bytes)\nstate:       {}\nsummary:     {}\nmessages:    {}\nduration:    {:.1} s\nstart:       {}\nend:         {}\nchunks:      {}\ncompression: {}\n",
        i.file,
        i.bytes,
        match &i.damage {
            None => "complete".to_string(),
            Some(d) => format!("DAMAGED: {d} — run `rosa recover` to rebuild it"),
        },
        if i.summary_present {
            "present (indexed)"
        } else {
            "absent"
        },
        i.messages,
        i.duration_s,
        time(i.start_ns),
        time(i.end_ns),
        i.chunks
            .map_or("unknown (no summary)".into(), |c| c.to_string()),
        if i.compression.is_empty() {
            "unknown".into()
        } else {
            i.compression.join(", ")
        },
    );
    out += "channels:\n";
    for c in &i.channels {
        out += &format!(
            "  {:<34} {:>7} msgs  {}  {}\n",
            c.topic,
            c.messages,
            c.message_encoding,
            c.schema.as_deref().unwrap_or("(no schema)")
        );
    }
    let r = &i.rosa;
    out += &format!(
        "rosa:\n  airport {}\n  windows {} · flights {} · decisions {} · rejects {}\n  methods {}\n  config digests {}\n  code versions {}\n",
        r.airport.as_deref().unwrap_or("unknown"),
        r.windows,
        r.flights,
        r.decisions,
        r.rejects,
        r.methods.join(", "),
        r.config_digests.join(", "),
        r.code_versions.join(", "),
    );
    if !r.schema_versions.is_empty() {
        let unread = |v: &String| !v.parse().is_ok_and(rosa_bus::messages::readable_schema);
        let current = rosa_bus::messages::SCHEMA_VERSION.to_string();
        let note = if r.schema_versions.iter().any(unread) {
            format!(
                " (this build reads {} to {current}: replay or audit it with the build that recorded it)",
                rosa_bus::messages::OLDEST_READABLE_SCHEMA
            )
        } else if r.schema_versions.iter().any(|v| *v != current) {
            format!(" (read as version {current}: fields added since are not recorded)")
        } else {
            String::new()
        };
        out += &format!("  schema versions {}{note}\n", r.schema_versions.join(", "));
    }
    for (topic, n) in &r.undecodable {
        out += &format!("  {n} undecodable message(s) on {topic} (recorded bad input)\n");
    }
    out
}
