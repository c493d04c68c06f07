//! Schedules (runway, position and start time per flight) and planning windows.

use serde::{Deserialize, Serialize};

use super::Seconds;

/// One flight's place in a schedule. Indices refer to the instance's flights and runways.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Slot {
    pub flight: usize,
    pub runway: usize,
    /// 0-based position in the runway's sequence.
    pub position: usize,
    pub time_s: Seconds,
}

/// A complete or partial assignment of flights to runway slots. Slots may be in any order;
/// schedules built by the library hold one slot per flight, in flight order.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Schedule {
    pub slots: Vec<Slot>,
}

impl Schedule {
    /// A schedule from (flight, runway, start) triples: positions on each runway by start
    /// time (ties by flight index); slots in flight order.
    pub fn from_timed(runways: usize, timed: &[(usize, usize, Seconds)]) -> Schedule {
        let mut by_time = timed.to_vec();
        by_time.sort_by(|a, b| a.2.total_cmp(&b.2).then(a.0.cmp(&b.0)));
        let mut next = vec![0usize; runways];
        let mut slots: Vec<Slot> = by_time
            .into_iter()
            .map(|(flight, runway, time_s)| {
                let position = next[runway];
                next[runway] += 1;
                Slot {
                    flight,
                    runway,
                    position,
                    time_s,
                }
            })
            .collect();
        slots.sort_by_key(|s| s.flight);
        Schedule { slots }
    }

    /// The flights of each runway in position order.
    pub fn sequences(&self, runways: usize) -> Vec<Vec<usize>> {
        let mut per_runway: Vec<Vec<&Slot>> = vec![Vec::new(); runways];
        for slot in &self.slots {
            if slot.runway < runways {
                per_runway[slot.runway].push(slot);
            }
        }
        per_runway
            .into_iter()
            .map(|mut slots| {
                slots.sort_by_key(|s| (s.position, s.flight));
                slots.into_iter().map(|s| s.flight).collect()
            })
            .collect()
    }

    /// The slot of a flight, if scheduled.
    pub fn slot_of(&self, flight: usize) -> Option<&Slot> {
        match self.slots.get(flight) {
            Some(slot) if slot.flight == flight => Some(slot),
            _ => self.slots.iter().find(|s| s.flight == flight),
        }
    }

    /// Flight indices in the order their operations start (ties by runway, then position).
    pub fn realised_order(&self) -> Vec<usize> {
        let mut slots: Vec<&Slot> = self.slots.iter().collect();
        slots.sort_by(|a, b| {
            a.time_s
                .total_cmp(&b.time_s)
                .then(a.runway.cmp(&b.runway))
                .then(a.position.cmp(&b.position))
        });
        slots.into_iter().map(|s| s.flight).collect()
    }
}

/// A planning window `[start_s, end_s)`; a flight belongs to the window holding its target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Window {
    pub index: u32,
    pub start_s: Seconds,
    pub end_s: Seconds,
}

impl Window {
    /// The `index`-th window of `length_s` seconds from `origin_s`.
    pub fn nth(origin_s: Seconds, length_s: Seconds, index: u32) -> Window {
        let start_s = origin_s + length_s * index as f64;
        Window {
            index,
            start_s,
            end_s: start_s + length_s,
        }
    }

    pub fn contains(&self, time_s: Seconds) -> bool {
        time_s >= self.start_s && time_s < self.end_s
    }
}
