//! The horizon manager's state, free of any bus: flights are assigned to the window holding
//! their target time; window k is sealed when bus time reaches `k·W − lookahead`; a sealed
//! window carries the operations committed before it that can still constrain it (its
//! frozen tail). Everything is decided by bus time and message order alone, so a replay gives
//! the same windows at any speed.
//!
//! - A flight announced after its window was sealed goes to the next open window, flagged
//!   `late`; nothing is dropped.
//! - The same announcement twice is accepted once; a changed announcement before sealing is an
//!   update.
//! - Updates and cancellations apply until the flight's window is sealed; after that they
//!   are rejected with the reason (and the raw message is kept by the caller).

use std::collections::{BTreeMap, HashMap};

use serde::{Deserialize, Serialize};

use crate::bus::messages::{
    BudgetSpec, FlightAnnouncement, FlightCancellation, FlightUpdate, FrozenSlot, Header,
    OperationKind, RecommendedSchedule, RunwaySpec, SealedWindow, WindowFlight,
};
use crate::model::ClassSet;

/// `[horizon]` in rosa.toml.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HorizonConfig {
    /// Window length.
    pub window_s: f64,
    /// A window is sealed this long before it starts.
    pub lookahead_s: f64,
    /// The airport scenario whose runway configuration is in use.
    pub scenario: u32,
    /// What the optimizer runs: "sbo", "deterministic", "greedy" or "fcfs".
    pub method: String,
    /// Seed of the searches (each window's seed derives from it and the window number).
    pub seed: u64,
    /// Evaluation budget per window (reproducible); absent = `budget_ms`.
    pub budget_evals: Option<u64>,
    /// Wall-clock budget per window when there is no evaluation budget.
    pub budget_ms: Option<u64>,
    /// How long (wall clock) the manager waits for the previous window's decision before
    /// sealing the next one without it.
    pub decision_timeout_s: f64,
}

impl Default for HorizonConfig {
    fn default() -> Self {
        HorizonConfig {
            window_s: 1200.0,
            lookahead_s: 300.0,
            scenario: 2,
            method: "sbo".into(),
            seed: 1,
            budget_evals: Some(20_000),
            budget_ms: None,
            decision_timeout_s: 60.0,
        }
    }
}

impl HorizonConfig {
    pub fn window_ms(&self) -> i64 {
        (self.window_s * 1000.0).round() as i64
    }

    pub fn lookahead_ms(&self) -> i64 {
        (self.lookahead_s * 1000.0).round() as i64
    }

    /// The window holding a time.
    pub fn window_of(&self, t_ms: i64) -> i64 {
        t_ms.div_euclid(self.window_ms())
    }

    /// When window `k` is sealed.
    pub fn seal_time(&self, k: i64) -> i64 {
        k * self.window_ms() - self.lookahead_ms()
    }

    /// The first window still open at bus time `t` (its seal time lies after `t`).
    pub fn first_open(&self, t_ms: i64) -> i64 {
        (t_ms + self.lookahead_ms()).div_euclid(self.window_ms()) + 1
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
    New { window: i64, late: bool },
    Duplicate,
    Updated { window: i64, late: bool },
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

#[derive(Debug, Clone)]
struct FlightState {
    flight: WindowFlight,
    window: i64,
    sealed: bool,
    announcement: FlightAnnouncement,
}

/// Counts for progress displays and the run summary.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct HorizonStats {
    pub flights: u64,
    pub duplicates: u64,
    pub updates: u64,
    pub cancellations: u64,
    pub late: u64,
    pub rejected: u64,
    pub windows_sealed: u64,
}

/// A committed operation (from a published decision).
#[derive(Debug, Clone, PartialEq)]
struct Committed {
    slot: FrozenSlot,
    runway: usize,
}

/// A window whose flight set is fixed, waiting for the previous decision.
#[derive(Debug, Clone)]
struct Draft {
    index: i64,
    flights: Vec<String>,
    sealed_at_ms: i64,
    last: bool,
}

/// The rest of what a sealed window names (from config).
#[derive(Debug, Clone)]
pub struct WindowTemplate {
    pub airport: String,
    pub scenario: u32,
    pub runways: Vec<RunwaySpec>,
    pub config_digest: String,
    pub seed: u64,
    pub budget: BudgetSpec,
    pub method: String,
    pub max_delay_ms: i64,
    /// How long after its start an operation can constrain another (largest separation or
    /// runway occupancy), in ms.
    pub reach_ms: i64,
}

pub struct Horizon {
    config: HorizonConfig,
    template: WindowTemplate,
    classes: ClassSet,
    flights: HashMap<String, FlightState>,
    /// Flight ids per unsealed window, in announcement order.
    pending: BTreeMap<i64, Vec<String>>,
    next_seal: Option<i64>,
    drafts: std::collections::VecDeque<Draft>,
    committed: Vec<Committed>,
    decided: std::collections::BTreeSet<i64>,
    last_sealed: Option<i64>,
    finished: bool,
    stats: HorizonStats,
}

/// The committed operations that can still constrain a block whose earliest ready time is
/// `earliest`: those within `reach` before it, and each runway's last one. `ops` are
/// (runway, time); returns their indices in input order.
pub fn frozen_tail(ops: &[(usize, f64)], earliest: f64, reach: f64) -> Vec<usize> {
    let mut last: HashMap<usize, usize> = HashMap::new();
    for (i, &(runway, time)) in ops.iter().enumerate() {
        match last.get(&runway) {
            Some(&j) if ops[j].1 > time => {}
            _ => {
                last.insert(runway, i);
            }
        }
    }
    (0..ops.len())
        .filter(|&i| ops[i].1 + reach > earliest || last.get(&ops[i].0) == Some(&i))
        .collect()
}

impl Horizon {
    pub fn new(config: HorizonConfig, template: WindowTemplate, classes: ClassSet) -> Horizon {
        Horizon {
            config,
            template,
            classes,
            flights: HashMap::new(),
            pending: BTreeMap::new(),
            next_seal: None,
            drafts: Default::default(),
            committed: Vec::new(),
            decided: Default::default(),
            last_sealed: None,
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

    fn open_window(&self, target_window: i64, now_ms: i64) -> (i64, bool) {
        let first_open = self
            .next_seal
            .unwrap_or_else(|| self.config.first_open(now_ms));
        if target_window >= first_open {
            (target_window, false)
        } else {
            (first_open, true)
        }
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
        if !self.template.runways.iter().any(takes) {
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
        })
    }

    fn unplace(&mut self, id: &str, window: i64) {
        if let Some(list) = self.pending.get_mut(&window) {
            list.retain(|f| f != id);
        }
    }

    /// Keeps a flight in `window` (taking it out of `previous` first).
    fn store(
        &mut self,
        flight: WindowFlight,
        window: i64,
        announcement: FlightAnnouncement,
        previous: Option<i64>,
    ) {
        let id = flight.flight_id.clone();
        if let Some(old) = previous {
            self.unplace(&id, old);
        }
        self.pending.entry(window).or_default().push(id.clone());
        self.flights.insert(
            id,
            FlightState {
                flight,
                window,
                sealed: false,
                announcement,
            },
        );
    }

    pub fn on_announcement(&mut self, a: &FlightAnnouncement) -> Result<Accepted, Refusal> {
        let result = self.accept_announcement(a);
        if result.is_err() {
            self.stats.rejected += 1;
        }
        result
    }

    fn accept_announcement(&mut self, a: &FlightAnnouncement) -> Result<Accepted, Refusal> {
        let mut flight = self.validate(a)?;
        let now = a.header.bus_time_ms;
        let (window, late) = self.open_window(self.config.window_of(flight.target_ms), now);
        flight.late = late;
        if let Some(existing) = self.flights.get(&flight.flight_id) {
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
            if existing.sealed {
                return Err(refuse(
                    &flight.flight_id,
                    format!(
                        "announced again with different data after its window {} was sealed",
                        existing.window
                    ),
                ));
            }
            let old = existing.window;
            self.store(flight, window, a.clone(), Some(old));
            self.stats.updates += 1;
            return Ok(Accepted::Updated { window, late });
        }
        self.store(flight, window, a.clone(), None);
        self.stats.flights += 1;
        if late {
            self.stats.late += 1;
        }
        Ok(Accepted::New { window, late })
    }

    pub fn on_update(&mut self, u: &FlightUpdate) -> Result<Accepted, Refusal> {
        let result = self.accept_update(u);
        if result.is_err() {
            self.stats.rejected += 1;
        }
        result
    }

    fn accept_update(&mut self, u: &FlightUpdate) -> Result<Accepted, Refusal> {
        let Some(state) = self.flights.get(&u.flight_id) else {
            return Err(refuse(&u.flight_id, "update for a flight never announced"));
        };
        if state.sealed {
            return Err(refuse(
                &u.flight_id,
                format!("update after its window {} was sealed", state.window),
            ));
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
        let mut flight = self.validate(&a)?;
        let (window, late) = self.open_window(
            self.config.window_of(flight.target_ms),
            u.header.bus_time_ms,
        );
        flight.late = late || state.flight.late;
        let old = state.window;
        self.store(flight, window, a, Some(old));
        self.stats.updates += 1;
        Ok(Accepted::Updated { window, late })
    }

    pub fn on_cancel(&mut self, c: &FlightCancellation) -> Result<Accepted, Refusal> {
        let result = match self.flights.get(&c.flight_id) {
            None => Err(refuse(
                &c.flight_id,
                "cancellation of a flight never announced",
            )),
            Some(s) if s.sealed => Err(refuse(
                &c.flight_id,
                format!("cancellation after its window {} was sealed", s.window),
            )),
            Some(s) => {
                let window = s.window;
                self.unplace(&c.flight_id, window);
                self.flights.remove(&c.flight_id);
                self.stats.cancellations += 1;
                Ok(Accepted::Cancelled)
            }
        };
        if result.is_err() {
            self.stats.rejected += 1;
        }
        result
    }

    /// Bus time moved to `t`: fixes the flight sets of every window whose seal time has come.
    /// Returns how many windows became due.
    pub fn advance(&mut self, t_ms: i64) -> usize {
        if self.finished {
            return 0;
        }
        let mut next = *self
            .next_seal
            .get_or_insert_with(|| self.config.first_open(t_ms));
        let mut due = 0;
        while self.config.seal_time(next) <= t_ms {
            self.draft(next, t_ms, false);
            next += 1;
            due += 1;
        }
        self.next_seal = Some(next);
        due
    }

    fn draft(&mut self, index: i64, at_ms: i64, last: bool) {
        let flights = self.pending.remove(&index).unwrap_or_default();
        for id in &flights {
            if let Some(s) = self.flights.get_mut(id) {
                s.sealed = true;
            }
        }
        self.drafts.push_back(Draft {
            index,
            flights,
            sealed_at_ms: at_ms,
            last,
        });
    }

    /// The input ended at bus time `t`: every window still holding flights becomes due, the
    /// last one marked `last` (an empty last window when none holds any).
    pub fn finish(&mut self, t_ms: i64) -> usize {
        if self.finished {
            return 0;
        }
        self.advance(t_ms);
        let mut due = 0;
        let windows: Vec<i64> = self.pending.keys().copied().collect();
        let last_index = windows.last().copied().unwrap_or_else(|| {
            self.next_seal
                .unwrap_or_else(|| self.config.first_open(t_ms))
        });
        for k in windows {
            self.draft(k, t_ms, k == last_index);
            due += 1;
        }
        if due == 0 {
            match self.drafts.back_mut() {
                Some(d) => d.last = true,
                None => {
                    self.draft(last_index, t_ms, true);
                    due += 1;
                }
            }
        }
        self.finished = true;
        due
    }

    /// Windows due but not yet sealed.
    pub fn waiting(&self) -> usize {
        self.drafts.len()
    }

    /// Whether the next due window may be sealed now: the window sealed before it has its
    /// decision (or there was none).
    pub fn can_seal(&self) -> bool {
        !self.drafts.is_empty() && self.last_sealed.is_none_or(|k| self.decided.contains(&k))
    }

    /// Seals the next due window; `force` seals it without the previous decision.
    pub fn seal_next(&mut self, force: bool) -> Option<SealedWindow> {
        if !(self.can_seal() || (force && !self.drafts.is_empty())) {
            return None;
        }
        let missing = !self.can_seal();
        let draft = self.drafts.pop_front()?;
        let flights: Vec<WindowFlight> = draft
            .flights
            .iter()
            .filter_map(|id| self.flights.get(id).map(|s| s.flight.clone()))
            .collect();
        let earliest = flights
            .iter()
            .map(|f| f.ready_ms)
            .min()
            .unwrap_or(draft.index * self.config.window_ms());
        let ops: Vec<(usize, f64)> = self
            .committed
            .iter()
            .map(|c| (c.runway, c.slot.time_ms as f64))
            .collect();
        let frozen = frozen_tail(&ops, earliest as f64, self.template.reach_ms as f64)
            .into_iter()
            .map(|i| self.committed[i].slot.clone())
            .collect();
        let start = draft.index * self.config.window_ms();
        let t = &self.template;
        self.last_sealed = Some(draft.index);
        self.stats.windows_sealed += 1;
        Some(SealedWindow {
            header: Header::at(draft.sealed_at_ms),
            airport: t.airport.clone(),
            scenario: t.scenario,
            index: draft.index,
            start_ms: start,
            end_ms: start + self.config.window_ms(),
            deadline_ms: start,
            runways: t.runways.clone(),
            flights,
            frozen,
            config_digest: t.config_digest.clone(),
            seed: crate::traffic::stream_seed(t.seed, draft.index as u64),
            budget: t.budget,
            method: t.method.clone(),
            previous_decision_missing: missing,
            last: draft.last,
        })
    }

    /// A decision was published: its slots become committed operations.
    pub fn on_decision(&mut self, r: &RecommendedSchedule) {
        if !self.decided.insert(r.window_index) {
            return;
        }
        for s in &r.slots {
            let Some(runway) = self.template.runways.iter().position(|x| x.id == s.runway) else {
                continue;
            };
            let wake_class = self
                .flights
                .get(&s.flight_id)
                .map(|f| f.flight.wake_class.clone())
                .unwrap_or_default();
            self.committed.push(Committed {
                slot: FrozenSlot {
                    flight_id: s.flight_id.clone(),
                    operation: s.operation,
                    wake_class,
                    runway: s.runway.clone(),
                    time_ms: s.time_ms,
                },
                runway,
            });
        }
        // Keep memory bounded over a long day: only recent operations can constrain.
        if let Some(latest) = self.committed.iter().map(|c| c.slot.time_ms).max() {
            let horizon = latest - 4 * self.template.reach_ms - self.config.window_ms();
            let ops: Vec<(usize, f64)> = self
                .committed
                .iter()
                .map(|c| (c.runway, c.slot.time_ms as f64))
                .collect();
            let keep = frozen_tail(&ops, horizon as f64, 0.0);
            let kept: Vec<Committed> = keep
                .into_iter()
                .map(|i| self.committed[i].clone())
                .collect();
            self.committed = kept;
        }
    }

    pub fn decided(&self, window: i64) -> bool {
        self.decided.contains(&window)
    }
}
