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

/// zenoh's link protocols (`<protocol>/<address>` endpoints).
const PROTOCOLS: [&str; 7] = [
    "tcp",
    "udp",
    "tls",
    "quic",
    "ws",
    "unixsock-stream",
    "unixpipe",
];

impl BusConfig {
    /// Checks the section (zenoh checks the addresses themselves when the session opens);
    /// the error names the key.
    pub fn validate(&self) -> Result<(), rosa_core::settings::InvalidKey> {
        let bad = |key: String, expected: String| rosa_core::settings::InvalidKey {
            key,
            expected,
            value: f64::NAN,
        };
        if !["peer", "client"].contains(&self.mode.as_str()) {
            return Err(bad(
                "bus.mode".into(),
                format!("\"peer\" or \"client\" (found \"{}\")", self.mode),
            ));
        }
        for (name, list) in [("listen", &self.listen), ("connect", &self.connect)] {
            for (i, endpoint) in list.iter().enumerate() {
                let known = endpoint
                    .split_once('/')
                    .is_some_and(|(p, addr)| PROTOCOLS.contains(&p) && !addr.is_empty());
                if !known {
                    return Err(bad(
                        format!("bus.{name}[{i}]"),
                        format!(
                            "an endpoint <protocol>/<address> with protocol {} (found \"{endpoint}\")",
                            PROTOCOLS.join(", ")
                        ),
                    ));
                }
            }
        }
        if self.mode == "client" && self.connect.is_empty() {
            return Err(bad(
                "bus.connect".into(),
                "a router to connect to in client mode".into(),
            ));
        }
        Ok(())
    }
}
