//! Flight intent: where each flight comes from and goes to, from a CSV of filed flight plans
//! or schedule data (an FDPS or A-CDM extract, an airline timetable), with the columns
//! `callsign` and `destination` (`ades`, `arrival` accepted) and, if known, `origin`
//! (`adep`, `departure`) and `icao_type` (`typecode`, `type`). Airports are ICAO codes.
//!
//! Surveillance alone cannot tell, 15 minutes out, an arrival of this airport from one of a
//! neighbour flying the same corridor a few thousand feet lower; the flight plan says it.
//! The tracker takes a plan's destination for *whether* a track is an arrival here, and
//! keeps the geometry for *which runway and when*. A callsign without a plan is judged by
//! its geometry alone.

use std::collections::HashMap;
use std::path::Path;

use super::csv_table::{self, TableError};

#[derive(Debug, Clone, PartialEq, Default)]
pub struct FlightPlan {
    pub origin: Option<String>,
    pub destination: Option<String>,
    pub icao_type: Option<String>,
}

#[derive(Debug, Clone, Default)]
pub struct FlightPlans {
    by_callsign: HashMap<String, FlightPlan>,
}

/// A callsign as plans and feeds compare it: upper case, without the padding feeds add.
fn key(callsign: &str) -> String {
    callsign.trim().to_ascii_uppercase()
}

/// An ICAO location indicator: four letters or digits.
fn airport_code(value: &str) -> Option<String> {
    let code = value.trim().to_ascii_uppercase();
    (code.len() == 4 && code.bytes().all(|b| b.is_ascii_alphanumeric())).then_some(code)
}

impl FlightPlans {
    pub fn load(path: &Path) -> Result<FlightPlans, TableError> {
        let columns: [&[&str]; 4] = [
            &["callsign"],
            &["destination", "ades", "arrival"],
            &["origin", "adep", "departure"],
            &["icao_type", "typecode", "type"],
        ];
        let mut by_callsign = HashMap::new();
        for row in csv_table::read(path, &columns, 2)? {
            let callsign = key(&row.values[0]);
            if callsign.is_empty() {
                return Err(csv_table::bad_cell(path, &row, "callsign: empty".into()));
            }
            let airport = |column: usize, name: &str| match row.values[column].as_str() {
                "" => Ok(None),
                v => airport_code(v).map(Some).ok_or_else(|| {
                    csv_table::bad_cell(
                        path,
                        &row,
                        format!("{name} of {callsign}: a 4-character ICAO code, found \"{v}\""),
                    )
                }),
            };
            let plan = FlightPlan {
                destination: airport(1, "destination")?,
                origin: airport(2, "origin")?,
                icao_type: Some(row.values[3].to_ascii_uppercase()).filter(|t| !t.is_empty()),
            };
            if let Some(earlier) = by_callsign.insert(callsign.clone(), plan.clone())
                && earlier != plan
            {
                return Err(csv_table::bad_cell(
                    path,
                    &row,
                    format!("{callsign}: a second, different plan (one plan per callsign)"),
                ));
            }
        }
        Ok(FlightPlans { by_callsign })
    }

    /// The plan filed under `callsign`.
    pub fn of(&self, callsign: &str) -> Option<&FlightPlan> {
        self.by_callsign.get(&key(callsign))
    }

    pub fn len(&self) -> usize {
        self.by_callsign.len()
    }

    pub fn is_empty(&self) -> bool {
        self.by_callsign.is_empty()
    }
}

impl FromIterator<(String, FlightPlan)> for FlightPlans {
    fn from_iter<I: IntoIterator<Item = (String, FlightPlan)>>(plans: I) -> FlightPlans {
        FlightPlans {
            by_callsign: plans.into_iter().map(|(c, p)| (key(&c), p)).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(text: &str) -> Result<FlightPlans, TableError> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("plans.csv");
        std::fs::write(&path, text).unwrap();
        FlightPlans::load(&path)
    }

    #[test]
    fn columns_are_found_by_any_accepted_name_and_callsigns_match_unpadded() {
        let plans =
            load("ADEP,callsign,ADES,typecode\nlfml,AFR7505 ,LFPG,a320\n,EZY12,LFPO,\n").unwrap();
        assert_eq!(plans.len(), 2);
        let afr = plans.of("afr7505").unwrap();
        assert_eq!(afr.destination.as_deref(), Some("LFPG"));
        assert_eq!(afr.origin.as_deref(), Some("LFML"));
        assert_eq!(afr.icao_type.as_deref(), Some("A320"));
        let ezy = plans.of("EZY12   ").unwrap();
        assert_eq!(
            (ezy.origin.as_deref(), ezy.icao_type.as_deref()),
            (None, None)
        );
        assert!(plans.of("BAW1").is_none());
    }

    #[test]
    fn a_bad_airport_code_names_its_line_and_flight() {
        let err = load("callsign,destination\nAFR1,LFPG\nAFR2,Paris\n").unwrap_err();
        let text = err.to_string();
        assert!(text.contains("line 3"), "{text}");
        assert!(
            text.contains("AFR2") && text.contains("\"Paris\""),
            "{text}"
        );
    }

    #[test]
    fn a_missing_destination_column_is_refused() {
        let err = load("callsign,origin\nAFR1,LFPG\n").unwrap_err();
        assert!(err.to_string().contains("`destination`"), "{err}");
    }

    #[test]
    fn two_different_plans_under_one_callsign_are_refused() {
        assert!(load("callsign,destination\nAFR1,LFPG\nAFR1,LFPG\n").is_ok());
        let err = load("callsign,destination\nAFR1,LFPG\nAFR1,LFPO\n").unwrap_err();
        assert!(err.to_string().contains("second, different plan"), "{err}");
    }
}
