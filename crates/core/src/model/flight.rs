//! Flights and the attributes that drive sequencing: operation, wake class, time window.

use serde::{Deserialize, Serialize};
use std::fmt;

use super::Seconds;

/// Landing or take-off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Operation {
    Arrival,
    Departure,
}

impl Operation {
    pub const ALL: [Operation; 2] = [Operation::Arrival, Operation::Departure];

    /// Dense index (arrival 0, departure 1) for table lookups.
    pub fn index(self) -> usize {
        match self {
            Operation::Arrival => 0,
            Operation::Departure => 1,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Operation::Arrival => "arrival",
            Operation::Departure => "departure",
        }
    }

    /// Parses `arrival`/`departure` (also the one-letter forms `A`/`D`).
    pub fn parse(text: &str) -> Option<Operation> {
        match text.to_ascii_lowercase().as_str() {
            "arrival" | "a" | "landing" => Some(Operation::Arrival),
            "departure" | "d" | "take-off" | "takeoff" => Some(Operation::Departure),
            _ => None,
        }
    }
}

/// A model value refused at construction: what was expected, and what was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("\"arrival\" or \"departure\", found \"{0}\"")]
    UnknownOperation(String),
    #[error("at least one wake class")]
    NoClasses,
    #[error("at most {max} wake classes, found {found}")]
    TooManyClasses { max: usize, found: usize },
    #[error("a non-empty name for wake class #{0}")]
    EmptyClassName(usize),
    #[error("unique wake class names, `{0}` appears twice")]
    DuplicateClass(String),
    #[error("{leader}→{follower} table has {found} entries, expected {expected}")]
    TableSize {
        leader: Operation,
        follower: Operation,
        found: usize,
        expected: usize,
    },
    #[error("{leader}→{follower} table holds {value}, expected seconds ≥ 0")]
    TableEntry {
        leader: Operation,
        follower: Operation,
        value: f64,
    },
}

/// Parses a list of operation names into (takes arrivals, takes departures).
pub fn parse_operations(names: &[String]) -> Result<(bool, bool), ModelError> {
    let mut ops = (false, false);
    for name in names {
        match Operation::parse(name) {
            Some(Operation::Arrival) => ops.0 = true,
            Some(Operation::Departure) => ops.1 = true,
            None => return Err(ModelError::UnknownOperation(name.clone())),
        }
    }
    Ok(ops)
}

impl fmt::Display for Operation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A wake-turbulence class: an index into the configured [`ClassSet`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct WakeClass(pub u8);

impl WakeClass {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// The configured wake classes, in table order (the order of separation-table columns).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ClassSet {
    names: Vec<String>,
}

impl ClassSet {
    /// Builds a class set; names must be unique and non-empty, at most 255 classes.
    pub fn new(names: Vec<String>) -> Result<ClassSet, ModelError> {
        if names.is_empty() {
            return Err(ModelError::NoClasses);
        }
        if names.len() > u8::MAX as usize {
            return Err(ModelError::TooManyClasses {
                max: u8::MAX as usize,
                found: names.len(),
            });
        }
        for (i, name) in names.iter().enumerate() {
            if name.trim().is_empty() {
                return Err(ModelError::EmptyClassName(i + 1));
            }
            if names[..i].contains(name) {
                return Err(ModelError::DuplicateClass(name.clone()));
            }
        }
        Ok(ClassSet { names })
    }

    /// The single class used by instances whose separations are given per flight pair.
    pub fn unclassified() -> ClassSet {
        ClassSet {
            names: vec!["-".into()],
        }
    }

    pub fn len(&self) -> usize {
        self.names.len()
    }

    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    pub fn name(&self, class: WakeClass) -> &str {
        &self.names[class.index()]
    }

    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Looks a class up by name (exact match first, then case-insensitive).
    pub fn lookup(&self, name: &str) -> Option<WakeClass> {
        let position = self
            .names
            .iter()
            .position(|n| n == name)
            .or_else(|| self.names.iter().position(|n| n.eq_ignore_ascii_case(name)))?;
        Some(WakeClass(position as u8))
    }

    pub fn iter(&self) -> impl Iterator<Item = WakeClass> + '_ {
        (0..self.names.len()).map(|i| WakeClass(i as u8))
    }
}

/// Penalties per second of deviation from the target time (OR-Library `g` and `h`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CostWeights {
    /// Cost per second of operating before the target time.
    pub early: f64,
    /// Cost per second of operating after the target time.
    pub late: f64,
}

/// One landing or take-off to be scheduled.
#[derive(Debug, Clone, PartialEq)]
pub struct Flight {
    /// Unique id within an instance.
    pub id: String,
    pub callsign: Option<String>,
    /// ICAO aircraft type designator, where known.
    pub icao_type: Option<String>,
    pub operation: Operation,
    pub wake_class: WakeClass,
    /// When the flight entered the system: terminal-area entry for an arrival, reaching the
    /// runway holding area for a departure. Defines the FCFS order.
    pub system_arrival_s: Seconds,
    /// Earliest time the runway operation can start.
    pub ready_s: Seconds,
    /// Estimated (target) time of the runway operation, δ.
    pub target_s: Seconds,
    /// Latest time the runway operation may start (hard).
    pub due_s: Seconds,
    /// Earliness/tardiness weights, where the instance has them.
    pub cost: Option<CostWeights>,
}
