//! Dominance between prefixes of the branch and bound: two prefixes holding the same flights,
//! ending in the same operation, with the same runways idle, differ for what follows only in
//! times (and cost): their last starts and, per runway and kind of flight still to place, the
//! earliest start each allows it there. One that is no later anywhere and no costlier leaves
//! no better completion to the other, which is then cut.

use std::collections::HashMap;
use std::hash::{DefaultHasher, Hash, Hasher};

use crate::model::Seconds;

/// Slack in comparing times and costs.
const EPS: f64 = 1e-9;
/// Prefixes remembered per key before new ones are only compared.
const PER_KEY: usize = 16;

/// What one prefix looks like to the memo.
pub(super) struct State<'s> {
    /// Hash of the set of flights placed (Zobrist).
    pub set: u128,
    /// What must be equal: the last operation, the idle runways.
    pub shape: &'s [u32],
    /// What is compared, in the same order for prefixes of the same flights.
    pub times: &'s [Seconds],
    pub cost: f64,
}

struct Entry {
    shape: Vec<u32>,
    times: Vec<Seconds>,
    cost: f64,
}

impl Entry {
    fn no_worse_than(&self, times: &[Seconds], cost: f64) -> bool {
        self.cost <= cost + EPS && self.times.iter().zip(times).all(|(a, b)| *a <= *b + EPS)
    }
}

pub(super) struct Memo {
    table: HashMap<(u128, u64), Vec<Entry>>,
    entries: usize,
    limit: usize,
    /// Prefixes cut because one seen before was no worse.
    pub cut: u64,
}

impl Memo {
    pub fn new(limit: usize) -> Memo {
        Memo {
            table: HashMap::new(),
            entries: 0,
            limit,
            cut: 0,
        }
    }

    /// True when a prefix seen before is no worse than `state` (count it as cut); otherwise
    /// remembers `state`, forgetting those it is no worse than.
    pub fn dominated(&mut self, state: &State) -> bool {
        let mut hasher = DefaultHasher::new();
        state.shape.hash(&mut hasher);
        let key = (state.set, hasher.finish());
        let list = self.table.entry(key).or_default();
        let alike = |e: &Entry| e.shape == state.shape;
        if list
            .iter()
            .any(|e| alike(e) && e.no_worse_than(state.times, state.cost))
        {
            self.cut += 1;
            return true;
        }
        let before = list.len();
        list.retain(|e| {
            !(alike(e)
                && state.cost <= e.cost + EPS
                && state
                    .times
                    .iter()
                    .zip(&e.times)
                    .all(|(a, b)| *a <= *b + EPS))
        });
        self.entries -= before - list.len();
        if list.len() < PER_KEY && self.entries < self.limit {
            list.push(Entry {
                shape: state.shape.to_vec(),
                times: state.times.to_vec(),
                cost: state.cost,
            });
            self.entries += 1;
        }
        false
    }
}
