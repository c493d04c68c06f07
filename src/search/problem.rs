//! The boundary between the search engine and a problem (pymoo/jMetal style): the engine is
//! the template, the problem fills in representation-specific steps.

use rand::rngs::StdRng;
use std::collections::HashMap;

/// How often attributes (a variable's range bucket, an aircraft's position…) occurred in the
/// solutions generated so far: diversification steers away from frequent ones.
#[derive(Debug, Clone, Default)]
pub struct FrequencyMemory {
    counts: HashMap<u64, u32>,
    solutions: u32,
}

impl FrequencyMemory {
    pub fn record(&mut self, attributes: &[u64]) {
        self.solutions += 1;
        for a in attributes {
            *self.counts.entry(*a).or_insert(0) += 1;
        }
    }

    /// How many recorded solutions had the attribute.
    pub fn count(&self, attribute: u64) -> u32 {
        self.counts.get(&attribute).copied().unwrap_or(0)
    }

    pub fn solutions(&self) -> u32 {
        self.solutions
    }
}

/// A multi-objective minimisation problem for the hybrid Tabu/Scatter Search.
pub trait Problem: Sync {
    type Solution: Clone + Send + Sync;

    /// Number of objectives, all minimised.
    fn objectives(&self) -> usize;

    /// A solution for the diversification generator: `index` counts the calls (a problem
    /// with a seed solution returns it, or a variation of it, first), biased away from the
    /// attributes `memory` has seen often.
    fn generate(&self, index: usize, rng: &mut StdRng, memory: &FrequencyMemory) -> Self::Solution;

    /// The attributes the frequency memory records for a solution.
    fn attributes(&self, solution: &Self::Solution) -> Vec<u64>;

    /// Distance between two solutions, in the units of the threshold-distance parameter.
    fn distance(&self, a: &Self::Solution, b: &Self::Solution) -> f64;

    /// New solutions built from two parents.
    fn combine(
        &self,
        a: &Self::Solution,
        b: &Self::Solution,
        rng: &mut StdRng,
    ) -> Vec<Self::Solution>;

    /// `count` neighbours by single moves, each with the move's attribute (what the tabu
    /// list forbids reversing for a while).
    fn neighbours(
        &self,
        solution: &Self::Solution,
        count: usize,
        rng: &mut StdRng,
    ) -> Vec<(u64, Self::Solution)>;

    /// A hash identifying the solution in the visited-solution memory.
    fn hash(&self, solution: &Self::Solution) -> u64;

    /// One (possibly noisy) evaluation; `sample` keys the noise so runs are reproducible.
    fn evaluate(&self, solution: &Self::Solution, sample: u64) -> Vec<f64>;
}
