//! The replay node: publishes a recording's input channels on the bus in bus-time order.
//! `rate` paces it against the wall clock (2.0 = twice as fast); without a rate (`--max`) it
//! goes as fast as the pipeline allows. It publishes a clock tick at every decision epoch it
//! passes (the horizon manager holds its input while a decision is outstanding, so the
//! decisions do not depend on the speed). At the end it publishes a final tick (the horizon
//! plans what is left) and waits for the last decision.

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use serde::Serialize;
use zenoh::Session;

use crate::clock::{BusClock, Pacing};
use crate::session::{BusError, publish};
use crate::{reject, rejection};
use rosa_bus::keys::{Keys, Topic};
use rosa_bus::messages::{
    Disruption, DisruptionEvent, FlightAnnouncement, FlightCancellation, FlightUpdate,
    RunwayConfigChange,
};
use rosa_bus::recording::{RecordingError, RecordingReader};
use rosa_bus::{decode, encode};
use rosa_stream::horizon::HorizonConfig;

const NODE: &str = "replay";

#[derive(Debug, Clone)]
pub struct ReplayOptions {
    pub file: PathBuf,
    /// Bus seconds per wall second; None = as fast as the pipeline allows.
    pub rate: Option<f64>,
    /// Skip this much bus time from the first message.
    pub start_offset_s: f64,
    /// Stop at this much bus time after the first message.
    pub until_s: Option<f64>,
    pub topics: Vec<Topic>,
    /// How many times to play the file (each pass shifted in time, ids suffixed `#n`).
    pub passes: u32,
    pub horizon: HorizonConfig,
    /// How long to wait for a window's decision before going on regardless.
    pub decision_timeout: Duration,
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct ReplayStats {
    pub published: u64,
    pub skipped: u64,
    pub first_ms: Option<i64>,
    pub last_ms: Option<i64>,
    /// Clock ticks published at decision epochs.
    pub epochs_ticked: u64,
    pub decisions_missed: u64,
    /// The file ended in the middle of a record (everything before it was published).
    pub truncated: Option<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error(transparent)]
    Recording(#[from] RecordingError),
    #[error(transparent)]
    Bus(#[from] BusError),
}

/// Suffixes ids and shifts times of an input message for pass `pass` (> 0).
fn shifted(topic: Topic, data: &[u8], shift_ms: i64, pass: u32) -> Option<Vec<u8>> {
    let id = |s: &str| format!("{s}#{pass}");
    match topic {
        Topic::FlightArrival => {
            let mut a: FlightAnnouncement = decode(data).ok()?;
            a.header.bus_time_ms += shift_ms;
            a.flight_id = id(&a.flight_id);
            a.system_arrival_ms += shift_ms;
            a.ready_ms += shift_ms;
            a.target_ms += shift_ms;
            a.due_ms = a.due_ms.map(|d| d + shift_ms);
            Some(encode(&a))
        }
        Topic::FlightUpdate => {
            let mut u: FlightUpdate = decode(data).ok()?;
            u.header.bus_time_ms += shift_ms;
            u.flight_id = id(&u.flight_id);
            u.ready_ms = u.ready_ms.map(|v| v + shift_ms);
            u.target_ms = u.target_ms.map(|v| v + shift_ms);
            u.due_ms = u.due_ms.map(|v| v + shift_ms);
            Some(encode(&u))
        }
        Topic::FlightCancel => {
            let mut c: FlightCancellation = decode(data).ok()?;
            c.header.bus_time_ms += shift_ms;
            c.flight_id = id(&c.flight_id);
            Some(encode(&c))
        }
        Topic::RunwayConfig => {
            let mut m: RunwayConfigChange = decode(data).ok()?;
            m.header.bus_time_ms += shift_ms;
            m.effective_ms += shift_ms;
            Some(encode(&m))
        }
        Topic::Disruption => {
            let mut d: Disruption = decode(data).ok()?;
            d.header.bus_time_ms += shift_ms;
            d.id = id(&d.id);
            match &mut d.event {
                DisruptionEvent::RunwayClosure {
                    from_ms, until_ms, ..
                } => {
                    *from_ms += shift_ms;
                    *until_ms += shift_ms;
                }
                DisruptionEvent::GoAround { flight_id, at_ms } => {
                    *flight_id = id(flight_id);
                    *at_ms += shift_ms;
                }
                DisruptionEvent::NotReady {
                    flight_id,
                    ready_ms,
                } => {
                    *flight_id = id(flight_id);
                    *ready_ms += shift_ms;
                }
                DisruptionEvent::Priority { flight_id, .. } => *flight_id = id(flight_id),
            }
            Some(encode(&d))
        }
        _ => None,
    }
}

/// Waits until `key` has a matching subscriber (only other processes' with `remote_only`),
/// up to `deadline`. True if it has.
pub async fn wait_for_match(
    session: &Session,
    key: &str,
    remote_only: bool,
    deadline: Instant,
) -> Result<bool, BusError> {
    let err = |e: zenoh::Error| BusError::Publish {
        key: key.to_owned(),
        reason: e.to_string(),
    };
    let mut builder = session.declare_publisher(key.to_owned());
    if remote_only {
        builder = builder.allowed_destination(zenoh::sample::Locality::Remote);
    }
    let publisher = builder.await.map_err(err)?;
    loop {
        if publisher.matching_status().await.map_err(err)?.matching() {
            return Ok(true);
        }
        if Instant::now() >= deadline {
            return Ok(false);
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// Waits (up to `timeout`) until the horizon manager and the optimizer are up in other
/// processes (their liveliness tokens) and the announcements have a subscriber, so a replay
/// does not publish into the void. True if they are.
pub async fn wait_for_subscribers(
    session: &Session,
    keys: &Keys,
    timeout: Duration,
) -> Result<bool, BusError> {
    let deadline = Instant::now() + timeout;
    let pattern = keys.node_token("*");
    loop {
        let seen: BTreeSet<String> = crate::live_tokens(session, &pattern)
            .await?
            .iter()
            .map(|key| key.rsplit('/').next().unwrap_or(key).to_owned())
            .collect();
        if ["horizon", "optimizer"].iter().all(|n| seen.contains(*n)) {
            break;
        }
        if Instant::now() >= deadline {
            return Ok(false);
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    // Each node declares its subscriptions before its token, and declarations arrive in
    // order, so the horizon's subscriptions are known here by now; the matching status
    // confirms it for every topic the replay publishes to.
    for topic in Topic::INPUTS.into_iter().chain([Topic::Clock]) {
        if !wait_for_match(session, &keys.key(topic), false, deadline).await? {
            return Ok(false);
        }
    }
    Ok(true)
}

/// Plays the file; returns what it published.
pub async fn run(
    session: &Session,
    keys: &Keys,
    options: &ReplayOptions,
) -> Result<ReplayStats, ReplayError> {
    let pacing = match options.rate {
        Some(r) => Pacing::Rate(r),
        None => Pacing::Max,
    };
    let mut clock = BusClock::new(
        session,
        keys,
        options.horizon.clone(),
        pacing,
        options.decision_timeout,
    )
    .await?;
    let mut stats = ReplayStats::default();
    let mut shift_ms = 0i64;
    for pass in 0..options.passes.max(1) {
        let reader = RecordingReader::open(&options.file)?;
        let mut first: Option<i64> = None;
        let mut pass_last = 0i64;
        for record in reader {
            let record = match record {
                Ok(r) => r,
                Err(e) => {
                    let reason = e.to_string();
                    tracing::error!("{reason}");
                    let raw = Vec::new();
                    let t = clock.bus_ms().unwrap_or(0);
                    reject(
                        session,
                        keys,
                        rejection(
                            NODE,
                            t,
                            &options.file.display().to_string(),
                            None,
                            reason.clone(),
                            raw,
                        ),
                    )
                    .await?;
                    stats.truncated = Some(reason);
                    break;
                }
            };
            let Some(topic) = keys
                .topic_of(&record.key)
                .filter(|t| options.topics.contains(t))
            else {
                stats.skipped += 1;
                continue;
            };
            let t_ms = (record.publish_time_ns / 1_000_000) as i64 + shift_ms;
            let origin = *first.get_or_insert(t_ms);
            if (t_ms - origin) as f64 / 1000.0 < options.start_offset_s {
                stats.skipped += 1;
                continue;
            }
            if options
                .until_s
                .is_some_and(|u| (t_ms - origin) as f64 / 1000.0 > u)
            {
                break;
            }
            let data = if pass == 0 {
                record.data
            } else {
                shifted(topic, &record.data, shift_ms, pass).unwrap_or(record.data)
            };
            clock.advance_to(t_ms).await?;
            publish(session, &record.key, data).await?;
            stats.published += 1;
            stats.first_ms.get_or_insert(t_ms);
            stats.last_ms = Some(t_ms);
            pass_last = t_ms;
        }
        let span = pass_last - first.unwrap_or(pass_last);
        let w = options.horizon.window_ms();
        shift_ms += (span / w + 2) * w;
    }
    clock.finish().await?;
    stats.epochs_ticked = clock.epochs_ticked;
    stats.decisions_missed = clock.decisions_missed;
    Ok(stats)
}
