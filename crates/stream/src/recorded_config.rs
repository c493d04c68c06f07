//! The configuration a recording was made with, kept in the recording itself (an MCAP
//! metadata record `rosa-config`: the effective rosa config as JSON, the airport file's
//! text, and their digest), so that an audit years later re-decides the recorded windows
//! under the configuration that decided them, without the files of the day.

use std::collections::BTreeMap;

use crate::config::RosaConfig;
use crate::decide::config_digest;
use rosa_core::airport::{Airport, ConfigError};

/// The name of the metadata record.
pub const RECORD: &str = "rosa-config";

/// Why a configuration cannot be kept in, or rebuilt from, a recording.
#[derive(Debug, thiserror::Error)]
pub enum RecordedConfigError {
    #[error("{0}")]
    AirportText(#[from] ConfigError),
    #[error("{RECORD}: config_json does not load: {0}")]
    ConfigJson(serde_json::Error),
    #[error("{RECORD}: {0}")]
    InvalidConfig(ConfigError),
    #[error("{RECORD}: airport_toml does not load: {0}")]
    AirportToml(ConfigError),
    #[error("{RECORD}: no field {0}")]
    MissingField(String),
    #[error(
        "{RECORD}: the configuration rebuilt has digest {rebuilt}, the recorded one {recorded}"
    )]
    DigestMismatch { rebuilt: String, recorded: String },
    #[error("the configuration and airport do not rebuild to what decides")]
    NoRoundTrip,
}

/// What feeds a recorded run: a replayed file, a surveillance feed, or other processes on
/// the bus (a recorder node on its own).
pub enum RunInput<'a> {
    Replay(&'a std::path::Path),
    Feed(String),
    Bus,
}

/// The metadata records of a recording made under `config`: `rosa` (airport, config
/// digest, code version, input, method) and, when it rebuilds, the configuration itself
/// (`rosa-config`). Every recorder writes these, so every recording can be audited alone.
pub fn recording_metadata(
    config: &RosaConfig,
    airport: &Airport,
    airport_name: &str,
    input: RunInput,
) -> BTreeMap<String, BTreeMap<String, String>> {
    let mut meta = BTreeMap::new();
    meta.insert("airport".into(), airport_name.to_lowercase());
    meta.insert("config_digest".into(), config_digest(config, airport));
    meta.insert("code_version".into(), env!("CARGO_PKG_VERSION").into());
    match input {
        RunInput::Replay(file) => meta.insert("replay".into(), file.display().to_string()),
        RunInput::Feed(source) => meta.insert("feed".into(), source),
        RunInput::Bus => None,
    };
    meta.insert("method".into(), config.horizon.method.clone());
    let mut records = BTreeMap::from([("rosa".to_owned(), meta)]);
    match record(config, airport, airport_name) {
        Ok(r) => {
            records.insert(RECORD.to_owned(), r);
        }
        Err(e) => tracing::warn!("the configuration is not kept in the recording: {e}"),
    }
    records
}

/// The record for `config` and `airport` (loaded as `airport_name`); an error when the
/// airport text cannot be read or the two would not rebuild to their digest.
pub fn record(
    config: &RosaConfig,
    airport: &Airport,
    airport_name: &str,
) -> Result<BTreeMap<String, String>, RecordedConfigError> {
    let (airport_toml, airport_file) = config.airport_text(airport_name, None)?;
    let config_json = serde_json::to_string(config).expect("the config serialises");
    let digest = config_digest(config, airport);
    // What an auditor will rebuild must be what decides: check the round trip now.
    let (config_back, airport_back) = parse(&config_json, &airport_toml, &airport_file)?;
    if config_digest(&config_back, &airport_back) != digest {
        return Err(RecordedConfigError::NoRoundTrip);
    }
    Ok(BTreeMap::from([
        ("config_json".to_owned(), config_json),
        ("airport_toml".to_owned(), airport_toml),
        ("airport_file".to_owned(), airport_file),
        ("config_digest".to_owned(), digest),
    ]))
}

fn parse(
    config_json: &str,
    airport_toml: &str,
    airport_file: &str,
) -> Result<(RosaConfig, Airport), RecordedConfigError> {
    let config: RosaConfig =
        serde_json::from_str(config_json).map_err(RecordedConfigError::ConfigJson)?;
    config
        .validate("<recorded config>")
        .map_err(RecordedConfigError::InvalidConfig)?;
    let airport =
        Airport::from_toml(airport_toml, airport_file).map_err(RecordedConfigError::AirportToml)?;
    Ok((config, airport))
}

/// The recorded configuration and airport, if the recording holds them: rebuilt and
/// checked against the digest recorded beside them.
pub fn load(
    metadata: &BTreeMap<String, BTreeMap<String, String>>,
) -> Option<Result<(RosaConfig, Airport), RecordedConfigError>> {
    let record = metadata.get(RECORD)?;
    let field = |name: &str| {
        record
            .get(name)
            .map(String::as_str)
            .ok_or_else(|| RecordedConfigError::MissingField(name.to_owned()))
    };
    Some((|| {
        let (config, airport) = parse(
            field("config_json")?,
            field("airport_toml")?,
            field("airport_file")?,
        )?;
        let rebuilt = config_digest(&config, &airport);
        let recorded = field("config_digest")?;
        if rebuilt != recorded {
            return Err(RecordedConfigError::DigestMismatch {
                rebuilt,
                recorded: recorded.to_owned(),
            });
        }
        Ok((config, airport))
    })())
}
