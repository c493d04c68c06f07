//! Opening the zenoh session from `[bus]` in rosa.toml ([`BusConfig`]), and publishing on it.
//! With `[bus.security]` the session speaks TLS only, presents this node's certificate,
//! requires one from every peer (signed by the same authority) and enforces the access
//! rules on what peers send.

use std::path::{Path, PathBuf};

use rosa_bus::{BusConfig, config::BusSecurity};
use zenoh::qos::CongestionControl;

/// rosa's access-control rules (which node may put which topic), used on every node of the
/// secure profile unless `bus.security.access_control` names another file.
pub const DEFAULT_ACCESS_CONTROL: &str = include_str!("../../../config/secure/acl.json5");

#[derive(Debug, thiserror::Error)]
pub enum BusError {
    #[error("bus configuration `{key}`: {reason}")]
    Config { key: String, reason: String },
    #[error("cannot open the zenoh session: {0}")]
    Open(String),
    #[error("{file}: {reason}")]
    Security { file: String, reason: String },
    #[error("publishing on {key}: {reason}")]
    Publish { key: String, reason: String },
    #[error("subscribing to {key}: {reason}")]
    Subscribe { key: String, reason: String },
}

/// The zenoh configuration for `bus`, for the process named `node` (its certificate in
/// the secure profile).
pub fn zenoh_config(bus: &BusConfig, node: &str) -> Result<zenoh::Config, BusError> {
    let mut c = zenoh::Config::default();
    let mut set = |key: &str, value: String| {
        c.insert_json5(key, &value).map_err(|e| BusError::Config {
            key: key.to_owned(),
            reason: e.to_string(),
        })
    };
    set("mode", json(&bus.mode))?;
    set("scouting/multicast/enabled", "false".into())?;
    set("listen/endpoints", json(&bus.listen))?;
    set("connect/endpoints", json(&bus.connect))?;
    if let Some(security) = &bus.security {
        let files = SecurityFiles::of(security, node)?;
        let tls = "transport/link/tls";
        set(&format!("{tls}/root_ca_certificate"), json(&files.ca))?;
        for side in ["listen", "connect"] {
            set(
                &format!("{tls}/{side}_certificate"),
                json(&files.certificate),
            )?;
            set(
                &format!("{tls}/{side}_private_key"),
                json(&files.private_key),
            )?;
        }
        set(&format!("{tls}/enable_mtls"), "true".into())?;
        set(&format!("{tls}/verify_name_on_connect"), "true".into())?;
        c.insert_json5("access_control", &files.access_control)
            .map_err(|e| BusError::Security {
                file: files.access_control_file.clone(),
                reason: format!("not zenoh access-control rules: {e}"),
            })?;
        let enabled = c.get_json("access_control/enabled").unwrap_or_default();
        let default = c
            .get_json("access_control/default_permission")
            .unwrap_or_default();
        if enabled != "true" || default != "\"deny\"" {
            return Err(BusError::Security {
                file: files.access_control_file,
                reason:
                    "the secure profile needs `enabled: true` and `default_permission: \"deny\"`"
                        .into(),
            });
        }
    }
    Ok(c)
}

/// The files of the secure profile for one node, checked to be there.
struct SecurityFiles {
    ca: String,
    certificate: String,
    private_key: String,
    access_control: String,
    access_control_file: String,
}

impl SecurityFiles {
    fn of(security: &BusSecurity, node: &str) -> Result<SecurityFiles, BusError> {
        let dir = Path::new(&security.certificates);
        let identity = security.identity.as_deref().unwrap_or(node);
        let existing = |path: PathBuf, what: &str| -> Result<String, BusError> {
            let file = path.display().to_string();
            if path.is_file() {
                Ok(file)
            } else {
                Err(BusError::Security {
                    file,
                    reason: format!(
                        "{what} is missing (`rosa certs --out {}` makes a test set)",
                        dir.display()
                    ),
                })
            }
        };
        let (access_control, access_control_file) = match &security.access_control {
            None => (
                DEFAULT_ACCESS_CONTROL.to_owned(),
                "<built-in config/secure/acl.json5>".to_owned(),
            ),
            Some(file) => (
                std::fs::read_to_string(file).map_err(|e| BusError::Security {
                    file: file.clone(),
                    reason: format!("cannot read the access-control rules: {e}"),
                })?,
                file.clone(),
            ),
        };
        Ok(SecurityFiles {
            ca: existing(dir.join("ca.pem"), "the certificate authority")?,
            certificate: existing(
                dir.join(format!("{identity}.pem")),
                &format!("the certificate of `{identity}`"),
            )?,
            private_key: existing(
                dir.join(format!("{identity}-key.pem")),
                &format!("the private key of `{identity}`"),
            )?,
            access_control,
            access_control_file,
        })
    }
}

/// A value as zenoh's JSON5 settings take it.
fn json<T: serde::Serialize + ?Sized>(value: &T) -> String {
    serde_json::to_string(value).expect("strings and lists of strings serialise")
}

/// Opens the session of the process named `node` (see [`zenoh_config`]).
pub async fn open(bus: &BusConfig, node: &str) -> Result<zenoh::Session, BusError> {
    zenoh::open(zenoh_config(bus, node)?)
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
