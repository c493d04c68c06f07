//! The disruptions a generated day carries (`rosa generate day --disruptions FILE`): a TOML
//! file of runway closures, go-arounds, departures that miss their slot, priority flights
//! and flow reversals, at local times of the day. Each becomes the bus message a tower
//! (or the controller's display) would send — a [`Disruption`], or a [`RunwayConfigChange`]
//! for a reversal — published when it would be known.
//!
//! ```toml
//! [[closure]]                  # the physical runway of this end closes
//! runway = "19C"
//! from = "15:00"               # local HH:MM[:SS]
//! until = "15:30"
//! announced = 5                # minutes before `from` it is known (default 0)
//! reason = "debris on the runway"
//!
//! [[go_around]]                # the arrival whose estimated landing is nearest `near`,
//! near = "16:10"               # or `flight = "A0123"`; it misses its approach then
//! reason = "unstable approach"
//!
//! [[not_ready]]                # the departure nearest `near` (or `flight`)
//! near = "17:05"
//! late = 8                     # minutes after its estimate it can go at the earliest
//! announced = 3                # minutes before its estimate (default 0)
//!
//! [[priority]]
//! near = "18:20"
//! operation = "arrival"        # or "departure"
//! level = "medical"            # emergency, medical, special
//! announced = 15               # minutes before its estimate (default 0)
//!
//! [[reversal]]                 # an unplanned change of runway configuration
//! configuration = "north"
//! at = "19:00"
//! announced = 0
//! ```

use std::path::Path;

use serde::Deserialize;

use rosa_bus::messages::{
    Disruption, DisruptionEvent, FlightAnnouncement, Header, OperationKind, PriorityLevel,
    RunwayConfigChange,
};
use rosa_core::airport::Airport;

/// A disruptions file, as written.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisruptionPlan {
    #[serde(default)]
    pub closure: Vec<ClosureEntry>,
    #[serde(default)]
    pub go_around: Vec<FlightEntry>,
    #[serde(default)]
    pub not_ready: Vec<FlightEntry>,
    #[serde(default)]
    pub priority: Vec<FlightEntry>,
    #[serde(default)]
    pub reversal: Vec<ReversalEntry>,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClosureEntry {
    pub runway: String,
    pub from: String,
    pub until: String,
    #[serde(default)]
    pub announced: f64,
    #[serde(default)]
    pub reason: Option<String>,
}

/// A disruption of one flight: named, or the one of `operation` whose estimate is nearest
/// `near`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlightEntry {
    #[serde(default)]
    pub flight: Option<String>,
    #[serde(default)]
    pub near: Option<String>,
    #[serde(default)]
    pub operation: Option<OperationKind>,
    /// not_ready: minutes after its estimate it can go.
    #[serde(default)]
    pub late: Option<f64>,
    /// priority: why it goes first.
    #[serde(default)]
    pub level: Option<PriorityLevel>,
    #[serde(default)]
    pub announced: f64,
    #[serde(default)]
    pub reason: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReversalEntry {
    pub configuration: String,
    pub at: String,
    #[serde(default)]
    pub announced: f64,
    #[serde(default)]
    pub reason: Option<String>,
}

/// A disruption as it goes on the bus.
#[derive(Debug, Clone, PartialEq)]
pub enum DisruptionMessage {
    Event(Disruption),
    Reversal(RunwayConfigChange),
}

impl DisruptionMessage {
    pub fn bus_time_ms(&self) -> i64 {
        match self {
            DisruptionMessage::Event(d) => d.header.bus_time_ms,
            DisruptionMessage::Reversal(c) => c.header.bus_time_ms,
        }
    }
}

impl DisruptionPlan {
    /// Reads a disruptions file; an error names the file and what is wrong.
    pub fn load(path: &Path) -> Result<DisruptionPlan, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    pub fn len(&self) -> usize {
        self.closure.len()
            + self.go_around.len()
            + self.not_ready.len()
            + self.priority.len()
            + self.reversal.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The plan's messages for a day whose local midnight is `midnight_ms` and whose flights
    /// are `flights` (their announcements), in the order the file lists them. An error names
    /// the entry (`[[closure]] 2`) and what is wrong with it.
    pub fn messages(
        &self,
        airport: &Airport,
        midnight_ms: i64,
        flights: &[&FlightAnnouncement],
        source: &str,
    ) -> Result<Vec<DisruptionMessage>, String> {
        let at = |text: &str, entry: &str| -> Result<i64, String> {
            local_time_ms(text)
                .map(|ms| midnight_ms + ms)
                .ok_or_else(|| format!("{entry}: \"{text}\" is not a local time HH:MM[:SS]"))
        };
        let minutes = |m: f64, entry: &str, key: &str| -> Result<i64, String> {
            if m.is_finite() && m >= 0.0 {
                Ok((m * 60_000.0).round() as i64)
            } else {
                Err(format!("{entry}: {key} = {m}: minutes ≥ 0"))
            }
        };
        let mut out = Vec::new();
        for (k, c) in self.closure.iter().enumerate() {
            let entry = format!("[[closure]] {}", k + 1);
            if airport.find_end(&c.runway).is_none() {
                return Err(format!(
                    "{entry}: the airport has no runway end {}",
                    c.runway
                ));
            }
            let (from, until) = (at(&c.from, &entry)?, at(&c.until, &entry)?);
            if until <= from {
                return Err(format!(
                    "{entry}: until {} is not after from {}",
                    c.until, c.from
                ));
            }
            let known = from - minutes(c.announced, &entry, "announced")?;
            out.push(DisruptionMessage::Event(Disruption {
                header: Header::at(known),
                id: format!("closure-{}", k + 1),
                event: DisruptionEvent::RunwayClosure {
                    runway: c.runway.clone(),
                    from_ms: from,
                    until_ms: until,
                },
                reason: c.reason.clone().unwrap_or_else(|| "runway closed".into()),
                source: source.into(),
            }));
        }
        let kinds = [
            ("go_around", &self.go_around, OperationKind::Arrival),
            ("not_ready", &self.not_ready, OperationKind::Departure),
            ("priority", &self.priority, OperationKind::Arrival),
        ];
        for (kind, entries, default_op) in kinds {
            for (k, e) in entries.iter().enumerate() {
                let entry = format!("[[{kind}]] {}", k + 1);
                let fixed = match kind {
                    "priority" => None,
                    _ => Some(default_op),
                };
                if let (Some(fixed), Some(op)) = (fixed, e.operation)
                    && op != fixed
                {
                    return Err(format!("{entry}: a {kind} is for {}", fixed.with_article()));
                }
                let op = e.operation.unwrap_or(default_op);
                let flight = pick(flights, e, op, midnight_ms, &entry)?;
                let target = flight.target_ms;
                let id = format!("{}-{}", kind.replace('_', "-"), k + 1);
                let flight_id = flight.flight_id.clone();
                let (known, event, default_reason) = match kind {
                    "go_around" => (
                        target,
                        DisruptionEvent::GoAround {
                            flight_id,
                            at_ms: target,
                        },
                        "missed approach",
                    ),
                    "not_ready" => {
                        let late = e
                            .late
                            .ok_or_else(|| format!("{entry}: late (minutes) is required"))?;
                        let late = minutes(late, &entry, "late")?;
                        (
                            target - minutes(e.announced, &entry, "announced")?,
                            DisruptionEvent::NotReady {
                                flight_id,
                                ready_ms: target + late,
                            },
                            "not ready for its slot",
                        )
                    }
                    _ => {
                        let level = e.level.ok_or_else(|| {
                            format!("{entry}: level is required (emergency, medical, special)")
                        })?;
                        (
                            target - minutes(e.announced, &entry, "announced")?,
                            DisruptionEvent::Priority { flight_id, level },
                            "priority flight",
                        )
                    }
                };
                // Never before the flight itself is known.
                let known = known.max(flight.header.bus_time_ms);
                out.push(DisruptionMessage::Event(Disruption {
                    header: Header::at(known),
                    id,
                    event,
                    reason: e.reason.clone().unwrap_or_else(|| default_reason.into()),
                    source: source.into(),
                }));
            }
        }
        for (k, r) in self.reversal.iter().enumerate() {
            let entry = format!("[[reversal]] {}", k + 1);
            if airport.configuration(&r.configuration).is_none() {
                let known: Vec<&str> = airport
                    .configurations()
                    .iter()
                    .map(|c| c.id.as_str())
                    .collect();
                return Err(format!(
                    "{entry}: the airport has no runway configuration {} (known: {})",
                    r.configuration,
                    known.join(", ")
                ));
            }
            let effective = at(&r.at, &entry)?;
            out.push(DisruptionMessage::Reversal(RunwayConfigChange {
                header: Header::at(effective - minutes(r.announced, &entry, "announced")?),
                configuration: r.configuration.clone(),
                effective_ms: effective,
                reason: r.reason.clone().unwrap_or_else(|| "flow reversal".into()),
                source: source.into(),
            }));
        }
        Ok(out)
    }
}

/// The flight an entry names, or the one of `op` whose target is nearest its `near` time.
fn pick<'a>(
    flights: &[&'a FlightAnnouncement],
    e: &FlightEntry,
    op: OperationKind,
    midnight_ms: i64,
    entry: &str,
) -> Result<&'a FlightAnnouncement, String> {
    match (&e.flight, &e.near) {
        (Some(id), None) => {
            let f = flights
                .iter()
                .find(|f| f.flight_id == *id)
                .ok_or_else(|| format!("{entry}: the day has no flight {id}"))?;
            if f.operation != op {
                return Err(format!("{entry}: flight {id} is not {}", op.with_article()));
            }
            Ok(f)
        }
        (None, Some(near)) => {
            let t = local_time_ms(near)
                .map(|ms| midnight_ms + ms)
                .ok_or_else(|| format!("{entry}: \"{near}\" is not a local time HH:MM[:SS]"))?;
            flights
                .iter()
                .filter(|f| f.operation == op)
                .min_by_key(|f| ((f.target_ms - t).abs(), f.flight_id.clone()))
                .copied()
                .ok_or_else(|| format!("{entry}: the day has no {}", op.name()))
        }
        _ => Err(format!("{entry}: give either flight or near")),
    }
}

/// "HH:MM" or "HH:MM:SS" as milliseconds after midnight.
fn local_time_ms(text: &str) -> Option<i64> {
    let parts: Vec<&str> = text.trim().split(':').collect();
    if !(2..=3).contains(&parts.len()) {
        return None;
    }
    let n: Vec<i64> = parts
        .iter()
        .map(|p| p.parse::<i64>().ok().filter(|_| p.len() == 2))
        .collect::<Option<_>>()?;
    let (h, m, s) = (n[0], n[1], n.get(2).copied().unwrap_or(0));
    ((0..24).contains(&h) && (0..60).contains(&m) && (0..60).contains(&s))
        .then_some(((h * 60 + m) * 60 + s) * 1000)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_times_are_hours_minutes_and_optional_seconds() {
        assert_eq!(local_time_ms("15:00"), Some(54_000_000));
        assert_eq!(local_time_ms("07:05:30"), Some(25_530_000));
        for bad in ["7:05", "24:00", "12:60", "12", "12:00:00:00", "ab:cd"] {
            assert_eq!(local_time_ms(bad), None, "{bad}");
        }
    }

    #[test]
    fn an_unknown_key_is_refused_by_name() {
        let e = toml::from_str::<DisruptionPlan>(
            "[[closure]]\nrunway='19C'\nfrom='10:00'\nuntil='10:30'\nuntill='x'\n",
        )
        .unwrap_err();
        assert!(e.to_string().contains("untill"), "{e}");
    }
}
