//! Opening the zenoh session from `[bus]` in rosa.toml ([`BusConfig`]), and publishing on it.

use rosa_bus::BusConfig;
use zenoh::qos::CongestionControl;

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
