//! The generic multi-objective search (SPEC §4.5): Pareto tools now; the hybrid Tabu/Scatter
//! Search engine over a `Problem` trait builds on them. The search knows nothing of runways.

pub mod pareto;
