//! The search-based methods (SPEC §4.5, §4.6): the Tabu/Scatter Search over runway schedules,
//! scored deterministically (the baseline) or by simulation (SbO), and the choice of the
//! recommended schedule from the Pareto set.

use std::collections::HashSet;
use std::sync::Arc;
use std::time::{Duration, Instant};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::exact::{ExactBudget, ExactReport, exact, exact_schedule};
use crate::heuristics::{fcfs, greedy};
use crate::model::{Instance, Schedule};
use crate::problems::runway::{Prepared, RunwayProblem, RunwaySettings, RunwaySolution, Scoring};
use crate::search::pareto::non_dominated_sort;
use crate::search::{Budget, Problem, SedrParams, run};
use crate::settings::CoreConfig;
use crate::sim::engine::Scratch;
use crate::sim::metrics::RepMetrics;
use crate::sim::model::SimLaws;
use crate::sim::random::Stream;
use crate::sim::{SimModel, Simulator};
use crate::timetable::{Timetable, TimingPolicy};
use crate::traffic::stream_seed;

/// How long a search may run: evaluations (samples; reproducible) and/or wall-clock time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SearchBudget {
    pub evaluations: Option<u64>,
    pub wall_ms: Option<u64>,
}

impl SearchBudget {
    /// The evaluation budget when given, else the wall-clock one (config default).
    pub fn resolve(evaluations: Option<u64>, wall_ms: Option<u64>, default_ms: u64) -> Self {
        match (evaluations, wall_ms) {
            (None, None) => SearchBudget {
                evaluations: None,
                wall_ms: Some(default_ms),
            },
            _ => SearchBudget {
                evaluations,
                wall_ms,
            },
        }
    }

    /// A run under this budget is a pure function of its inputs and seed.
    pub fn reproducible(&self) -> bool {
        self.wall_ms.is_none()
    }
}

/// One member of the final Pareto set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParetoPoint {
    pub makespan_s: f64,
    /// Mean delay over the window's flights. SbO builds its set on f1 =
    /// `optimizer.throughput` (makespan or this) and unfairness.
    pub mean_delay_s: f64,
    pub unfairness: f64,
    pub recommended: bool,
    /// Fraction of the re-scoring replications that broke a holding limit or a due time.
    pub infeasible_fraction: f64,
    /// The makespan as planned, without uncertainty (the deterministic objective).
    pub planned_makespan_s: f64,
    /// On the front of the simulated objectives. The one point that is not: the schedule
    /// with the best planned makespan known, added where no front member plans as short.
    pub on_front: bool,
}

/// What a search did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SearchReport {
    pub evaluations: u64,
    /// Distinct schedules evaluated.
    pub candidates: u64,
    pub sim_replications: u64,
    pub rebuilds: u64,
    pub pareto: Vec<ParetoPoint>,
    pub budget: SearchBudget,
    /// True when the archive held no acceptable schedule and the greedy one was returned.
    pub fell_back: bool,
    /// The set's schedules, in `pareto`'s order (not serialised: a decision carries its own).
    #[serde(skip)]
    pub members: Vec<Schedule>,
}

fn settings(config: &CoreConfig) -> RunwaySettings {
    RunwaySettings {
        throughput: config.optimizer.throughput,
        move_span: config.optimizer.move_span,
        max_position_shift: config.optimizer.max_position_shift,
        arrival_delay_weight: config.optimizer.arrival_delay_weight,
        penalty_s: config.optimizer.penalty_s,
    }
}

/// The problem with `optimizer.max_delay_over_fcfs_s` applied against the FCFS seed.
fn capped<'a>(
    problem: RunwayProblem<'a>,
    seeds: &[Timetable],
    config: &CoreConfig,
) -> RunwayProblem<'a> {
    match config.optimizer.max_delay_over_fcfs_s {
        Some(cap) => problem.with_delay_cap_over_fcfs(&seeds[FCFS_SEED].schedule, |op| cap.of(op)),
        None => problem,
    }
}

/// The engine's budget for what is left of `budget` since `started` (wall-clock part only).
fn engine_budget_after(budget: SearchBudget, started: Instant) -> Budget {
    let mut b = engine_budget(budget);
    b.wall = b.wall.map(|w| w.saturating_sub(started.elapsed()));
    b
}

fn engine_budget(budget: SearchBudget) -> Budget {
    Budget {
        evaluations: budget.evaluations.unwrap_or(u64::MAX),
        wall: budget.wall_ms.map(Duration::from_millis),
    }
}

/// Greedy and FCFS schedules under `policy`, and the warm start's sequences timed under it:
/// where diversification starts (greedy first).
/// Where the FCFS schedule is among the seeds.
const FCFS_SEED: usize = 1;
/// Where the warm start is among the seeds, when there is one.
const WARM_SEED: usize = 2;

/// The seeds of a search: [`seed_timetables`], and where the instance anchors previous
/// advice, the warm start with its new flights placed where the plan costs least
/// (`RunwayProblem::with_new_flights_placed`).
fn search_seeds(
    instance: &Instance,
    config: &CoreConfig,
    policy: TimingPolicy,
    warm: Option<&Schedule>,
) -> Vec<Timetable> {
    let mut seeds = seed_timetables(instance, config, policy, warm);
    if instance.anchors().is_some() && seeds.len() > WARM_SEED {
        let placer = capped(
            RunwayProblem::new(
                instance,
                Scoring::Makespan,
                policy,
                settings(config),
                &seeds.iter().map(|t| &t.schedule).collect::<Vec<_>>(),
            ),
            &seeds,
            config,
        );
        seeds[WARM_SEED] = placer.with_new_flights_placed(&seeds[WARM_SEED]);
    }
    seeds
}

pub(crate) fn seed_timetables(
    instance: &Instance,
    config: &CoreConfig,
    policy: TimingPolicy,
    warm: Option<&Schedule>,
) -> Vec<Timetable> {
    // Greedy first (diversification starts from it), FCFS at `FCFS_SEED`.
    let mut seeds = vec![
        greedy(instance, &config.greedy, policy),
        fcfs(instance, policy),
    ];
    let timed = warm.and_then(|w| {
        crate::timetable::timetable_sequences(
            instance,
            &w.sequences(instance.runways().len()),
            policy,
        )
        .ok()
    });
    seeds.extend(timed);
    seeds
}

/// Deterministic optimizer: one objective on the deterministic timetable, no simulation —
/// total |t − δ| or the OR-Library cost (never before target), or makespan (every
/// operation as early as it can go). Makespan and deviation run the branch and bound first;
/// et-cost (OR-Library case) runs the sequence search and then its bound. Either way the
/// third value says what is proven of the schedule returned.
pub fn deterministic(
    instance: &Instance,
    objective: crate::objectives::Objective,
    config: &CoreConfig,
    seed: u64,
    budget: SearchBudget,
    warm: Option<&Schedule>,
) -> (Timetable, SearchReport, Option<ExactReport>) {
    use crate::objectives::Objective;
    use crate::sequence_search::Goal;
    let started = Instant::now();
    let policy = objective.timing();
    let mut seeds = search_seeds(instance, config, policy, warm);
    let proof = prove_first(instance, objective, config, &seeds, budget, true);
    if let Some((found, report)) = &proof {
        // The proof knows nothing of the previous advice: with anchors it only seeds the
        // search, which pays for changes.
        if report.proven && instance.anchors().is_none() {
            let report = single_point_report(instance, found, budget);
            return (found.clone(), report, proof.map(|p| p.1));
        }
        seeds.push(found.clone());
    }
    // The sequence search knows no position-shift limit, delay cap or previous advice.
    let unconstrained = config.optimizer.max_position_shift.is_none()
        && config.optimizer.max_delay_over_fcfs_s.is_none()
        && instance.anchors().is_none();
    // The sequence search where it applies (it says so by returning a schedule), the general
    // search otherwise.
    let goal = match objective {
        Objective::Makespan => Some(Goal::Makespan),
        Objective::EtCost => Some(Goal::EtCost),
        Objective::Deviation => None,
    };
    if let Some(goal) = goal.filter(|_| unconstrained) {
        let nodes = config.optimizer.exact_nodes;
        let et_cost_proof = goal == Goal::EtCost && nodes > 0;
        let mut search_budget = engine_budget_after(budget, started);
        // Under a wall-clock budget the et-cost proof after the search takes at most a quarter.
        if et_cost_proof {
            search_budget.wall = search_budget.wall.map(|w| w * 3 / 4);
        }
        let searched = sequence_searched(
            instance,
            objective,
            goal,
            &seeds,
            seed,
            search_budget,
            budget,
        );
        if let Some((mut found, mut report)) = searched {
            let proof = if goal == Goal::Makespan {
                // The branch and bound's bound, against the schedule returned.
                proven_of(instance, objective, proof, &found)
            } else {
                // What the et-cost bound proves of it, where it applies; the program's own
                // schedule where it is cheaper.
                et_cost_proof.then(|| {
                    let proof_budget = ExactBudget {
                        nodes: Some(nodes),
                        wall_ms: budget.wall_ms.map(|ms| ms / 4),
                    };
                    let (proof, cheaper) = crate::exact::et_cost_proof(
                        instance,
                        found.is_feasible().then_some(&found),
                        proof_budget,
                    );
                    if let Some(cheaper) = cheaper {
                        report = SearchReport {
                            evaluations: report.evaluations,
                            ..single_point_report(instance, &cheaper, budget)
                        };
                        found = cheaper;
                    }
                    proof
                })
            };
            return (found, report, proof);
        }
    }
    let scoring = match objective {
        Objective::EtCost => Scoring::EtCost,
        Objective::Deviation => Scoring::Deviation,
        Objective::Makespan => Scoring::Makespan,
    };
    let problem = capped(
        RunwayProblem::new(
            instance,
            scoring,
            policy,
            settings(config),
            &seeds.iter().map(|t| &t.schedule).collect::<Vec<_>>(),
        ),
        &seeds,
        config,
    );
    let mut params = config.optimizer.search.clone();
    params.sedr = None;
    let outcome = run(
        &problem,
        &params,
        engine_budget_after(budget, started),
        seed,
    );
    // The archive's best, or a seed as its method timed it if that is better (timetabling
    // a seed's sequences may interleave dependent runways differently).
    let candidates: Vec<Prepared> = outcome
        .archive
        .iter()
        .map(|m| problem.prepare(&m.solution))
        .chain(seeds.iter().map(|t| problem.assess(t.clone())))
        .collect();
    let best = candidates
        .iter()
        .filter(|p| p.rejection.count() == 0)
        .map(|p| (problem.deterministic_score(p)[0], p))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let (timetable, fell_back) = match best {
        Some((_, p)) => (p.timetable.clone(), false),
        None => match least_rejected(&problem, candidates) {
            Some(t) => (t, false),
            None => (seeds[0].clone(), true),
        },
    };
    let report = SearchReport {
        evaluations: outcome.evaluations,
        candidates: outcome.solutions_evaluated,
        rebuilds: outcome.rebuilds,
        fell_back,
        ..single_point_report(instance, &timetable, budget)
    };
    let proof = proven_of(instance, objective, proof, &timetable);
    (timetable, report, proof)
}

/// Where no candidate keeps every rule (an overloaded window: some flight is late whatever
/// the plan), the least late of those that keep the delay cap over FCFS and the
/// position-shift limit (FCFS usually is one), then the best penalised score; None when
/// none keeps them. Without this the greedy rule, which knows no cap, would plan such windows, and a
/// flight it keeps passing over at every re-plan would wait without end.
fn least_rejected(
    problem: &RunwayProblem,
    candidates: impl IntoIterator<Item = Prepared>,
) -> Option<Timetable> {
    candidates
        .into_iter()
        .map(|p| {
            let r = p.rejection;
            (r, problem.deterministic_score(&p)[0], p)
        })
        .filter(|(r, _, _)| r.over_fcfs + r.over_shift == 0)
        .min_by(|a, b| a.0.late.cmp(&b.0.late).then(a.1.total_cmp(&b.1)))
        .map(|(_, _, p)| p.timetable)
}

/// What the branch and bound run first proves of the schedule returned: its bound holds
/// whatever found the schedule.
fn proven_of(
    instance: &Instance,
    objective: crate::objectives::Objective,
    proof: Option<(Timetable, ExactReport)>,
    returned: &Timetable,
) -> Option<ExactReport> {
    let value = returned
        .is_feasible()
        .then(|| objective.value(instance, &returned.schedule));
    proof.map(|(_, bound)| bound.for_value(value))
}

/// The sequence search for `goal` from the seeds, under a search budget (and the method's
/// budget, for the report): its best schedule, or a seed as its method timed it where that is
/// better, with its report. None out of its scope.
fn sequence_searched(
    instance: &Instance,
    objective: crate::objectives::Objective,
    goal: crate::sequence_search::Goal,
    seeds: &[Timetable],
    seed: u64,
    search_budget: Budget,
    budget: SearchBudget,
) -> Option<(Timetable, SearchReport)> {
    let starts: Vec<&Schedule> = seeds.iter().map(|t| &t.schedule).collect();
    let (found, evaluations) =
        crate::sequence_search::search(instance, goal, &starts, search_budget, seed)?;
    let mut candidates = vec![found];
    candidates.extend(seeds.iter().cloned());
    let best = best_feasible(instance, objective, &candidates)
        .unwrap_or(&candidates[0])
        .clone();
    let report = SearchReport {
        evaluations,
        ..single_point_report(instance, &best, budget)
    };
    Some((best, report))
}

/// The branch and bound under `optimizer.exact_nodes`, from the best seed keeping every due
/// time: its best schedule and what it proved (None when off, or for et-cost). With
/// `for_proof` false only the schedule is wanted (the flow bound is skipped).
fn prove_first(
    instance: &Instance,
    objective: crate::objectives::Objective,
    config: &CoreConfig,
    seeds: &[Timetable],
    budget: SearchBudget,
    for_proof: bool,
) -> Option<(Timetable, ExactReport)> {
    let nodes = config.optimizer.exact_nodes;
    // Position-shift limits are not modelled by the branch and bound.
    if nodes == 0
        || objective == crate::objectives::Objective::EtCost
        || config.optimizer.max_position_shift.is_some()
    {
        return None;
    }
    // A cap on the delay over FCFS is a due time.
    let capped;
    let instance = match config.optimizer.max_delay_over_fcfs_s {
        Some(cap) => {
            let fcfs = &seeds[FCFS_SEED].schedule;
            let mut due: Vec<f64> = instance.flights().iter().map(|f| f.due_s).collect();
            for slot in &fcfs.slots {
                let operation = instance.flights()[slot.flight].operation;
                due[slot.flight] = slot.time_s + cap.of(operation);
            }
            capped = instance.with_earlier_due(&due).ok()?;
            &capped
        }
        None => instance,
    };
    let incumbent = best_feasible(instance, objective, seeds);
    // Under a wall-clock budget the proof takes at most a quarter of it (the search gets
    // what is left); evaluation budgets keep the result a pure function of the inputs.
    let budget = ExactBudget {
        nodes: Some(nodes),
        wall_ms: budget.wall_ms.map(|ms| ms / 4),
    };
    let method = if for_proof { exact } else { exact_schedule };
    let (found, report) =
        method(instance, objective, incumbent.map(|t| &t.schedule), budget).ok()?;
    Some((found?, report))
}

/// The seed keeping every due time that is best on `objective` (the first of equals).
pub(crate) fn best_feasible<'a>(
    instance: &Instance,
    objective: crate::objectives::Objective,
    seeds: &'a [Timetable],
) -> Option<&'a Timetable> {
    seeds.iter().filter(|t| t.is_feasible()).min_by(|a, b| {
        let value = |t: &Timetable| objective.value(instance, &t.schedule);
        value(a).total_cmp(&value(b))
    })
}

/// The report of a deterministic result: its one point recommended, no search counted (the
/// branch and bound proved it, unless the caller fills in what the search did).
fn single_point_report(
    instance: &Instance,
    found: &Timetable,
    budget: SearchBudget,
) -> SearchReport {
    let objectives = crate::objectives::evaluate(instance, &found.schedule);
    SearchReport {
        evaluations: 0,
        candidates: 0,
        sim_replications: 0,
        rebuilds: 0,
        pareto: vec![ParetoPoint {
            makespan_s: objectives.makespan_s,
            mean_delay_s: objectives.mean_delay_s,
            unfairness: objectives.unfairness,
            recommended: true,
            infeasible_fraction: 0.0,
            planned_makespan_s: objectives.makespan_s,
            on_front: true,
        }],
        budget,
        fell_back: false,
        members: vec![found.schedule.clone()],
    }
}

/// The Pareto front of re-scored candidates among those with the fewest infeasible
/// replications: indices into `scored`, by makespan, equal objective pairs once.
fn pareto_front(scored: &[(Timetable, Rescored)]) -> Vec<usize> {
    let fewest = scored
        .iter()
        .map(|s| s.1.infeasible)
        .fold(f64::INFINITY, f64::min);
    let kept: Vec<usize> = (0..scored.len())
        .filter(|&i| scored[i].1.infeasible <= fewest)
        .collect();
    let points: Vec<Vec<f64>> = kept
        .iter()
        .map(|&i| scored[i].1.objectives.to_vec())
        .collect();
    let (fronts, _) = non_dominated_sort(&points);
    let mut front: Vec<usize> = fronts
        .first()
        .map(|f| f.iter().map(|&k| kept[k]).collect())
        .unwrap_or_default();
    let f = |i: usize| scored[i].1.objectives;
    front.sort_by(|&a, &b| f(a)[0].total_cmp(&f(b)[0]).then(a.cmp(&b)));
    front.dedup_by(|a, b| f(*a) == f(*b));
    front
}

/// The candidate with the shortest planned makespan (`planned`, by candidate) among those
/// keeping every due time as planned (among all where none does); the first of equals.
fn best_planned(scored: &[(Timetable, Rescored)], planned: &[f64]) -> Option<usize> {
    let any_feasible = scored.iter().any(|s| s.0.is_feasible());
    (0..scored.len())
        .filter(|&i| !any_feasible || scored[i].0.is_feasible())
        .min_by(|&a, &b| planned[a].total_cmp(&planned[b]).then(a.cmp(&b)))
}

/// A schedule re-simulated on fresh streams: means over the replications.
#[derive(Debug, Clone, Copy)]
struct Rescored {
    /// SbO's f1 (`optimizer.throughput`, plus what the plan's changes of the previous
    /// advice cost) and f2: what the Pareto set is built on.
    objectives: [f64; 2],
    makespan_s: f64,
    mean_delay_s: f64,
    /// Fraction of replications that broke a holding limit or a due time.
    infeasible: f64,
}

/// Re-simulates a candidate with `count` replications (parallel, independent of the thread
/// count).
fn rescore(
    problem: &RunwayProblem,
    model: &SimModel,
    seed: u64,
    antithetic: bool,
    count: u64,
) -> Rescored {
    let sim = Simulator::new(problem.instance(), model);
    let reps: Vec<RepMetrics> = (0..count)
        .into_par_iter()
        .map_init(Scratch::default, |scratch, rep| {
            sim.run(&Stream::new(seed, rep, antithetic), scratch)
        })
        .collect();
    let k = count.max(1) as f64;
    let mean = |f: &dyn Fn(&RepMetrics) -> f64| reps.iter().map(f).sum::<f64>() / k;
    Rescored {
        objectives: [mean(&|m| problem.throughput(m)), mean(&|m| m.unfairness)],
        makespan_s: mean(&|m| m.makespan_s),
        mean_delay_s: mean(&|m| problem.mean_delay(m)),
        infeasible: reps.iter().filter(|m| m.infeasible).count() as f64 / k,
    }
}

/// The index minimising `w·normalised objectives` (normalised over `points`); ties go to
/// the smaller makespan, then the first.
pub fn recommend(points: &[[f64; 2]], weights: [f64; 2]) -> Option<usize> {
    let lo = |i: usize| points.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min);
    let hi = |i: usize| {
        points
            .iter()
            .map(|p| p[i])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let norm = |v: f64, i: usize| {
        let span = hi(i) - lo(i);
        if span > 0.0 { (v - lo(i)) / span } else { 0.0 }
    };
    (0..points.len()).min_by(|&a, &b| {
        let score = |p: &[f64; 2]| weights[0] * norm(p[0], 0) + weights[1] * norm(p[1], 1);
        score(&points[a])
            .total_cmp(&score(&points[b]))
            .then(points[a][0].total_cmp(&points[b][0]))
            .then(a.cmp(&b))
    })
}

/// SbO: the search scores candidates by simulation (SEDR, common random numbers); the
/// archive's schedules are re-scored on fresh streams, those with the fewest infeasible
/// replications form the Pareto front, and the recommended one is chosen by the weights.
/// The set reported is the front, plus the best planned makespan's schedule where no front
/// member plans as short.
pub fn sbo(
    instance: &Instance,
    laws: Arc<SimLaws>,
    config: &CoreConfig,
    seed: u64,
    budget: SearchBudget,
    warm: Option<&Schedule>,
) -> (Timetable, SearchReport) {
    let started = Instant::now();
    let policy = TimingPolicy::Earliest;
    let mut seeds = search_seeds(instance, config, policy, warm);
    // The window's best known deterministic makespan (proven where the branch and bound
    // closes it) is a seed: the search starts from it and it is re-scored with the archive.
    if let Some((found, _)) = prove_first(
        instance,
        crate::objectives::Objective::Makespan,
        config,
        &seeds,
        budget,
        false,
    ) {
        seeds.push(found);
    }
    let antithetic = config.simulation.antithetic;
    let per_sample = if antithetic { 2 } else { 1 };
    let problem = capped(
        RunwayProblem::new(
            instance,
            Scoring::Simulated {
                laws: laws.clone(),
                seed: stream_seed(seed, 0x5B0),
                antithetic,
            },
            policy,
            settings(config),
            &seeds.iter().map(|t| &t.schedule).collect::<Vec<_>>(),
        ),
        &seeds,
        config,
    );
    let mut params = config.optimizer.search.clone();
    params.sedr = Some(SedrParams {
        t_min: (config.sedr.t_min as u32).div_ceil(per_sample),
        cap: (config.sedr.cap as u32).div_ceil(per_sample),
        threshold: config.sedr.threshold,
        elite_cap: None,
    });
    // Leave a twentieth of a wall-clock budget for re-scoring.
    let mut search_budget = engine_budget(budget);
    search_budget.wall = search_budget
        .wall
        .map(|w| w.mul_f64(0.95).saturating_sub(started.elapsed()));
    let outcome = run(&problem, &params, search_budget, seed);
    let rescore_seed = stream_seed(seed, 0xF17A1);
    let reps = config.optimizer.final_replications;
    let rescored = |p: Prepared| {
        // Rejected candidates have no model.
        let model = p.model.as_ref()?;
        let mut r = rescore(&problem, model, rescore_seed, antithetic, reps);
        // The front and the recommendation weigh the plan's changes of the advice too.
        r.objectives[0] += p.change_cost;
        Some((p.timetable, r))
    };
    // The archive's schedules and the seeds as their methods timed them.
    let mut scored: Vec<(Timetable, Rescored)> = outcome
        .archive
        .iter()
        .map(|m| problem.prepare(&m.solution))
        .chain(seeds.iter().map(|t| problem.assess(t.clone())))
        .filter_map(rescored)
        .collect();
    // Polish: where runways fall into independent groups (S1: the arrival pair and the
    // departure runway), a front member can be good in one group and poor in another, and
    // the objectives, driven by one group, hardly tell. Each front member is also tried with
    // one group's plan taken from a seed; they compete on the same fresh streams.
    let n = instance.flights().len();
    let mut seen: HashSet<u64> = scored
        .iter()
        .map(|s| problem.hash(&RunwaySolution::from_schedule(&s.0.schedule, n)))
        .collect();
    let mut polished = Vec::new();
    for i in pareto_front(&scored) {
        let base = RunwaySolution::from_schedule(&scored[i].0.schedule, n);
        for donor in problem.seed_solutions() {
            for group in 0..problem.group_count() {
                if let Some(child) = problem.transplant(&base, donor, group)
                    && seen.insert(problem.hash(&child))
                {
                    polished.extend(rescored(problem.prepare(&child)));
                }
            }
        }
    }
    scored.extend(polished);
    let front = pareto_front(&scored);
    let front_points: Vec<[f64; 2]> = front.iter().map(|&i| scored[i].1.objectives).collect();
    let choice = recommend(&front_points, config.optimizer.recommend_weights);
    let rescored_reps = scored.len() as u64 * reps;
    let (timetable, fell_back) = match choice {
        Some(c) => (scored[front[c]].0.clone(), false),
        None => {
            let candidates = outcome
                .archive
                .iter()
                .map(|m| problem.prepare(&m.solution))
                .chain(seeds.iter().map(|t| problem.assess(t.clone())));
            match least_rejected(&problem, candidates) {
                Some(t) => (t, false),
                None => (seeds[0].clone(), true),
            }
        }
    };
    // Each candidate's makespan as planned (no uncertainty), evaluated once.
    let planned: Vec<f64> = scored
        .iter()
        .map(|s| crate::objectives::evaluate(instance, &s.0.schedule).makespan_s)
        .collect();
    // The set shows what the best deterministic plan would do under uncertainty even where
    // the simulation ranks it off the front (more infeasible replications, or dominated).
    let mut members = front.clone();
    if let Some(best) = best_planned(&scored, &planned)
        && front.iter().all(|&i| planned[i] > planned[best])
    {
        members.push(best);
    }
    let pareto = members
        .iter()
        .enumerate()
        .map(|(k, &i)| ParetoPoint {
            makespan_s: scored[i].1.makespan_s,
            mean_delay_s: scored[i].1.mean_delay_s,
            unfairness: scored[i].1.objectives[1],
            recommended: Some(k) == choice,
            infeasible_fraction: scored[i].1.infeasible,
            planned_makespan_s: planned[i],
            on_front: k < front.len(),
        })
        .collect();
    let report = SearchReport {
        evaluations: outcome.evaluations,
        candidates: outcome.solutions_evaluated,
        sim_replications: problem.replications_run() + rescored_reps,
        rebuilds: outcome.rebuilds,
        pareto,
        budget,
        fell_back,
        members: members
            .iter()
            .map(|&i| scored[i].0.schedule.clone())
            .collect(),
    };
    tracing::debug!(
        elapsed_ms = started.elapsed().as_secs_f64() * 1e3,
        candidates = report.candidates,
        "sbo search done"
    );
    (timetable, report)
}
