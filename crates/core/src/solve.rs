//! One entry point for "schedule this instance with that method": runs the scheduler, scores
//! the result and passes it through the independent checker. A schedule whose only
//! violations are the due times the scheduler already reported is *infeasible*; any other
//! violation is a scheduler bug and is returned as an error, never as a schedule.

use std::sync::Arc;
use std::time::Instant;

use crate::checker::{Violation, check};
use crate::exact::{ExactBudget, ExactError, ExactReport, exact};
use crate::heuristics::{fcfs, greedy};
use crate::model::{Instance, Schedule};
pub use crate::objectives::Objective;
use crate::objectives::{Objectives, evaluate};
use crate::optimizer::{
    SearchBudget, SearchReport, best_feasible, deterministic, sbo, seed_timetables,
};
use crate::settings::CoreConfig;
use crate::sim::model::SimLaws;
use crate::timetable::Timetable;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    Fcfs,
    Greedy,
    /// The Tabu/Scatter Search on one objective of the deterministic timetable (makespan,
    /// deviation or et-cost).
    Deterministic,
    /// Simulation-based optimisation: makespan and unfairness under uncertainty.
    Sbo,
    /// Branch and bound: the proven optimum of makespan or deviation (or the best found, its
    /// lower bound and the gap when the budget runs out).
    Exact,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Fcfs => "fcfs",
            Method::Greedy => "greedy",
            Method::Deterministic => "deterministic",
            Method::Sbo => "sbo",
            Method::Exact => "exact",
        }
    }

    pub fn searches(self) -> bool {
        matches!(self, Method::Deterministic | Method::Sbo | Method::Exact)
    }
}

/// What to solve with: the method, its objective, and for the searches their seed, budget
/// and (SbO) the airport's simulation laws. For the exact method the budget's evaluations
/// count branch-and-bound nodes.
#[derive(Debug, Clone)]
pub struct Request {
    pub method: Method,
    pub objective: Objective,
    pub seed: u64,
    pub budget: SearchBudget,
    pub laws: Option<Arc<SimLaws>>,
    /// A schedule of the instance the searches also start from (the previous plan).
    pub warm: Option<Schedule>,
}

impl Request {
    /// A constructive method (no search).
    pub fn simple(method: Method, objective: Objective) -> Request {
        Request {
            method,
            objective,
            seed: 0,
            budget: SearchBudget {
                evaluations: None,
                wall_ms: None,
            },
            laws: None,
            warm: None,
        }
    }
}

#[derive(Debug, Clone)]
pub struct Outcome {
    pub method: Method,
    pub objective: Objective,
    pub timetable: Timetable,
    pub objectives: Objectives,
    /// Checker findings; only due-time violations of flights in `timetable.late` remain here.
    pub violations: Vec<Violation>,
    pub elapsed_ms: f64,
    /// What the search did (the Tabu/Scatter searches).
    pub search: Option<SearchReport>,
    /// What the branch and bound proved (exact method).
    pub exact: Option<ExactReport>,
}

impl Outcome {
    pub fn feasible(&self) -> bool {
        self.timetable.is_feasible() && self.violations.is_empty()
    }
}

/// Why `solve` returned no schedule.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    #[error(transparent)]
    Unsafe(#[from] UnsafeSchedule),
    /// A request for SbO without `Request::laws` (the airport's uncertainty model).
    #[error("method sbo needs the simulation laws of an airport (Request::laws)")]
    NoLaws,
    #[error(transparent)]
    Exact(#[from] ExactError),
}

/// The checker found something the scheduler did not account for.
#[derive(Debug, thiserror::Error)]
#[error("the {method} schedule failed the separation checker ({} violations; first: {})", violations.len(), violations[0])]
pub struct UnsafeSchedule {
    pub method: &'static str,
    pub violations: Vec<Violation>,
}

/// The checker's findings other than the due times of flights the timetable reported late
/// (those make a schedule infeasible, not unsafe).
pub fn unexplained(
    instance: &Instance,
    timetable: &Timetable,
    violations: &[Violation],
) -> Vec<Violation> {
    let late_ids: Vec<&str> = timetable
        .late
        .iter()
        .map(|l| instance.flights()[l.flight].id.as_str())
        .collect();
    violations
        .iter()
        .filter(|v| !matches!(v, Violation::AfterDue { flight, .. } if late_ids.contains(&flight.as_str())))
        .cloned()
        .collect()
}

/// Runs the request's method. SbO without laws uses the laws of `traffic.airport`.
pub fn solve(
    instance: &Instance,
    request: &Request,
    config: &CoreConfig,
) -> Result<Outcome, SolveError> {
    let started = Instant::now();
    let (method, objective) = (request.method, request.objective);
    let mut exact_report = None;
    let (timetable, search) = match method {
        Method::Fcfs => (fcfs(instance, objective.timing()), None),
        Method::Greedy => (greedy(instance, &config.greedy, objective.timing()), None),
        Method::Exact => {
            let (t, r) = exact_with_constructive_start(instance, request, config)?;
            exact_report = Some(r);
            (t, None)
        }
        Method::Deterministic => {
            let (t, r, proof) = deterministic(
                instance,
                objective,
                config,
                request.seed,
                request.budget,
                request.warm.as_ref(),
            );
            exact_report = proof;
            (t, Some(r))
        }
        Method::Sbo => {
            let laws = request.laws.clone().ok_or(SolveError::NoLaws)?;
            let (t, r) = sbo(
                instance,
                laws,
                config,
                request.seed,
                request.budget,
                request.warm.as_ref(),
            );
            (t, Some(r))
        }
    };
    let elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    let violations = check(instance, &timetable.schedule);
    let unexplained = unexplained(instance, &timetable, &violations);
    if !unexplained.is_empty() {
        return Err(SolveError::Unsafe(UnsafeSchedule {
            method: method.name(),
            violations: unexplained,
        }));
    }
    let objectives = evaluate(instance, &timetable.schedule);
    Ok(Outcome {
        method,
        objective,
        timetable,
        objectives,
        violations,
        elapsed_ms,
        search,
        exact: exact_report,
    })
}

/// The branch and bound, its incumbent the best of greedy, FCFS and the warm start under the
/// objective's timing. Where it knows no schedule keeping every due time, the greedy one
/// (with its late flights) is returned.
fn exact_with_constructive_start(
    instance: &Instance,
    request: &Request,
    config: &CoreConfig,
) -> Result<(Timetable, ExactReport), ExactError> {
    let policy = request.objective.timing();
    let seeds = seed_timetables(instance, config, policy, request.warm.as_ref());
    let budget = ExactBudget {
        nodes: request.budget.evaluations,
        wall_ms: request.budget.wall_ms,
    };
    let incumbent = best_feasible(instance, request.objective, &seeds);
    let (found, report) = exact(
        instance,
        request.objective,
        incumbent.map(|t| &t.schedule),
        budget,
    )?;
    // Greedy comes first among the seeds.
    Ok((found.unwrap_or_else(|| seeds[0].clone()), report))
}
