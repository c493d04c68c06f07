//! Opening the zenoh session from `[bus]` in rosa.toml, and publishing on it. Defaults keep
//! everything on loopback: peer mode, multicast scouting off, listening on a free loopback
//! port, no router.

use serde::{Deserialize, Serialize};
use zenoh::qos::CongestionControl;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BusConfig {
    /// zenoh mode: "peer" or "client" (with a router in `connect`).
    pub mode: String,
    /// Endpoints to listen on, e.g. "tcp/127.0.0.1:7447".
    pub listen: Vec<String>,
    /// Endpoints to connect to (other rosa processes or a router).
    pub connect: Vec<String>,
}

impl Default for BusConfig {
    fn default() -> Self {
        BusConfig {
            mode: "peer".into(),
            listen: vec!["tcp/127.0.0.1:0".into()],
            connect: Vec::new(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum BusError {
    #[error("bus configuration `{key}`: {reason}")]
    Config { key: String, reason: String },
    #[error("cannot open the zenoh session: {0}")]
    Open(String),
    #[error("publishing on {key}: {reason}")]
    Publish { key: String, reason: String },
    #[error("subscribing to {key}: {reason}")]
    Subscribe { key: String, reason: String },
}

/// The zenoh configuration for `bus`.
pub fn zenoh_config(bus: &BusConfig) -> Result<zenoh::Config, BusError> {
    let mut c = zenoh::Config::default();
    let mut set = |key: &str, value: String| {
        c.insert_json5(key, &value).map_err(|e| BusError::Config {
            key: key.to_owned(),
            reason: e.to_string(),
        })
    };
    set("mode", serde_json::to_string(&bus.mode).expect("a string"))?;
    set("scouting/multicast/enabled", "false".into())?;
    set(
        "listen/endpoints",
        serde_json::to_string(&bus.listen).expect("strings"),
    )?;
    set(
        "connect/endpoints",
        serde_json::to_string(&bus.connect).expect("strings"),
    )?;
    Ok(c)
}

pub async fn open(bus: &BusConfig) -> Result<zenoh::Session, BusError> {
    zenoh::open(zenoh_config(bus)?)
        .await
        .map_err(|e| BusError::Open(e.to_string()))
}

/// Publishes `bytes` on `key`, blocking rather than dropping under congestion: everything
/// on rosa's bus is recorded for audit.
pub async fn publish(session: &zenoh::Session, key: &str, bytes: Vec<u8>) -> Result<(), BusError> {
    session
        .put(key, bytes)
        .congestion_control(CongestionControl::Block)
        .await
        .map_err(|e| BusError::Publish {
            key: key.to_owned(),
            reason: e.to_string(),
        })
}
