//! The generic multi-objective search (SPEC §4.5): a hybrid Tabu/Scatter Search over a
//! [`Problem`](problem::Problem) trait, a bounded elite archive and Pareto tools. The search
//! knows nothing of runways.

pub mod archive;
pub mod engine;
pub mod pareto;
pub mod problem;

pub use archive::{Archive, Member};
pub use engine::{Budget, Outcome, SearchParams, SedrParams, run};
pub use problem::{FrequencyMemory, Problem, Sample};
