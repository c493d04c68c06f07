//! The published IAD study (SPEC §4.6, §5), reproduced: a scenario's hour of traffic plus
//! margins, solved in rolling horizon by FCFS, the deterministic search and SbO, each joined
//! schedule simulated with common random numbers, measured over the hour's flights.
//!
//! Rolling horizon: the margin before the hour is planned by FCFS for every method (it is
//! the state the hour starts from); the hour is cut into windows by target time, and each
//! window is solved with every earlier commitment frozen; the margin after the hour is then
//! planned by FCFS behind the last window. Every window's schedule passes the independent
//! checker (the solver refuses otherwise), and so must the joined day.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::airport::Airport;
use crate::checker::check;
use crate::model::{FrozenOp, Instance, Schedule};
use crate::optimizer::{ParetoPoint, SearchBudget};
use crate::settings::CoreConfig;
use crate::sim::metrics::{METRICS, Summary, summarise};
use crate::sim::model::SimLaws;
use crate::sim::{Evaluation, SimModel, Simulator, evaluate};
use crate::solve::{Method, Objective, Request, SolveError, solve};
use crate::traffic::{generate, stream_seed};

/// The three methods of the study, in table order.
pub const METHODS: [Method; 3] = [Method::Fcfs, Method::Deterministic, Method::Sbo];

/// The metrics of the SPEC §5 table, in its order.
pub const TABLE_METRICS: [&str; 6] = [
    "makespan_s",
    "avg_takeoff_delay_s",
    "max_takeoff_delay_s",
    "avg_landing_delay_s",
    "max_landing_delay_s",
    "avg_sequence_change",
];

/// SPEC §5's published values per scenario: the table metrics then compute s per window, for
/// FCFS, deterministic, SbO.
pub fn published(scenario: u32) -> Option<[[f64; 7]; 3]> {
    match scenario {
        1 => Some([
            [3471.0, 87.0, 272.0, 63.0, 241.0, 0.0, 12.0],
            [3286.0, 81.0, 246.0, 48.0, 217.0, 24.8, 357.0],
            [3189.0, 62.0, 144.0, 36.0, 127.0, 11.2, 1200.0],
        ]),
        2 => Some([
            [3473.0, 97.0, 295.0, 89.0, 277.0, 0.0, 17.0],
            [3321.0, 82.0, 211.0, 76.0, 246.0, 15.8, 731.0],
            [3273.0, 67.0, 178.0, 60.0, 182.0, 9.7, 1200.0],
        ]),
        3 => Some([
            [3589.0, 125.0, 373.0, 98.0, 312.0, 0.0, 32.0],
            [3473.0, 97.0, 321.0, 88.0, 227.0, 28.1, 843.0],
            [3385.0, 82.0, 235.0, 70.0, 180.0, 17.8, 1200.0],
        ]),
        _ => None,
    }
}

pub use crate::settings::FcfsTiming;

impl FcfsTiming {
    /// The objective whose timing policy FCFS's timetable follows.
    fn objective(self) -> Objective {
        match self {
            FcfsTiming::Earliest => Objective::Makespan,
            FcfsTiming::Target => Objective::Deviation,
        }
    }
}

#[derive(Debug, Clone)]
pub struct StudyParams {
    pub scenario: u32,
    pub seed: u64,
    pub replications: u64,
    pub budget: SearchBudget,
    pub window_s: f64,
}

/// One window as one method solved it.
#[derive(Debug, Clone, Serialize)]
pub struct WindowResult {
    pub index: usize,
    pub start_s: f64,
    pub flights: usize,
    pub compute_s: f64,
    pub evaluations: u64,
    pub sim_replications: u64,
    pub pareto: Vec<ParetoPoint>,
}

/// A method's joined schedule and how it simulated.
#[derive(Debug, Clone)]
pub struct MethodResult {
    pub method: Method,
    pub windows: Vec<WindowResult>,
    pub schedule: Schedule,
    pub evaluation: Evaluation,
    /// Checker findings on the joined day (due times only, for flights no order could serve).
    pub day_violations: Vec<String>,
}

impl MethodResult {
    pub fn summary(&self, metric: &str) -> Option<Summary> {
        self.evaluation
            .summaries
            .iter()
            .find(|(n, _)| *n == metric)
            .map(|(_, s)| *s)
    }

    /// This method minus `base` on `metric`, replication by replication: both were simulated
    /// on the same streams (common random numbers), so the paired difference's interval says
    /// whether the two really differ. `None` for an unknown metric or unpaired evaluations.
    pub fn difference(&self, base: &MethodResult, metric: &str) -> Option<Summary> {
        let (_, read) = METRICS.iter().find(|(n, _)| *n == metric)?;
        let (a, b) = (&self.evaluation, &base.evaluation);
        if a.seed != b.seed || a.replication_metrics.len() != b.replication_metrics.len() {
            return None;
        }
        let diffs: Vec<f64> = a
            .replication_metrics
            .iter()
            .zip(&b.replication_metrics)
            .map(|(x, y)| read(x) - read(y))
            .collect();
        Some(summarise(&diffs, a.antithetic))
    }

    pub fn compute_s_per_window(&self) -> f64 {
        let n = self.windows.len().max(1) as f64;
        self.windows.iter().map(|w| w.compute_s).sum::<f64>() / n
    }
}

#[derive(Debug, Clone)]
pub struct Study {
    pub params: StudyParams,
    /// How the FCFS baseline was timed (`study.fcfs_timing`).
    pub fcfs_timing: FcfsTiming,
    pub day: Instance,
    /// Flights of the studied period (the measured ones).
    pub in_period: Vec<bool>,
    pub methods: Vec<MethodResult>,
}

/// The metrics that have a floor (`floor_<metric>` of the simulation).
pub const FLOOR_METRICS: [&str; 5] = [
    "makespan_s",
    "avg_takeoff_delay_s",
    "max_takeoff_delay_s",
    "avg_landing_delay_s",
    "max_landing_delay_s",
];

impl Study {
    /// The floor of `metric` (mean over the replications): what it would measure if every
    /// flight started unimpeded (`Trace::unimpeded_s`). It depends only on the draws, which
    /// all methods share, so no method's schedule measures lower — the headroom the traffic
    /// and its uncertainty leave any optimizer. `None` for a metric without a floor.
    pub fn floor(&self, metric: &str) -> Option<f64> {
        if !FLOOR_METRICS.contains(&metric) {
            return None;
        }
        let name = format!("floor_{metric}");
        self.methods.first()?.summary(&name).map(|s| s.mean)
    }
}

#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Unsafe(#[from] SolveError),
}

/// The operations of `committed` (flight index in `day`, runway, start) as frozen operations.
fn frozen_ops(day: &Instance, committed: &[(usize, usize, f64)]) -> Vec<FrozenOp> {
    committed
        .iter()
        .map(|&(f, runway, time_s)| day.frozen_op(f, runway, time_s))
        .collect()
}

/// `day` restricted to `flights`, behind the operations committed so far (only those that
/// can still constrain: within the separation reach of the block's earliest ready time).
fn block(
    day: &Instance,
    flights: &[usize],
    committed: &[(usize, usize, f64)],
    name: String,
) -> Result<Instance, StudyError> {
    let earliest = flights
        .iter()
        .map(|&f| day.flights()[f].ready_s)
        .fold(f64::INFINITY, f64::min);
    let ops: Vec<(usize, f64)> = committed.iter().map(|c| (c.1, c.2)).collect();
    let relevant: Vec<(usize, usize, f64)> =
        crate::model::frozen_tail(&ops, earliest, day.reach_s())
            .into_iter()
            .map(|i| committed[i])
            .collect();
    day.subset(flights, name)
        .and_then(|sub| sub.with_frozen(frozen_ops(day, &relevant)))
        .map_err(|e| StudyError::Input(e.to_string()))
}

/// The joined day's schedule from the committed operations (positions by start time).
fn joined_schedule(day: &Instance, committed: &[(usize, usize, f64)]) -> Schedule {
    Schedule::from_timed(day.runways().len(), committed)
}

/// Solves `flights` of `day` with `request`, behind `committed`, and commits the result.
fn solve_block(
    day: &Instance,
    flights: &[usize],
    committed: &mut Vec<(usize, usize, f64)>,
    request: &Request,
    config: &CoreConfig,
    name: String,
) -> Result<(f64, Option<crate::optimizer::SearchReport>), StudyError> {
    if flights.is_empty() {
        return Ok((0.0, None));
    }
    let instance = block(day, flights, committed, name)?;
    let started = std::time::Instant::now();
    let outcome = solve(&instance, request, config)?;
    let compute_s = started.elapsed().as_secs_f64();
    for slot in &outcome.timetable.schedule.slots {
        committed.push((flights[slot.flight], slot.runway, slot.time_s));
    }
    Ok((compute_s, outcome.search))
}

/// Runs the study.
pub fn run_study(
    config: &CoreConfig,
    airport: &Airport,
    params: &StudyParams,
) -> Result<Study, StudyError> {
    let scenario = airport
        .scenario(params.scenario)
        .ok_or_else(|| {
            let known: Vec<String> = airport
                .scenarios()
                .iter()
                .map(|s| s.id.to_string())
                .collect();
            StudyError::Input(format!(
                "--scenario {}: {} has scenarios {}",
                params.scenario,
                airport.icao(),
                known.join(", ")
            ))
        })?
        .clone();
    if !(params.window_s.is_finite() && params.window_s > 0.0) {
        return Err(StudyError::Input(format!(
            "the window length must be positive, found {} s",
            params.window_s
        )));
    }
    let mut day = generate(airport, &scenario, config, params.seed, None)
        .map_err(|e| StudyError::Input(e.to_string()))?;
    day = day.with_airport(Some(config.traffic.airport.clone()));
    let period = config.traffic.period_s;
    let target = |f: usize| day.flights()[f].target_s;
    let all: Vec<usize> = (0..day.flights().len()).collect();
    let before: Vec<usize> = all.iter().copied().filter(|&f| target(f) < 0.0).collect();
    let after: Vec<usize> = all
        .iter()
        .copied()
        .filter(|&f| target(f) >= period)
        .collect();
    let windows = (period / params.window_s).ceil() as usize;
    let window_flights: Vec<Vec<usize>> = (0..windows)
        .map(|k| {
            let (lo, hi) = (
                k as f64 * params.window_s,
                ((k + 1) as f64 * params.window_s).min(period),
            );
            all.iter()
                .copied()
                .filter(|&f| target(f) >= lo && target(f) < hi)
                .collect()
        })
        .collect();
    let in_period: Vec<bool> = all
        .iter()
        .map(|&f| (0.0..period).contains(&target(f)))
        .collect();
    let laws = Arc::new(SimLaws::new(airport));
    let fcfs_request = Request::simple(Method::Fcfs, Objective::Makespan);

    // The margin before the hour: FCFS, the same for every method.
    let mut warm_up = Vec::new();
    solve_block(
        &day,
        &before,
        &mut warm_up,
        &fcfs_request,
        config,
        format!("{}-before", day.name()),
    )?;

    let eval_seed = stream_seed(params.seed, 0xE7A1);
    let mut methods = Vec::new();
    for method in METHODS {
        let mut committed = warm_up.clone();
        let mut results = Vec::new();
        for (k, flights) in window_flights.iter().enumerate() {
            let request = Request {
                method,
                objective: match method {
                    Method::Deterministic => Objective::Deviation,
                    Method::Fcfs => config.study.fcfs_timing.objective(),
                    _ => Objective::Makespan,
                },
                seed: stream_seed(params.seed, 0x51D0 + k as u64),
                budget: params.budget,
                laws: Some(laws.clone()),
                warm: None,
            };
            let (compute_s, report) = solve_block(
                &day,
                flights,
                &mut committed,
                &request,
                config,
                format!("{}-w{k}", day.name()),
            )?;
            results.push(WindowResult {
                index: k,
                start_s: k as f64 * params.window_s,
                flights: flights.len(),
                compute_s,
                evaluations: report.as_ref().map_or(0, |r| r.evaluations),
                sim_replications: report.as_ref().map_or(0, |r| r.sim_replications),
                pareto: report.map(|r| r.pareto).unwrap_or_default(),
            });
        }
        solve_block(
            &day,
            &after,
            &mut committed,
            &fcfs_request,
            config,
            format!("{}-after", day.name()),
        )?;
        let schedule = joined_schedule(&day, &committed);
        let day_violations: Vec<String> = check(&day, &schedule)
            .iter()
            .map(ToString::to_string)
            .collect();
        let model = SimModel::with_laws(&day, &schedule, laws.clone())
            .map_err(|e| StudyError::Input(e.to_string()))?
            .measuring(|f| in_period[f]);
        let simulator = Simulator::new(&day, &model);
        let evaluation = evaluate(
            &simulator,
            eval_seed,
            config.simulation.antithetic,
            params.replications,
        );
        methods.push(MethodResult {
            method,
            windows: results,
            schedule,
            evaluation,
            day_violations,
        });
    }
    Ok(Study {
        params: params.clone(),
        fcfs_timing: config.study.fcfs_timing,
        day,
        in_period,
        methods,
    })
}

/// What one (scenario, seed) study contributes to the bench table: computed here or by a
/// study worker on the bus (`nodes::study`), and the same bit for bit under an evaluation
/// budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedOutcome {
    pub scenario: u32,
    pub seed: u64,
    /// Per `TABLE_METRICS` entry and then compute seconds per window: the mean of
    /// `[fcfs, deterministic, sbo]` (NaN where a method lacks the metric).
    pub values: Vec<[f64; 3]>,
    /// Per `TABLE_METRICS` entry: the floor, where the metric has one.
    pub floors: Vec<Option<f64>>,
    /// Per `TABLE_METRICS` entry: SbO − FCFS and SbO − deterministic as `[mean, ci95]`.
    pub differences: Vec<[[f64; 2]; 2]>,
}

/// One seed of one scenario: the study run and reduced to what the bench table needs.
pub fn seed_outcome(
    config: &CoreConfig,
    airport: &crate::airport::Airport,
    scenario: u32,
    seed: u64,
    replications: u64,
    budget: crate::optimizer::SearchBudget,
) -> Result<SeedOutcome, StudyError> {
    let params = StudyParams {
        scenario,
        seed,
        replications,
        budget,
        window_s: config.traffic.window_s,
    };
    let study = run_study(config, airport, &params)?;
    debug_assert_eq!(METHODS.len(), 3);
    let (fcfs, det, sbo) = (&study.methods[0], &study.methods[1], &study.methods[2]);
    let per_method = |read: &dyn Fn(&MethodResult) -> f64| [read(fcfs), read(det), read(sbo)];
    let mut values: Vec<[f64; 3]> = TABLE_METRICS
        .iter()
        .map(|metric| per_method(&|m| m.summary(metric).map_or(f64::NAN, |s| s.mean)))
        .collect();
    values.push(per_method(&|m| m.compute_s_per_window()));
    let pair = |base, metric: &str| {
        sbo.difference(base, metric)
            .map_or([f64::NAN; 2], |d| [d.mean, d.ci95])
    };
    Ok(SeedOutcome {
        scenario,
        seed,
        values,
        floors: TABLE_METRICS.iter().map(|m| study.floor(m)).collect(),
        differences: TABLE_METRICS
            .iter()
            .map(|m| [pair(fcfs, m), pair(det, m)])
            .collect(),
    })
}
