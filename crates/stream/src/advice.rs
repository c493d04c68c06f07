//! Was the advice in time? Judged from the messages themselves (announcements, planning
//! windows, recommendations), the way a controller would meet them: for every flight's
//! first recommended slot and every later change of it, the lead (planned time − bus time
//! of the recommendation); how long flights waited from announcement to first advice; how
//! often advised slots moved; whether a frozen slot ever changed; and which flights could
//! not be served in time, with the reason. `rosa run` and `rosa audit` both report it.

use std::collections::{HashMap, HashSet};

use serde::Serialize;

use crate::horizon::StatesConfig;
use rosa_bus::messages::{LateFlight, PlanningWindow, RecommendedSchedule};

/// p5 / p50 / p95 of a sample (None when empty).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Spread {
    pub p5: Option<f64>,
    pub p50: Option<f64>,
    pub p95: Option<f64>,
}

/// p50 / p95 / max of a sample (None when empty).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Tail {
    pub p50: Option<f64>,
    pub p95: Option<f64>,
    pub max: Option<f64>,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct AdviceReport {
    pub recommendations: u64,
    pub flights_announced: u64,
    pub flights_advised: u64,
    /// Announced flights never advised.
    pub never_advised: u64,
    /// First slots and changed slots judged.
    pub judged_slots: u64,
    /// Judged slots planned before the recommendation that carried them.
    pub planned_before_decision: u64,
    /// Judged slots with less than the window's minimum lead for their operation type.
    pub below_min_lead: u64,
    pub lead_s: Spread,
    pub first_advice_wait_s: Tail,
    /// Slot changes (runway or time) of flights advised before and not frozen.
    pub revisions: u64,
    /// Big changes: a slot moved to another runway or by more than a minute between two
    /// recommendations.
    pub revisions_over_60_s: u64,
    /// Big changes per advised flight.
    pub big_changes_per_flight: Option<f64>,
    /// The big changes by the state the flight was in (`[horizon.stability.states]`, by how
    /// far its previous slot lay ahead of the recommendation); absent without states.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub big_changes_by_state: Option<BigChanges>,
    /// Frozen slots that moved, or frozen flights advised a different slot, without a
    /// window releasing them first: must be 0 (the one change no state allows).
    pub frozen_changes: u64,
    /// Frozen flights a window released for re-planning (a disruption made their slot
    /// unusable), each with its reason in that window.
    pub unfrozen: u64,
    /// Flights that could not be served in time, with the first reason given.
    pub late: Vec<LateFlight>,
    /// Leads of every judged slot, seconds (the audit report's histogram).
    #[serde(skip)]
    pub leads: Vec<f64>,
}

/// Big changes per stability state.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct BigChanges {
    pub unstable: u64,
    pub stable: u64,
    pub super_stable: u64,
}

/// The sample's q-quantile by rank (the element at ⌊n·q⌋ of the sorted values).
fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let k = ((sorted.len() as f64 * q) as usize).min(sorted.len() - 1);
    Some((sorted[k] * 10.0).round() / 10.0)
}

/// `announced`: each flight's id and the bus time of its first announcement. Windows and
/// recommendations are taken in window order; `states` counts the big changes by state.
pub fn judge(
    announced: &[(String, i64)],
    windows: &[PlanningWindow],
    decisions: &[RecommendedSchedule],
    states: Option<StatesConfig>,
) -> AdviceReport {
    let mut judge = AdviceJudge::with_states(states);
    for (id, t) in announced {
        judge.announced(id, *t);
    }
    let by_index: HashMap<i64, &PlanningWindow> = windows.iter().map(|w| (w.index, w)).collect();
    let mut ordered: Vec<&RecommendedSchedule> = decisions.iter().collect();
    ordered.sort_by_key(|d| (d.window_index, d.header.bus_time_ms));
    for d in ordered {
        if let Some(w) = by_index.get(&d.window_index) {
            judge.window(w);
        }
        judge.decision(d);
    }
    judge.report()
}

/// What a window tells about its decisions: the frozen slots it carries, the minimum lead.
struct WindowFacts {
    frozen: Vec<(String, (String, i64))>,
    unfrozen: Vec<String>,
    min_lead: rosa_bus::messages::LeadSpec,
}

/// The judgement made as the messages come (a live run), in the order they come: per
/// flight it keeps only its first announcement, last slot and frozen slot, and of the
/// windows only those not yet superseded, so memory grows with the day's flights, not with
/// its messages. [`judge`] feeds a whole recording through it.
#[derive(Default)]
pub struct AdviceJudge {
    first_announced: HashMap<String, i64>,
    windows: HashMap<i64, WindowFacts>,
    last: HashMap<String, (String, i64)>,
    frozen: HashMap<String, (String, i64)>,
    waits: Vec<f64>,
    late_seen: HashSet<String>,
    states: Option<StatesConfig>,
    report: AdviceReport,
}

impl AdviceJudge {
    /// A judge that counts big changes by the stability state `states` gives them.
    pub fn with_states(states: Option<StatesConfig>) -> AdviceJudge {
        AdviceJudge {
            states,
            report: AdviceReport {
                big_changes_by_state: states.map(|_| BigChanges::default()),
                ..AdviceReport::default()
            },
            ..AdviceJudge::default()
        }
    }

    pub fn announced(&mut self, flight_id: &str, bus_time_ms: i64) {
        self.first_announced
            .entry(flight_id.to_owned())
            .or_insert(bus_time_ms);
    }

    pub fn window(&mut self, w: &PlanningWindow) {
        let frozen = w
            .frozen
            .iter()
            .map(|z| (z.flight_id.clone(), (z.runway.clone(), z.time_ms)))
            .collect();
        self.windows.insert(
            w.index,
            WindowFacts {
                frozen,
                unfrozen: w.unfrozen.iter().map(|u| u.flight_id.clone()).collect(),
                min_lead: w.min_lead,
            },
        );
    }

    pub fn decision(&mut self, d: &RecommendedSchedule) {
        // Windows before this one will see no decision judged against them any more.
        self.windows.retain(|index, _| *index >= d.window_index);
        let report = &mut self.report;
        report.recommendations += 1;
        let window = self.windows.get(&d.window_index);
        if let Some(w) = window {
            for id in &w.unfrozen {
                if self.frozen.remove(id).is_some() {
                    report.unfrozen += 1;
                }
            }
            for (id, key) in &w.frozen {
                if self.last.get(id).is_some_and(|l| l != key)
                    || self.frozen.get(id).is_some_and(|f| f != key)
                {
                    report.frozen_changes += 1;
                }
                self.frozen.insert(id.clone(), key.clone());
            }
        }
        let now = d.header.bus_time_ms;
        for s in &d.slots {
            let id = s.flight_id.as_str();
            let key = (s.runway.clone(), s.time_ms);
            if self.frozen.get(id).is_some_and(|f| *f != key) {
                report.frozen_changes += 1;
            }
            let judged = match self.last.get(id) {
                None => {
                    if let Some(t) = self.first_announced.get(id) {
                        self.waits.push((now - t) as f64 / 1000.0);
                    }
                    true
                }
                Some(previous) if *previous != key => {
                    report.revisions += 1;
                    if previous.0 != key.0 || (previous.1 - key.1).abs() > 60_000 {
                        report.revisions_over_60_s += 1;
                        if let (Some(states), Some(by)) =
                            (&self.states, report.big_changes_by_state.as_mut())
                        {
                            use rosa_core::stability::AdviceState;
                            match states.state(s.operation, previous.1 - now) {
                                AdviceState::Unstable => by.unstable += 1,
                                AdviceState::Stable => by.stable += 1,
                                AdviceState::SuperStable => by.super_stable += 1,
                            }
                        }
                    }
                    true
                }
                Some(_) => false,
            };
            if judged {
                let lead_ms = s.time_ms - now;
                report.judged_slots += 1;
                report.leads.push(lead_ms as f64 / 1000.0);
                if lead_ms < 0 {
                    report.planned_before_decision += 1;
                }
                if window.is_some_and(|w| lead_ms < w.min_lead.of(s.operation)) {
                    report.below_min_lead += 1;
                }
            }
            self.last.insert(id.to_owned(), key);
        }
        for l in &d.late {
            if self.late_seen.insert(l.flight_id.clone()) {
                report.late.push(l.clone());
            }
        }
    }

    /// The report on everything seen so far.
    pub fn report(&self) -> AdviceReport {
        let mut report = self.report.clone();
        report.flights_announced = self.first_announced.len() as u64;
        report.flights_advised = self.last.len() as u64;
        report.big_changes_per_flight = (report.flights_advised > 0).then(|| {
            (report.revisions_over_60_s as f64 / report.flights_advised as f64 * 1000.0).round()
                / 1000.0
        });
        report.never_advised = self
            .first_announced
            .keys()
            .filter(|id| !self.last.contains_key(*id))
            .count() as u64;
        let mut leads = report.leads.clone();
        leads.sort_by(f64::total_cmp);
        report.lead_s = Spread {
            p5: quantile(&leads, 0.05),
            p50: quantile(&leads, 0.5),
            p95: quantile(&leads, 0.95),
        };
        let mut waits = self.waits.clone();
        waits.sort_by(f64::total_cmp);
        report.first_advice_wait_s = Tail {
            p50: quantile(&waits, 0.5),
            p95: quantile(&waits, 0.95),
            max: waits.last().copied(),
        };
        report
    }
}
