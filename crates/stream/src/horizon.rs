//! The horizon manager's state, free of any bus: a re-planning rolling horizon.
//!
//! At decision epochs on bus time — every `replan_s`, and at once when a flight is announced
//! or updated that the current plan cannot serve in time — the manager issues a planning
//! window: every announced flight not yet frozen whose target lies within `window_s` of the
//! epoch (or that an earlier epoch already planned), plus the frozen operations that can
//! constrain them, plus the previous recommendation of those flights (the search's warm
//! start). A flight whose recommended slot comes within `freeze_s` (per operation) of an
//! epoch is frozen: from then on its runway, position and time never change, and later
//! updates or cancellations of it are refused with the reason.
//!
//! An epoch at which nothing changed (no input since the last window, no flight new to the
//! horizon) issues no window: the previous plan still holds, because every unfrozen slot
//! lies beyond the freeze horizon, which is at least the minimum lead.
//!
//! The runway configuration (flow) in use is an input too: a `runway-config` message names
//! the configuration and when it takes effect. Every epoch from then on plans with its
//! runways (an epoch is held at that time); frozen operations keep the runway they froze
//! on, and before the change no slot at or after it freezes on a runway the new
//! configuration does not give its operation (it is planned again once the change is in).
//!
//! Everything is decided by bus time, message order and the decisions read back, and one
//! window is outstanding at a time (the caller holds further input until its decision is in
//! or it gives up waiting), so a replay gives the same windows at any speed.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use rosa_bus::messages::{
    BudgetSpec, ClosureSpec, Disruption, DisruptionEvent, FlightAnnouncement, FlightCancellation,
    FlightUpdate, FrozenSlot, Header, LeadSpec, OperationKind, PlanningWindow, RecommendedSchedule,
    RunwayConfigChange, RunwaySpec, SlotSpec, SlotState, UnfrozenFlight, WindowFlight,
};
use rosa_core::model::ClassSet;

pub use rosa_core::settings::PerOperation;

/// When a re-plan may move flights that were advised before: by their stability states
/// ([`StatesConfig`]). Configurations recorded before the states existed have none and ran
/// the hold rule of `max_move_s` and `min_gain_s`, which their re-decision still applies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StabilityConfig {
    /// The hold rule: a new plan that moves an advised flight by more than this (seconds; a
    /// runway change counts as more) …
    pub max_move_s: f64,
    /// … is published only if it saves at least this much total planned delay (seconds,
    /// summed over the window's flights) against holding the advice: every advised flight at
    /// its previous slot, the new ones placed around them by the window's method.
    pub min_gain_s: f64,
    /// The stability states (absent only in configurations recorded before them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub states: Option<StatesConfig>,
}

impl Default for StabilityConfig {
    fn default() -> Self {
        StabilityConfig {
            max_move_s: 120.0,
            min_gain_s: 0.0,
            states: Some(StatesConfig::default()),
        }
    }
}

/// The stability states of advised flights, by how far their advised slot lies ahead of the
/// epoch (per operation): unstable beyond `stable_s`, stable within it, super-stable within
/// `super_stable_s`, frozen within `horizon.freeze_s`. Each state prices a big change — a
/// runway change or a move of more than `big_move_s` — in seconds of planned delay the
/// search must save to make it: little for an unstable flight, a real gain for a stable
/// one (hysteresis), a gain no ordinary re-plan finds for a super-stable one. Frozen flights
/// never change.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StatesConfig {
    pub stable_s: PerOperation,
    pub super_stable_s: PerOperation,
    /// Moves up to this (seconds) are time shifts, free in every state but frozen.
    pub big_move_s: f64,
    pub unstable_change_s: f64,
    pub stable_change_s: f64,
    pub super_stable_change_s: f64,
}

impl Default for StatesConfig {
    fn default() -> Self {
        StatesConfig {
            stable_s: PerOperation {
                arrival: 1080.0,
                departure: 900.0,
            },
            super_stable_s: PerOperation {
                arrival: 780.0,
                departure: 420.0,
            },
            big_move_s: 60.0,
            unstable_change_s: 30.0,
            stable_change_s: 120.0,
            super_stable_change_s: 1800.0,
        }
    }
}

impl StatesConfig {
    /// The state of a flight whose slot lies `ahead_ms` after the epoch (not frozen: the
    /// horizon freezes those).
    pub fn state(&self, op: OperationKind, ahead_ms: i64) -> rosa_core::stability::AdviceState {
        use rosa_core::stability::AdviceState;
        if ahead_ms <= self.super_stable_s.ms(op) {
            AdviceState::SuperStable
        } else if ahead_ms <= self.stable_s.ms(op) {
            AdviceState::Stable
        } else {
            AdviceState::Unstable
        }
    }

    pub fn costs(&self) -> rosa_core::stability::ChangeCosts {
        rosa_core::stability::ChangeCosts {
            max_move_s: self.big_move_s,
            unstable_s: self.unstable_change_s,
            stable_s: self.stable_change_s,
            super_stable_s: self.super_stable_change_s,
        }
    }
}

/// The times a message may carry: from 1970 to the end of the year 9999.
pub const MESSAGE_TIME_MS: std::ops::RangeInclusive<i64> = 0..=*rosa_core::utc::WRITABLE_MS.end();

/// `[horizon]` in rosa.toml.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HorizonConfig {
    /// Planning horizon: flights whose target lies this far ahead of an epoch are planned.
    pub window_s: f64,
    /// Cadence of the decision epochs.
    pub replan_s: f64,
    /// A flight whose slot is this close to an epoch is frozen (per operation type).
    pub freeze_s: PerOperation,
    /// No slot is recommended earlier than its epoch plus this (per operation type).
    pub min_lead_s: PerOperation,
    pub stability: StabilityConfig,
    /// What the search weighs a second of landing delay at against one of take-off delay:
    /// an aircraft held in the air burns several times what one waiting at the holding point
    /// does, and without it the search buys take-off delay with landing delay.
    pub arrival_delay_weight: f64,
    /// No flight planned later than the window's FCFS plan has it plus this (per operation
    /// type; None = no cap): a re-sequence may not make one flight pay for the others. The
    /// default is the shipped cap, so a file that leaves the key out keeps it.
    pub max_delay_over_fcfs_s: Option<PerOperation>,
    /// Weights of the normalised (mean delay, unfairness) that choose a window's
    /// recommended plan from its Pareto set; None = `optimizer.recommend_weights` (how a
    /// configuration recorded before this key decided). The
    /// change costs of the stability states are part of the mean delay, and the unfairness
    /// knows nothing of them, so a heavy unfairness weight picks plans that change the
    /// advice.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recommend_weights: Option<[f64; 2]>,
    /// The airport scenario (its traffic, and its runways unless `runway_configuration`
    /// names others).
    pub scenario: u32,
    /// The runway configuration in use at the start: an id of the airport file's
    /// `[[configuration]]`s; absent = the scenario's runways (`scenario-<id>`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub runway_configuration: Option<String>,
    /// What the optimizer runs: "sbo", "deterministic", "greedy" or "fcfs".
    pub method: String,
    /// Seed of the searches (each window's seed derives from it and the window number).
    pub seed: u64,
    /// Evaluation budget per window (reproducible); absent = `budget_ms`.
    pub budget_evals: Option<u64>,
    /// Wall-clock budget per window when there is no evaluation budget.
    pub budget_ms: Option<u64>,
    /// How long (wall clock) the manager waits for a window's decision before it goes on
    /// without it (the next window says so).
    pub decision_timeout_s: f64,
    /// A flight message dated more than this ahead of bus time is refused (clock ticks set
    /// bus time and may jump; announcements, updates and cancellations follow it).
    pub max_time_ahead_s: f64,
    /// An arrival that goes around is ready to land again this long after its missed
    /// approach (a radar circuit back to final: about ten minutes).
    pub go_around_s: f64,
}

impl Default for HorizonConfig {
    fn default() -> Self {
        HorizonConfig {
            window_s: 1200.0,
            replan_s: 60.0,
            freeze_s: PerOperation {
                arrival: 600.0,
                departure: 300.0,
            },
            min_lead_s: PerOperation {
                arrival: 300.0,
                departure: 120.0,
            },
            stability: StabilityConfig::default(),
            arrival_delay_weight: 3.0,
            max_delay_over_fcfs_s: Some(PerOperation {
                arrival: 60.0,
                departure: 30.0,
            }),
            recommend_weights: Some([0.9, 0.1]),
            scenario: 2,
            runway_configuration: None,
            method: "sbo".into(),
            seed: 1,
            budget_evals: Some(1500),
            budget_ms: None,
            decision_timeout_s: 60.0,
            max_time_ahead_s: 21_600.0,
            go_around_s: 600.0,
        }
    }
}

pub use rosa_core::settings::InvalidKey;

impl HorizonConfig {
    pub fn window_ms(&self) -> i64 {
        (self.window_s * 1000.0).round() as i64
    }

    pub fn replan_ms(&self) -> i64 {
        (self.replan_s * 1000.0).round() as i64
    }

    /// The first cadence epoch at or after `t`.
    pub fn cadence_at_or_after(&self, t_ms: i64) -> i64 {
        let step = self.replan_ms();
        t_ms.div_euclid(step) * step + if t_ms.rem_euclid(step) == 0 { 0 } else { step }
    }

    /// The first cadence epoch strictly after `t`.
    pub fn cadence_after(&self, t_ms: i64) -> i64 {
        self.cadence_at_or_after(t_ms + 1)
    }

    /// The state of a slot `ahead_ms` after the epoch: frozen within the freeze horizon (the
    /// next epoch freezes it), else by the stability states (unstable where there are none).
    pub fn slot_state(&self, op: OperationKind, ahead_ms: i64) -> SlotState {
        use rosa_core::stability::AdviceState;
        if ahead_ms <= self.freeze_s.ms(op) {
            return SlotState::Frozen;
        }
        match self.stability.states.map(|s| s.state(op, ahead_ms)) {
            None | Some(AdviceState::Unstable) => SlotState::Unstable,
            Some(AdviceState::Stable) => SlotState::Stable,
            Some(AdviceState::SuperStable) => SlotState::SuperStable,
        }
    }

    pub fn min_lead(&self) -> LeadSpec {
        LeadSpec {
            arrival_ms: self.min_lead_s.ms(OperationKind::Arrival),
            departure_ms: self.min_lead_s.ms(OperationKind::Departure),
        }
    }

    /// Checks every key; the first bad one is named.
    pub fn validate(&self) -> Result<(), InvalidKey> {
        let bad = |key: &str, expected: &str, value: f64| {
            Err(InvalidKey {
                key: format!("horizon.{key}"),
                expected: expected.into(),
                value,
            })
        };
        let finite_positive = |v: f64| v.is_finite() && v > 0.0;
        if !finite_positive(self.replan_s) || self.replan_ms() < 1 {
            return bad("replan_s", "a positive number of seconds", self.replan_s);
        }
        if !finite_positive(self.window_s) {
            return bad("window_s", "a positive number of seconds", self.window_s);
        }
        for op in [OperationKind::Arrival, OperationKind::Departure] {
            let name = match op {
                OperationKind::Arrival => "arrival",
                OperationKind::Departure => "departure",
            };
            let (lead, freeze) = (self.min_lead_s.of(op), self.freeze_s.of(op));
            if !(lead.is_finite() && lead >= 0.0) {
                return bad(&format!("min_lead_s.{name}"), "seconds ≥ 0", lead);
            }
            if !(freeze.is_finite() && freeze >= lead) {
                return bad(
                    &format!("freeze_s.{name}"),
                    &format!("seconds ≥ min_lead_s.{name} ({lead})"),
                    freeze,
                );
            }
            if self.window_s < freeze {
                return bad(
                    "window_s",
                    &format!("a planning horizon ≥ freeze_s.{name} ({freeze})"),
                    self.window_s,
                );
            }
            // Frozen ≤ super-stable ≤ stable ≤ the planning horizon.
            if let Some(states) = &self.stability.states {
                let (ss, st) = (states.super_stable_s.of(op), states.stable_s.of(op));
                if !(ss.is_finite() && ss >= freeze) {
                    return bad(
                        &format!("stability.states.super_stable_s.{name}"),
                        &format!("seconds ≥ freeze_s.{name} ({freeze})"),
                        ss,
                    );
                }
                if !(st.is_finite() && st >= ss && st <= self.window_s) {
                    return bad(
                        &format!("stability.states.stable_s.{name}"),
                        &format!(
                            "seconds from super_stable_s.{name} ({ss}) to window_s ({})",
                            self.window_s
                        ),
                        st,
                    );
                }
            }
        }
        if let Some(states) = &self.stability.states {
            for (key, value) in [
                ("big_move_s", states.big_move_s),
                ("unstable_change_s", states.unstable_change_s),
                ("stable_change_s", states.stable_change_s),
                ("super_stable_change_s", states.super_stable_change_s),
            ] {
                if !(value.is_finite() && value >= 0.0) {
                    return bad(&format!("stability.states.{key}"), "seconds ≥ 0", value);
                }
            }
        }
        let s = &self.stability;
        if s.max_move_s.is_nan() || s.max_move_s < 0.0 {
            return bad("stability.max_move_s", "seconds ≥ 0", s.max_move_s);
        }
        if !(s.min_gain_s.is_finite() && s.min_gain_s >= 0.0) {
            return bad("stability.min_gain_s", "seconds ≥ 0", s.min_gain_s);
        }
        if !finite_positive(self.arrival_delay_weight) {
            return bad(
                "arrival_delay_weight",
                "a finite number > 0",
                self.arrival_delay_weight,
            );
        }
        if let Some(w) = self.recommend_weights
            && w.iter().any(|w| !w.is_finite() || *w < 0.0)
        {
            return bad(
                "recommend_weights",
                "two finite numbers ≥ 0",
                w[0].min(w[1]),
            );
        }
        if let Some(cap) = &self.max_delay_over_fcfs_s {
            for (name, value) in [("arrival", cap.arrival), ("departure", cap.departure)] {
                if !(value.is_finite() && value >= 0.0) {
                    return bad(
                        &format!("max_delay_over_fcfs_s.{name}"),
                        "seconds ≥ 0",
                        value,
                    );
                }
            }
        }
        if !finite_positive(self.max_time_ahead_s) {
            return bad(
                "max_time_ahead_s",
                "a positive number of seconds",
                self.max_time_ahead_s,
            );
        }
        if !finite_positive(self.go_around_s) {
            return bad(
                "go_around_s",
                "a positive number of seconds",
                self.go_around_s,
            );
        }
        if !(self.decision_timeout_s.is_finite() && self.decision_timeout_s >= 0.0) {
            return bad(
                "decision_timeout_s",
                "a finite number of seconds ≥ 0",
                self.decision_timeout_s,
            );
        }
        Ok(())
    }

    pub fn budget(&self) -> BudgetSpec {
        BudgetSpec {
            evaluations: self.budget_evals,
            wall_ms: if self.budget_evals.is_some() {
                None
            } else {
                Some(self.budget_ms.unwrap_or(5000))
            },
        }
    }
}

/// What happened to an input message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Accepted {
    New,
    Duplicate,
    Updated,
    Cancelled,
}

/// Why an input message was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refusal {
    pub flight_id: Option<String>,
    pub reason: String,
}

fn refuse(flight: &str, reason: impl Into<String>) -> Refusal {
    Refusal {
        flight_id: Some(flight.to_owned()),
        reason: reason.into(),
    }
}

/// A flight's slot in the latest recommendation that planned it.
#[derive(Debug, Clone, PartialEq)]
struct Planned {
    runway: String,
    position: u32,
    time_ms: i64,
}

#[derive(Debug, Clone)]
struct FlightState {
    flight: WindowFlight,
    announcement: FlightAnnouncement,
    /// Announcement order: windows list their flights in it.
    order: u64,
    plan: Option<Planned>,
    frozen: bool,
    /// Counted in `late` already.
    late_counted: bool,
    /// Declared a priority flight.
    priority: Option<rosa_bus::messages::PriorityLevel>,
}

/// Counts for progress displays and the run summary.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct HorizonStats {
    pub flights: u64,
    pub duplicates: u64,
    pub updates: u64,
    pub cancellations: u64,
    /// Flights first planned when their target was already inside the minimum lead.
    pub late: u64,
    pub rejected: u64,
    /// Planning windows issued.
    pub windows: u64,
    /// Of those, issued at once for a flight the plan could not serve in time.
    pub urgent_windows: u64,
    /// Cadence epochs that issued no window (nothing had changed).
    pub epochs_skipped: u64,
    pub frozen: u64,
    /// Windows issued without the previous window's decision (it did not come in time).
    pub decisions_missing: u64,
    /// Runway configuration changes taken into effect.
    pub configuration_changes: u64,
    /// Slots not frozen because a configuration change before them takes their runway away
    /// from their operation (planned again once it is in).
    pub held_for_configuration: u64,
    /// Disruptions taken (closures, go-arounds, missed departure slots, priorities).
    pub disruptions: u64,
    /// Frozen flights released for re-planning because a disruption left their slot
    /// unusable.
    pub unfrozen: u64,
}

/// A frozen operation.
#[derive(Debug, Clone, PartialEq)]
struct Committed {
    slot: FrozenSlot,
    runway: usize,
}

/// A runway configuration as windows name it: its id and the runway ends it uses.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigurationRunways {
    pub id: String,
    pub runways: Vec<RunwaySpec>,
}

/// The rest of what a planning window names (from config).
#[derive(Debug, Clone)]
pub struct WindowTemplate {
    pub airport: String,
    pub scenario: u32,
    /// Every configuration the airport has; `configuration` indexes the one in use at the
    /// start.
    pub configurations: Vec<ConfigurationRunways>,
    pub configuration: usize,
    /// Physical runway of each runway end (two ends of one runway never both plan).
    pub physical: HashMap<String, usize>,
    pub config_digest: String,
    pub seed: u64,
    pub budget: BudgetSpec,
    pub method: String,
    pub max_delay_ms: i64,
    /// How long after its start an operation can constrain another (largest separation or
    /// runway occupancy), in ms.
    pub reach_ms: i64,
    /// Mean runway occupancy per operation and wake class name, in ms: a frozen slot that
    /// starts before a closure but still holds the runway when it closes cannot be flown.
    pub occupancy_ms: HashMap<(OperationKind, String), i64>,
}

/// Why an epoch is held.
#[derive(Debug, Clone, PartialEq)]
enum Trigger {
    Cadence,
    Urgent(String),
    Final,
}

pub struct Horizon {
    config: HorizonConfig,
    template: WindowTemplate,
    classes: ClassSet,
    flights: HashMap<String, FlightState>,
    next_order: u64,
    /// The next cadence epoch (None before the first input).
    next_cadence_ms: Option<i64>,
    /// Latest bus time seen.
    now_ms: i64,
    /// Input since the last window.
    changed: bool,
    /// A flight the plan cannot serve in time: hold an epoch as soon as possible.
    urgent: Option<String>,
    /// The window whose decision is outstanding.
    awaiting: Option<i64>,
    /// The last window was given up on.
    missing: bool,
    /// The latest window issued.
    latest: Option<i64>,
    committed: Vec<Committed>,
    /// Every runway end a frozen operation used, in first-use order (`Committed::runway`).
    ends: Vec<String>,
    /// The configuration in use (index into the template's).
    active: usize,
    /// Changes still to come: (effective time, configuration), in time order.
    pending: Vec<(i64, usize)>,
    /// Runway closures taken, in arrival order (a later one with the same id replaces it).
    closures: Vec<ClosureSpec>,
    /// Flights unfrozen since the last window (the next one says so).
    unfrozen: Vec<UnfrozenFlight>,
    finished: bool,
    stats: HorizonStats,
}

impl Horizon {
    pub fn new(config: HorizonConfig, template: WindowTemplate, classes: ClassSet) -> Horizon {
        Horizon {
            active: template.configuration,
            pending: Vec::new(),
            closures: Vec::new(),
            unfrozen: Vec::new(),
            ends: Vec::new(),
            config,
            template,
            classes,
            flights: HashMap::new(),
            next_order: 0,
            next_cadence_ms: None,
            now_ms: i64::MIN,
            changed: false,
            urgent: None,
            awaiting: None,
            missing: false,
            latest: None,
            committed: Vec::new(),
            finished: false,
            stats: HorizonStats::default(),
        }
    }

    pub fn stats(&self) -> HorizonStats {
        self.stats
    }

    pub fn config(&self) -> &HorizonConfig {
        &self.config
    }

    /// Counts a message refused before it reached the horizon (it did not decode).
    pub fn count_rejected(&mut self) {
        self.stats.rejected += 1;
    }

    /// A window's decision is outstanding: hold further input until it is in.
    pub fn awaiting(&self) -> bool {
        self.awaiting.is_some()
    }

    /// The input ended and the last window was issued.
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// Stops waiting for the outstanding decision (it did not come in time); the next
    /// window says so.
    pub fn give_up_waiting(&mut self) {
        if self.awaiting.take().is_some() {
            self.missing = true;
        }
    }

    /// Bus time is `t`: holds the cadence epochs up to `t` (and a pending urgent one) until
    /// one of them issues a window, which is returned. Call again after its decision.
    pub fn epochs_until(&mut self, t_ms: i64) -> Option<PlanningWindow> {
        if self.awaiting() || self.finished {
            return None;
        }
        if let Some(w) = self.poll() {
            return Some(w);
        }
        let mut next = *self
            .next_cadence_ms
            .get_or_insert_with(|| self.config.cadence_at_or_after(t_ms));
        loop {
            // A configuration change due by the next cadence epoch: an epoch of its own
            // (standing for the cadence epoch at the same time).
            if let Some((at, c)) = self
                .pending
                .first()
                .copied()
                .filter(|&(at, _)| at <= t_ms && at <= next)
            {
                if at == next {
                    next = self.config.cadence_after(next);
                }
                self.now_ms = self.now_ms.max(at);
                self.next_cadence_ms = Some(next);
                if self.flights.values().any(|f| !f.frozen) {
                    let name = &self.template.configurations[c].id;
                    let why = format!("runway configuration {name} in effect");
                    if let Some(w) = self.epoch(self.now_ms, Trigger::Urgent(why)) {
                        return Some(w);
                    }
                } else {
                    self.apply_configurations(self.now_ms);
                }
                continue;
            }
            if next > t_ms {
                break;
            }
            // Nothing left to plan or freeze: the clock may jump (one line dated years
            // ahead must not make it step through every epoch in between).
            if self.flights.values().all(|f| f.frozen) {
                let skipped = (t_ms - next).div_euclid(self.config.replan_ms()) + 1;
                self.stats.epochs_skipped += skipped as u64;
                next = self.config.cadence_after(t_ms);
                self.changed = false;
                break;
            }
            let epoch = next;
            next = self.config.cadence_after(epoch);
            self.next_cadence_ms = Some(next);
            self.now_ms = self.now_ms.max(epoch);
            if let Some(w) = self.epoch(epoch, Trigger::Cadence) {
                return Some(w);
            }
        }
        self.next_cadence_ms = Some(next);
        self.now_ms = self.now_ms.max(t_ms);
        self.apply_configurations(self.now_ms);
        None
    }

    /// Takes the changes due by `t_ms` into effect; returns the configuration in use.
    fn apply_configurations(&mut self, t_ms: i64) -> String {
        while let Some(&(at, c)) = self.pending.first() {
            if at > t_ms {
                break;
            }
            self.pending.remove(0);
            if c != self.active {
                self.active = c;
                self.stats.configuration_changes += 1;
            }
        }
        self.template.configurations[self.active].id.clone()
    }

    /// The runways of the configuration in use.
    fn active_runways(&self) -> &[RunwaySpec] {
        &self.template.configurations[self.active].runways
    }

    /// The configuration in use at `t_ms`, counting the changes still to come.
    fn configuration_at(&self, t_ms: i64) -> usize {
        self.pending
            .iter()
            .take_while(|(at, _)| *at <= t_ms)
            .last()
            .map_or(self.active, |(_, c)| *c)
    }

    /// Takes a runway configuration change: refused when it names no configuration of the
    /// airport or takes effect before bus time.
    pub fn on_runway_config(&mut self, m: &RunwayConfigChange) -> Result<(), Refusal> {
        let result = self.accept_runway_config(m);
        if result.is_err() {
            self.stats.rejected += 1;
        }
        result
    }

    fn accept_runway_config(&mut self, m: &RunwayConfigChange) -> Result<(), Refusal> {
        let none = |reason: String| Refusal {
            flight_id: None,
            reason,
        };
        let known = &self.template.configurations;
        let Some(index) = known.iter().position(|c| c.id == m.configuration) else {
            return Err(none(format!(
                "unknown runway configuration \"{}\" (known: {})",
                m.configuration,
                known
                    .iter()
                    .map(|c| c.id.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        };
        self.check_time(m.effective_ms, false)?;
        if self.now_ms != i64::MIN && m.effective_ms < self.now_ms {
            return Err(none(format!(
                "runway configuration {} to take effect at {}, before bus time {}: a change \
                 cannot be in the past",
                m.configuration,
                rosa_core::utc::format_utc(m.effective_ms),
                rosa_core::utc::format_utc(self.now_ms)
            )));
        }
        // A later message for the same time or earlier overrides what it would follow.
        self.pending.retain(|(at, _)| *at < m.effective_ms);
        self.pending.push((m.effective_ms, index));
        self.note_time(m.header.bus_time_ms);
        self.changed = true;
        // Frozen slots from the change on, on a runway it takes from their operation, cannot
        // be flown (a change known in time holds such slots before they freeze).
        let gone: Vec<(String, String)> = self
            .committed
            .iter()
            .filter(|c| c.slot.time_ms >= m.effective_ms)
            .filter(|c| {
                let then = &self.template.configurations[self.configuration_at(c.slot.time_ms)];
                !then.runways.iter().any(|r| {
                    r.id == c.slot.runway
                        && match c.slot.operation {
                            OperationKind::Arrival => r.arrivals,
                            OperationKind::Departure => r.departures,
                        }
                })
            })
            .map(|c| (c.slot.flight_id.clone(), c.slot.runway.clone()))
            .collect();
        for (id, runway) in gone {
            let why = format!(
                "runway {runway} out of use for its operation from {} (configuration {})",
                rosa_core::utc::format_utc(m.effective_ms),
                m.configuration
            );
            self.unfreeze(&id, &why);
        }
        if m.effective_ms <= self.now_ms {
            self.urgent.get_or_insert_with(|| {
                format!("runway configuration {} in effect", m.configuration)
            });
        }
        Ok(())
    }

    /// Holds an epoch now for a flight the plan cannot serve in time, if one is pending.
    pub fn poll(&mut self) -> Option<PlanningWindow> {
        if self.awaiting() || self.finished {
            return None;
        }
        let reason = self.urgent.take()?;
        self.epoch(self.now_ms, Trigger::Urgent(reason))
    }

    /// The input ended at bus time `t` (after [`Self::epochs_until`] returned None for
    /// it): a last window plans every flight not yet frozen, whatever its target.
    pub fn finish(&mut self, t_ms: i64) -> Option<PlanningWindow> {
        if self.awaiting() || self.finished {
            return None;
        }
        self.now_ms = self.now_ms.max(t_ms);
        let w = self.epoch(self.now_ms, Trigger::Final);
        self.finished = true;
        w
    }

    /// Freezes what the epoch reaches and issues its window (None: nothing to re-plan).
    fn epoch(&mut self, epoch_ms: i64, trigger: Trigger) -> Option<PlanningWindow> {
        self.apply_configurations(epoch_ms);
        self.freeze(epoch_ms);
        let horizon_end = epoch_ms + self.config.window_ms();
        let mut ids: Vec<(u64, String)> = self
            .flights
            .iter()
            .filter(|(_, s)| {
                !s.frozen
                    && (trigger == Trigger::Final
                        || s.plan.is_some()
                        || s.flight.target_ms <= horizon_end)
            })
            .map(|(id, s)| (s.order, id.clone()))
            .collect();
        ids.sort();
        let new_to_plan = ids.iter().any(|(_, id)| self.flights[id].plan.is_none());
        if trigger == Trigger::Cadence && (ids.is_empty() || !(self.changed || new_to_plan)) {
            self.stats.epochs_skipped += 1;
            self.changed = false;
            return None;
        }
        let lead = self.config.min_lead();
        let mut flights = Vec::with_capacity(ids.len());
        let mut previous = Vec::new();
        for (_, id) in &ids {
            let state = self.flights.get_mut(id).expect("listed");
            let mut f = state.flight.clone();
            f.priority = state.priority;
            // Late: its first advice cannot come the minimum lead before its target.
            f.late = state.plan.is_none() && f.target_ms < epoch_ms + lead.of(f.operation);
            if f.late && !state.late_counted {
                state.late_counted = true;
                self.stats.late += 1;
            }
            if let Some(p) = &state.plan {
                previous.push(SlotSpec {
                    flight_id: id.clone(),
                    operation: f.operation,
                    runway: p.runway.clone(),
                    position: p.position,
                    time_ms: p.time_ms,
                    state: self.config.slot_state(f.operation, p.time_ms - epoch_ms),
                });
            }
            flights.push(f);
        }
        let earliest = epoch_ms + lead.arrival_ms.min(lead.departure_ms);
        let ops: Vec<(usize, f64)> = self
            .committed
            .iter()
            .map(|c| (c.runway, c.slot.time_ms as f64))
            .collect();
        let frozen: Vec<FrozenSlot> =
            rosa_core::model::frozen_tail(&ops, earliest as f64, self.template.reach_ms as f64)
                .into_iter()
                .map(|i| self.committed[i].slot.clone())
                .collect();
        // The configuration's runways, and the runways operations froze on before a change
        // that the configuration no longer uses (taking nothing new): unless another end of
        // the same physical runway is in use, which then carries them.
        let mut runways = self.active_runways().to_vec();
        for z in &frozen {
            let physical = self.template.physical.get(&z.runway);
            let carried = runways.iter().any(|r| {
                r.id == z.runway
                    || physical.is_some() && self.template.physical.get(&r.id) == physical
            });
            if !carried {
                runways.push(RunwaySpec {
                    id: z.runway.clone(),
                    arrivals: false,
                    departures: false,
                });
            }
        }
        let closures = self.closures_in(&runways, epoch_ms, horizon_end);
        let index = self.latest.map_or(0, |k| k + 1);
        let t = &self.template;
        let window = PlanningWindow {
            header: Header::at(epoch_ms),
            airport: t.airport.clone(),
            scenario: t.scenario,
            index,
            start_ms: epoch_ms,
            end_ms: horizon_end,
            deadline_ms: epoch_ms + self.config.replan_ms(),
            runways,
            flights,
            frozen,
            previous,
            closures,
            unfrozen: std::mem::take(&mut self.unfrozen),
            min_lead: lead,
            trigger: match &trigger {
                Trigger::Cadence => "cadence".into(),
                Trigger::Urgent(why) => why.clone(),
                Trigger::Final => "input ended".into(),
            },
            config_digest: t.config_digest.clone(),
            seed: rosa_core::traffic::stream_seed(t.seed, index as u64),
            budget: t.budget,
            method: t.method.clone(),
            previous_decision_missing: std::mem::take(&mut self.missing),
            last: trigger == Trigger::Final,
        };
        if window.previous_decision_missing {
            self.stats.decisions_missing += 1;
        }
        if matches!(trigger, Trigger::Urgent(_)) {
            self.stats.urgent_windows += 1;
        }
        self.stats.windows += 1;
        self.latest = Some(index);
        self.awaiting = Some(index);
        self.changed = false;
        self.urgent = None;
        self.prune(epoch_ms);
        Some(window)
    }

    /// Flights whose recommended slot is within their freeze horizon of the epoch freeze.
    fn freeze(&mut self, epoch_ms: i64) {
        let mut newly: Vec<(u64, String)> = Vec::new();
        let mut held = 0;
        for (id, s) in &self.flights {
            if let (false, Some(p)) = (s.frozen, &s.plan)
                && p.time_ms - epoch_ms <= self.config.freeze_s.ms(s.flight.operation)
            {
                // A change to come before the slot that takes its runway away: not frozen.
                let then = &self.template.configurations[self.configuration_at(p.time_ms)];
                let op = s.flight.operation;
                let keeps = then.runways.iter().any(|r| {
                    r.id == p.runway
                        && match op {
                            OperationKind::Arrival => r.arrivals,
                            OperationKind::Departure => r.departures,
                        }
                });
                if keeps {
                    newly.push((s.order, id.clone()));
                } else {
                    held += 1;
                }
            }
        }
        self.stats.held_for_configuration += held;
        newly.sort();
        for (_, id) in newly {
            let s = self.flights.get_mut(&id).expect("listed");
            let p = s.plan.clone().expect("planned");
            s.frozen = true;
            self.stats.frozen += 1;
            let runway = match self.ends.iter().position(|e| *e == p.runway) {
                Some(i) => i,
                None => {
                    self.ends.push(p.runway.clone());
                    self.ends.len() - 1
                }
            };
            self.committed.push(Committed {
                slot: FrozenSlot {
                    flight_id: id,
                    operation: s.flight.operation,
                    wake_class: s.flight.wake_class.clone(),
                    runway: p.runway,
                    time_ms: p.time_ms,
                },
                runway,
            });
        }
    }

    /// Keeps memory bounded over a long day: frozen operations that can no longer
    /// constrain anything, and frozen flights an hour past their slot, are dropped.
    fn prune(&mut self, epoch_ms: i64) {
        let reach = self.template.reach_ms;
        let ops: Vec<(usize, f64)> = self
            .committed
            .iter()
            .map(|c| (c.runway, c.slot.time_ms as f64))
            .collect();
        let keep = rosa_core::model::frozen_tail(&ops, (epoch_ms - 4 * reach) as f64, 0.0);
        self.committed = keep
            .into_iter()
            .map(|i| self.committed[i].clone())
            .collect();
        self.flights.retain(|_, s| {
            !(s.frozen
                && s.plan
                    .as_ref()
                    .is_some_and(|p| p.time_ms < epoch_ms - 3_600_000))
        });
    }

    /// Checks an announcement's fields.
    fn validate(&self, a: &FlightAnnouncement) -> Result<WindowFlight, Refusal> {
        let id = a.flight_id.trim();
        if id.is_empty() {
            return Err(Refusal {
                flight_id: None,
                reason: "flight_id is empty".into(),
            });
        }
        let times = [
            ("system_arrival_ms", Some(a.system_arrival_ms)),
            ("ready_ms", Some(a.ready_ms)),
            ("target_ms", Some(a.target_ms)),
            ("due_ms", a.due_ms),
        ];
        for (field, t) in times {
            if let Some(t) = t.filter(|t| !MESSAGE_TIME_MS.contains(t)) {
                return Err(refuse(
                    id,
                    format!("{field} {t} is outside 1970-01-01 to 9999-12-31"),
                ));
            }
        }
        if self.classes.lookup(&a.wake_class).is_none() {
            return Err(refuse(
                id,
                format!(
                    "wake_class \"{}\" is not one of the configured classes ({})",
                    a.wake_class,
                    self.classes.names().join(", ")
                ),
            ));
        }
        let takes = |r: &RunwaySpec| match a.operation {
            OperationKind::Arrival => r.arrivals,
            OperationKind::Departure => r.departures,
        };
        if !self.active_runways().iter().any(takes) {
            return Err(refuse(
                id,
                format!("no active runway takes {:?} operations", a.operation),
            ));
        }
        let due = a.due_ms.unwrap_or(a.target_ms + self.template.max_delay_ms);
        let checks = [
            (
                a.system_arrival_ms <= a.ready_ms,
                "system_arrival_ms is after ready_ms",
            ),
            (a.ready_ms <= due, "ready_ms is after the due time"),
            (a.target_ms <= due, "target_ms is after the due time"),
        ];
        if let Some((_, reason)) = checks.iter().find(|(ok, _)| !ok) {
            return Err(refuse(
                id,
                format!(
                    "inconsistent times: {reason} (system arrival {}, ready {}, target {}, due {due})",
                    a.system_arrival_ms, a.ready_ms, a.target_ms
                ),
            ));
        }
        Ok(WindowFlight {
            flight_id: id.to_owned(),
            callsign: a.callsign.clone(),
            icao_type: a.icao_type.clone(),
            operation: a.operation,
            wake_class: a.wake_class.clone(),
            system_arrival_ms: a.system_arrival_ms,
            ready_ms: a.ready_ms,
            target_ms: a.target_ms,
            due_ms: due,
            late: false,
            priority: None,
        })
    }

    fn frozen_refusal(&self, id: &str, what: &str) -> Option<Refusal> {
        let s = self.flights.get(id)?;
        let p = s.plan.as_ref().filter(|_| s.frozen)?;
        Some(refuse(
            id,
            format!(
                "{what} after the flight froze (slot {} on runway {}, bus time {})",
                rosa_core::utc::format_utc(p.time_ms),
                p.runway,
                rosa_core::utc::format_utc(self.now_ms.max(0)),
            ),
        ))
    }

    /// Stores new data for a flight; drops its plan if the plan no longer serves it and
    /// asks for an epoch at once if waiting for the next one would be too late.
    fn store(&mut self, flight: WindowFlight, announcement: FlightAnnouncement) {
        let id = flight.flight_id.clone();
        let order = match self.flights.get(&id) {
            Some(s) => s.order,
            None => {
                self.next_order += 1;
                self.next_order
            }
        };
        let previous = self.flights.remove(&id);
        let plan = previous
            .as_ref()
            .and_then(|s| s.plan.clone())
            .filter(|p| p.time_ms >= flight.ready_ms && p.time_ms <= flight.due_ms);
        let next_cadence = self
            .next_cadence_ms
            .unwrap_or_else(|| self.config.cadence_after(self.now_ms));
        let in_horizon = flight.target_ms <= self.now_ms + self.config.window_ms();
        let estimate = plan.as_ref().map_or(flight.target_ms, |p| p.time_ms);
        let too_late_for_cadence =
            estimate - next_cadence <= self.config.freeze_s.ms(flight.operation);
        if in_horizon && plan.is_none() && too_late_for_cadence && self.urgent.is_none() {
            self.urgent = Some(format!("flight {id} cannot wait for the next epoch"));
        }
        self.flights.insert(
            id,
            FlightState {
                flight,
                announcement,
                order,
                plan,
                frozen: false,
                late_counted: previous.as_ref().is_some_and(|s| s.late_counted),
                priority: previous.and_then(|s| s.priority),
            },
        );
        self.changed = true;
    }

    fn note_time(&mut self, t_ms: i64) {
        self.now_ms = self.now_ms.max(t_ms);
        if self.next_cadence_ms.is_none() {
            self.next_cadence_ms = Some(self.config.cadence_at_or_after(t_ms));
        }
    }

    /// Whether a message dated `t_ms` may move bus time: every time lies between 1970 and the
    /// end of the year 9999 (so no sum with a configured duration overflows), and a flight
    /// message (`tick` false) no more than `max_time_ahead_s` ahead of bus time.
    pub fn check_time(&self, t_ms: i64, tick: bool) -> Result<(), Refusal> {
        let none = |reason: String| Refusal {
            flight_id: None,
            reason,
        };
        if !MESSAGE_TIME_MS.contains(&t_ms) {
            return Err(none(format!(
                "bus time {t_ms} ms is outside 1970-01-01 to 9999-12-31"
            )));
        }
        let ahead_ms = (self.config.max_time_ahead_s * 1000.0) as i64;
        if !tick && self.now_ms != i64::MIN && t_ms > self.now_ms.saturating_add(ahead_ms) {
            return Err(none(format!(
                "dated {}, {:.0} s ahead of bus time {} (more than horizon.max_time_ahead_s = {:.0})",
                rosa_core::utc::format_utc(t_ms),
                (t_ms - self.now_ms) as f64 / 1000.0,
                rosa_core::utc::format_utc(self.now_ms),
                self.config.max_time_ahead_s
            )));
        }
        Ok(())
    }

    pub fn on_announcement(&mut self, a: &FlightAnnouncement) -> Result<Accepted, Refusal> {
        let result = self.accept_announcement(a);
        if result.is_err() {
            self.stats.rejected += 1;
        }
        result
    }

    fn accept_announcement(&mut self, a: &FlightAnnouncement) -> Result<Accepted, Refusal> {
        self.note_time(a.header.bus_time_ms);
        let flight = self.validate(a)?;
        let Some(existing) = self.flights.get(&flight.flight_id) else {
            self.store(flight, a.clone());
            self.stats.flights += 1;
            return Ok(Accepted::New);
        };
        let same = {
            let mut x = existing.announcement.clone();
            x.header = a.header;
            x.source = a.source.clone();
            x == *a
        };
        if same {
            self.stats.duplicates += 1;
            return Ok(Accepted::Duplicate);
        }
        if let Some(r) = self.frozen_refusal(&flight.flight_id, "announced again with new data") {
            return Err(r);
        }
        self.store(flight, a.clone());
        self.stats.updates += 1;
        Ok(Accepted::Updated)
    }

    pub fn on_update(&mut self, u: &FlightUpdate) -> Result<Accepted, Refusal> {
        let result = self.accept_update(u);
        if result.is_err() {
            self.stats.rejected += 1;
        }
        result
    }

    fn accept_update(&mut self, u: &FlightUpdate) -> Result<Accepted, Refusal> {
        self.note_time(u.header.bus_time_ms);
        let Some(state) = self.flights.get(&u.flight_id) else {
            return Err(refuse(&u.flight_id, "update for a flight never announced"));
        };
        if let Some(r) = self.frozen_refusal(&u.flight_id, "update") {
            return Err(r);
        }
        let mut a = state.announcement.clone();
        a.header = u.header;
        if let Some(v) = u.ready_ms {
            a.ready_ms = v;
        }
        if let Some(v) = u.target_ms {
            a.target_ms = v;
        }
        if u.due_ms.is_some() {
            a.due_ms = u.due_ms;
        }
        let flight = self.validate(&a)?;
        self.store(flight, a);
        self.stats.updates += 1;
        Ok(Accepted::Updated)
    }

    pub fn on_cancel(&mut self, c: &FlightCancellation) -> Result<Accepted, Refusal> {
        self.note_time(c.header.bus_time_ms);
        let result = match self.flights.get(&c.flight_id) {
            None => Err(refuse(
                &c.flight_id,
                "cancellation of a flight never announced",
            )),
            Some(_) => match self.frozen_refusal(&c.flight_id, "cancellation") {
                Some(r) => Err(r),
                None => {
                    self.flights.remove(&c.flight_id);
                    self.changed = true;
                    self.stats.cancellations += 1;
                    Ok(Accepted::Cancelled)
                }
            },
        };
        if result.is_err() {
            self.stats.rejected += 1;
        }
        result
    }

    /// A decision was published: its slots become the flights' plans. Only the decision of
    /// the latest window counts (a late answer to a window given up on is ignored).
    pub fn on_decision(&mut self, r: &RecommendedSchedule) {
        if Some(r.window_index) != self.latest {
            return;
        }
        for s in &r.slots {
            if let Some(state) = self.flights.get_mut(&s.flight_id)
                && !state.frozen
            {
                state.plan = Some(Planned {
                    runway: s.runway.clone(),
                    position: s.position,
                    time_ms: s.time_ms,
                });
            }
        }
        if self.awaiting == Some(r.window_index) {
            self.awaiting = None;
        }
    }

    /// Takes a disruption; it is answered at once by an epoch of its own. Refused (and
    /// counted) when it names an unknown runway or flight, a flight of the other operation,
    /// or times that cannot be: the day goes on without it.
    pub fn on_disruption(&mut self, d: &Disruption) -> Result<(), Refusal> {
        let result = self.accept_disruption(d);
        match &result {
            Ok(()) => {
                self.stats.disruptions += 1;
                self.changed = true;
                // The epoch answers the disruption (a flight it put back in the sequence
                // would otherwise name itself as the one that cannot wait).
                self.urgent = Some(format!("disruption {}: {}", d.id, d.reason));
            }
            Err(_) => self.stats.rejected += 1,
        }
        result
    }

    fn accept_disruption(&mut self, d: &Disruption) -> Result<(), Refusal> {
        let none = |reason: String| Refusal {
            flight_id: None,
            reason,
        };
        self.check_time(d.header.bus_time_ms, false)?;
        if d.id.trim().is_empty() {
            return Err(none("disruption id is empty".into()));
        }
        let utc = rosa_core::utc::format_utc;
        match &d.event {
            DisruptionEvent::RunwayClosure {
                runway,
                from_ms,
                until_ms,
            } => {
                let Some(&physical) = self.template.physical.get(runway) else {
                    let mut known: Vec<&str> =
                        self.template.physical.keys().map(String::as_str).collect();
                    known.sort();
                    return Err(none(format!(
                        "closure {}: unknown runway {runway} (known: {})",
                        d.id,
                        known.join(", ")
                    )));
                };
                for t in [*from_ms, *until_ms] {
                    self.check_time(t, false)?;
                }
                if until_ms < from_ms {
                    return Err(none(format!(
                        "closure {}: runway {runway} reopens at {}, before it closes at {}",
                        d.id,
                        utc(*until_ms),
                        utc(*from_ms)
                    )));
                }
                self.note_time(d.header.bus_time_ms);
                if *until_ms < self.now_ms {
                    return Err(none(format!(
                        "closure {}: runway {runway} closed until {}, which is past (bus time {})",
                        d.id,
                        utc(*until_ms),
                        utc(self.now_ms)
                    )));
                }
                let closure = ClosureSpec {
                    id: d.id.clone(),
                    runway: runway.clone(),
                    from_ms: *from_ms,
                    until_ms: *until_ms,
                    reason: d.reason.clone(),
                };
                self.closures.retain(|c| c.id != d.id);
                if until_ms > from_ms {
                    self.closures.push(closure);
                }
                // Frozen slots that hold the runway while it is closed cannot be flown.
                let why = format!(
                    "runway {runway} closed from {} until {} ({})",
                    utc(*from_ms),
                    utc(*until_ms),
                    d.reason
                );
                let hit: Vec<String> = self
                    .committed
                    .iter()
                    .filter(|c| {
                        self.template.physical.get(&c.slot.runway) == Some(&physical)
                            && self.holds_runway_during(&c.slot, *from_ms, *until_ms)
                            && self.flights.contains_key(&c.slot.flight_id)
                    })
                    .map(|c| c.slot.flight_id.clone())
                    .collect();
                for id in hit {
                    self.unfreeze(&id, &why);
                }
                Ok(())
            }
            DisruptionEvent::GoAround { flight_id, at_ms } => {
                self.check_time(*at_ms, false)?;
                let state = self.planned_flight(flight_id, OperationKind::Arrival, "go-around")?;
                let mut a = state.announcement.clone();
                a.header = d.header;
                a.ready_ms = at_ms + (self.config.go_around_s * 1000.0).round() as i64;
                a.system_arrival_ms = a.system_arrival_ms.min(a.ready_ms);
                a.target_ms = a.ready_ms;
                a.due_ms = None;
                let why = format!("go-around at {}", utc(*at_ms));
                self.note_time(d.header.bus_time_ms);
                self.unfreeze(flight_id, &why);
                let flight = self.validate(&a)?;
                self.store(flight, a);
                Ok(())
            }
            DisruptionEvent::NotReady {
                flight_id,
                ready_ms,
            } => {
                self.check_time(*ready_ms, false)?;
                let state =
                    self.planned_flight(flight_id, OperationKind::Departure, "not-ready")?;
                let mut a = state.announcement.clone();
                a.header = d.header;
                a.ready_ms = (*ready_ms).max(a.ready_ms);
                a.target_ms = a.target_ms.max(a.ready_ms);
                a.due_ms = a.due_ms.map(|due| due.max(a.target_ms));
                self.note_time(d.header.bus_time_ms);
                // A frozen slot still after the new ready time still serves the flight.
                if let Some((_, slot_ms)) = self.frozen_slot(flight_id) {
                    if slot_ms >= a.ready_ms {
                        return Ok(());
                    }
                    let why = format!("not ready before {}", utc(a.ready_ms));
                    self.unfreeze(flight_id, &why);
                }
                let flight = self.validate(&a)?;
                self.store(flight, a);
                Ok(())
            }
            DisruptionEvent::Priority { flight_id, level } => {
                let Some(state) = self.flights.get_mut(flight_id) else {
                    return Err(refuse(flight_id, "priority for a flight never announced"));
                };
                state.priority = Some(*level);
                self.note_time(d.header.bus_time_ms);
                Ok(())
            }
        }
    }

    /// A flight the plan holds, of operation `op` (what a go-around or a missed departure
    /// slot is about).
    fn planned_flight(
        &self,
        flight_id: &str,
        op: OperationKind,
        what: &str,
    ) -> Result<&FlightState, Refusal> {
        let Some(state) = self.flights.get(flight_id) else {
            return Err(refuse(
                flight_id,
                format!("{what} for a flight never announced"),
            ));
        };
        if state.flight.operation != op {
            return Err(refuse(
                flight_id,
                format!(
                    "{what} for a flight that is not {} (it is {})",
                    op.with_article(),
                    state.flight.operation.with_article()
                ),
            ));
        }
        if state.plan.is_none() {
            return Err(refuse(
                flight_id,
                format!("{what} for a flight the plan does not hold yet"),
            ));
        }
        Ok(state)
    }

    /// Whether `slot` holds its runway at some time of [from_ms, until_ms): it starts before
    /// the end and its occupancy runs past the start (a class the template does not know
    /// holds the runway for its start alone).
    fn holds_runway_during(&self, slot: &FrozenSlot, from_ms: i64, until_ms: i64) -> bool {
        let occupancy_ms = self
            .template
            .occupancy_ms
            .get(&(slot.operation, slot.wake_class.clone()))
            .copied()
            .unwrap_or(0);
        slot.time_ms < until_ms && slot.time_ms + occupancy_ms.max(1) > from_ms
    }

    /// Releases a frozen flight for re-planning, saying why (the next window lists it).
    fn unfreeze(&mut self, flight_id: &str, why: &str) {
        let Some(state) = self.flights.get_mut(flight_id) else {
            return;
        };
        if !state.frozen {
            return;
        }
        let p = state.plan.take().expect("a frozen flight has a slot");
        state.frozen = false;
        self.committed.retain(|c| c.slot.flight_id != flight_id);
        self.stats.unfrozen += 1;
        self.unfrozen.push(UnfrozenFlight {
            flight_id: flight_id.to_owned(),
            runway: p.runway,
            time_ms: p.time_ms,
            reason: why.to_owned(),
        });
    }

    /// The closures a window from `start_ms` to `end_ms` must respect, on each of its runway
    /// ends whose physical runway is closed.
    fn closures_in(&self, runways: &[RunwaySpec], start_ms: i64, end_ms: i64) -> Vec<ClosureSpec> {
        let physical = |end: &str| self.template.physical.get(end);
        let mut out = Vec::new();
        for c in &self.closures {
            if c.until_ms <= start_ms || c.from_ms >= end_ms + self.template.reach_ms {
                continue;
            }
            for r in runways
                .iter()
                .filter(|r| physical(&r.id) == physical(&c.runway))
            {
                out.push(ClosureSpec {
                    runway: r.id.clone(),
                    ..c.clone()
                });
            }
        }
        out
    }

    /// The frozen slot of a flight, if it froze.
    pub fn frozen_slot(&self, flight_id: &str) -> Option<(String, i64)> {
        let s = self.flights.get(flight_id)?;
        let p = s.plan.as_ref().filter(|_| s.frozen)?;
        Some((p.runway.clone(), p.time_ms))
    }
}
