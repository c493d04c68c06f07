//! The horizon-manager node: flight announcements, updates, cancellations, runway
//! configuration changes and clock ticks in; planning windows out. Decisions are read back as the flights' plans. Input is taken
//! strictly in order, and while a window's decision is outstanding the input waits (for at
//! most `horizon.decision_timeout_s`, then the next window says the decision is missing),
//! so the windows do not depend on how fast the input comes or the optimizer answers.
//! Decisions come on their own inbox: while one is awaited the input is not read, so a
//! fast feed waits on its bounded inbox instead of queueing here.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use zenoh::Session;

use crate::session::{BusError, publish};
use crate::{Inbox, Incoming, reject, rejection};
use rosa_bus::keys::{Keys, Topic};
use rosa_bus::messages::{
    ClockTick, Disruption, FlightAnnouncement, FlightCancellation, FlightUpdate, PlanningWindow,
    RecommendedSchedule, RunwayConfigChange,
};
use rosa_bus::{decode, encode};
use rosa_stream::horizon::{Horizon, HorizonStats, Refusal};

const NODE: &str = "horizon";

/// Runs until the last window is issued (the input ended) or `stop` fires.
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
        Topic::RunwayConfig,
        Topic::Disruption,
        Topic::Clock,
    ];
    let mut inbox = Inbox::subscribe(&session, &inputs.map(|t| keys.key(t))).await?;
    let mut decisions = Inbox::subscribe(&session, &[keys.key(Topic::Recommended)]).await?;
    let _token = crate::announce_node(&session, &keys, NODE).await?;
    let timeout = Duration::from_secs_f64(horizon.config().decision_timeout_s);
    let mut queue: VecDeque<Incoming> = VecDeque::new();
    let mut waiting_since: Option<Instant> = None;
    let mut bus_time = i64::MIN;
    while !horizon.finished() {
        // Take queued input in order until a window is issued.
        while !horizon.awaiting() && !horizon.finished() {
            if let Some(w) = horizon.poll() {
                issue(&session, &keys, &w).await?;
                break;
            }
            let Some(m) = queue.front() else { break };
            let topic = keys.topic_of(&m.key);
            let time = rosa_bus::codec::header(&m.payload).map(|h| h.bus_time_ms);
            if let Ok(t) = time {
                // A message dated absurdly or far ahead moves nothing: refused as it is.
                if let Err(refusal) = horizon.check_time(t, topic == Some(Topic::Clock)) {
                    horizon.count_rejected();
                    let m = queue.pop_front().expect("front");
                    let r = rejection(
                        NODE,
                        bus_time.max(0),
                        &m.key,
                        None,
                        refusal.reason,
                        m.payload,
                    );
                    reject(&session, &keys, r).await?;
                    continue;
                }
                bus_time = bus_time.max(t);
            }
            if let Some(w) = horizon.epochs_until(bus_time) {
                issue(&session, &keys, &w).await?;
                break;
            }
            let m = queue.pop_front().expect("front");
            let outcome = match topic {
                Some(t) => apply(&mut horizon, t, &m.payload, bus_time),
                None => Ok(None),
            };
            match outcome {
                Ok(Some(w)) => {
                    issue(&session, &keys, &w).await?;
                    break;
                }
                Ok(None) => {}
                Err(refusal) => {
                    let r = rejection(
                        NODE,
                        bus_time.max(0),
                        &m.key,
                        refusal.flight_id,
                        refusal.reason,
                        m.payload,
                    );
                    reject(&session, &keys, r).await?;
                }
            }
        }
        if horizon.finished() {
            break;
        }
        if horizon.awaiting() {
            waiting_since.get_or_insert_with(Instant::now);
        } else {
            waiting_since = None;
        }
        let wait = waiting_since.map(|t| timeout.saturating_sub(t.elapsed()));
        // At most the one message that made a window due waits in `queue`.
        let reading = !horizon.awaiting();
        let incoming = tokio::select! {
            m = inbox.recv(), if reading => match m { Some(m) => Some(m), None => break },
            d = decisions.recv() => match d { Some(d) => {
                if let Ok(r) = decode::<RecommendedSchedule>(&d.payload) {
                    horizon.on_decision(&r);
                }
                continue;
            }, None => break },
            _ = tokio::time::sleep(wait.unwrap_or(Duration::from_secs(3600))), if wait.is_some() => None,
            _ = stop.changed() => break,
        };
        match incoming {
            Some(m) => queue.push_back(m),
            None => {
                tracing::warn!("no decision within the timeout; going on without it");
                horizon.give_up_waiting();
                waiting_since = None;
            }
        }
    }
    Ok(horizon.stats())
}

async fn issue(session: &Session, keys: &Keys, w: &PlanningWindow) -> Result<(), BusError> {
    if w.previous_decision_missing {
        tracing::warn!(
            window = w.index,
            "issued without the previous window's decision"
        );
    }
    publish(session, &keys.key(Topic::Window), encode(w)).await
}

/// Decodes an input; a message that does not decode is counted as rejected.
fn decoded<T: rosa_bus::BusMessage>(horizon: &mut Horizon, payload: &[u8]) -> Result<T, Refusal> {
    decode(payload).map_err(|e| {
        horizon.count_rejected();
        Refusal {
            flight_id: None,
            reason: e.to_string(),
        }
    })
}

/// Applies one input message; a refusal says why (and for which flight). The input's end
/// returns the last window.
fn apply(
    horizon: &mut Horizon,
    topic: Topic,
    payload: &[u8],
    bus_time: i64,
) -> Result<Option<PlanningWindow>, Refusal> {
    match topic {
        Topic::FlightArrival => {
            let a: FlightAnnouncement = decoded(horizon, payload)?;
            horizon.on_announcement(&a).map(|_| None)
        }
        Topic::FlightUpdate => {
            let u: FlightUpdate = decoded(horizon, payload)?;
            horizon.on_update(&u).map(|_| None)
        }
        Topic::FlightCancel => {
            let c: FlightCancellation = decoded(horizon, payload)?;
            horizon.on_cancel(&c).map(|_| None)
        }
        Topic::RunwayConfig => {
            let m: RunwayConfigChange = decoded(horizon, payload)?;
            horizon.on_runway_config(&m).map(|_| None)
        }
        Topic::Disruption => {
            let d: Disruption = decoded(horizon, payload)?;
            horizon.on_disruption(&d).map(|_| None)
        }
        Topic::Clock => {
            let c: ClockTick = decoded(horizon, payload)?;
            Ok(if c.final_tick {
                horizon.finish(bus_time.max(c.header.bus_time_ms))
            } else {
                None
            })
        }
        _ => Ok(None),
    }
}
