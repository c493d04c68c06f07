//! The nodes: thin adapters between the bus and library calls. Each is an async function
//! over a shared zenoh session, usable alone (`rosa node <name>`) or together (`rosa run`).
//! Subscriptions forward samples into an unbounded channel from zenoh's callback, so a busy
//! node never blocks the bus.

pub mod adapter;
pub mod clock;
pub mod horizon;
pub mod optimizer;
pub mod recorder;
pub mod replay;
pub mod run;
pub mod session;
pub mod source;
pub mod study;

use tokio::sync::mpsc;
use zenoh::Session;

use crate::session::{BusError, publish};
use rosa_bus::keys::Keys;
use rosa_bus::messages::{Header, Rejected};

/// A received sample.
#[derive(Debug, Clone)]
pub struct Incoming {
    pub key: String,
    pub payload: Vec<u8>,
}

/// Samples of several subscriptions, merged in arrival order.
pub struct Inbox {
    pub rx: mpsc::UnboundedReceiver<Incoming>,
    _subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
}

impl Inbox {
    pub async fn subscribe(session: &Session, keys: &[String]) -> Result<Inbox, BusError> {
        let (tx, rx) = mpsc::unbounded_channel();
        let mut subscribers = Vec::new();
        for key in keys {
            let tx = tx.clone();
            let sub = session
                .declare_subscriber(key.as_str())
                .callback(move |sample| {
                    let _ = tx.send(Incoming {
                        key: sample.key_expr().as_str().to_owned(),
                        payload: sample.payload().to_bytes().into_owned(),
                    });
                })
                .await
                .map_err(|e| BusError::Subscribe {
                    key: key.clone(),
                    reason: e.to_string(),
                })?;
            subscribers.push(sub);
        }
        Ok(Inbox {
            rx,
            _subscribers: subscribers,
        })
    }
}

/// Announces a running node to other processes (the replay waits for its peers); dropping
/// the token withdraws it.
pub async fn announce_node(
    session: &Session,
    keys: &Keys,
    node: &str,
) -> Result<zenoh::liveliness::LivelinessToken, BusError> {
    declare_token(session, keys.node_token(node)).await
}

/// Holds a liveliness token on `key` while the returned value lives.
pub async fn declare_token(
    session: &Session,
    key: String,
) -> Result<zenoh::liveliness::LivelinessToken, BusError> {
    session
        .liveliness()
        .declare_token(key.clone())
        .await
        .map_err(|e| BusError::Publish {
            key,
            reason: e.to_string(),
        })
}

/// The keys of the liveliness tokens alive now under `pattern`.
pub async fn live_tokens(
    session: &Session,
    pattern: &str,
) -> Result<std::collections::BTreeSet<String>, BusError> {
    let replies = session
        .liveliness()
        .get(pattern)
        .await
        .map_err(|e| BusError::Subscribe {
            key: pattern.to_owned(),
            reason: e.to_string(),
        })?;
    let mut keys = std::collections::BTreeSet::new();
    while let Ok(reply) = replies.recv_async().await {
        if let Ok(sample) = reply.result() {
            keys.insert(sample.key_expr().as_str().to_owned());
        }
    }
    Ok(keys)
}

/// Publishes a rejected input on `errors` (the reason and the raw bytes) and logs it.
pub async fn reject(session: &Session, keys: &Keys, message: Rejected) -> Result<(), BusError> {
    tracing::warn!(
        node = message.node,
        topic = message.topic,
        flight = ?message.flight_id,
        "rejected: {}",
        message.reason
    );
    publish(
        session,
        &keys.key(rosa_bus::Topic::Errors),
        rosa_bus::encode(&message),
    )
    .await
}

/// A rejection of `raw` received on `topic`.
pub fn rejection(
    node: &str,
    bus_time_ms: i64,
    topic: &str,
    flight_id: Option<String>,
    reason: String,
    raw: Vec<u8>,
) -> Rejected {
    Rejected {
        header: Header::at(bus_time_ms),
        node: node.to_owned(),
        topic: topic.to_owned(),
        flight_id,
        reason,
        raw,
    }
}
