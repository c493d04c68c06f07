//! The configuration a recording was made with, kept in the recording itself (an MCAP
//! metadata record `rosa-config`: the effective rosa config as JSON, the airport file's
//! text, and their digest), so that an audit years later re-decides the recorded windows
//! under the configuration that decided them, without the files of the day.

use std::collections::BTreeMap;

use crate::config::RosaConfig;
use crate::decide::config_digest;
use rosa_core::airport::Airport;

/// The name of the metadata record.
pub const RECORD: &str = "rosa-config";

/// The record for `config` and `airport` (loaded as `airport_name`); an error (the reason)
/// when the airport text cannot be read or the two would not rebuild to their digest.
pub fn record(
    config: &RosaConfig,
    airport: &Airport,
    airport_name: &str,
) -> Result<BTreeMap<String, String>, String> {
    let (airport_toml, airport_file) = config
        .airport_text(airport_name, None)
        .map_err(|e| e.to_string())?;
    let config_json = serde_json::to_string(config).expect("the config serialises");
    let digest = config_digest(config, airport);
    // What an auditor will rebuild must be what decides: check the round trip now.
    let (config_back, airport_back) = parse(&config_json, &airport_toml, &airport_file)?;
    if config_digest(&config_back, &airport_back) != digest {
        return Err("the configuration and airport do not rebuild to what decides".into());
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
) -> Result<(RosaConfig, Airport), String> {
    let config: RosaConfig = serde_json::from_str(config_json)
        .map_err(|e| format!("{RECORD}: config_json does not load: {e}"))?;
    config
        .validate("<recorded config>")
        .map_err(|e| format!("{RECORD}: {e}"))?;
    let airport = Airport::from_toml(airport_toml, airport_file)
        .map_err(|e| format!("{RECORD}: airport_toml does not load: {e}"))?;
    Ok((config, airport))
}

/// The recorded configuration and airport, if the recording holds them: rebuilt and
/// checked against the digest recorded beside them.
pub fn load(
    metadata: &BTreeMap<String, BTreeMap<String, String>>,
) -> Option<Result<(RosaConfig, Airport), String>> {
    let record = metadata.get(RECORD)?;
    let field = |name: &str| {
        record
            .get(name)
            .map(String::as_str)
            .ok_or_else(|| format!("{RECORD}: no field {name}"))
    };
    Some((|| {
        let (config, airport) = parse(
            field("config_json")?,
            field("airport_toml")?,
            field("airport_file")?,
        )?;
        let digest = config_digest(&config, &airport);
        if digest != field("config_digest")? {
            return Err(format!(
                "{RECORD}: the configuration rebuilt has digest {digest}, the recorded one {}",
                field("config_digest")?
            ));
        }
        Ok((config, airport))
    })())
}
