//! `[bus]` in rosa.toml: how a process joins the bus. Plain data, so that the crates that
//! plan and record do not compile zenoh; the session itself is opened by `rosa-nodes`.
//! Defaults keep everything on loopback: peer mode, multicast scouting off, listening on a
//! free loopback port, no router. `[bus.security]` turns on the secure profile: TLS with
//! mutual authentication (a certificate per node) and zenoh access control.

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
    /// The secure profile; absent: plain TCP on loopback, no authentication.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub security: Option<BusSecurity>,
}

/// `[bus.security]`: who a process is on the bus and what each node may do there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BusSecurity {
    /// The directory `rosa certs` writes: `ca.pem` (the authority every node trusts) and,
    /// per node, `<name>.pem` with `<name>-key.pem`. Relative to the config file.
    pub certificates: String,
    /// Which certificate this process presents; by default the node it runs (`adapter`,
    /// `replay`, `horizon`, `optimizer`, `recorder`, `study`, `study-worker`, `run`). Its
    /// common name is the subject the access-control rules name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub identity: Option<String>,
    /// A zenoh access-control file (JSON5) replacing rosa's built-in rules
    /// (`config/secure/acl.json5`); relative to the config file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub access_control: Option<String>,
}

impl BusSecurity {
    /// Makes the paths absolute against `dir` (the config file's directory).
    pub fn resolve(&mut self, dir: &std::path::Path) {
        fn join(dir: &std::path::Path, p: &str) -> String {
            dir.join(p).display().to_string()
        }
        self.certificates = join(dir, &self.certificates);
        self.access_control = self.access_control.as_deref().map(|p| join(dir, p));
    }
}

impl Default for BusConfig {
    fn default() -> Self {
        BusConfig {
            mode: "peer".into(),
            listen: vec!["tcp/127.0.0.1:0".into()],
            connect: Vec::new(),
            security: None,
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
        if self.security.is_some() {
            for (name, list) in [("listen", &self.listen), ("connect", &self.connect)] {
                if let Some((i, e)) = list
                    .iter()
                    .enumerate()
                    .find(|(_, e)| !e.starts_with("tls/"))
                {
                    return Err(bad(
                        format!("bus.{name}[{i}]"),
                        format!("a tls/ endpoint, since [bus.security] is set (found \"{e}\")"),
                    ));
                }
            }
        }
        if let Some(identity) = self.security.as_ref().and_then(|s| s.identity.as_deref()) {
            let plain = !identity.is_empty()
                && identity
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
            if !plain {
                return Err(bad(
                    "bus.security.identity".into(),
                    format!(
                        "a certificate name of letters, digits, - and _ (found \"{identity}\")"
                    ),
                ));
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
