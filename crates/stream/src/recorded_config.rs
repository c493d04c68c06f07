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
    let digest = config_digest(config, airport);
    let mut meta = BTreeMap::new();
    meta.insert("airport".into(), airport_name.to_lowercase());
    meta.insert("config_digest".into(), digest.clone());
    meta.insert("code_version".into(), env!("CARGO_PKG_VERSION").into());
    match input {
        RunInput::Replay(file) => meta.insert("replay".into(), file.display().to_string()),
        RunInput::Feed(source) => meta.insert("feed".into(), source),
        RunInput::Bus => None,
    };
    meta.insert("method".into(), config.horizon.method.clone());
    let mut records = BTreeMap::from([("rosa".to_owned(), meta)]);
    match record(config, airport_name, digest) {
        Ok(r) => {
            records.insert(RECORD.to_owned(), r);
        }
        Err(e) => tracing::warn!("the configuration is not kept in the recording: {e}"),
    }
    records
}

/// A configuration rebuilt from a recording, with the digest it was recorded under (the
/// current definition's, or for older recordings the one of `legacy_config_digest`).
#[derive(Debug, Clone)]
pub struct RecordedConfig {
    pub config: RosaConfig,
    pub airport: Airport,
    pub digest: String,
}

/// The record for `config` and its airport (loaded as `airport_name`, of digest `digest`);
/// an error when the airport text cannot be read or the two would not rebuild to the digest.
fn record(
    config: &RosaConfig,
    airport_name: &str,
    digest: String,
) -> Result<BTreeMap<String, String>, RecordedConfigError> {
    let (airport_toml, airport_file) = config.airport_text(airport_name, None)?;
    let config_json = serde_json::to_string(config).expect("the config serialises");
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
    let value: serde_json::Value =
        serde_json::from_str(config_json).map_err(RecordedConfigError::ConfigJson)?;
    let mut config: RosaConfig =
        serde_json::from_value(value.clone()).map_err(RecordedConfigError::ConfigJson)?;
    // Recorded before the stability states existed: it ran the hold rule, and re-decides so.
    if value.pointer("/horizon/stability/states").is_none() {
        config.horizon.stability.states = None;
    }
    // Recorded before windows had recommendation weights of their own: the optimizer's chose.
    if value.pointer("/horizon/recommend_weights").is_none() {
        config.horizon.recommend_weights = None;
    }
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
) -> Option<Result<RecordedConfig, RecordedConfigError>> {
    let record = metadata.get(RECORD)?;
    let field = |name: &str| {
        record
            .get(name)
            .map(String::as_str)
            .ok_or_else(|| RecordedConfigError::MissingField(name.to_owned()))
    };
    Some((|| {
        let config_json = field("config_json")?;
        let (config, airport) = parse(config_json, field("airport_toml")?, field("airport_file")?)?;
        let recorded = field("config_digest")?;
        let rebuilt = config_digest(&config, &airport);
        let legacy = || crate::decide::legacy_config_digest(config_json, &airport);
        if rebuilt != recorded && legacy() != recorded {
            return Err(RecordedConfigError::DigestMismatch {
                rebuilt,
                recorded: recorded.to_owned(),
            });
        }
        Ok(RecordedConfig {
            config,
            airport,
            digest: recorded.to_owned(),
        })
    })())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_checks_against_its_digest_by_either_definition() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/rosa.toml");
        let config = RosaConfig::load(&path).unwrap();
        let airport = config.airport("iad", None).unwrap();
        let mut records = recording_metadata(&config, &airport, "iad", RunInput::Bus);
        assert!(load(&records).unwrap().is_ok());
        // A recording made before the digest covered only what decides carries the older
        // digest of the same configuration: it still rebuilds.
        let json = &records[RECORD]["config_json"];
        let legacy = crate::decide::legacy_config_digest(json, &airport);
        assert_ne!(legacy, config_digest(&config, &airport));
        records
            .get_mut(RECORD)
            .unwrap()
            .insert("config_digest".into(), legacy);
        assert!(load(&records).unwrap().is_ok());
        // Any other digest does not.
        records
            .get_mut(RECORD)
            .unwrap()
            .insert("config_digest".into(), "0".repeat(16));
        let e = load(&records).unwrap().unwrap_err();
        assert!(
            matches!(e, RecordedConfigError::DigestMismatch { .. }),
            "{e}"
        );
    }

    #[test]
    fn a_configuration_recorded_before_the_windows_own_weights_keeps_the_optimizers() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/rosa.toml");
        let mut config = RosaConfig::load(&path).unwrap();
        assert_eq!(config.horizon.recommend_weights, Some([0.9, 0.1]));
        let airport = config.airport("iad", None).unwrap();
        // Such a configuration: the key absent from its JSON, its digest without it.
        config.horizon.recommend_weights = None;
        let records = recording_metadata(&config, &airport, "iad", RunInput::Bus);
        let json: serde_json::Value =
            serde_json::from_str(&records[RECORD]["config_json"]).unwrap();
        assert!(json.pointer("/horizon/recommend_weights").is_none());
        let rebuilt = load(&records).unwrap().unwrap();
        assert_eq!(rebuilt.config.horizon.recommend_weights, None);
        assert_eq!(rebuilt.digest, config_digest(&config, &airport));
    }
}
