//! The recorder node: every sample under `rosa/<airport>/**` goes to MCAP, rejected input
//! included (its raw bytes on its own channel, and the reason on `errors`). A dedicated
//! thread writes, closing a chunk at least every `run.flush_ms`, so the bus never waits on
//! the disk and a crash loses at most the last flush interval.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use zenoh::Session;

use crate::session::BusError;
use rosa_bus::keys::Keys;
use rosa_bus::recording::{RecordingError, RecordingWriter, ms_to_ns, now_ns};

/// A running recorder; `stop` ends it and writes the summary.
pub struct Recorder {
    path: PathBuf,
    tx: mpsc::Sender<Entry>,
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
        let (tx, rx) = mpsc::channel::<Entry>();
        let (last_tx, last_written) = tokio::sync::watch::channel(false);
        let keys_w = keys.clone();
        let handle = std::thread::Builder::new()
            .name("rosa-recorder".into())
            .spawn(move || -> Result<u64, RecordingError> {
                loop {
                    match rx.recv_timeout(flush) {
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
                let _ = tx_cb.send(Entry::Sample {
                    key: sample.key_expr().as_str().to_owned(),
                    data: sample.payload().to_bytes().into_owned(),
                    log_ns: now_ns(),
                });
            })
            .await
            .map_err(|e| BusError::Subscribe {
                key: keys.all(),
                reason: e.to_string(),
            })?;
        Ok(Recorder {
            path: path.to_owned(),
            tx,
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

/// Publishes `messages` small clock ticks as fast as the bus takes them (blocking
/// congestion control) while recording, and counts what reached the file.
pub async fn bench(
    session: &Session,
    keys: &Keys,
    path: &Path,
    messages: u64,
) -> Result<RecorderBench, RecorderError> {
    use rosa_bus::messages::{ClockTick, Header};
    let recorder = Recorder::start(
        session,
        keys,
        path,
        BTreeMap::new(),
        Duration::from_millis(1000),
    )
    .await?;
    let key = keys.key(rosa_bus::Topic::Clock);
    let publisher = session
        .declare_publisher(key.clone())
        .congestion_control(zenoh::qos::CongestionControl::Block)
        .await
        .map_err(|e| BusError::Publish {
            key: key.clone(),
            reason: e.to_string(),
        })?;
    let started = std::time::Instant::now();
    let mut payload_bytes = 0;
    for i in 0..messages {
        let bytes = rosa_bus::encode(&ClockTick {
            header: Header::at(i as i64),
            final_tick: false,
        });
        payload_bytes = bytes.len();
        publisher.put(bytes).await.map_err(|e| BusError::Publish {
            key: key.clone(),
            reason: e.to_string(),
        })?;
    }
    let recorded = recorder.close().await?;
    let seconds = started.elapsed().as_secs_f64();
    Ok(RecorderBench {
        sent: messages,
        recorded,
        lost: messages.saturating_sub(recorded),
        payload_bytes,
        seconds,
        messages_per_s: recorded as f64 / seconds,
        file_bytes: std::fs::metadata(path).map_or(0, |m| m.len()),
    })
}
