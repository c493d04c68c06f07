//! The recorder node: every sample under `rosa/<airport>/**` goes to MCAP, rejected input
//! included (its raw bytes on its own channel, and the reason on `errors`). A dedicated
//! thread writes, closing a chunk at least every `run.flush_ms`, so a crash loses at most
//! the last flush interval. The queue to the writer is bounded (`QUEUE`): when the disk
//! falls behind, zenoh's callback waits, the bus stops taking samples from the link, and a
//! publisher with blocking congestion control waits too — nothing is dropped and memory
//! stays flat.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use zenoh::Session;

use crate::session::BusError;
use rosa_bus::keys::Keys;
use rosa_bus::recording::{RecordingError, RecordingWriter, ms_to_ns, now_ns};

/// Samples queued for the writer at most (a few MB of typical messages).
pub const QUEUE: usize = 16_384;

/// A running recorder; `stop` ends it and writes the summary.
pub struct Recorder {
    path: PathBuf,
    tx: mpsc::SyncSender<Entry>,
    /// Samples taken from the bus so far.
    received: Arc<AtomicU64>,
    writer: Option<std::thread::JoinHandle<Result<u64, RecordingError>>>,
    subscriber: Option<zenoh::pubsub::Subscriber<()>>,
    /// Set by the writer once it has written the last window's decision.
    last_written: tokio::sync::watch::Receiver<bool>,
}

/// What the writer thread receives.
enum Entry {
    Sample {
        key: String,
        data: Vec<u8>,
        log_ns: u64,
    },
    Stop,
}

impl Recorder {
    pub async fn start(
        session: &Session,
        keys: &Keys,
        path: &Path,
        metadata: BTreeMap<String, BTreeMap<String, String>>,
        flush: Duration,
    ) -> Result<Recorder, RecorderError> {
        let mut writer = RecordingWriter::create_with(path, metadata)?;
        let (tx, rx) = mpsc::sync_channel::<Entry>(QUEUE);
        let received = Arc::new(AtomicU64::new(0));
        let counter = received.clone();
        let (last_tx, last_written) = tokio::sync::watch::channel(false);
        let keys_w = keys.clone();
        let handle = std::thread::Builder::new()
            .name("rosa-recorder".into())
            .spawn(move || -> Result<u64, RecordingError> {
                loop {
                    // Wake up when the open chunk is due, even if nothing comes.
                    let wait = writer.flush_due_in(flush).unwrap_or(flush);
                    match rx.recv_timeout(wait) {
                        Ok(Entry::Sample { key, data, log_ns }) => {
                            // Publish time = the message's bus time; a sample that does not
                            // decode keeps its receive time.
                            let publish_ns = rosa_bus::codec::header(&data)
                                .map_or(log_ns, |h| ms_to_ns(h.bus_time_ms));
                            let topic = keys_w.topic_of(&key);
                            writer.write(&key, topic, &data, log_ns, publish_ns)?;
                            if topic == Some(rosa_bus::Topic::Recommended) && is_last(&data) {
                                let _ = last_tx.send(true);
                            }
                        }
                        Err(mpsc::RecvTimeoutError::Timeout) => {}
                        Ok(Entry::Stop) | Err(mpsc::RecvTimeoutError::Disconnected) => break,
                    }
                    writer.flush_if_due(flush)?;
                }
                writer.finish()
            })
            .map_err(|e| {
                RecorderError::Recording(RecordingError::Io {
                    path: path.display().to_string(),
                    source: e,
                })
            })?;
        let tx_cb = tx.clone();
        let subscriber = session
            .declare_subscriber(keys.all())
            .callback(move |sample| {
                // Blocks while the queue is full: backpressure, not loss.
                let _ = tx_cb.send(Entry::Sample {
                    key: sample.key_expr().as_str().to_owned(),
                    data: sample.payload().to_bytes().into_owned(),
                    log_ns: now_ns(),
                });
                counter.fetch_add(1, Ordering::Relaxed);
            })
            .await
            .map_err(|e| BusError::Subscribe {
                key: keys.all(),
                reason: e.to_string(),
            })?;
        Ok(Recorder {
            path: path.to_owned(),
            tx,
            received,
            writer: Some(handle),
            subscriber: Some(subscriber),
            last_written,
        })
    }

    /// Returns once the last window's decision is in the file (for `rosa node recorder
    /// --stop-after-last`).
    pub async fn last_decision_written(&mut self) {
        // An error means the writer has ended (it failed); `stop` reports why.
        let _ = self.last_written.wait_for(|written| *written).await;
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Samples taken from the bus so far (queued or written).
    pub fn received(&self) -> u64 {
        self.received.load(Ordering::Relaxed)
    }

    /// Stops recording (after everything received so far is written) and finishes the file;
    /// returns how many messages it holds. It waits for the writer thread: from async code,
    /// call [`Recorder::close`].
    pub fn stop(mut self) -> Result<u64, RecorderError> {
        self.finish()
    }

    /// [`Recorder::stop`] without blocking the async runtime's thread.
    pub async fn close(self) -> Result<u64, RecorderError> {
        tokio::task::spawn_blocking(move || self.stop())
            .await
            .map_err(|_| RecorderError::Panicked)?
    }

    fn finish(&mut self) -> Result<u64, RecorderError> {
        if self.writer.is_none() {
            return Ok(0);
        }
        // Undeclare first, so nothing arrives after the stop mark.
        drop(self.subscriber.take());
        let _ = self.tx.send(Entry::Stop);
        match self.writer.take() {
            Some(h) => h
                .join()
                .map_err(|_| RecorderError::Panicked)?
                .map_err(RecorderError::from),
            None => Ok(0),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RecorderError {
    #[error(transparent)]
    Recording(#[from] RecordingError),
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error("the recorder's writer thread panicked")]
    Panicked,
    #[error("the benchmark's publisher process: {0}")]
    Publisher(String),
}

/// What `rosa bench recorder` measured.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RecorderBench {
    pub sent: u64,
    pub recorded: u64,
    pub lost: u64,
    pub payload_bytes: usize,
    pub seconds: f64,
    pub messages_per_s: f64,
    pub file_bytes: u64,
    /// The recording process's resident set size: at the start, its peak, at the end (MiB).
    pub rss_start_mib: f64,
    pub rss_peak_mib: f64,
    pub rss_end_mib: f64,
}

impl RecorderBench {
    fn new(
        sent: u64,
        recorded: u64,
        payload_bytes: usize,
        seconds: f64,
        path: &Path,
        rss_kib: Vec<u64>,
    ) -> RecorderBench {
        let mib = |k: Option<&u64>| k.map_or(0.0, |k| *k as f64 / 1024.0);
        RecorderBench {
            sent,
            recorded,
            lost: sent.saturating_sub(recorded),
            payload_bytes,
            seconds,
            messages_per_s: recorded as f64 / seconds,
            file_bytes: std::fs::metadata(path).map_or(0, |m| m.len()),
            rss_start_mib: mib(rss_kib.first()),
            rss_peak_mib: mib(rss_kib.iter().max()),
            rss_end_mib: mib(rss_kib.last()),
        }
    }
}

/// A recorder dropped without `stop` (its node ended early, with an error or a panic) still
/// finishes its file: summary and index written, nothing received lost.
impl Drop for Recorder {
    fn drop(&mut self) {
        if let Err(e) = self.finish() {
            tracing::error!("finishing the recording {}: {e}", self.path.display());
        }
    }
}

/// Whether a recommended schedule is the last window's.
fn is_last(payload: &[u8]) -> bool {
    rosa_bus::decode::<rosa_bus::messages::RecommendedSchedule>(payload).is_ok_and(|r| r.last)
}

/// The benchmarks' message: clock tick `i`, encoded.
fn tick(i: u64) -> Vec<u8> {
    rosa_bus::encode(&rosa_bus::messages::ClockTick {
        header: rosa_bus::messages::Header::at(i as i64),
        final_tick: false,
    })
}

/// Publishes `messages` small clock ticks on `keys`' clock topic as fast as the bus takes
/// them (blocking congestion control: a full link makes `put` wait); returns the size of
/// one.
pub async fn publish_ticks(
    session: &Session,
    keys: &Keys,
    messages: u64,
) -> Result<usize, BusError> {
    let key = keys.key(rosa_bus::Topic::Clock);
    let err = |e: zenoh::Error| BusError::Publish {
        key: key.clone(),
        reason: e.to_string(),
    };
    let publisher = session
        .declare_publisher(key.clone())
        .congestion_control(zenoh::qos::CongestionControl::Block)
        .await
        .map_err(err)?;
    let mut payload_bytes = 0;
    for i in 0..messages {
        let bytes = tick(i);
        payload_bytes = bytes.len();
        publisher.put(bytes).await.map_err(err)?;
    }
    Ok(payload_bytes)
}

/// Publishes `messages` small clock ticks as fast as the bus takes them (blocking
/// congestion control) while recording in the same process, and counts what reached the
/// file.
pub async fn bench(
    session: &Session,
    keys: &Keys,
    path: &Path,
    messages: u64,
) -> Result<RecorderBench, RecorderError> {
    let (recorder, rss) = bench_recorder(session, keys, path).await?;
    let started = std::time::Instant::now();
    let payload_bytes = publish_ticks(session, keys, messages).await?;
    let recorded = recorder.close().await?;
    let seconds = started.elapsed().as_secs_f64();
    Ok(RecorderBench::new(
        messages,
        recorded,
        payload_bytes,
        seconds,
        path,
        rss.stop(),
    ))
}

/// A benchmark's recorder (no metadata, a chunk a second) and the RSS sampler beside it.
async fn bench_recorder(
    session: &Session,
    keys: &Keys,
    path: &Path,
) -> Result<(Recorder, RssSampler), RecorderError> {
    let flush = Duration::from_millis(1000);
    let recorder = Recorder::start(session, keys, path, BTreeMap::new(), flush).await?;
    Ok((recorder, RssSampler::start()))
}

/// The same with the publisher in another process (`publisher`, already started, connected
/// to `session` over loopback and publishing `messages` ticks): the recorder takes them from
/// a real link, so a disk slower than the publisher pushes back over TCP.
pub async fn bench_remote(
    session: &Session,
    keys: &Keys,
    path: &Path,
    messages: u64,
    mut publisher: std::process::Child,
) -> Result<RecorderBench, RecorderError> {
    let (recorder, rss) = bench_recorder(session, keys, path).await?;
    // The clock starts at the first message (the publisher waits for this subscriber).
    while recorder.received() == 0 {
        if let Ok(Some(status)) = publisher.try_wait() {
            return Err(RecorderError::Publisher(format!(
                "it ended before publishing: {status}"
            )));
        }
        tokio::time::sleep(Duration::from_millis(1)).await;
    }
    let started = std::time::Instant::now();
    let status = tokio::task::spawn_blocking(move || publisher.wait())
        .await
        .map_err(|_| RecorderError::Panicked)?
        .map_err(|e| RecorderError::Publisher(e.to_string()))?;
    if !status.success() {
        return Err(RecorderError::Publisher(format!("it failed: {status}")));
    }
    // What the publisher put is on the link; let the last samples arrive (a lost one never
    // does: then the count stays short after the grace period).
    let deadline = std::time::Instant::now() + Duration::from_secs(10);
    while recorder.received() < messages && std::time::Instant::now() < deadline {
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let seconds = started.elapsed().as_secs_f64();
    // The size of the publisher's last tick, as the in-process bench reports it.
    let payload_bytes = tick(messages.saturating_sub(1)).len();
    let recorded = recorder.close().await?;
    Ok(RecorderBench::new(
        messages,
        recorded,
        payload_bytes,
        seconds,
        path,
        rss.stop(),
    ))
}

/// This process's resident set size, sampled every 50 ms while a benchmark runs.
struct RssSampler {
    stop: Arc<std::sync::atomic::AtomicBool>,
    thread: std::thread::JoinHandle<Vec<u64>>,
}

impl RssSampler {
    fn start() -> RssSampler {
        let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || {
            let mut samples = Vec::new();
            while !flag.load(Ordering::Relaxed) {
                samples.extend(rss_kib());
                std::thread::sleep(Duration::from_millis(50));
            }
            samples.extend(rss_kib());
            samples
        });
        RssSampler { stop, thread }
    }

    fn stop(self) -> Vec<u64> {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap_or_default()
    }
}

/// VmRSS of this process in KiB (Linux; None elsewhere).
fn rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}
