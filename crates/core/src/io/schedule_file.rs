//! Schedule files: a JSON object with a `slots` array, each slot naming the flight and runway
//! by id with a 1-based `position` and a `time_s` — exactly the `slots` that
//! `rosa optimize --json` prints, so its output can be checked again. Extra keys are allowed
//! (the optimizer adds target, delay and class for readers).

use serde::Serialize;
use serde_json::Value;

use super::InputError;
use crate::model::{Instance, Schedule, Slot};

/// A slot as written for people and tools: ids, 1-based position, and context.
#[derive(Debug, Clone, Serialize)]
pub struct SlotRecord {
    pub flight: String,
    pub runway: String,
    pub position: usize,
    pub time_s: f64,
    pub operation: String,
    pub wake_class: String,
    pub target_s: f64,
    pub delay_s: f64,
}

/// Slots in start-time order, with ids and context.
pub fn records(instance: &Instance, schedule: &Schedule) -> Vec<SlotRecord> {
    schedule
        .realised_order()
        .into_iter()
        .filter_map(|f| schedule.slot_of(f))
        .map(|s| {
            let flight = &instance.flights()[s.flight];
            SlotRecord {
                flight: flight.id.clone(),
                runway: instance.runways()[s.runway].id.clone(),
                position: s.position + 1,
                time_s: s.time_s,
                operation: flight.operation.name().to_owned(),
                wake_class: instance.classes().name(flight.wake_class).to_owned(),
                target_s: flight.target_s,
                delay_s: s.time_s - flight.target_s,
            }
        })
        .collect()
}

/// Reads a schedule file against an instance (ids must exist; everything else is the
/// checker's business).
pub fn parse(text: &str, file: &str, instance: &Instance) -> Result<Schedule, InputError> {
    let value: Value = serde_json::from_str(text)
        .map_err(|e| InputError::new(file, Some(e.line()), None, e.to_string()))?;
    let Some(slots) = value.get("slots").and_then(Value::as_array) else {
        return Err(InputError::new(
            file,
            None,
            Some("slots".into()),
            "expected an array `slots` at the top level",
        ));
    };
    let mut schedule = Schedule::default();
    for (i, slot) in slots.iter().enumerate() {
        let field = |name: &str| Some(format!("slots[{i}].{name}"));
        let text_of = |name: &str| -> Result<String, InputError> {
            match slot.get(name) {
                Some(Value::String(s)) => Ok(s.clone()),
                Some(Value::Number(n)) => Ok(n.to_string()),
                _ => Err(InputError::new(
                    file,
                    None,
                    field(name),
                    "expected an id (string)",
                )),
            }
        };
        let flight_id = text_of("flight")?;
        let runway_id = text_of("runway")?;
        let flight = instance.flight_index(&flight_id).ok_or_else(|| {
            InputError::new(
                file,
                None,
                field("flight"),
                format!("no flight \"{flight_id}\" in instance {}", instance.name()),
            )
        })?;
        let runway = instance.runway_index(&runway_id).ok_or_else(|| {
            InputError::new(
                file,
                None,
                field("runway"),
                format!("no runway \"{runway_id}\" in instance {}", instance.name()),
            )
        })?;
        let position = slot
            .get("position")
            .and_then(Value::as_u64)
            .filter(|p| *p >= 1)
            .ok_or_else(|| {
                InputError::new(file, None, field("position"), "expected a whole number ≥ 1")
            })?;
        let time_s = slot.get("time_s").and_then(Value::as_f64).ok_or_else(|| {
            InputError::new(file, None, field("time_s"), "expected a number of seconds")
        })?;
        schedule.slots.push(Slot {
            flight,
            runway,
            position: position as usize - 1,
            time_s,
        });
    }
    Ok(schedule)
}
