//! The optimizer node: planning windows in, recommended schedules and their Pareto sets out
//! (with `CongestionControl::Block`), each only after the independent checker passed it.
//! Windows are decided one at a time, in order, on a blocking thread.

use std::sync::Arc;

use zenoh::Session;

use crate::session::{BusError, publish};
use crate::{Inbox, reject, rejection};
use rosa_bus::keys::{Keys, Topic};
use rosa_bus::messages::{ParetoSet, PlanningWindow, RecommendedSchedule};
use rosa_bus::{decode, encode};
use rosa_stream::decide::{DecisionContext, decide};

const NODE: &str = "optimizer";

/// What the node did.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct OptimizerStats {
    pub decided: u64,
    pub failed: u64,
}

/// Runs until it has decided the last window or `stop` fires. `on_decision` sees every
/// published decision (for progress displays).
pub async fn run(
    session: Session,
    keys: Keys,
    ctx: Arc<DecisionContext>,
    mut stop: tokio::sync::watch::Receiver<bool>,
) -> Result<OptimizerStats, BusError> {
    let mut inbox = Inbox::subscribe(&session, &[keys.key(Topic::Window)]).await?;
    let _token = crate::announce_node(&session, &keys, NODE).await?;
    let mut stats = OptimizerStats::default();
    loop {
        let m = tokio::select! {
            m = inbox.recv() => match m { Some(m) => m, None => break },
            _ = stop.changed() => break,
        };
        let window: PlanningWindow = match decode(&m.payload) {
            Ok(w) => w,
            Err(e) => {
                stats.failed += 1;
                let t = rosa_bus::codec::header(&m.payload).map_or(0, |h| h.bus_time_ms);
                let r = rejection(NODE, t, &m.key, None, e.to_string(), m.payload);
                reject(&session, &keys, r).await?;
                continue;
            }
        };
        if window.config_digest != ctx.config_digest {
            tracing::warn!(
                window = window.index,
                "the window names config {} but this optimizer runs {}",
                window.config_digest,
                ctx.config_digest
            );
        }
        let last = window.last;
        let ctx2 = ctx.clone();
        let w2 = window.clone();
        let result = tokio::task::spawn_blocking(move || decide(&w2, &ctx2))
            .await
            .unwrap_or_else(|e| {
                Err(rosa_stream::decide::DecideError::Unsafe {
                    window: window.index,
                    reason: format!("the decision panicked: {e}"),
                })
            });
        match result {
            Ok(decision) => {
                stats.decided += 1;
                publish_decision(&session, &keys, &decision).await?;
            }
            Err(e) => {
                stats.failed += 1;
                let r = rejection(
                    NODE,
                    window.header.bus_time_ms,
                    &m.key,
                    None,
                    e.to_string(),
                    m.payload,
                );
                reject(&session, &keys, r).await?;
            }
        }
        if last {
            break;
        }
    }
    Ok(stats)
}

pub async fn publish_decision(
    session: &Session,
    keys: &Keys,
    decision: &RecommendedSchedule,
) -> Result<(), BusError> {
    let pareto = ParetoSet {
        header: decision.header,
        window_index: decision.window_index,
        points: decision.pareto.clone(),
    };
    publish(session, &keys.key(Topic::Pareto), encode(&pareto)).await?;
    publish(session, &keys.key(Topic::Recommended), encode(decision)).await
}
