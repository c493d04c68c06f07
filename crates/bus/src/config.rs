//! `[bus]` in rosa.toml: how a process joins the bus. Plain data, so that the crates that
//! plan and record do not compile zenoh; the session itself is opened by `rosa-nodes`.
//! Defaults keep everything on loopback: peer mode, multicast scouting off, listening on a
//! free loopback port, no router.

use serde::{Deserialize, Serialize};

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
