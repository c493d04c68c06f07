//! The messages on rosa's bus. Every one starts with a [`Header`]: the schema version (a
//! reader refuses versions it does not know) and the bus time the message speaks for.
//! Times are integer milliseconds since the Unix epoch (UTC).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The version written of every message type below. Bump it when any of them changes shape,
/// and freeze the old layout in [`crate::legacy`] so that older recordings stay readable.
pub const SCHEMA_VERSION: u16 = 4;

/// The oldest bus schema version this build reads.
pub const OLDEST_READABLE_SCHEMA: u16 = 2;

/// Whether this build reads messages of schema `version`.
pub fn readable_schema(version: u16) -> bool {
    (OLDEST_READABLE_SCHEMA..=SCHEMA_VERSION).contains(&version)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct Header {
    pub schema: u16,
    /// The time this message is about on the bus clock (replayed or live).
    pub bus_time_ms: i64,
}

impl Header {
    pub fn at(bus_time_ms: i64) -> Header {
        Header {
            schema: SCHEMA_VERSION,
            bus_time_ms,
        }
    }

    /// A header at the wall clock's now (for messages about no bus time, such as study jobs).
    pub fn now() -> Header {
        Header::at(wall_clock_ms())
    }
}

/// Wall-clock milliseconds since the Unix epoch.
pub fn wall_clock_ms() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as i64)
}

#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum OperationKind {
    Arrival,
    Departure,
}

impl OperationKind {
    pub fn name(self) -> &'static str {
        match self {
            OperationKind::Arrival => "arrival",
            OperationKind::Departure => "departure",
        }
    }

    /// "an arrival", "a departure".
    pub fn with_article(self) -> &'static str {
        match self {
            OperationKind::Arrival => "an arrival",
            OperationKind::Departure => "a departure",
        }
    }
}

impl From<rosa_core::model::Operation> for OperationKind {
    fn from(op: rosa_core::model::Operation) -> Self {
        match op {
            rosa_core::model::Operation::Arrival => OperationKind::Arrival,
            rosa_core::model::Operation::Departure => OperationKind::Departure,
        }
    }
}

impl From<OperationKind> for rosa_core::model::Operation {
    fn from(op: OperationKind) -> Self {
        match op {
            OperationKind::Arrival => rosa_core::model::Operation::Arrival,
            OperationKind::Departure => rosa_core::model::Operation::Departure,
        }
    }
}

/// A flight entering the system: an arrival at the terminal-area boundary, a departure at
/// the runway holding area (or ready to taxi), with its estimated runway time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FlightAnnouncement {
    pub header: Header,
    pub flight_id: String,
    pub callsign: Option<String>,
    pub icao_type: Option<String>,
    pub operation: OperationKind,
    pub wake_class: String,
    /// The class is the configured default because the type was unknown.
    pub wake_class_assumed: bool,
    /// Terminal-area entry (arrivals) or holding-area arrival (departures).
    pub system_arrival_ms: i64,
    /// Earliest possible runway time.
    pub ready_ms: i64,
    /// Estimated runway time (ETL/ETT).
    pub target_ms: i64,
    /// Latest acceptable runway time; absent = target + the configured maximum delay.
    pub due_ms: Option<i64>,
    /// Who announced it (replay file, adapter name).
    pub source: String,
}

/// New estimates for a flight already announced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FlightUpdate {
    pub header: Header,
    pub flight_id: String,
    pub ready_ms: Option<i64>,
    pub target_ms: Option<i64>,
    pub due_ms: Option<i64>,
    pub source: String,
}

/// A flight that will not use the runway after all (track lost, diverted, cancelled).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FlightCancellation {
    pub header: Header,
    pub flight_id: String,
    pub reason: String,
    pub source: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RunwaySpec {
    pub id: String,
    pub arrivals: bool,
    pub departures: bool,
}

/// A flight as the optimizer receives it in a window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct WindowFlight {
    pub flight_id: String,
    pub callsign: Option<String>,
    pub icao_type: Option<String>,
    pub operation: OperationKind,
    pub wake_class: String,
    pub system_arrival_ms: i64,
    pub ready_ms: i64,
    pub target_ms: i64,
    pub due_ms: i64,
    /// Not advised before, and its target lies inside the minimum lead of this epoch: it
    /// cannot be served at its target (it is planned at the earliest feasible time after
    /// the lead).
    pub late: bool,
    /// A priority flight (declared by a [`Disruption`]): planned first, at its earliest.
    pub priority: Option<PriorityLevel>,
}

/// A frozen operation (its runway and time never change) that can still constrain the
/// window's flights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FrozenSlot {
    pub flight_id: String,
    pub operation: OperationKind,
    pub wake_class: String,
    pub runway: String,
    pub time_ms: i64,
}

/// How long the optimizer may search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct BudgetSpec {
    pub evaluations: Option<u64>,
    pub wall_ms: Option<u64>,
}

/// The minimum lead per operation type: no slot is recommended earlier than the epoch plus
/// this (the time a controller needs to pass the instruction).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct LeadSpec {
    pub arrival_ms: i64,
    pub departure_ms: i64,
}

impl LeadSpec {
    pub fn of(&self, op: OperationKind) -> i64 {
        match op {
            OperationKind::Arrival => self.arrival_ms,
            OperationKind::Departure => self.departure_ms,
        }
    }
}

/// One decision epoch of the re-planning horizon: everything the optimizer needs, and
/// nothing else — with an evaluation budget the decision is a pure function of this
/// message (and the config it names).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlanningWindow {
    /// Its bus time is the epoch.
    pub header: Header,
    pub airport: String,
    pub scenario: u32,
    /// Epoch number of the horizon manager (0, 1, …).
    pub index: i64,
    /// The epoch (instance times count from here).
    pub start_ms: i64,
    /// The end of the planning horizon (epoch + `horizon.window_s`).
    pub end_ms: i64,
    /// The recommendation is due by this bus time (the next cadence epoch).
    pub deadline_ms: i64,
    pub runways: Vec<RunwaySpec>,
    /// The flights to plan: announced, not frozen, target within the horizon (or planned
    /// before).
    pub flights: Vec<WindowFlight>,
    /// Frozen operations that can constrain them (fixed in time).
    pub frozen: Vec<FrozenSlot>,
    /// The previous recommendation's slots of these flights (warm start, stability).
    pub previous: Vec<SlotSpec>,
    /// Runway closures in force during the horizon: no operation starts on the runway
    /// while it is closed, nor holds it into the closure.
    pub closures: Vec<ClosureSpec>,
    /// Flights frozen before that this window plans again, and why (a closure over their
    /// slot, a go-around, a missed departure slot, their runway out of use).
    pub unfrozen: Vec<UnfrozenFlight>,
    pub min_lead: LeadSpec,
    /// Why the epoch was held: "cadence", a flight the plan could not serve in time, or
    /// "input ended".
    pub trigger: String,
    pub config_digest: String,
    pub seed: u64,
    pub budget: BudgetSpec,
    pub method: String,
    /// Issued without the previous window's decision (it did not arrive in time).
    pub previous_decision_missing: bool,
    /// No window follows (the input ended).
    pub last: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SlotSpec {
    pub flight_id: String,
    pub operation: OperationKind,
    pub runway: String,
    /// 1-based position in the runway's sequence within the window's flights.
    pub position: u32,
    pub time_ms: i64,
    /// What a later re-plan may do with this slot (its stability state at the epoch).
    pub state: SlotState,
}

/// A slot's stability state at the epoch of the plan that holds it, by how far ahead it
/// lies: a re-plan moves an unstable slot for a small gain, a stable one only for a real
/// gain, a super-stable one only when it can no longer be served as advised, a frozen one
/// never (only a disruption unfreezes it, with an explicit reason).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum SlotState {
    Unstable,
    Stable,
    SuperStable,
    Frozen,
}

impl SlotState {
    pub fn name(self) -> &'static str {
        match self {
            SlotState::Unstable => "unstable",
            SlotState::Stable => "stable",
            SlotState::SuperStable => "super-stable",
            SlotState::Frozen => "frozen",
        }
    }
}

/// A runway closed from `from_ms` until `until_ms` (a window's copy of a closure).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct ClosureSpec {
    /// The disruption's id (a later message with the same id replaces the closure).
    pub id: String,
    /// The runway end closed; every end of the same physical runway closes with it.
    pub runway: String,
    pub from_ms: i64,
    pub until_ms: i64,
    pub reason: String,
}

/// A frozen flight released for re-planning, with its slot as frozen and why.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct UnfrozenFlight {
    pub flight_id: String,
    pub runway: String,
    pub time_ms: i64,
    pub reason: String,
}

/// Why a flight goes first.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum PriorityLevel {
    Emergency,
    Medical,
    /// State, humanitarian or search-and-rescue flights.
    Special,
}

/// What happened (see [`Disruption`]).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum DisruptionEvent {
    /// The runway end (and every end of its physical runway) is closed from `from_ms` until
    /// `until_ms`. Reopening early, or cancelling, is a new message with the same id.
    RunwayClosure {
        runway: String,
        from_ms: i64,
        until_ms: i64,
    },
    /// The arrival missed its approach at `at_ms`: it re-enters the sequence once it has
    /// flown the circuit (`horizon.disruptions.go_around_s`).
    GoAround { flight_id: String, at_ms: i64 },
    /// The departure will not be ready for its slot: it can take off at `ready_ms` at the
    /// earliest.
    NotReady { flight_id: String, ready_ms: i64 },
    /// The flight goes first: planned at its earliest, ahead of every other.
    Priority {
        flight_id: String,
        level: PriorityLevel,
    },
}

/// An event that changes what the runways can do or what a flight needs, from a person
/// (the tower, the controller's display) or detected by a surveillance adapter. Replayed
/// with the flights, carried by the windows it changes.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct Disruption {
    pub header: Header,
    /// Unique per event; a closure's later message with the same id replaces it.
    pub id: String,
    pub event: DisruptionEvent,
    pub reason: String,
    pub source: String,
}

impl Disruption {
    /// The flight the event is about, if it is about one.
    pub fn flight_id(&self) -> Option<&str> {
        match &self.event {
            DisruptionEvent::RunwayClosure { .. } => None,
            DisruptionEvent::GoAround { flight_id, .. }
            | DisruptionEvent::NotReady { flight_id, .. }
            | DisruptionEvent::Priority { flight_id, .. } => Some(flight_id),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ObjectivesSpec {
    pub makespan_s: f64,
    pub unfairness: f64,
    pub total_deviation_s: f64,
    pub mean_delay_s: f64,
}

/// A member of the Pareto set: its simulated means, and its makespan as planned.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ParetoSpec {
    pub makespan_s: f64,
    pub unfairness: f64,
    pub recommended: bool,
    pub infeasible_fraction: f64,
    /// The makespan as planned, without uncertainty.
    pub planned_makespan_s: f64,
    /// On the front of the simulated objectives; false for the one point added because no
    /// front member plans as short a makespan as the best known schedule.
    pub on_front: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SolverStats {
    pub evaluations: u64,
    pub candidates: u64,
    pub sim_replications: u64,
    /// Wall-clock milliseconds from receiving the window to the decision.
    pub compute_ms: f64,
    /// The decision took no longer than the window allows (until its deadline).
    pub deadline_met: bool,
    /// The search's result was not used (it failed or found nothing acceptable); the
    /// greedy schedule was published.
    pub fell_back: bool,
}

/// Where a decision came from, for an auditor a year later.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Provenance {
    pub code_version: String,
    pub config_digest: String,
    pub seed: u64,
    pub budget: BudgetSpec,
    /// An evaluation budget: re-deciding the window gives the same schedule.
    pub reproducible: bool,
    /// The independent separation checker passed the schedule.
    pub checker_passed: bool,
}

/// A flight that cannot be served in time, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LateFlight {
    pub flight_id: String,
    pub reason: String,
}

/// The optimizer's recommendation for one window: a slot for every flight of the window,
/// none earlier than the epoch plus the minimum lead.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RecommendedSchedule {
    pub header: Header,
    pub window_index: i64,
    pub window_start_ms: i64,
    pub method: String,
    pub slots: Vec<SlotSpec>,
    pub objectives: ObjectivesSpec,
    /// The same objectives for FCFS on the same window (the baseline an operator knows).
    pub fcfs_objectives: ObjectivesSpec,
    pub pareto: Vec<ParetoSpec>,
    pub stats: SolverStats,
    pub provenance: Provenance,
    /// Flights that cannot start by their due time (placed all the same, reported).
    pub late_flights: Vec<String>,
    /// Flights whose target lies inside the minimum lead (planned after it).
    pub late_announced: Vec<String>,
    /// Every flight that cannot be served in time (at its target, or by its due time),
    /// with the reason.
    pub late: Vec<LateFlight>,
    /// Flights of the previous recommendation whose runway or time this one changes.
    pub revisions: u32,
    /// The stability rule held the previous advice (new flights placed around it) instead
    /// of the search's plan.
    pub kept_previous: bool,
    /// The window was the last one.
    pub last: bool,
}

/// The Pareto set alone, on its own topic for displays.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ParetoSet {
    pub header: Header,
    pub window_index: i64,
    pub points: Vec<ParetoSpec>,
}

/// Input a node could not accept: why, from which topic, and the raw bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Rejected {
    pub header: Header,
    pub node: String,
    pub topic: String,
    pub flight_id: Option<String>,
    pub reason: String,
    pub raw: Vec<u8>,
}

/// Bus time while replaying (live: wall-clock time).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct ClockTick {
    pub header: Header,
    /// The input has ended: plan whatever is left.
    pub final_tick: bool,
}

/// The runway configuration (flow) in use from `effective_ms` on: a configuration of the
/// airport file (or `scenario-<id>`, a scenario's runways). Set by a person or detected by an
/// adapter from the landings and take-offs it sees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RunwayConfigChange {
    pub header: Header,
    pub configuration: String,
    pub effective_ms: i64,
    /// Why: who set it, or the operations that showed it.
    pub reason: String,
    pub source: String,
}

/// A landing or take-off the surveillance saw happen: on which runway end and when, and the
/// announced flight it was (none: the flight was never announced, a gap in detection).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RunwayMovement {
    pub header: Header,
    /// ICAO 24-bit address, six hex digits (a leading `~` for a non-ICAO address).
    pub icao24: String,
    pub callsign: Option<String>,
    pub operation: OperationKind,
    /// The runway end used (the one landed on or taken off from); None when the positions
    /// near the ground match no runway.
    pub runway: Option<String>,
    /// When it happened (touchdown; lift-off), epoch milliseconds.
    pub time_ms: i64,
    /// The announced flight; None = it was never announced.
    pub flight_id: Option<String>,
    pub source: String,
}

/// Raw lines of a surveillance feed, in order, as an adapter read them: recorded so a live
/// day can be replayed through the adapter exactly (`rosa export --feed`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FeedBatch {
    /// Bus time of the batch's last line.
    pub header: Header,
    pub adapter: String,
    /// The file or server the lines came from.
    pub source: String,
    /// The feed's line number of `lines[0]` (1-based).
    pub first_line: u64,
    /// The lines without their endings (bytes that are not UTF-8 replaced by U+FFFD; the
    /// exact bytes of such a line are in its `Rejected` message).
    pub lines: Vec<String>,
}

/// One seed of one scenario of the study, for a study worker (`rosa node study-worker`).
/// It carries everything the result depends on — the coordinator's whole configuration and
/// its airport file's text — so a worker needs no files of its own, and the config digest,
/// which the worker recomputes to prove the job arrived intact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyJob {
    pub header: Header,
    /// The coordinator's number for this job (its replies name it).
    pub job: u64,
    pub config: rosa_core::settings::CoreConfig,
    pub airport_toml: String,
    /// Where the airport text came from (named in the worker's errors).
    pub airport_file: String,
    pub config_digest: String,
    pub scenario: u32,
    pub seed: u64,
    pub replications: u64,
    pub budget: rosa_core::optimizer::SearchBudget,
}

/// A study worker's answer to a [`StudyJob`] it ran.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyDone {
    pub header: Header,
    pub job: u64,
    pub worker: String,
    /// The digest of the configuration the worker rebuilt from the job (the coordinator
    /// checks it is the job's), and the worker's code version.
    pub config_digest: String,
    pub code_version: String,
    /// Wall seconds the worker spent on the job.
    pub wall_s: f64,
    pub outcome: rosa_core::study::SeedOutcome,
}

/// A study worker's refusal of a job (bad bytes, a config that did not arrive intact, an
/// input the study rejects): sent as the query's error reply.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyRefused {
    pub header: Header,
    /// The job's number, when the request decoded that far.
    pub job: Option<u64>,
    pub worker: String,
    pub reason: String,
}
