//! ICAO 24-bit address → ICAO aircraft type, from a CSV file with a header naming the
//! columns `icao24` and `typecode` (OpenSky's aircraft database; `icao_type` or `type` are
//! accepted too). Rows without a type are skipped; a malformed row is an error naming its line.

use std::collections::HashMap;
use std::path::Path;

use super::csv_table::{self, TableError};

#[derive(Debug, Clone, Default)]
pub struct AircraftDb {
    types: HashMap<u32, String>,
}

impl AircraftDb {
    pub fn load(path: &Path) -> Result<AircraftDb, TableError> {
        let rows = csv_table::read(path, &[&["icao24"], &["typecode", "icao_type", "type"]], 2)?;
        let mut types = HashMap::new();
        for row in rows {
            let (hex, t) = (&row.values[0], &row.values[1]);
            if t.is_empty() {
                continue;
            }
            let icao24 = u32::from_str_radix(hex, 16)
                .ok()
                .filter(|_| hex.len() == 6)
                .ok_or_else(|| {
                    csv_table::bad_cell(
                        path,
                        &row,
                        format!("icao24: 6 hex digits, found \"{hex}\""),
                    )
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
