//! The rosa JSON instance format (version 1).
//!
//! ```json
//! { "rosa_instance": 1, "name": "…", "airport": "iad",
//!   "runways": [{"id": "19C", "operations": ["arrival"]}],
//!   "flights": [{"id": "A001", "operation": "arrival", "wake_class": "L",
//!                "system_arrival_s": 0, "ready_s": 740, "target_s": 823, "due_s": 1423}],
//!   "frozen": [{"id": "A000", "operation": "arrival", "wake_class": "H", "runway": "19C", "time_s": -60}] }
//! ```
//!
//! `airport` names a shipped airport (`config/airports/<name>.toml`) or a `.toml` path
//! relative to the instance file; separations, occupancy and runway dependence come from it.
//! Without `airport`, the instance carries its own rules: `separation_s` (an n×n matrix in
//! flight order, same runway only, runways independent), optional `rot_s` per flight and
//! optional `classes`. Defaults: `ready_s` = `target_s`, `system_arrival_s` = `ready_s`,
//! `due_s` = `target_s` + `scheduling.max_delay_s`.

use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

use super::{InputError, LoadError};
use crate::airport::Airport;
use crate::model::{
    ClassSet, CostWeights, Flight, FrozenOp, Instance, Operation, Runway, SeparationModel,
    WakeClass, parse_operations,
};
use crate::settings::CoreConfig;

pub const FORMAT_VERSION: u32 = 1;

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawInstance {
    pub rosa_instance: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub airport: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin_utc_ms: Option<i64>,
    pub runways: Vec<RawRunway>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub classes: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub separation_s: Option<Vec<Vec<f64>>>,
    pub flights: Vec<RawFlight>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub frozen: Vec<RawFrozen>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRunway {
    pub id: String,
    pub operations: Vec<String>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFlight {
    pub id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub callsign: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub icao_type: Option<String>,
    pub operation: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wake_class: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub system_arrival_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ready_s: Option<f64>,
    pub target_s: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub due_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost: Option<CostWeights>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rot_s: Option<f64>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFrozen {
    pub id: String,
    pub operation: String,
    pub wake_class: String,
    pub runway: String,
    pub time_s: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rot_s: Option<f64>,
}

/// The line of the object whose `"id"` is `id`, for errors found after parsing.
fn line_of_id(text: &str, id: &str) -> Option<usize> {
    let quoted = serde_json::to_string(id).ok()?;
    let mut from = 0;
    while let Some(at) = text[from..].find("\"id\"") {
        let start = from + at + 4;
        let rest = text[start..].trim_start();
        if let Some(value) = rest.strip_prefix(':')
            && value.trim_start().starts_with(&quoted)
        {
            return Some(text[..start].matches('\n').count() + 1);
        }
        from = start;
    }
    None
}

fn operations(list: &[String]) -> Result<(bool, bool), String> {
    match parse_operations(list) {
        Ok((false, false)) => Err("expected at least one operation".into()),
        Ok(ops) => Ok(ops),
        Err(e) => Err(format!("expected {e}")),
    }
}

/// Parses rosa JSON text. `dir` resolves relative airport paths.
pub fn parse(
    text: &str,
    file: &str,
    dir: Option<&Path>,
    config: &CoreConfig,
) -> Result<Instance, LoadError> {
    let raw: RawInstance = serde_json::from_str(text)
        .map_err(|e| InputError::new(file, Some(e.line()), None, e.to_string()))?;
    let at = |id: &str| line_of_id(text, id);
    let fail = |line: Option<usize>, field: String, reason: String| -> LoadError {
        InputError::new(file, line, Some(field), reason).into()
    };

    if raw.rosa_instance != FORMAT_VERSION {
        return Err(fail(
            Some(1),
            "rosa_instance".into(),
            format!(
                "format version {FORMAT_VERSION}, found {}",
                raw.rosa_instance
            ),
        ));
    }
    let mut runways = Vec::new();
    for (i, r) in raw.runways.iter().enumerate() {
        let (arrivals, departures) = operations(&r.operations)
            .map_err(|e| fail(None, format!("runways[{i}] ({}).operations", r.id), e))?;
        runways.push(Runway {
            id: r.id.clone(),
            arrivals,
            departures,
        });
    }

    let airport: Option<Airport> = match &raw.airport {
        Some(name) => Some(config.airport(name, dir)?),
        None => None,
    };
    let classes = match (&airport, &raw.classes) {
        (Some(_), Some(_)) => {
            return Err(fail(
                None,
                "classes".into(),
                "comes from the airport; give either `airport` or `classes`".into(),
            ));
        }
        (Some(a), None) => a.classes.clone(),
        (None, Some(names)) => ClassSet::new(names.clone())
            .map_err(|e| fail(None, "classes".into(), format!("expected {e}")))?,
        (None, None) => ClassSet::unclassified(),
    };
    let separation = match (&airport, &raw.separation_s) {
        (Some(a), None) => a
            .separation_for(&runways)
            .map_err(|e| fail(None, "runways".into(), e.to_string()))?,
        (None, Some(rows)) => {
            let n = raw.flights.len();
            if rows.len() != n || rows.iter().any(|r| r.len() != n) {
                return Err(fail(
                    None,
                    "separation_s".into(),
                    format!("an {n}×{n} matrix (one row and column per flight)"),
                ));
            }
            let mut gaps = Vec::with_capacity(n * n);
            for (i, row) in rows.iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    if i != j && (!v.is_finite() || *v < 0.0) {
                        return Err(fail(
                            None,
                            format!("separation_s[{i}][{j}]"),
                            format!("expected seconds ≥ 0, found {v}"),
                        ));
                    }
                    gaps.push(if i == j { 0.0 } else { *v });
                }
            }
            SeparationModel::PerPair { flights: n, gaps }
        }
        (Some(_), Some(_)) => {
            return Err(fail(
                None,
                "separation_s".into(),
                "comes from the airport; give either `airport` or `separation_s`".into(),
            ));
        }
        (None, None) => {
            return Err(fail(
                None,
                "airport".into(),
                "an `airport` (e.g. \"iad\") or an inline `separation_s` matrix".into(),
            ));
        }
    };

    let class_of = |name: Option<&String>, id: &str, field: &str| -> Result<WakeClass, LoadError> {
        match name {
            None if classes.len() == 1 => Ok(WakeClass(0)),
            None => Err(fail(
                at(id),
                format!("flight {id}: {field}"),
                format!("a wake class ({})", classes.names().join(", ")),
            )),
            Some(n) => classes.lookup(n).ok_or_else(|| {
                fail(
                    at(id),
                    format!("flight {id}: {field}"),
                    format!(
                        "unknown wake class \"{n}\" (known: {})",
                        classes.names().join(", ")
                    ),
                )
            }),
        }
    };
    let mut seen: HashMap<&str, usize> = HashMap::new();
    let mut flights = Vec::with_capacity(raw.flights.len());
    let mut occupancy = Vec::with_capacity(raw.flights.len());
    for (i, f) in raw.flights.iter().enumerate() {
        let id = f.id.as_str();
        let field = |name: &str| format!("flights[{i}] (id {id}).{name}");
        if let Some(first) = seen.insert(id, i) {
            return Err(fail(
                at(id),
                field("id"),
                format!("duplicated flight id (also flights[{first}])"),
            ));
        }
        let operation = Operation::parse(&f.operation).ok_or_else(|| {
            fail(
                at(id),
                field("operation"),
                format!("\"arrival\" or \"departure\", found \"{}\"", f.operation),
            )
        })?;
        let wake_class = class_of(f.wake_class.as_ref(), id, "wake_class")?;
        let ready_s = f.ready_s.unwrap_or(f.target_s);
        let due_s = f
            .due_s
            .unwrap_or(f.target_s + config.scheduling.max_delay_s);
        if ready_s > due_s {
            return Err(fail(
                at(id),
                field("ready_s"),
                format!("ready time {ready_s} is after due time {due_s}"),
            ));
        }
        let rot = match (f.rot_s, &airport) {
            (Some(r), _) => r,
            (None, Some(a)) => a.rot_mean_s(operation, wake_class),
            (None, None) => 0.0,
        };
        occupancy.push(rot);
        flights.push(Flight {
            id: f.id.clone(),
            callsign: f.callsign.clone(),
            icao_type: f.icao_type.clone(),
            operation,
            wake_class,
            system_arrival_s: f.system_arrival_s.unwrap_or(ready_s),
            ready_s,
            target_s: f.target_s,
            due_s,
            cost: f.cost,
        });
    }
    let mut frozen = Vec::new();
    for (i, op) in raw.frozen.iter().enumerate() {
        let id = op.id.as_str();
        let field = |name: &str| format!("frozen[{i}] (id {id}).{name}");
        let operation = Operation::parse(&op.operation).ok_or_else(|| {
            fail(
                at(id),
                field("operation"),
                format!("\"arrival\" or \"departure\", found \"{}\"", op.operation),
            )
        })?;
        let wake_class = class_of(Some(&op.wake_class), id, "wake_class")?;
        let runway = runways
            .iter()
            .position(|r| r.id == op.runway)
            .ok_or_else(|| {
                fail(
                    at(id),
                    field("runway"),
                    format!("one of the instance's runways, found \"{}\"", op.runway),
                )
            })?;
        let occupancy_s = op
            .rot_s
            .or(airport
                .as_ref()
                .map(|a| a.rot_mean_s(operation, wake_class)))
            .unwrap_or(0.0);
        frozen.push(FrozenOp {
            id: op.id.clone(),
            operation,
            wake_class,
            runway,
            time_s: op.time_s,
            occupancy_s,
        });
    }
    let name = raw.name.clone().unwrap_or_else(|| {
        Path::new(file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    let mut instance = Instance::new(
        name,
        classes,
        runways,
        flights,
        frozen,
        separation,
        occupancy,
        raw.origin_utc_ms,
    )
    .map_err(|e| -> LoadError {
        let line = e.flight.as_deref().and_then(at);
        InputError::new(file, line, Some(e.field.clone()), e.to_string()).into()
    })?;
    instance.airport = raw.airport.clone();
    Ok(instance)
}

/// The JSON form of an airport-based instance (what `rosa generate` writes).
pub fn to_raw(
    instance: &Instance,
    airport: &str,
    scenario: Option<u32>,
    seed: Option<u64>,
) -> RawInstance {
    let op_names = |r: &Runway| {
        let mut ops = Vec::new();
        if r.arrivals {
            ops.push("arrival".to_owned());
        }
        if r.departures {
            ops.push("departure".to_owned());
        }
        ops
    };
    RawInstance {
        rosa_instance: FORMAT_VERSION,
        name: Some(instance.name.clone()),
        airport: Some(airport.to_owned()),
        scenario,
        seed,
        origin_utc_ms: instance.origin_utc_ms,
        runways: instance
            .runways
            .iter()
            .map(|r| RawRunway {
                id: r.id.clone(),
                operations: op_names(r),
            })
            .collect(),
        classes: None,
        separation_s: None,
        flights: instance
            .flights
            .iter()
            .map(|f| RawFlight {
                id: f.id.clone(),
                callsign: f.callsign.clone(),
                icao_type: f.icao_type.clone(),
                operation: f.operation.name().to_owned(),
                wake_class: Some(instance.classes.name(f.wake_class).to_owned()),
                system_arrival_s: Some(f.system_arrival_s),
                ready_s: Some(f.ready_s),
                target_s: f.target_s,
                due_s: Some(f.due_s),
                cost: f.cost,
                rot_s: None,
            })
            .collect(),
        frozen: instance
            .frozen
            .iter()
            .map(|op| RawFrozen {
                id: op.id.clone(),
                operation: op.operation.name().to_owned(),
                wake_class: instance.classes.name(op.wake_class).to_owned(),
                runway: instance.runways[op.runway].id.clone(),
                time_s: op.time_s,
                rot_s: Some(op.occupancy_s),
            })
            .collect(),
    }
}
