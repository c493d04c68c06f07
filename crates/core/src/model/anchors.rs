//! The previous advice of flights re-planned (their anchors) and what changing it costs,
//! per stability state: data the instance carries for the searches; [`crate::stability`]
//! prices a schedule's changes of it.

use std::collections::HashMap;

use super::Seconds;

/// What a re-plan may do with a flight advised before (the soft states; see the module).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AdviceState {
    Unstable,
    Stable,
    SuperStable,
}

/// A flight's previous advice.
#[derive(Debug, Clone, PartialEq)]
pub struct Anchor {
    pub runway: String,
    pub time_s: Seconds,
    pub state: AdviceState,
}

/// Seconds of planned delay a big change costs, per state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChangeCosts {
    /// A move of more than this (seconds) is a big change; smaller ones are free.
    pub max_move_s: Seconds,
    pub unstable_s: Seconds,
    pub stable_s: Seconds,
    pub super_stable_s: Seconds,
}

impl ChangeCosts {
    pub fn of(&self, state: AdviceState) -> Seconds {
        match state {
            AdviceState::Unstable => self.unstable_s,
            AdviceState::Stable => self.stable_s,
            AdviceState::SuperStable => self.super_stable_s,
        }
    }
}

/// The anchors of a window's flights, by flight id.
#[derive(Debug, Clone, PartialEq)]
pub struct Anchors {
    by_flight: HashMap<String, Anchor>,
    costs: ChangeCosts,
}

impl Anchors {
    pub fn new(anchors: impl IntoIterator<Item = (String, Anchor)>, costs: ChangeCosts) -> Anchors {
        Anchors {
            by_flight: anchors.into_iter().collect(),
            costs,
        }
    }

    pub fn get(&self, flight_id: &str) -> Option<&Anchor> {
        self.by_flight.get(flight_id)
    }

    pub fn costs(&self) -> &ChangeCosts {
        &self.costs
    }

    pub fn len(&self) -> usize {
        self.by_flight.len()
    }

    pub fn is_empty(&self) -> bool {
        self.by_flight.is_empty()
    }
}
