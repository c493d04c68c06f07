//! Message layouts of older schema versions that this build still reads, frozen as they were
//! recorded, and how each becomes the current type. A recording outlives the build that
//! wrote it: an auditor a year later must still read its decisions.
//!
//! Only types whose layout changed since [`OLDEST_READABLE_SCHEMA`] appear here; the
//! others decode as they are (see [`BusMessage::LAYOUT_SINCE`]). The sub-structures these
//! frozen layouts share with the current ones are unchanged since then; when one of those
//! changes, freeze its old layout here too.

use serde::{Deserialize, Serialize};

use crate::codec::BusMessage;
use crate::messages::*;

/// Schema 2: a Pareto member held its simulated means only, and every member was on the
/// front.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename = "ParetoSpec")] // the name it had (for the layout snapshots)
pub struct ParetoSpecV2 {
    pub makespan_s: f64,
    pub unfairness: f64,
    pub recommended: bool,
    pub infeasible_fraction: f64,
}

impl From<ParetoSpecV2> for ParetoSpec {
    fn from(p: ParetoSpecV2) -> ParetoSpec {
        ParetoSpec {
            makespan_s: p.makespan_s,
            unfairness: p.unfairness,
            recommended: p.recommended,
            infeasible_fraction: p.infeasible_fraction,
            // Not recorded before schema 3 (NaN, `null` in JSON).
            planned_makespan_s: f64::NAN,
            on_front: true,
        }
    }
}

impl From<ParetoSpec> for ParetoSpecV2 {
    fn from(p: ParetoSpec) -> ParetoSpecV2 {
        ParetoSpecV2 {
            makespan_s: p.makespan_s,
            unfairness: p.unfairness,
            recommended: p.recommended,
            infeasible_fraction: p.infeasible_fraction,
        }
    }
}

/// Whether a Pareto set decided today is the one recorded in a message of schema
/// `version`, on what that version records: from version 3 every field of every member;
/// version 2 held the front only, without planned makespans.
pub fn same_pareto(version: u16, recorded: &[ParetoSpec], today: &[ParetoSpec]) -> bool {
    if version >= 3 {
        return recorded == today;
    }
    let as_v2 = |points: &[ParetoSpec]| -> Vec<ParetoSpecV2> {
        points
            .iter()
            .filter(|p| p.on_front)
            .map(|&p| p.into())
            .collect()
    };
    as_v2(recorded) == as_v2(today)
}

/// Schema 3's slot: no stability state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "SlotSpec")]
pub struct SlotSpecV3 {
    pub flight_id: String,
    pub operation: OperationKind,
    pub runway: String,
    pub position: u32,
    pub time_ms: i64,
}

impl From<SlotSpecV3> for SlotSpec {
    fn from(s: SlotSpecV3) -> SlotSpec {
        SlotSpec {
            flight_id: s.flight_id,
            operation: s.operation,
            runway: s.runway,
            position: s.position,
            time_ms: s.time_ms,
            // Not recorded before schema 4.
            state: SlotState::Unstable,
        }
    }
}

/// Whether slots decided today are the ones recorded in a message of schema `version`, on
/// what that version records: from version 4 every field; before, all but the state.
pub fn same_slots(version: u16, recorded: &[SlotSpec], today: &[SlotSpec]) -> bool {
    if version >= 4 {
        return recorded == today;
    }
    recorded.len() == today.len()
        && recorded.iter().zip(today).all(|(a, b)| {
            SlotSpec {
                state: b.state,
                ..a.clone()
            } == *b
        })
}

/// Schema 3's recommendation: slots without states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "RecommendedSchedule")]
pub struct RecommendedScheduleV3 {
    pub header: Header,
    pub window_index: i64,
    pub window_start_ms: i64,
    pub method: String,
    pub slots: Vec<SlotSpecV3>,
    pub objectives: ObjectivesSpec,
    pub fcfs_objectives: ObjectivesSpec,
    pub pareto: Vec<ParetoSpec>,
    pub stats: SolverStats,
    pub provenance: Provenance,
    pub late_flights: Vec<String>,
    pub late_announced: Vec<String>,
    pub late: Vec<LateFlight>,
    pub revisions: u32,
    pub kept_previous: bool,
    pub last: bool,
}

impl From<RecommendedScheduleV3> for RecommendedSchedule {
    fn from(r: RecommendedScheduleV3) -> RecommendedSchedule {
        RecommendedSchedule {
            header: r.header,
            window_index: r.window_index,
            window_start_ms: r.window_start_ms,
            method: r.method,
            slots: r.slots.into_iter().map(SlotSpec::from).collect(),
            objectives: r.objectives,
            fcfs_objectives: r.fcfs_objectives,
            pareto: r.pareto,
            stats: r.stats,
            provenance: r.provenance,
            late_flights: r.late_flights,
            late_announced: r.late_announced,
            late: r.late,
            revisions: r.revisions,
            kept_previous: r.kept_previous,
            last: r.last,
        }
    }
}

/// Schema 3's window flight: no priority.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "WindowFlight")]
pub struct WindowFlightV3 {
    pub flight_id: String,
    pub callsign: Option<String>,
    pub icao_type: Option<String>,
    pub operation: OperationKind,
    pub wake_class: String,
    pub system_arrival_ms: i64,
    pub ready_ms: i64,
    pub target_ms: i64,
    pub due_ms: i64,
    pub late: bool,
}

impl From<WindowFlightV3> for WindowFlight {
    fn from(f: WindowFlightV3) -> WindowFlight {
        WindowFlight {
            flight_id: f.flight_id,
            callsign: f.callsign,
            icao_type: f.icao_type,
            operation: f.operation,
            wake_class: f.wake_class,
            system_arrival_ms: f.system_arrival_ms,
            ready_ms: f.ready_ms,
            target_ms: f.target_ms,
            due_ms: f.due_ms,
            late: f.late,
            priority: None,
        }
    }
}

/// Schemas 2 and 3's planning window: no closures, no unfrozen flights, slots without
/// states, flights without priorities.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "PlanningWindow")]
pub struct PlanningWindowV3 {
    pub header: Header,
    pub airport: String,
    pub scenario: u32,
    pub index: i64,
    pub start_ms: i64,
    pub end_ms: i64,
    pub deadline_ms: i64,
    pub runways: Vec<RunwaySpec>,
    pub flights: Vec<WindowFlightV3>,
    pub frozen: Vec<FrozenSlot>,
    pub previous: Vec<SlotSpecV3>,
    pub min_lead: LeadSpec,
    pub trigger: String,
    pub config_digest: String,
    pub seed: u64,
    pub budget: BudgetSpec,
    pub method: String,
    pub previous_decision_missing: bool,
    pub last: bool,
}

impl From<PlanningWindowV3> for PlanningWindow {
    fn from(w: PlanningWindowV3) -> PlanningWindow {
        PlanningWindow {
            header: w.header,
            airport: w.airport,
            scenario: w.scenario,
            index: w.index,
            start_ms: w.start_ms,
            end_ms: w.end_ms,
            deadline_ms: w.deadline_ms,
            runways: w.runways,
            flights: w.flights.into_iter().map(WindowFlight::from).collect(),
            frozen: w.frozen,
            previous: w.previous.into_iter().map(SlotSpec::from).collect(),
            closures: Vec::new(),
            unfrozen: Vec::new(),
            min_lead: w.min_lead,
            trigger: w.trigger,
            config_digest: w.config_digest,
            seed: w.seed,
            budget: w.budget,
            method: w.method,
            previous_decision_missing: w.previous_decision_missing,
            last: w.last,
        }
    }
}

/// Schema 2's recommendation: as schema 3's, but with [`ParetoSpecV2`] members.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "RecommendedSchedule")]
pub struct RecommendedScheduleV2 {
    pub header: Header,
    pub window_index: i64,
    pub window_start_ms: i64,
    pub method: String,
    pub slots: Vec<SlotSpecV3>,
    pub objectives: ObjectivesSpec,
    pub fcfs_objectives: ObjectivesSpec,
    pub pareto: Vec<ParetoSpecV2>,
    pub stats: SolverStats,
    pub provenance: Provenance,
    pub late_flights: Vec<String>,
    pub late_announced: Vec<String>,
    pub late: Vec<LateFlight>,
    pub revisions: u32,
    pub kept_previous: bool,
    pub last: bool,
}

impl From<RecommendedScheduleV2> for RecommendedScheduleV3 {
    fn from(r: RecommendedScheduleV2) -> RecommendedScheduleV3 {
        RecommendedScheduleV3 {
            header: r.header,
            window_index: r.window_index,
            window_start_ms: r.window_start_ms,
            method: r.method,
            slots: r.slots,
            objectives: r.objectives,
            fcfs_objectives: r.fcfs_objectives,
            pareto: r.pareto.into_iter().map(ParetoSpec::from).collect(),
            stats: r.stats,
            provenance: r.provenance,
            late_flights: r.late_flights,
            late_announced: r.late_announced,
            late: r.late,
            revisions: r.revisions,
            kept_previous: r.kept_previous,
            last: r.last,
        }
    }
}

/// Schema 2's Pareto set message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "ParetoSet")]
pub struct ParetoSetV2 {
    pub header: Header,
    pub window_index: i64,
    pub points: Vec<ParetoSpecV2>,
}

impl From<ParetoSetV2> for ParetoSet {
    fn from(p: ParetoSetV2) -> ParetoSet {
        ParetoSet {
            header: p.header,
            window_index: p.window_index,
            points: p.points.into_iter().map(ParetoSpec::from).collect(),
        }
    }
}

impl BusMessage for RecommendedSchedule {
    const LAYOUT_SINCE: u16 = 4;
    fn decode_older(version: u16, bytes: &[u8]) -> Result<(Self, usize), crate::CodecError> {
        use crate::codec::decode_layout;
        match version {
            3 => decode_layout::<RecommendedScheduleV3>(bytes).map(|(m, n)| (m.into(), n)),
            _ => decode_layout::<RecommendedScheduleV2>(bytes)
                .map(|(m, n)| (RecommendedScheduleV3::from(m).into(), n)),
        }
    }
}

impl BusMessage for PlanningWindow {
    const LAYOUT_SINCE: u16 = 4;
    fn decode_older(_version: u16, bytes: &[u8]) -> Result<(Self, usize), crate::CodecError> {
        crate::codec::decode_layout::<PlanningWindowV3>(bytes).map(|(m, n)| (m.into(), n))
    }
}

impl BusMessage for Disruption {
    const LAYOUT_SINCE: u16 = 4;
}

impl BusMessage for ParetoSet {
    const LAYOUT_SINCE: u16 = 3;
    fn decode_older(version: u16, bytes: &[u8]) -> Result<(Self, usize), crate::CodecError> {
        debug_assert_eq!(version, 2);
        crate::codec::decode_layout::<ParetoSetV2>(bytes).map(|(m, n)| (m.into(), n))
    }
}

/// Types whose layout is the same in every readable version.
macro_rules! unchanged_since_oldest {
    ($($t:ty),* $(,)?) => {
        $(impl BusMessage for $t {
            const LAYOUT_SINCE: u16 = OLDEST_READABLE_SCHEMA;
        })*
    };
}

/// Calls `$callback!` with every message type whose layout is the same in every readable
/// version (named unqualified: the caller imports `rosa_bus::messages::*`). One list for the
/// impls here and for the layout snapshot test, so a new type is covered by both.
#[macro_export]
macro_rules! with_unchanged_message_types {
    ($callback:ident) => {
        $callback! {
            Header,
            FlightAnnouncement,
            FlightUpdate,
            FlightCancellation,
            Rejected,
            ClockTick,
            RunwayConfigChange,
            RunwayMovement,
            FeedBatch,
            StudyJob,
            StudyDone,
            StudyRefused,
        }
    };
}

with_unchanged_message_types!(unchanged_since_oldest);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CodecError, decode, encode};

    fn v2_point(makespan_s: f64, recommended: bool) -> ParetoSpecV2 {
        ParetoSpecV2 {
            makespan_s,
            unfairness: 12.5,
            recommended,
            infeasible_fraction: 0.0,
        }
    }

    #[test]
    fn a_schema_2_pareto_set_reads_as_the_front_without_planned_makespans() {
        let old = ParetoSetV2 {
            header: Header {
                schema: 2,
                bus_time_ms: 7,
            },
            window_index: 4,
            points: vec![v2_point(900.0, true), v2_point(950.0, false)],
        };
        let read: ParetoSet = decode(&encode(&old)).unwrap();
        assert_eq!((read.header.schema, read.window_index), (2, 4));
        assert_eq!(read.points.len(), 2);
        assert!(
            read.points
                .iter()
                .all(|p| p.on_front && p.planned_makespan_s.is_nan())
        );
        assert_eq!(read.points[0].makespan_s, 900.0);
        assert!(read.points[0].recommended && !read.points[1].recommended);
        // The same bytes claiming today's version are not misread as today's layout.
        let mut claimed = old.clone();
        claimed.header.schema = SCHEMA_VERSION;
        assert!(decode::<ParetoSet>(&encode(&claimed)).is_err());
        // Nor is a version older than the oldest readable one.
        claimed.header.schema = 1;
        assert!(matches!(
            decode::<ParetoSet>(&encode(&claimed)),
            Err(CodecError::UnknownSchema { found: 1, .. })
        ));
    }

    #[test]
    fn a_schema_2_front_compares_with_todays_on_the_fields_it_recorded() {
        let today = |planned: f64| {
            let mut front: Vec<ParetoSpec> = [v2_point(900.0, true), v2_point(950.0, false)]
                .into_iter()
                .map(|p| ParetoSpec {
                    planned_makespan_s: planned,
                    ..p.into()
                })
                .collect();
            // The point added off the front since version 3.
            front.push(ParetoSpec {
                on_front: false,
                ..front[1]
            });
            front
        };
        let recorded: Vec<ParetoSpec> = [v2_point(900.0, true), v2_point(950.0, false)]
            .into_iter()
            .map(ParetoSpec::from)
            .collect();
        assert!(same_pareto(2, &recorded, &today(880.0)));
        assert!(!same_pareto(3, &recorded, &today(880.0)));
        let mut moved = today(880.0);
        moved[0].makespan_s += 1.0;
        assert!(!same_pareto(2, &recorded, &moved));
        assert!(same_pareto(3, &today(880.0), &today(880.0)));
    }

    #[test]
    fn a_schema_3_window_reads_without_closures_and_its_slots_compare_without_states() {
        let slot = SlotSpecV3 {
            flight_id: "A1".into(),
            operation: OperationKind::Arrival,
            runway: "19C".into(),
            position: 1,
            time_ms: 60_000,
        };
        let old = PlanningWindowV3 {
            header: Header {
                schema: 3,
                bus_time_ms: 0,
            },
            airport: "iad".into(),
            scenario: 2,
            index: 7,
            start_ms: 0,
            end_ms: 1_200_000,
            deadline_ms: 60_000,
            runways: Vec::new(),
            flights: vec![WindowFlightV3 {
                flight_id: "A1".into(),
                callsign: None,
                icao_type: None,
                operation: OperationKind::Arrival,
                wake_class: "L".into(),
                system_arrival_ms: 0,
                ready_ms: 0,
                target_ms: 60_000,
                due_ms: 900_000,
                late: false,
            }],
            frozen: Vec::new(),
            previous: vec![slot.clone()],
            min_lead: LeadSpec {
                arrival_ms: 300_000,
                departure_ms: 120_000,
            },
            trigger: "cadence".into(),
            config_digest: "0".into(),
            seed: 1,
            budget: BudgetSpec {
                evaluations: Some(10),
                wall_ms: None,
            },
            method: "sbo".into(),
            previous_decision_missing: false,
            last: false,
        };
        let read: PlanningWindow = decode(&encode(&old)).unwrap();
        assert_eq!((read.index, read.flights[0].priority), (7, None));
        assert!(read.closures.is_empty() && read.unfrozen.is_empty());
        // Today's decision of it states every slot; version 3 recorded none.
        let today = vec![SlotSpec {
            state: SlotState::SuperStable,
            ..slot.into()
        }];
        assert!(same_slots(3, &read.previous, &today));
        assert!(!same_slots(4, &read.previous, &today));
        let mut moved = today.clone();
        moved[0].time_ms += 1;
        assert!(!same_slots(3, &read.previous, &moved));
    }
}
