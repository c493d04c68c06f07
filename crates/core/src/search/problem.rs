//! The boundary between the search engine and a problem (pymoo/jMetal style): the engine is
//! the template, the problem fills in representation-specific steps.

use crate::rng::SeededRng;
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
    fn generate(
        &self,
        index: usize,
        rng: &mut SeededRng,
        memory: &FrequencyMemory,
    ) -> Self::Solution;

    /// The attributes the frequency memory records for a solution.
    fn attributes(&self, solution: &Self::Solution) -> Vec<u64>;

    /// Distance between two solutions, in the units of the threshold-distance parameter.
    fn distance(&self, a: &Self::Solution, b: &Self::Solution) -> f64;

    /// New solutions built from two parents.
    fn combine(
        &self,
        a: &Self::Solution,
        b: &Self::Solution,
        rng: &mut SeededRng,
    ) -> Vec<Self::Solution>;

    /// `count` neighbours by single moves, each with the move's attribute (what the tabu
    /// list forbids reversing for a while).
    fn neighbours(
        &self,
        solution: &Self::Solution,
        count: usize,
        rng: &mut SeededRng,
    ) -> Vec<(u64, Self::Solution)>;

    /// A hash identifying the solution in the visited-solution memory.
    fn hash(&self, solution: &Self::Solution) -> u64;

    /// What evaluating a solution needs once, whatever the number of samples (for the
    /// runways: the timetable and the simulation model).
    type Prepared: Send;

    fn prepare(&self, solution: &Self::Solution) -> Self::Prepared;

    /// True when preparing is costly enough (an exact retiming, say) that the engine should
    /// prepare a batch of neighbours or children on all threads before it goes through them
    /// in order. The outcome is the same either way; only unneeded preparations are wasted.
    fn prepare_in_parallel(&self) -> bool {
        false
    }

    /// True when every sample of this solution gives the same values (the engine then takes
    /// one): e.g. a schedule rejected before any simulation.
    fn exact(&self, _prepared: &Self::Prepared) -> bool {
        false
    }

    /// One (possibly noisy) evaluation; `sample` keys the noise so runs are reproducible.
    fn sample(&self, prepared: &Self::Prepared, sample: Sample) -> Vec<f64>;

    /// Several samples at once, in order (a problem may run them in parallel; the values
    /// must not depend on how).
    fn samples(&self, prepared: &Self::Prepared, samples: &[Sample]) -> Vec<Vec<f64>> {
        samples.iter().map(|&s| self.sample(prepared, s)).collect()
    }
}

/// Which sample of which solution is being drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sample {
    /// 0, 1, 2… for each solution: common random numbers key their streams by it, so the
    /// k-th sample of every solution sees the same randomness.
    pub index: u32,
    /// Counts every sample of the run: independent noise keys by it.
    pub global: u64,
}
