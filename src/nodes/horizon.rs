//! The horizon-manager node: flight announcements, updates, cancellations and clock ticks
//! in; sealed windows out. Decisions are read back to build each window's frozen tail; a
//! window is sealed once the previous window's decision is in (or after
//! `horizon.decision_timeout_s` without it, flagged).

use std::time::{Duration, Instant};

use zenoh::Session;

use crate::bus::keys::{Keys, Topic};
use crate::bus::messages::{
    ClockTick, FlightAnnouncement, FlightCancellation, FlightUpdate, RecommendedSchedule,
};
use crate::bus::session::{BusError, publish};
use crate::bus::{decode, encode};
use crate::horizon::{Horizon, HorizonStats, Refusal};
use crate::nodes::{Inbox, reject, rejection};

const NODE: &str = "horizon";

/// Runs until the last window is sealed (the input ended) or `stop` fires.
pub async fn run(
    session: Session,
    keys: Keys,
    mut horizon: Horizon,
    mut stop: tokio::sync::watch::Receiver<bool>,
) -> Result<HorizonStats, BusError> {
    let inputs = [
        Topic::FlightArrival,
        Topic::FlightUpdate,
        Topic::FlightCancel,
        Topic::Clock,
        Topic::Recommended,
    ];
    let mut inbox = Inbox::subscribe(&session, &inputs.map(|t| keys.key(t))).await?;
    let _token = crate::nodes::announce_node(&session, &keys, NODE).await?;
    let timeout = Duration::from_secs_f64(horizon.config().decision_timeout_s.max(0.0));
    let mut waiting_since: Option<Instant> = None;
    let mut bus_time = i64::MIN;
    let mut last_sealed = false;
    while !last_sealed {
        let incoming = tokio::select! {
            m = inbox.rx.recv() => m,
            _ = tokio::time::sleep(Duration::from_millis(100)), if horizon.waiting() > 0 => None,
            _ = stop.changed() => break,
        };
        if let Some(m) = incoming {
            let topic = keys.topic_of(&m.key);
            if let Some(t) = topic.filter(|t| *t != Topic::Recommended) {
                if let Ok(h) = crate::bus::codec::header(&m.payload) {
                    bus_time = bus_time.max(h.bus_time_ms);
                    horizon.advance(bus_time);
                }
                let outcome = apply(&mut horizon, t, &m.payload, bus_time);
                if let Err(refusal) = outcome {
                    reject(
                        &session,
                        &keys,
                        rejection(
                            NODE,
                            bus_time.max(0),
                            &m.key,
                            refusal.flight_id,
                            refusal.reason,
                            m.payload,
                        ),
                    )
                    .await?;
                }
            } else if topic == Some(Topic::Recommended) {
                if let Ok(r) = decode::<RecommendedSchedule>(&m.payload) {
                    horizon.on_decision(&r);
                }
            }
        }
        // Seal what can be sealed; force after the timeout.
        loop {
            let force = waiting_since.is_some_and(|t| t.elapsed() >= timeout);
            let Some(window) = horizon.seal_next(force) else {
                break;
            };
            if window.previous_decision_missing {
                tracing::warn!(
                    window = window.index,
                    "sealed without the previous window's decision"
                );
            }
            waiting_since = None;
            last_sealed = window.last;
            publish(&session, &keys.key(Topic::Window), encode(&window)).await?;
        }
        if horizon.waiting() > 0 {
            waiting_since.get_or_insert_with(Instant::now);
        } else {
            waiting_since = None;
        }
    }
    Ok(horizon.stats())
}

/// Decodes an input; a message that does not decode is counted as rejected.
fn decoded<T: serde::de::DeserializeOwned>(
    horizon: &mut Horizon,
    payload: &[u8],
) -> Result<T, Refusal> {
    decode(payload).map_err(|e| {
        horizon.count_rejected();
        Refusal {
            flight_id: None,
            reason: e.to_string(),
        }
    })
}

/// Applies one input message; a refusal says why (and for which flight).
fn apply(
    horizon: &mut Horizon,
    topic: Topic,
    payload: &[u8],
    bus_time: i64,
) -> Result<(), Refusal> {
    match topic {
        Topic::FlightArrival => {
            let a: FlightAnnouncement = decoded(horizon, payload)?;
            horizon.on_announcement(&a).map(|_| ())
        }
        Topic::FlightUpdate => {
            let u: FlightUpdate = decoded(horizon, payload)?;
            horizon.on_update(&u).map(|_| ())
        }
        Topic::FlightCancel => {
            let c: FlightCancellation = decoded(horizon, payload)?;
            horizon.on_cancel(&c).map(|_| ())
        }
        Topic::Clock => {
            let c: ClockTick = decoded(horizon, payload)?;
            if c.final_tick {
                horizon.finish(bus_time.max(c.header.bus_time_ms));
            }
            Ok(())
        }
        _ => Ok(()),
    }
}
