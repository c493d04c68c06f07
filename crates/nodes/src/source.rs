//! Where feed lines come from: a file (or standard input), a TCP server such as
//! dump1090's SBS port 30003, or a file re-read on a period (a receiver's live
//! `aircraft.json`, each new content one line). A TCP feed that drops is reconnected with exponential backoff;
//! line numbers keep counting across connections so an error names the line of the whole
//! feed.

use std::path::PathBuf;
use std::time::Duration;

use serde::Serialize;
use tokio::io::{AsyncBufReadExt, AsyncRead, BufReader};

#[derive(Debug, Clone, PartialEq)]
pub enum LineSource {
    /// A capture file; `-` is standard input.
    File(PathBuf),
    /// `HOST:PORT` of a server that streams lines.
    Tcp(String),
    /// A document another program keeps current (readsb's `aircraft.json`, as a file or
    /// from a local web server), read every `every`; each new content is one line (its line
    /// breaks made spaces).
    Polled { target: PollTarget, every: Duration },
}

/// What a polled source reads.
#[derive(Debug, Clone, PartialEq)]
pub enum PollTarget {
    File(PathBuf),
    /// An `http://` URL (e.g. tar1090's `http://HOST/tar1090/data/aircraft.json`).
    Http(String),
}

impl PollTarget {
    /// The document's bytes now, at most `limit` of them.
    async fn read(&self, timeout: Duration, limit: usize) -> Result<Vec<u8>, String> {
        match self {
            PollTarget::File(path) => tokio::fs::read(path).await.map_err(|e| e.to_string()),
            PollTarget::Http(url) => {
                let url = url.clone();
                tokio::task::spawn_blocking(move || {
                    let agent: ureq::Agent = ureq::Agent::config_builder()
                        .timeout_global(Some(timeout))
                        .build()
                        .into();
                    let mut response = agent.get(&url).call().map_err(|e| e.to_string())?;
                    response
                        .body_mut()
                        .with_config()
                        .limit(limit as u64)
                        .read_to_vec()
                        .map_err(|e| e.to_string())
                })
                .await
                .map_err(|e| e.to_string())?
            }
        }
    }
}

impl LineSource {
    pub fn describe(&self) -> String {
        match self {
            LineSource::File(p) if p.as_os_str() == "-" => "stdin".into(),
            LineSource::File(p) => p.display().to_string(),
            LineSource::Tcp(a) => format!("tcp://{a}"),
            LineSource::Polled {
                target: PollTarget::File(path),
                ..
            } => path.display().to_string(),
            LineSource::Polled {
                target: PollTarget::Http(url),
                ..
            } => url.clone(),
        }
    }
}

/// Longer lines are cut to this (a feed that never sends a newline cannot exhaust memory).
pub const MAX_LINE_BYTES: usize = 64 * 1024;

/// The limit for a line that holds a whole snapshot document (hundreds of aircraft).
pub const MAX_SNAPSHOT_BYTES: usize = 16 * 1024 * 1024;

/// One line of the feed, without its line ending.
#[derive(Debug, Clone)]
pub struct Line {
    /// 1-based, over the whole feed.
    pub number: u64,
    /// At most the reader's limit ([`MAX_LINE_BYTES`] unless set).
    pub bytes: Vec<u8>,
    /// Bytes of the line beyond the limit, dropped.
    pub cut_bytes: u64,
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct SourceStats {
    pub lines: u64,
    pub bytes: u64,
    pub connections: u64,
    pub disconnects: u64,
    pub failed_connects: u64,
}

#[derive(Debug, Clone)]
pub struct Backoff {
    pub initial: Duration,
    pub max: Duration,
    /// Give up after this many failed attempts in a row (None: never).
    pub give_up_after: Option<u32>,
}

#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    #[error("{source_name}: {error}")]
    Io {
        source_name: String,
        error: std::io::Error,
    },
}

type Reader = BufReader<Box<dyn AsyncRead + Unpin + Send>>;

pub struct LineReader {
    source: LineSource,
    backoff: Backoff,
    reader: Option<Reader>,
    failures_in_row: u32,
    next_wait: Duration,
    ended: bool,
    buffer: Vec<u8>,
    cut: u64,
    max_line: usize,
    /// A polled file: its last content and when it is read next.
    last_content: Option<Vec<u8>>,
    next_poll: Option<tokio::time::Instant>,
    pub stats: SourceStats,
}

/// Reads through the next `\n` into `buf`, keeping at most `max` bytes of the line and
/// counting the rest in `cut`. True when a line ended, false at the end of the stream.
/// Cancel-safe: what was read is in `buf` and `cut`.
async fn read_line_capped(
    reader: &mut Reader,
    buf: &mut Vec<u8>,
    cut: &mut u64,
    max: usize,
) -> std::io::Result<bool> {
    loop {
        let available = reader.fill_buf().await?;
        if available.is_empty() {
            return Ok(false);
        }
        let (used, ended) = match available.iter().position(|b| *b == b'\n') {
            Some(i) => (i + 1, true),
            None => (available.len(), false),
        };
        let keep = used.min(max.saturating_sub(buf.len()));
        buf.extend_from_slice(&available[..keep]);
        *cut += (used - keep) as u64;
        reader.consume(used);
        if ended {
            return Ok(true);
        }
    }
}

impl LineReader {
    pub fn new(source: LineSource, backoff: Backoff) -> LineReader {
        let next_wait = backoff.initial;
        LineReader {
            source,
            backoff,
            reader: None,
            failures_in_row: 0,
            next_wait,
            ended: false,
            buffer: Vec::with_capacity(256),
            cut: 0,
            max_line: MAX_LINE_BYTES,
            last_content: None,
            next_poll: None,
            stats: SourceStats::default(),
        }
    }

    /// Cuts lines at `bytes` instead of [`MAX_LINE_BYTES`].
    pub fn with_max_line(mut self, bytes: usize) -> LineReader {
        self.max_line = bytes.max(1);
        self
    }

    pub fn max_line(&self) -> usize {
        self.max_line
    }

    pub fn source(&self) -> &LineSource {
        &self.source
    }

    async fn open(&mut self) -> Result<Option<Reader>, SourceError> {
        let name = self.source.describe();
        // A copy: the attempts below update `self`.
        match &self.source.clone() {
            LineSource::File(path) => {
                if self.stats.connections > 0 {
                    return Ok(None); // a file is read once
                }
                let inner: Box<dyn AsyncRead + Unpin + Send> = if path.as_os_str() == "-" {
                    Box::new(tokio::io::stdin())
                } else {
                    Box::new(tokio::fs::File::open(path).await.map_err(|error| {
                        SourceError::Io {
                            source_name: name,
                            error,
                        }
                    })?)
                };
                self.stats.connections += 1;
                Ok(Some(BufReader::with_capacity(1 << 16, inner)))
            }
            LineSource::Polled { .. } => unreachable!("a polled file is read by `poll`"),
            LineSource::Tcp(address) => loop {
                match tokio::net::TcpStream::connect(address.as_str()).await {
                    Ok(stream) => {
                        let _ = stream.set_nodelay(true);
                        self.stats.connections += 1;
                        tracing::info!("connected to {name}");
                        return Ok(Some(BufReader::with_capacity(1 << 16, Box::new(stream))));
                    }
                    Err(e) => {
                        if self.failed_attempt() {
                            tracing::warn!(
                                "{name}: {e}; giving up after {} attempts in a row",
                                self.failures_in_row
                            );
                            return Ok(None);
                        }
                        tracing::warn!("{name}: {e}; retrying in {:?}", self.next_wait);
                        tokio::time::sleep(self.next_wait).await;
                        self.next_wait = (self.next_wait * 2).min(self.backoff.max);
                    }
                }
            },
        }
    }

    /// Counts a failed connection or read; true when `give_up_after` of them came in a row.
    fn failed_attempt(&mut self) -> bool {
        self.stats.failed_connects += 1;
        self.failures_in_row += 1;
        self.backoff
            .give_up_after
            .is_some_and(|n| self.failures_in_row >= n)
    }

    /// The buffered line, without its ending, numbered.
    fn take_line(&mut self) -> Line {
        self.stats.lines += 1;
        self.stats.bytes += self.buffer.len() as u64 + self.cut;
        while matches!(self.buffer.last(), Some(b'\n' | b'\r')) {
            self.buffer.pop();
        }
        Line {
            number: self.stats.lines,
            bytes: std::mem::take(&mut self.buffer),
            cut_bytes: std::mem::take(&mut self.cut),
        }
    }

    /// The next line; None when the feed has ended (a file's end, or a TCP server gone
    /// for good). Cancel-safe: dropping the future loses no data.
    pub async fn next(&mut self) -> Result<Option<Line>, SourceError> {
        if let LineSource::Polled { target, every } = &self.source {
            let (target, every) = (target.clone(), *every);
            return self.poll(&target, every).await;
        }
        loop {
            if self.ended {
                return Ok(None);
            }
            if self.reader.is_none() {
                match self.open().await? {
                    Some(r) => self.reader = Some(r),
                    None => {
                        self.ended = true;
                        return Ok(None);
                    }
                }
            }
            let reader = self.reader.as_mut().expect("opened above");
            match read_line_capped(reader, &mut self.buffer, &mut self.cut, self.max_line).await {
                Ok(false) if !self.buffer.is_empty() || self.cut > 0 => {
                    return Ok(Some(self.take_line()));
                }
                Ok(false) => {
                    self.reader = None;
                    if let LineSource::Tcp(_) = self.source {
                        self.stats.disconnects += 1;
                        tracing::warn!(
                            "{}: connection closed; reconnecting",
                            self.source.describe()
                        );
                    }
                }
                Ok(true) => {
                    // Data flowed: the next outage starts its backoff afresh.
                    self.failures_in_row = 0;
                    self.next_wait = self.backoff.initial;
                    return Ok(Some(self.take_line()));
                }
                Err(error) => {
                    self.buffer.clear();
                    self.cut = 0;
                    self.reader = None;
                    match self.source {
                        LineSource::Tcp(_) => {
                            self.stats.disconnects += 1;
                            tracing::warn!("{}: {error}; reconnecting", self.source.describe());
                        }
                        LineSource::File(_) | LineSource::Polled { .. } => {
                            return Err(SourceError::Io {
                                source_name: self.source.describe(),
                                error,
                            });
                        }
                    }
                }
            }
        }
    }

    /// A polled document's next new content. A read that fails (the writer is between
    /// files, the web server is down) counts as a failed connection and is retried at the
    /// next period; `give_up_after` failures in a row end the feed. Cancel-safe: the
    /// document keeps what was not read.
    async fn poll(
        &mut self,
        target: &PollTarget,
        every: Duration,
    ) -> Result<Option<Line>, SourceError> {
        let name = self.source.describe();
        loop {
            if self.ended {
                return Ok(None);
            }
            let due = *self.next_poll.get_or_insert_with(tokio::time::Instant::now);
            tokio::time::sleep_until(due).await;
            let now = tokio::time::Instant::now();
            self.next_poll = Some((due + every).max(now));
            // A read may take up to the period (at least a second) before it counts as failed.
            let timeout = every.max(Duration::from_secs(1));
            let bytes = match target.read(timeout, self.max_line).await {
                Ok(bytes) => bytes,
                Err(e) => {
                    if self.failed_attempt() {
                        tracing::warn!(
                            "{name}: {e}; giving up after {} reads in a row",
                            self.failures_in_row
                        );
                        self.ended = true;
                        return Ok(None);
                    }
                    if self.failures_in_row == 1 {
                        tracing::warn!("{name}: {e}; reading again every {every:?}");
                    }
                    continue;
                }
            };
            if self.stats.connections == 0 || self.failures_in_row > 0 {
                self.stats.connections += 1;
            }
            self.failures_in_row = 0;
            if self.last_content.as_ref() == Some(&bytes) {
                continue;
            }
            // One document, one line: its line breaks are whitespace to JSON.
            let mut line: Vec<u8> = bytes
                .iter()
                .map(|b| if matches!(b, b'\n' | b'\r') { b' ' } else { *b })
                .collect();
            tracing::debug!("{name}: new content, {} bytes", bytes.len());
            self.last_content = Some(bytes);
            self.cut = line.len().saturating_sub(self.max_line) as u64;
            line.truncate(self.max_line);
            self.buffer = line;
            return Ok(Some(self.take_line()));
        }
    }
}
