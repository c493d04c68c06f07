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
    let src = Source { text, file };
    if raw.rosa_instance != FORMAT_VERSION {
        return Err(src.fail(
            Some(1),
            "rosa_instance".into(),
            format!(
                "format version {FORMAT_VERSION}, found {}",
                raw.rosa_instance
            ),
        ));
    }
    let runways = src.runways(&raw.runways)?;
    let airport: Option<Airport> = match &raw.airport {
        Some(name) => Some(config.airport(name, dir)?),
        None => None,
    };
    let rules = Rules {
        classes: src.classes(airport.as_ref(), raw.classes.as_ref())?,
        airport: airport.as_ref(),
    };
    let separation = src.separation(&raw, airport.as_ref(), &runways)?;
    let (flights, occupancy) = src.flights(&raw.flights, &rules, config)?;
    let frozen = src.frozen(&raw.frozen, &rules, &runways)?;
    let name = raw.name.clone().unwrap_or_else(|| {
        Path::new(file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    let mut instance = Instance::new(
        name,
        rules.classes,
        runways,
        flights,
        frozen,
        separation,
        occupancy,
        raw.origin_utc_ms,
    )
    .map_err(|e| -> LoadError {
        let line = e.flight.as_deref().and_then(|id| src.line_of(id));
        InputError::new(file, line, Some(e.field.clone()), e.to_string()).into()
    })?;
    instance = instance.with_airport(raw.airport.clone());
    Ok(instance)
}

/// The text being parsed, to point errors at its file and line.
struct Source<'a> {
    text: &'a str,
    file: &'a str,
}

/// The instance's classes and, when it names one, its airport (occupancy times).
struct Rules<'a> {
    classes: ClassSet,
    airport: Option<&'a Airport>,
}

impl Rules<'_> {
    /// The runway occupancy of a flight without its own `rot_s`: the airport's mean, or
    /// none for an instance that carries its own rules.
    fn occupancy_s(&self, own: Option<f64>, operation: Operation, class: WakeClass) -> f64 {
        own.or(self.airport.map(|a| a.rot_mean_s(operation, class)))
            .unwrap_or(0.0)
    }
}

impl Source<'_> {
    fn fail(&self, line: Option<usize>, field: String, reason: String) -> LoadError {
        InputError::new(self.file, line, Some(field), reason).into()
    }

    fn line_of(&self, id: &str) -> Option<usize> {
        line_of_id(self.text, id)
    }

    fn runways(&self, raw: &[RawRunway]) -> Result<Vec<Runway>, LoadError> {
        let mut runways = Vec::new();
        for (i, r) in raw.iter().enumerate() {
            let (arrivals, departures) = operations(&r.operations)
                .map_err(|e| self.fail(None, format!("runways[{i}] ({}).operations", r.id), e))?;
            runways.push(Runway {
                id: r.id.clone(),
                arrivals,
                departures,
            });
        }
        Ok(runways)
    }

    fn classes(
        &self,
        airport: Option<&Airport>,
        names: Option<&Vec<String>>,
    ) -> Result<ClassSet, LoadError> {
        match (airport, names) {
            (Some(_), Some(_)) => Err(self.fail(
                None,
                "classes".into(),
                "comes from the airport; give either `airport` or `classes`".into(),
            )),
            (Some(a), None) => Ok(a.classes().clone()),
            (None, Some(names)) => ClassSet::new(names.clone())
                .map_err(|e| self.fail(None, "classes".into(), format!("expected {e}"))),
            (None, None) => Ok(ClassSet::unclassified()),
        }
    }

    fn separation(
        &self,
        raw: &RawInstance,
        airport: Option<&Airport>,
        runways: &[Runway],
    ) -> Result<SeparationModel, LoadError> {
        match (airport, &raw.separation_s) {
            (Some(a), None) => a
                .separation_for(runways)
                .map_err(|e| self.fail(None, "runways".into(), e.to_string())),
            (None, Some(rows)) => self.separation_matrix(rows, raw.flights.len()),
            (Some(_), Some(_)) => Err(self.fail(
                None,
                "separation_s".into(),
                "comes from the airport; give either `airport` or `separation_s`".into(),
            )),
            (None, None) => Err(self.fail(
                None,
                "airport".into(),
                "an `airport` (e.g. \"iad\") or an inline `separation_s` matrix".into(),
            )),
        }
    }

    /// An inline n×n matrix of same-runway gaps in flight order (the diagonal is ignored).
    fn separation_matrix(&self, rows: &[Vec<f64>], n: usize) -> Result<SeparationModel, LoadError> {
        if rows.len() != n || rows.iter().any(|r| r.len() != n) {
            return Err(self.fail(
                None,
                "separation_s".into(),
                format!("an {n}×{n} matrix (one row and column per flight)"),
            ));
        }
        let mut gaps = Vec::with_capacity(n * n);
        for (i, row) in rows.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                if i != j && (!v.is_finite() || *v < 0.0) {
                    return Err(self.fail(
                        None,
                        format!("separation_s[{i}][{j}]"),
                        format!("expected seconds ≥ 0, found {v}"),
                    ));
                }
                gaps.push(if i == j { 0.0 } else { *v });
            }
        }
        Ok(SeparationModel::PerPair { flights: n, gaps })
    }

    /// A flight's wake class by name; an instance with one class may leave it out.
    fn class_of(
        &self,
        classes: &ClassSet,
        name: Option<&String>,
        id: &str,
        field: String,
    ) -> Result<WakeClass, LoadError> {
        match name {
            None if classes.len() == 1 => Ok(WakeClass(0)),
            None => Err(self.fail(
                self.line_of(id),
                field,
                format!("a wake class ({})", classes.names().join(", ")),
            )),
            Some(n) => classes.lookup(n).ok_or_else(|| {
                self.fail(
                    self.line_of(id),
                    field,
                    format!(
                        "unknown wake class \"{n}\" (known: {})",
                        classes.names().join(", ")
                    ),
                )
            }),
        }
    }

    fn operation(&self, name: &str, id: &str, field: String) -> Result<Operation, LoadError> {
        Operation::parse(name).ok_or_else(|| {
            self.fail(
                self.line_of(id),
                field,
                format!("\"arrival\" or \"departure\", found \"{name}\""),
            )
        })
    }

    /// The flights and their runway occupancy times, in file order.
    fn flights(
        &self,
        raw: &[RawFlight],
        rules: &Rules,
        config: &CoreConfig,
    ) -> Result<(Vec<Flight>, Vec<f64>), LoadError> {
        let mut seen: HashMap<&str, usize> = HashMap::new();
        let mut flights = Vec::with_capacity(raw.len());
        let mut occupancy = Vec::with_capacity(raw.len());
        for (i, f) in raw.iter().enumerate() {
            let id = f.id.as_str();
            let field = |name: &str| format!("flights[{i}] (id {id}).{name}");
            if let Some(first) = seen.insert(id, i) {
                return Err(self.fail(
                    self.line_of(id),
                    field("id"),
                    format!("duplicated flight id (also flights[{first}])"),
                ));
            }
            let operation = self.operation(&f.operation, id, field("operation"))?;
            let wake_class = self.class_of(
                &rules.classes,
                f.wake_class.as_ref(),
                id,
                format!("flight {id}: wake_class"),
            )?;
            let ready_s = f.ready_s.unwrap_or(f.target_s);
            let due_s = f
                .due_s
                .unwrap_or(f.target_s + config.scheduling.max_delay_s);
            if ready_s > due_s {
                return Err(self.fail(
                    self.line_of(id),
                    field("ready_s"),
                    format!("ready time {ready_s} is after due time {due_s}"),
                ));
            }
            occupancy.push(rules.occupancy_s(f.rot_s, operation, wake_class));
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
        Ok((flights, occupancy))
    }

    /// Operations already fixed on their runways before the instance's flights.
    fn frozen(
        &self,
        raw: &[RawFrozen],
        rules: &Rules,
        runways: &[Runway],
    ) -> Result<Vec<FrozenOp>, LoadError> {
        let mut frozen = Vec::new();
        for (i, op) in raw.iter().enumerate() {
            let id = op.id.as_str();
            let field = |name: &str| format!("frozen[{i}] (id {id}).{name}");
            let operation = self.operation(&op.operation, id, field("operation"))?;
            let wake_class = self.class_of(
                &rules.classes,
                Some(&op.wake_class),
                id,
                format!("flight {id}: wake_class"),
            )?;
            let runway = runways
                .iter()
                .position(|r| r.id == op.runway)
                .ok_or_else(|| {
                    self.fail(
                        self.line_of(id),
                        field("runway"),
                        format!("one of the instance's runways, found \"{}\"", op.runway),
                    )
                })?;
            frozen.push(FrozenOp {
                id: op.id.clone(),
                operation,
                wake_class,
                runway,
                time_s: op.time_s,
                occupancy_s: rules.occupancy_s(op.rot_s, operation, wake_class),
            });
        }
        Ok(frozen)
    }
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
        name: Some(instance.name().to_owned()),
        airport: Some(airport.to_owned()),
        scenario,
        seed,
        origin_utc_ms: instance.origin_utc_ms(),
        runways: instance
            .runways()
            .iter()
            .map(|r| RawRunway {
                id: r.id.clone(),
                operations: op_names(r),
            })
            .collect(),
        classes: None,
        separation_s: None,
        flights: instance
            .flights()
            .iter()
            .map(|f| RawFlight {
                id: f.id.clone(),
                callsign: f.callsign.clone(),
                icao_type: f.icao_type.clone(),
                operation: f.operation.name().to_owned(),
                wake_class: Some(instance.classes().name(f.wake_class).to_owned()),
                system_arrival_s: Some(f.system_arrival_s),
                ready_s: Some(f.ready_s),
                target_s: f.target_s,
                due_s: Some(f.due_s),
                cost: f.cost,
                rot_s: None,
            })
            .collect(),
        frozen: instance
            .frozen()
            .iter()
            .map(|op| RawFrozen {
                id: op.id.clone(),
                operation: op.operation.name().to_owned(),
                wake_class: instance.classes().name(op.wake_class).to_owned(),
                runway: instance.runways()[op.runway].id.clone(),
                time_s: op.time_s,
                rot_s: Some(op.occupancy_s),
            })
            .collect(),
    }
}
