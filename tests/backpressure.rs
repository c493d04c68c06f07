//! Backpressure on the bus: a node's inbox is bounded, and a publisher that outruns the node
//! waits (blocking congestion control) — nothing is dropped and nothing piles up in memory.
//! Checked for a publisher in the same process (zenoh delivers inside `put`) and for one in
//! another session over loopback TCP (zenoh's receive thread waits, the link fills).

mod common;

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use common::free_port;
use rosa_bus::BusConfig;
use rosa_nodes::{INBOX_CAPACITY, Inbox, session};

const KEY: &str = "rosa-test/backpressure/flood";
const MESSAGES: usize = 8 * INBOX_CAPACITY;
/// Large enough that the flood (64 MiB) outgrows the link's and zenoh's buffers.
const PAYLOAD: usize = 8 * 1024;

/// Publishes `MESSAGES` numbered samples on `KEY`, counting those `put` has returned from.
fn flood(publisher: zenoh::Session, sent: Arc<AtomicUsize>) -> tokio::task::JoinHandle<()> {
    tokio::spawn(async move {
        for i in 0..MESSAGES {
            let mut payload = (i as u64).to_le_bytes().to_vec();
            payload.resize(PAYLOAD, 0);
            session::publish(&publisher, KEY, payload).await.unwrap();
            sent.store(i + 1, Ordering::SeqCst);
        }
    })
}

/// Waits until the count has not moved for a while (the publisher is stuck or done).
async fn settled(sent: &AtomicUsize) -> usize {
    let mut last = usize::MAX;
    loop {
        tokio::time::sleep(Duration::from_millis(400)).await;
        let now = sent.load(Ordering::SeqCst);
        if now == last {
            return now;
        }
        last = now;
    }
}

/// Subscribes, lets `publisher` flood an inbox nobody reads, then reads everything.
async fn publisher_waits_and_nothing_is_lost(
    subscriber: zenoh::Session,
    publisher: zenoh::Session,
) {
    let mut inbox = Inbox::subscribe(&subscriber, &[KEY.to_owned()])
        .await
        .unwrap();
    // The subscription must be known to the publisher (another session learns of it over
    // the link) before the flood starts: empty samples until one arrives.
    loop {
        session::publish(&publisher, KEY, Vec::new()).await.unwrap();
        if tokio::time::timeout(Duration::from_millis(200), inbox.recv())
            .await
            .is_ok()
        {
            break;
        }
    }
    let sent = Arc::new(AtomicUsize::new(0));
    let task = flood(publisher, sent.clone());
    let stuck_at = settled(&sent).await;
    assert!(
        stuck_at < MESSAGES,
        "the publisher should wait for the node, but put all {MESSAGES} samples"
    );
    assert!(
        stuck_at >= INBOX_CAPACITY,
        "the publisher stopped at {stuck_at}, before the inbox was full"
    );
    for expected in 0..MESSAGES as u64 {
        let mut m = inbox.try_recv();
        while m.as_ref().is_none_or(|m| m.payload.is_empty()) {
            m = tokio::time::timeout(Duration::from_secs(30), inbox.recv())
                .await
                .unwrap_or_else(|_| panic!("sample {expected} never came"));
        }
        let m = m.unwrap();
        let got = u64::from_le_bytes(m.payload[..8].try_into().unwrap());
        assert_eq!(got, expected, "samples lost or reordered");
    }
    task.await.unwrap();
    assert_eq!(sent.load(Ordering::SeqCst), MESSAGES);
    assert!(inbox.try_recv().is_none(), "more samples than were sent");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_publisher_in_the_same_process_waits_for_a_full_inbox() {
    let s = session::open(&BusConfig::default(), "run").await.unwrap();
    publisher_waits_and_nothing_is_lost(s.clone(), s).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_publisher_over_tcp_waits_for_a_full_inbox() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let listening = BusConfig {
        listen: vec![endpoint.clone()],
        ..BusConfig::default()
    };
    let connecting = BusConfig {
        listen: Vec::new(),
        connect: vec![endpoint],
        ..BusConfig::default()
    };
    let subscriber = session::open(&listening, "recorder").await.unwrap();
    let publisher = session::open(&connecting, "replay").await.unwrap();
    publisher_waits_and_nothing_is_lost(subscriber, publisher).await;
}
