//! The nodes: thin adapters between the bus and library calls. Each is an async function
//! over a shared zenoh session, usable alone (`rosa node <name>`) or together (`rosa run`).
//! Subscriptions forward samples into a bounded inbox from zenoh's callback: when a node
//! falls behind, the callback waits, and the wait reaches the publisher (blocking
//! congestion control) instead of memory growing.

pub mod adapter;
pub mod certificates;
pub mod clock;
pub mod horizon;
pub mod optimizer;
pub mod recorder;
pub mod replay;
pub mod run;
pub mod session;
pub mod source;
pub mod study;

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

/// How many samples an inbox holds before its callback waits for the node to catch up.
pub const INBOX_CAPACITY: usize = 1024;

/// Samples of several subscriptions, merged in arrival order, at most [`INBOX_CAPACITY`]
/// waiting.
pub struct Inbox {
    rx: flume::Receiver<Incoming>,
    _subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
}

impl Inbox {
    pub async fn subscribe(session: &Session, keys: &[String]) -> Result<Inbox, BusError> {
        let (tx, rx) = flume::bounded(INBOX_CAPACITY);
        let mut subscribers = Vec::new();
        for key in keys {
            let tx = tx.clone();
            let sub = session
                .declare_subscriber(key.as_str())
                .callback(move |sample| {
                    deliver(
                        &tx,
                        Incoming {
                            key: sample.key_expr().as_str().to_owned(),
                            payload: sample.payload().to_bytes().into_owned(),
                        },
                    )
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

    /// The next sample; None once the subscriptions are gone.
    pub async fn recv(&mut self) -> Option<Incoming> {
        self.rx.recv_async().await.ok()
    }

    /// The next sample if one is waiting.
    pub fn try_recv(&mut self) -> Option<Incoming> {
        self.rx.try_recv().ok()
    }
}

/// Hands a sample to the inbox, waiting while it is full. The callback runs on the
/// publisher's thread for a publisher in this process (zenoh delivers locally inside `put`)
/// and on zenoh's receive thread for a remote one; on a worker of a multi-threaded tokio
/// runtime the wait is announced with `block_in_place`, so the node that drains the inbox
/// keeps running on another worker.
fn deliver(tx: &flume::Sender<Incoming>, sample: Incoming) {
    let sample = match tx.try_send(sample) {
        Ok(()) => return,
        Err(flume::TrySendError::Full(sample)) => sample,
        // The node has stopped listening; nothing waits for this sample.
        Err(flume::TrySendError::Disconnected(_)) => return,
    };
    let on_worker = tokio::runtime::Handle::try_current()
        .is_ok_and(|h| h.runtime_flavor() == tokio::runtime::RuntimeFlavor::MultiThread);
    if on_worker {
        tokio::task::block_in_place(|| {
            let _ = tx.send(sample);
        });
    } else {
        let _ = tx.send(sample);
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
