//! MCAP recordings of the bus: one channel per key expression, message encoding `bincode`,
//! a schema record per message type naming the Rust type and the schema version; log time =
//! when the sample was received, publish time = the message's bus time (nanoseconds).
//! The writer closes a chunk when asked to flush, or once its oldest message is as old as
//! the flush interval, so a crash loses at most what came after the last flush; the reader
//! streams (it never holds a file in memory).

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufReader, BufWriter, Read};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::keys::Topic;
use crate::messages::{OLDEST_READABLE_SCHEMA, SCHEMA_VERSION, readable_schema};

/// Message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "bincode";
/// Encoding of rosa's schema records (their data is a short text naming the type).
pub const SCHEMA_ENCODING: &str = "rosa-serde-bincode2";

#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: not an MCAP file (it does not start with the MCAP magic bytes)")]
    NotMcap { path: String },
    #[error("{path}: {reason}")]
    Mcap { path: String, reason: String },
    #[error(
        "{path}: recorded with bus schema version {found} (channel {channel}); this build reads versions {oldest} to {expected}. Replay or audit it with the rosa build that recorded it; `rosa export --format jsonl` lists its messages with their raw bytes"
    )]
    OtherSchema {
        path: String,
        channel: String,
        found: String,
        oldest: u16,
        expected: u16,
    },
}

/// Refuses a recording whose rosa channels name a schema version this build does not read
/// (its messages would all be rejected one by one); older readable versions are upgraded
/// message by message. `channels`: each channel's topic and
/// metadata; channels without a schema version (raw input) pass.
pub fn check_schema_version<'a>(
    path: &str,
    channels: impl IntoIterator<Item = (&'a str, &'a BTreeMap<String, String>)>,
) -> Result<(), RecordingError> {
    for (topic, metadata) in channels {
        match metadata.get("schema_version") {
            Some(v) if !v.parse::<u16>().is_ok_and(readable_schema) => {
                return Err(RecordingError::OtherSchema {
                    path: path.to_owned(),
                    channel: topic.to_owned(),
                    found: v.clone(),
                    oldest: OLDEST_READABLE_SCHEMA,
                    expected: SCHEMA_VERSION,
                });
            }
            _ => {}
        }
    }
    Ok(())
}

/// Writes a recording.
pub struct RecordingWriter {
    path: PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    channels: HashMap<String, u16>,
    sequence: u32,
    /// When the oldest message not yet in a closed chunk was written.
    oldest_unflushed: Option<Instant>,
    messages: u64,
}

impl RecordingWriter {
    /// Creates the file (and its directory) and writes a `rosa` metadata record.
    pub fn create(
        path: &Path,
        metadata: BTreeMap<String, String>,
    ) -> Result<RecordingWriter, RecordingError> {
        RecordingWriter::create_with(path, BTreeMap::from([("rosa".to_owned(), metadata)]))
    }

    /// Creates the file (and its directory) and writes these metadata records (by name).
    pub fn create_with(
        path: &Path,
        records: BTreeMap<String, BTreeMap<String, String>>,
    ) -> Result<RecordingWriter, RecordingError> {
        let io = |source| RecordingError::Io {
            path: path.display().to_string(),
            source,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let file = File::create(path).map_err(io)?;
        let mcap_err = |e: mcap::McapError| RecordingError::Mcap {
            path: path.display().to_string(),
            reason: e.to_string(),
        };
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(0)
            .chunk_size(Some(1024 * 1024))
            .profile("rosa")
            .library(format!("rosa {}", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(mcap_err)?;
        for (name, metadata) in records {
            writer
                .write_metadata(&mcap::records::Metadata { name, metadata })
                .map_err(mcap_err)?;
        }
        Ok(RecordingWriter {
            path: path.to_owned(),
            writer,
            channels: HashMap::new(),
            sequence: 0,
            oldest_unflushed: None,
            messages: 0,
        })
    }

    fn mcap_err(&self, e: mcap::McapError) -> RecordingError {
        RecordingError::Mcap {
            path: self.path.display().to_string(),
            reason: e.to_string(),
        }
    }

    /// The channel of a key expression, declared with its schema on first use.
    fn channel(&mut self, key: &str, topic: Option<Topic>) -> Result<u16, RecordingError> {
        if let Some(&id) = self.channels.get(key) {
            return Ok(id);
        }
        let mut meta = BTreeMap::new();
        let schema = match topic {
            Some(t) => {
                meta.insert("rust_type".into(), t.type_name().into());
                meta.insert("schema_version".into(), SCHEMA_VERSION.to_string());
                let text = format!(
                    "{} schema_version={SCHEMA_VERSION} (bincode 2, standard configuration, serde)",
                    t.type_name()
                );
                self.writer
                    .add_schema(t.type_name(), SCHEMA_ENCODING, text.as_bytes())
                    .map_err(|e| self.mcap_err(e))?
            }
            None => 0,
        };
        let id = self
            .writer
            .add_channel(schema, key, MESSAGE_ENCODING, &meta)
            .map_err(|e| self.mcap_err(e))?;
        self.channels.insert(key.to_owned(), id);
        Ok(id)
    }

    /// Appends one message. `topic` is the rosa topic of `key` (None: recorded without schema).
    pub fn write(
        &mut self,
        key: &str,
        topic: Option<Topic>,
        data: &[u8],
        log_time_ns: u64,
        publish_time_ns: u64,
    ) -> Result<(), RecordingError> {
        let channel_id = self.channel(key, topic)?;
        self.sequence = self.sequence.wrapping_add(1);
        self.writer
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id,
                    sequence: self.sequence,
                    log_time: log_time_ns,
                    publish_time: publish_time_ns,
                },
                data,
            )
            .map_err(|e| self.mcap_err(e))?;
        self.oldest_unflushed.get_or_insert_with(Instant::now);
        self.messages += 1;
        Ok(())
    }

    /// Closes the current chunk once its oldest message is `every` old, so a crash loses
    /// at most the messages of the last `every`.
    pub fn flush_if_due(&mut self, every: Duration) -> Result<(), RecordingError> {
        if self.flush_due_in(every) == Some(Duration::ZERO) {
            self.flush()?;
        }
        Ok(())
    }

    /// How long until [`flush_if_due`](Self::flush_if_due) closes the chunk (None: nothing
    /// waits to be flushed).
    pub fn flush_due_in(&self, every: Duration) -> Option<Duration> {
        self.oldest_unflushed
            .map(|t| every.saturating_sub(t.elapsed()))
    }

    pub fn flush(&mut self) -> Result<(), RecordingError> {
        self.writer.flush().map_err(|e| self.mcap_err(e))?;
        self.oldest_unflushed = None;
        Ok(())
    }

    pub fn messages(&self) -> u64 {
        self.messages
    }

    /// Writes the summary and the footer.
    pub fn finish(mut self) -> Result<u64, RecordingError> {
        self.writer.finish().map_err(|e| self.mcap_err(e))?;
        Ok(self.messages)
    }
}

/// One recorded message.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedMessage {
    pub key: String,
    pub schema: Option<String>,
    pub log_time_ns: u64,
    pub publish_time_ns: u64,
    pub data: Vec<u8>,
}

/// Streams a recording's messages in file order.
pub struct RecordingReader {
    path: String,
    inner: mcap::io::MessageReader<BufReader<File>>,
}

impl RecordingReader {
    /// Opens a recording to replay: as [`Self::open`], and refused where its first message
    /// on a rosa channel names another schema version (a recording is written by one build).
    pub fn open_to_replay(path: &Path) -> Result<RecordingReader, RecordingError> {
        let mut probe = RecordingReader::open(path)?;
        let first = probe.inner.by_ref().find_map(|m| {
            let m = m.ok()?;
            m.channel
                .metadata
                .contains_key("schema_version")
                .then(|| (m.channel.topic.clone(), m.channel.metadata.clone()))
        });
        if let Some((topic, metadata)) = &first {
            check_schema_version(&probe.path, [(topic.as_str(), metadata)])?;
        }
        RecordingReader::open(path)
    }

    pub fn open(path: &Path) -> Result<RecordingReader, RecordingError> {
        let shown = path.display().to_string();
        let io = |source| RecordingError::Io {
            path: shown.clone(),
            source,
        };
        let mut file = File::open(path).map_err(io)?;
        let mut magic = [0u8; 8];
        let n = read_up_to(&mut file, &mut magic).map_err(io)?;
        if n < magic.len() || magic != mcap::MAGIC {
            return Err(RecordingError::NotMcap { path: shown });
        }
        let file = File::open(path).map_err(io)?;
        Ok(RecordingReader {
            path: shown,
            inner: mcap::io::MessageReader::new_with_options(
                BufReader::new(file),
                reader_options(),
            ),
        })
    }
}

fn read_up_to(file: &mut File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match file.read(&mut buf[n..])? {
            0 => break,
            k => n += k,
        }
    }
    Ok(n)
}

impl Iterator for RecordingReader {
    type Item = Result<RecordedMessage, RecordingError>;

    fn next(&mut self) -> Option<Self::Item> {
        Some(match self.inner.next()? {
            Ok(m) => Ok(RecordedMessage {
                key: m.channel.topic.clone(),
                schema: m.channel.schema.as_ref().map(|s| s.name.clone()),
                log_time_ns: m.log_time,
                publish_time_ns: m.publish_time,
                data: m.data.into_owned(),
            }),
            Err(e) => Err(RecordingError::Mcap {
                path: self.path.clone(),
                reason: format!("{e} (the file may be truncated; records up to here were read)"),
            }),
        })
    }
}

/// The largest MCAP record a reader accepts (rosa's chunks hold 1 MiB): a corrupt length
/// cannot make a reader allocate more (found by fuzzing).
pub const MAX_RECORD_BYTES: usize = 64 * 1024 * 1024;

/// Reading options for every streaming reader: damaged files end early, never allocate
/// beyond [`MAX_RECORD_BYTES`].
pub fn reader_options() -> mcap::sans_io::LinearReaderOptions {
    mcap::sans_io::LinearReaderOptions::default()
        .with_skip_end_magic(true)
        .with_record_length_limit(MAX_RECORD_BYTES)
}

/// Milliseconds since the epoch → MCAP nanoseconds (negative times clamp to 0).
pub fn ms_to_ns(ms: i64) -> u64 {
    (ms.max(0) as u64).saturating_mul(1_000_000)
}

/// Wall-clock now in MCAP nanoseconds.
pub fn now_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}
