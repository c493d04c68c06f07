//! The surveillance adapter node (`rosa node adapter-sbs|adapter-jsonl`): feed lines in;
//! flight announcements, updates, cancellations, clock ticks and the raw lines out.
//!
//! Bus time is the feed's: every message carries the time of the observation that caused
//! it, and the node drives the bus clock like a replay does ([`Pacing`]). A line that cannot
//! be parsed is counted and published on `errors` with its line number, the field and the
//! raw bytes; it is never fatal. The raw lines themselves go out in batches on `feed/raw`,
//! so a recording of a live day holds its input exactly.

use std::time::Duration;

use serde::Serialize;
use zenoh::Session;

use crate::clock::{BusClock, Pacing};
use crate::session::{BusError, publish};
use crate::source::{Backoff, LineReader, LineSource, SourceError, SourceStats};
use crate::{reject, rejection};
use rosa_bus::encode;
use rosa_bus::keys::{Keys, Topic};
use rosa_bus::messages::{FeedBatch, Header, RunwayConfigChange};
use rosa_core::airport::Airport;
use rosa_stream::adapters::aircraft_db::AircraftDb;
use rosa_stream::adapters::flight_plans::FlightPlans;
use rosa_stream::adapters::snapshot::{RepeatFilter, Snapshot};
use rosa_stream::adapters::time_gate::{TimeGate, Verdicts};
use rosa_stream::adapters::tracker::{TrackEvent, Tracker, TrackerStats};
use rosa_stream::adapters::{FeedFormat, LineError, Observation, Parsed};
use rosa_stream::config::RosaConfig;

/// How long a live feed may be quiet before bus time is moved on without it.
const IDLE_TICK: Duration = Duration::from_secs(1);

#[derive(Debug, Clone)]
pub struct AdapterOptions {
    pub format: FeedFormat,
    pub source: LineSource,
    pub pacing: Pacing,
    /// TCP: give up after this many failed reconnection attempts in a row (None: never).
    pub give_up_after: Option<u32>,
    pub aircraft_db: Option<std::path::PathBuf>,
    /// Flight plans (callsign → origin, destination, type); None: `adapter.flight_plans`.
    pub flight_plans: Option<std::path::PathBuf>,
}

impl AdapterOptions {
    /// The node's name on the bus and in messages: `adapter-sbs`, `adapter-jsonl`.
    pub fn node_name(&self) -> String {
        format!("adapter-{}", self.format.name())
    }
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct AdapterStats {
    pub source: SourceStats,
    pub tracker: TrackerStats,
    pub malformed_lines: u64,
    /// Observations refused for their time: before 1970, or dated far ahead of the feed's
    /// time and never confirmed (`adapter.max_time_jump_s`).
    pub time_refused: u64,
    /// Lines that are valid but say nothing about an aircraft (SBS `SEL`, `STA`, blank).
    pub other_lines: u64,
    /// Snapshot feeds: documents read, aircraft entries refused (each on `errors`), and
    /// entries that repeat an aircraft's last position (no new report since).
    pub snapshots: u64,
    pub snapshot_entries_refused: u64,
    pub repeated_observations: u64,
    pub raw_batches: u64,
    pub first_ms: Option<i64>,
    pub last_ms: Option<i64>,
    /// Clock ticks published at decision epochs.
    pub epochs_ticked: u64,
    pub decisions_missed: u64,
}

#[derive(Debug, thiserror::Error)]
pub enum AdapterError {
    #[error("{0}")]
    Setup(String),
    #[error(transparent)]
    Tracker(#[from] rosa_stream::adapters::SetupError),
    #[error(transparent)]
    Source(#[from] SourceError),
    #[error(transparent)]
    Bus(#[from] BusError),
}

/// The tracker for `config`'s airport and scenario, with the aircraft database and the
/// flight plans named by `options` or the config.
pub fn tracker_for(
    config: &RosaConfig,
    airport: &Airport,
    options: &AdapterOptions,
) -> Result<Tracker, AdapterError> {
    // The option's file, else the config's (empty there: none).
    let file = |option: &Option<std::path::PathBuf>, configured: &str| {
        option
            .clone()
            .or_else(|| (!configured.is_empty()).then(|| configured.into()))
    };
    let setup =
        |e: rosa_stream::adapters::csv_table::TableError| AdapterError::Setup(e.to_string());
    let db = match file(&options.aircraft_db, &config.adapter.aircraft_db) {
        Some(path) => AircraftDb::load(&path).map_err(setup)?,
        None => AircraftDb::default(),
    };
    let plans = match file(&options.flight_plans, &config.adapter.flight_plans) {
        Some(path) => FlightPlans::load(&path).map_err(setup)?,
        None => FlightPlans::default(),
    };
    let tracker = Tracker::new(config.adapter_settings(), airport, db, &options.node_name())?;
    Ok(tracker.with_flight_plans(plans))
}

struct Batcher {
    adapter: String,
    source: String,
    first_line: u64,
    lines: Vec<String>,
    limit: usize,
    sent: u64,
}

impl Batcher {
    async fn flush(&mut self, session: &Session, keys: &Keys, bus_ms: i64) -> Result<(), BusError> {
        if self.lines.is_empty() {
            return Ok(());
        }
        let batch = FeedBatch {
            header: Header::at(bus_ms),
            adapter: self.adapter.clone(),
            source: self.source.clone(),
            first_line: self.first_line,
            lines: std::mem::take(&mut self.lines),
        };
        self.sent += 1;
        publish(session, &keys.key(Topic::Feed), encode(&batch)).await
    }
}

/// Publishes the tracker's events in order and empties the list.
async fn publish_events(
    session: &Session,
    keys: &Keys,
    events: &mut Vec<TrackEvent>,
) -> Result<(), BusError> {
    for event in events.drain(..) {
        let (topic, bytes) = match &event {
            TrackEvent::Announce(a) => (Topic::FlightArrival, encode(a)),
            TrackEvent::Update(u) => (Topic::FlightUpdate, encode(u)),
            TrackEvent::Cancel(c) => (Topic::FlightCancel, encode(c)),
            TrackEvent::Movement(m) => (Topic::Movement, encode(m)),
            TrackEvent::Configuration(c) => (Topic::RunwayConfig, encode(c)),
            TrackEvent::Disruption(d) => (Topic::Disruption, encode(d)),
        };
        publish(session, &keys.key(topic), bytes).await?;
    }
    Ok(())
}

/// The node's state while it reads: what turns observations into bus messages.
struct Feed<'a> {
    session: &'a Session,
    keys: &'a Keys,
    name: String,
    source_name: String,
    clock: BusClock<'a>,
    gate: TimeGate<(u64, Vec<u8>)>,
    tracker: Tracker,
    events: Vec<TrackEvent>,
    batch: Batcher,
    stats: AdapterStats,
    /// A live feed's time is the wall clock's: when it goes quiet, bus time goes on from the
    /// last line so epochs are still held and lost tracks still cancelled.
    last_line: Option<(std::time::Instant, i64)>,
    /// Snapshot feeds: the reports already taken.
    repeats: RepeatFilter,
    /// Runway configuration changes from the bus (its own detections come back too).
    configurations: crate::Inbox,
}

impl Feed<'_> {
    fn bus_ms(&self) -> i64 {
        self.clock.bus_ms().unwrap_or(0)
    }

    /// A line that cannot be used, on `errors` with its raw bytes.
    async fn refuse(&mut self, line: u64, raw: Vec<u8>, why: String) -> Result<(), BusError> {
        let reason = format!("{}, line {line}: {why}", self.source_name);
        let topic = self.keys.key(Topic::Feed);
        let message = rejection(&self.name, self.bus_ms(), &topic, None, reason, raw);
        reject(self.session, self.keys, message).await
    }

    /// Passes an observation through the time gate, then tracks what it releases.
    async fn offer(
        &mut self,
        observation: Observation,
        line: u64,
        raw: Vec<u8>,
    ) -> Result<(), BusError> {
        let verdicts = self.gate.offer(observation, (line, raw));
        self.take(verdicts).await
    }

    /// A snapshot: its refused entries on `errors`, then every aircraft with a new report.
    /// (The document itself is in the raw batch, so a refusal names its line and entry.)
    async fn snapshot(&mut self, mut s: Snapshot, line: u64) -> Result<(), BusError> {
        self.stats.snapshots += 1;
        for (index, e) in std::mem::take(&mut s.refused) {
            self.stats.snapshot_entries_refused += 1;
            self.refuse(line, Vec::new(), format!("aircraft {index}: {e}"))
                .await?;
        }
        let (fresh, repeated) = self.repeats.new_reports(s);
        self.stats.repeated_observations += repeated;
        for o in fresh {
            self.offer(o, line, Vec::new()).await?;
        }
        Ok(())
    }

    async fn take(&mut self, verdicts: Verdicts<(u64, Vec<u8>)>) -> Result<(), BusError> {
        for ((line, raw), why) in verdicts.rejected {
            self.stats.time_refused += 1;
            self.refuse(line, raw, why).await?;
        }
        for (observation, _) in verdicts.released {
            self.track(&observation).await?;
        }
        Ok(())
    }

    /// Takes the runway configuration changes the bus brought in.
    fn take_configurations(&mut self) {
        while let Some(m) = self.configurations.try_recv() {
            match rosa_bus::decode::<RunwayConfigChange>(&m.payload) {
                Ok(change) => {
                    if let Err(e) = self.tracker.schedule_configuration(&change) {
                        tracing::warn!("runway-config ignored: {e}");
                    }
                }
                Err(e) => tracing::warn!("runway-config that does not decode ignored: {e}"),
            }
        }
    }

    async fn track(&mut self, observation: &Observation) -> Result<(), BusError> {
        self.take_configurations();
        let t = observation.time_ms;
        // Flush the raw lines before an epoch tick, so a window's input precedes it.
        if self.clock.next_tick_ms().is_some_and(|s| t >= s)
            || self.batch.lines.len() >= self.batch.limit
        {
            let at = self.bus_ms().max(t);
            self.batch.flush(self.session, self.keys, at).await?;
        }
        self.clock.advance_to(t).await?;
        self.last_line = Some((std::time::Instant::now(), self.clock.bus_ms().unwrap_or(t)));
        self.tracker.observe(observation, &mut self.events);
        publish_events(self.session, self.keys, &mut self.events).await?;
        self.stats.first_ms.get_or_insert(t);
        self.stats.last_ms = Some(self.stats.last_ms.map_or(t, |l: i64| l.max(t)));
        Ok(())
    }

    /// A quiet live feed: bus time moves on with the wall clock from the last line.
    async fn idle(&mut self) -> Result<(), BusError> {
        let Some((wall, feed_ms)) = self.last_line else {
            return Ok(());
        };
        let t = feed_ms + wall.elapsed().as_millis() as i64;
        self.take_configurations();
        if self.clock.next_tick_ms().is_some_and(|s| t >= s) {
            let at = self.clock.bus_ms().unwrap_or(t);
            self.batch.flush(self.session, self.keys, at).await?;
        }
        self.clock.advance_to(t).await?;
        self.tracker.advance_clock(t, &mut self.events);
        publish_events(self.session, self.keys, &mut self.events).await
    }
}

/// Reads the feed to its end (a file's end; a TCP server gone for good) and publishes what
/// `tracker` (from [`tracker_for`], built before the bus is touched) makes of it.
pub async fn run(
    session: &Session,
    keys: &Keys,
    config: &RosaConfig,
    tracker: Tracker,
    options: &AdapterOptions,
) -> Result<AdapterStats, AdapterError> {
    let name = options.node_name();
    let source_name = options.source.describe();
    let a = &config.adapter;
    let mut reader = LineReader::new(
        options.source.clone(),
        Backoff {
            initial: Duration::from_millis(a.reconnect_initial_ms.max(1)),
            max: Duration::from_millis(a.reconnect_max_ms.max(a.reconnect_initial_ms.max(1))),
            give_up_after: options.give_up_after,
        },
    )
    .with_max_line(if options.format.is_snapshot() {
        crate::source::MAX_SNAPSHOT_BYTES
    } else {
        crate::source::MAX_LINE_BYTES
    });
    let clock = BusClock::new(
        session,
        keys,
        config.horizon.clone(),
        options.pacing,
        Duration::from_secs_f64(config.horizon.decision_timeout_s.max(0.0)),
    )
    .await?;
    let configurations = crate::Inbox::subscribe(session, &[keys.key(Topic::RunwayConfig)]).await?;
    let _token = crate::announce_node(session, keys, &name).await?;
    let mut feed = Feed {
        configurations,
        session,
        keys,
        name: name.clone(),
        source_name: source_name.clone(),
        clock,
        gate: TimeGate::new(
            (a.max_time_jump_s * 1000.0).round() as i64,
            a.time_jump_confirmations,
        ),
        tracker,
        events: Vec::new(),
        batch: Batcher {
            adapter: name,
            source: source_name,
            first_line: 1,
            lines: Vec::new(),
            limit: a.raw_batch_lines.max(1),
            sent: 0,
        },
        stats: AdapterStats::default(),
        last_line: None,
        repeats: RepeatFilter::default(),
    };
    loop {
        let line = if options.pacing == Pacing::Live {
            tokio::select! {
                line = reader.next() => line?,
                _ = tokio::time::sleep(IDLE_TICK) => {
                    feed.idle().await?;
                    continue;
                }
            }
        } else {
            reader.next().await?
        };
        let Some(line) = line else {
            break;
        };
        if feed.batch.lines.is_empty() {
            feed.batch.first_line = line.number;
        }
        // One UTF-8 check per line: the text goes to the batch, the parser reads it there.
        let (text, utf8) = match std::str::from_utf8(&line.bytes) {
            Ok(s) => (s.to_owned(), Ok(())),
            Err(e) => (String::from_utf8_lossy(&line.bytes).into_owned(), Err(e)),
        };
        let parsed = match utf8 {
            _ if line.cut_bytes > 0 => Err(LineError::new(
                "line",
                format!(
                    "longer than {} bytes ({} more bytes dropped)",
                    reader.max_line(),
                    line.cut_bytes
                ),
            )),
            Ok(()) => options.format.parse(&text, a.sbs_utc_offset_minutes),
            Err(e) => Err(LineError::new("line", format!("not UTF-8: {e}"))),
        };
        feed.batch.lines.push(text);
        match parsed {
            Err(e) => {
                feed.stats.malformed_lines += 1;
                feed.refuse(line.number, line.bytes, e.to_string()).await?;
            }
            Ok(Parsed::Nothing) => feed.stats.other_lines += 1,
            Ok(Parsed::Observation(o)) => feed.offer(o, line.number, line.bytes).await?,
            Ok(Parsed::Snapshot(s)) => feed.snapshot(s, line.number).await?,
        }
    }
    let held = feed.gate.finish();
    feed.take(held).await?;
    let end = feed.bus_ms();
    feed.batch.flush(session, keys, end).await?;
    // What is still unresolved at the end of the feed stays announced: the horizon
    // schedules it with the rest.
    feed.clock.finish().await?;
    let mut stats = feed.stats;
    stats.source = reader.stats.clone();
    stats.tracker = feed.tracker.stats().clone();
    stats.raw_batches = feed.batch.sent;
    stats.epochs_ticked = feed.clock.epochs_ticked;
    stats.decisions_missed = feed.clock.decisions_missed;
    Ok(stats)
}
