//! `rosa optimize`: the outcome as JSON (also the schedule file `rosa check` reads) and as a table.

use serde_json::Value;

use rosa_core::io::schedule_file::records;
use rosa_core::model::Instance;
use rosa_core::solve::Outcome;

use super::sorted_keys;

/// `rosa optimize --json` (and `--out`, the schedule file `rosa check` reads). Printed with
/// its keys in alphabetical order at every level, as it always was; the search's fields are
/// present for the searching methods only.
#[derive(Debug, Clone, serde::Serialize)]
pub struct OptimizeReport {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub budget: Option<rosa_core::optimizer::SearchBudget>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub candidates: Option<u64>,
    pub elapsed_ms: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaluations: Option<u64>,
    pub feasible: bool,
    /// What the branch and bound proved (exact method).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exact: Option<rosa_core::exact::ExactReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fell_back_to_greedy: Option<bool>,
    pub flights: usize,
    pub instance: String,
    /// Each flight the timetable could not keep within its limits, described.
    pub late: Vec<String>,
    pub method: &'static str,
    pub objective: &'static str,
    pub objectives: rosa_core::objectives::Objectives,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pareto: Option<Vec<rosa_core::optimizer::ParetoPoint>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rebuilds: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reproducible: Option<bool>,
    pub runways: Vec<String>,
    pub seed: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sim_replications: Option<u64>,
    pub slots: Vec<rosa_core::io::schedule_file::SlotRecord>,
    /// What the independent checker found (empty: the schedule passed).
    pub violations: Vec<String>,
}

impl OptimizeReport {
    pub fn new(instance: &Instance, outcome: &Outcome, seed: u64) -> OptimizeReport {
        let search = outcome.search.as_ref();
        OptimizeReport {
            budget: search.map(|s| s.budget),
            candidates: search.map(|s| s.candidates),
            elapsed_ms: outcome.elapsed_ms,
            evaluations: search.map(|s| s.evaluations),
            feasible: outcome.feasible(),
            exact: outcome.exact.clone(),
            fell_back_to_greedy: search.map(|s| s.fell_back),
            flights: instance.flights().len(),
            instance: instance.name().to_owned(),
            late: outcome
                .timetable
                .late
                .iter()
                .map(|l| l.describe(instance))
                .collect(),
            method: outcome.method.name(),
            objective: outcome.objective.name(),
            objectives: outcome.objectives,
            pareto: search.map(|s| s.pareto.clone()),
            rebuilds: search.map(|s| s.rebuilds),
            reproducible: search.map(|s| s.budget.reproducible()),
            runways: instance.runways().iter().map(|r| r.id.clone()).collect(),
            seed,
            sim_replications: search.map(|s| s.sim_replications),
            slots: records(instance, &outcome.timetable.schedule),
            violations: outcome.violations.iter().map(ToString::to_string).collect(),
        }
    }

    /// As printed: keys sorted at every level (nested types keep their own field order
    /// otherwise).
    pub fn to_json(&self) -> Value {
        sorted_keys(self)
    }
}

/// `rosa optimize` without `--json`.
pub fn outcome_table(instance: &Instance, outcome: &Outcome) -> String {
    let o = &outcome.objectives;
    let mut out = format!(
        "instance {} · {} flights · runways {} · method {} · objective {}\n",
        instance.name(),
        instance.flights().len(),
        instance
            .runways()
            .iter()
            .map(|r| r.id.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        outcome.method.name(),
        outcome.objective.name()
    );
    out += &format!(
        "feasible: {}   makespan {:.1} s   unfairness {:.0}   total deviation {:.1} s",
        if outcome.feasible() { "yes" } else { "NO" },
        o.makespan_s,
        o.unfairness,
        o.total_deviation_s
    );
    if let Some(cost) = o.et_cost {
        out += &format!("   et-cost {cost:.2}");
    }
    out += &format!("   ({:.2} ms)\n", outcome.elapsed_ms);
    if let Some(search) = &outcome.search {
        out += &format!(
            "search: {} evaluations, {} schedules, {} simulation replications{}\n",
            search.evaluations,
            search.candidates,
            search.sim_replications,
            if search.fell_back {
                " (no acceptable schedule found: greedy returned)"
            } else {
                ""
            }
        );
        if search.pareto.len() > 1 {
            out += "pareto set (simulated means; planned makespan):\n";
            for p in &search.pareto {
                out += &format!(
                    "  {} makespan {:>9.1} s   unfairness {:>12.0}   infeasible {:>5.1} %   planned {:>9.1} s{}\n",
                    if p.recommended { "*" } else { " " },
                    p.makespan_s,
                    p.unfairness,
                    100.0 * p.infeasible_fraction,
                    p.planned_makespan_s,
                    if p.on_front {
                        ""
                    } else {
                        "   (off the front: the best planned makespan)"
                    }
                );
            }
        }
    }
    if let Some(exact) = &outcome.exact {
        out += &exact_line(exact);
    }
    out += "\n";
    out += &format!(
        "{:>4}  {:<10} {:<7} {:>4}  {:<9} {:<5} {:>10} {:>10} {:>9}\n",
        "#", "flight", "runway", "pos", "operation", "class", "target_s", "time_s", "delay_s"
    );
    for (n, r) in records(instance, &outcome.timetable.schedule)
        .iter()
        .enumerate()
    {
        out += &format!(
            "{:>4}  {:<10} {:<7} {:>4}  {:<9} {:<5} {:>10.1} {:>10.1} {:>+9.1}\n",
            n + 1,
            r.flight,
            r.runway,
            r.position,
            r.operation,
            r.wake_class,
            r.target_s,
            r.time_s,
            r.delay_s
        );
    }
    for late in &outcome.timetable.late {
        out += &format!("late: {}\n", late.describe(instance));
    }
    out
}

/// Why a report is not a proof.
fn why_open(exact: &rosa_core::exact::ExactReport) -> String {
    match exact.stopped_by {
        Some("time") => format!("time ran out after {} nodes", exact.nodes),
        Some("not rebuilt") => format!(
            "after {} nodes the dynamic program ends on a cheaper schedule (its cost is the bound), too large to rebuild",
            exact.nodes
        ),
        Some("runways") => "no bound is computed for runways that differ".to_string(),
        Some("fractional times") => "its bound needs whole-second data".to_string(),
        Some("flights") => "its bound takes at most 128 flights".to_string(),
        _ => format!("the budget of {} nodes ran out", exact.nodes),
    }
}

/// What the branch and bound proved, in one line.
fn exact_line(exact: &rosa_core::exact::ExactReport) -> String {
    let objective = exact.objective;
    match (exact.proven, exact.value, exact.gap_percent) {
        (true, Some(v), _) => format!(
            "exact: {objective} {v:.1} proven optimal ({} nodes)\n",
            exact.nodes
        ),
        (true, None, _) => format!(
            "exact: proven that no schedule keeps every due time ({} nodes)\n",
            exact.nodes
        ),
        (false, Some(v), Some(gap)) => format!(
            "exact: best {objective} {v:.1}, lower bound {:.1}, gap {gap:.2} % ({})\n",
            exact.lower_bound,
            why_open(exact)
        ),
        _ => format!(
            "exact: no schedule keeping every due time found, lower bound {:.1} (the budget ran out after {} nodes)\n",
            exact.lower_bound, exact.nodes
        ),
    }
}
