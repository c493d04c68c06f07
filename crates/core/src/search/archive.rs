//! The bounded elite archive: only mutually non-dominated members, at most `capacity`; when
//! full, the most crowded member goes (extremes are never the most crowded).

use crate::search::pareto::{Dominance, compare, crowding_distance};

/// An evaluated solution.
#[derive(Debug, Clone)]
pub struct Member<S> {
    pub solution: S,
    /// Estimated objectives (mean over the samples taken).
    pub objectives: Vec<f64>,
    pub samples: u32,
    pub hash: u64,
}

#[derive(Debug, Clone)]
pub struct Archive<S> {
    capacity: usize,
    members: Vec<Member<S>>,
}

impl<S: Clone> Archive<S> {
    pub fn new(capacity: usize) -> Archive<S> {
        Archive {
            capacity: capacity.max(1),
            members: Vec::new(),
        }
    }

    pub fn members(&self) -> &[Member<S>] {
        &self.members
    }

    pub fn len(&self) -> usize {
        self.members.len()
    }

    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }

    /// Whether a member with these objectives would be kept now (not dominated by, nor equal
    /// to, a member held; capacity aside).
    pub fn would_accept(&self, objectives: &[f64]) -> bool {
        self.members.iter().all(|m| {
            compare(&m.objectives, objectives) != Dominance::Dominates && m.objectives != objectives
        })
    }

    /// Offers a member; returns whether it was kept. A member equal to or dominated by one
    /// already held is refused; members it dominates leave.
    pub fn offer(&mut self, candidate: &Member<S>) -> bool {
        for m in &self.members {
            match compare(&m.objectives, &candidate.objectives) {
                Dominance::Dominates => return false,
                Dominance::Neither if m.objectives == candidate.objectives => return false,
                _ => {}
            }
        }
        self.members
            .retain(|m| compare(&candidate.objectives, &m.objectives) != Dominance::Dominates);
        self.members.push(candidate.clone());
        let kept_hash = candidate.hash;
        while self.members.len() > self.capacity {
            let points: Vec<Vec<f64>> = self.members.iter().map(|m| m.objectives.clone()).collect();
            let all: Vec<usize> = (0..points.len()).collect();
            let crowding = crowding_distance(&points, &all);
            let victim = (0..crowding.len())
                .min_by(|&a, &b| crowding[a].total_cmp(&crowding[b]).then(b.cmp(&a)))
                .expect("a non-empty archive");
            self.members.remove(victim);
        }
        self.members.iter().any(|m| m.hash == kept_hash)
    }
}
