//! Reading a recording whole for the offline tools (`rosa info`, `audit`, `recover`,
//! `export`): every message in file order, the summary and metadata when present, and — for
//! a damaged file — where reading stopped.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// One message with its channel.
#[derive(Debug, Clone)]
pub struct Entry {
    pub channel: Arc<mcap::Channel<'static>>,
    pub log_time_ns: u64,
    pub publish_time_ns: u64,
    pub sequence: u32,
    pub data: Vec<u8>,
}

/// What a file holds.
pub struct Loaded {
    pub path: String,
    pub bytes: u64,
    pub entries: Vec<Entry>,
    pub summary: Option<mcap::Summary>,
    /// Metadata records by name (the last of each name wins).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Why reading stopped early (truncated, corrupt), if it did.
    pub damage: Option<String>,
    /// The file ends with the MCAP footer and magic.
    pub complete: bool,
}

impl Loaded {
    /// Writes this recording's metadata records to another MCAP file (a recovered copy, a
    /// view), so it names its airport, configuration and code version like the original.
    pub fn write_metadata<W: std::io::Write + std::io::Seek>(
        &self,
        writer: &mut mcap::Writer<W>,
    ) -> Result<(), mcap::McapError> {
        for (name, metadata) in &self.metadata {
            writer.write_metadata(&mcap::records::Metadata {
                name: name.clone(),
                metadata: metadata.clone(),
            })?;
        }
        Ok(())
    }
}

/// Reading errors are the recording module's (a file that is missing or not MCAP).
pub type LoadError = rosa_bus::recording::RecordingError;

pub fn load(path: &Path) -> Result<Loaded, LoadError> {
    let shown = path.display().to_string();
    let buf = std::fs::read(path).map_err(|source| LoadError::Io {
        path: shown.clone(),
        source,
    })?;
    load_bytes(&shown, buf)
}

/// The same from bytes already in memory (`label` names them in errors).
pub fn load_bytes(label: &str, buf: Vec<u8>) -> Result<Loaded, LoadError> {
    let shown = label.to_owned();
    if buf.len() < mcap::MAGIC.len() || &buf[..mcap::MAGIC.len()] != mcap::MAGIC {
        return Err(LoadError::NotMcap { path: shown });
    }
    let complete = buf.len() >= 2 * mcap::MAGIC.len() && buf.ends_with(mcap::MAGIC);
    let summary = if complete {
        mcap::Summary::read(&buf).ok().flatten()
    } else {
        None
    };
    let mut damage = None;
    let mut entries = Vec::new();
    let reader = mcap::io::MessageReader::new_with_options(
        std::io::Cursor::new(&buf[..]),
        rosa_bus::recording::reader_options(),
    );
    for m in reader {
        match m {
            Ok(m) => entries.push(Entry {
                channel: m.channel.clone(),
                log_time_ns: m.log_time,
                publish_time_ns: m.publish_time,
                sequence: m.sequence,
                data: m.data.into_owned(),
            }),
            Err(e) => {
                damage = Some(e.to_string());
                break;
            }
        }
    }
    let mut metadata = BTreeMap::new();
    if let Ok(reader) =
        mcap::read::LinearReader::new_with_options(&buf, mcap::read::Options::IgnoreEndMagic.into())
    {
        for record in reader {
            match record {
                Ok(mcap::records::Record::Metadata(m)) => {
                    metadata.insert(m.name.clone(), m.metadata.clone());
                }
                Ok(_) => {}
                Err(_) => break,
            }
        }
    }
    if !complete && damage.is_none() {
        damage = Some("the file has no footer (the recording did not finish)".into());
    }
    Ok(Loaded {
        path: shown,
        bytes: buf.len() as u64,
        entries,
        summary,
        metadata,
        damage,
        complete,
    })
}
