//! ICAO 24-bit address → ICAO aircraft type, from a CSV file with a header naming the
//! columns `icao24` and `typecode` (OpenSky's aircraft database; `icao_type` or `type` are
//! accepted too). Rows without a type are skipped; a malformed row is an error naming its line.

use std::collections::HashMap;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum AircraftDbError {
    #[error("{file}: {reason}")]
    Invalid { file: String, reason: String },
    #[error("{file}, line {line}: {reason}")]
    Row {
        file: String,
        line: u64,
        reason: String,
    },
}

#[derive(Debug, Clone, Default)]
pub struct AircraftDb {
    types: HashMap<u32, String>,
}

impl AircraftDb {
    pub fn load(path: &Path) -> Result<AircraftDb, AircraftDbError> {
        let file = path.display().to_string();
        let mut reader = csv::ReaderBuilder::new()
            .flexible(true)
            .from_path(path)
            .map_err(|e| AircraftDbError::Invalid {
                file: file.clone(),
                reason: e.to_string(),
            })?;
        let headers = reader
            .headers()
            .map_err(|e| AircraftDbError::Invalid {
                file: file.clone(),
                reason: e.to_string(),
            })?
            .clone();
        let column = |names: &[&str]| {
            headers
                .iter()
                .position(|h| names.contains(&h.trim().to_ascii_lowercase().as_str()))
        };
        let (Some(address), Some(kind)) = (
            column(&["icao24"]),
            column(&["typecode", "icao_type", "type"]),
        ) else {
            return Err(AircraftDbError::Invalid {
                file,
                reason: format!(
                    "the header must name an `icao24` and a `typecode` column, found {:?}",
                    headers.iter().collect::<Vec<_>>()
                ),
            });
        };
        let mut types = HashMap::new();
        for row in reader.records() {
            let row = row.map_err(|e| AircraftDbError::Row {
                file: file.clone(),
                line: e.position().map_or(0, |p| p.line()),
                reason: e.to_string(),
            })?;
            let line = row.position().map_or(0, |p| p.line());
            let hex = row.get(address).unwrap_or("").trim();
            let t = row.get(kind).unwrap_or("").trim();
            if t.is_empty() {
                continue;
            }
            let icao24 = u32::from_str_radix(hex, 16)
                .ok()
                .filter(|_| hex.len() == 6)
                .ok_or_else(|| AircraftDbError::Row {
                    file: file.clone(),
                    line,
                    reason: format!("icao24: 6 hex digits, found \"{hex}\""),
                })?;
            types.insert(icao24, t.to_ascii_uppercase());
        }
        Ok(AircraftDb { types })
    }

    pub fn type_of(&self, icao24: u32) -> Option<&str> {
        self.types.get(&icao24).map(String::as_str)
    }

    pub fn len(&self) -> usize {
        self.types.len()
    }

    pub fn is_empty(&self) -> bool {
        self.types.is_empty()
    }
}
