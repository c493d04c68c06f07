//! Renders results for people (aligned tables) and tools (JSON). The JSON shapes are the
//! command line's contract; README.md documents their keys.

use serde_json::{Value, json};

use rosa_core::bench::AirlandRow;
use rosa_core::checker::Violation;
use rosa_core::io::schedule_file::records;
use rosa_core::model::Instance;
use rosa_core::solve::Outcome;

/// A report as JSON with its keys sorted at every level (serde_json's map orders them), the
/// shape the hand-built outputs always had.
fn sorted_keys(report: &impl serde::Serialize) -> Value {
    serde_json::to_value(report).expect("reports serialise")
}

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
            fell_back_to_greedy: search.map(|s| s.fell_back),
            flights: instance.flights.len(),
            instance: instance.name.clone(),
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
            runways: instance.runways.iter().map(|r| r.id.clone()).collect(),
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
        instance.name,
        instance.flights.len(),
        instance
            .runways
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
            out += "pareto set (simulated means):\n";
            for p in &search.pareto {
                out += &format!(
                    "  {} makespan {:>9.1} s   unfairness {:>12.0}   infeasible {:>5.1} %\n",
                    if p.recommended { "*" } else { " " },
                    p.makespan_s,
                    p.unfairness,
                    100.0 * p.infeasible_fraction
                );
            }
        }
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

/// `rosa check` output.
/// `rosa check --json`: the checker's verdict on a schedule file.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CheckReport {
    pub instance: String,
    pub passed: bool,
    /// Each violation, as the text table writes it.
    pub violations: Vec<String>,
}

impl CheckReport {
    pub fn new(instance: &str, violations: &[Violation]) -> CheckReport {
        CheckReport {
            instance: instance.to_owned(),
            passed: violations.is_empty(),
            violations: violations.iter().map(ToString::to_string).collect(),
        }
    }
}

pub fn violations_text(violations: &[Violation]) -> String {
    if violations.is_empty() {
        return "schedule passes the separation checker: no violations\n".into();
    }
    let mut out = format!("{} violation(s):\n", violations.len());
    for v in violations {
        out += &format!("  {v}\n");
    }
    out
}

/// `rosa bench airland` table.
pub fn airland_table(rows: &[AirlandRow]) -> String {
    let searched = rows.iter().any(|r| r.deterministic.is_some());
    let mut out = format!(
        "{:<9} {:>6} {:>3} {:>8} | {:>10} {:>8} {:>9} | {:>10} {:>8} {:>9}",
        "instance",
        "planes",
        "R",
        "optimum",
        "fcfs",
        "gap %",
        "fcfs ms",
        "greedy",
        "gap %",
        "greedy ms"
    );
    if searched {
        out += &format!(
            " | {:>10} {:>10} {:>8} {:>7}",
            "det best", "det worst", "optimal", "det ms"
        );
    }
    out += "\n";
    let gap = |g: Option<f64>| g.map_or("-".to_string(), |g| format!("{g:.1}"));
    let cost = |c: f64, feasible: bool| {
        if feasible {
            format!("{c:.0}")
        } else {
            format!("{c:.0}*")
        }
    };
    for r in rows {
        out += &format!(
            "{:<9} {:>6} {:>3} {:>8.0} | {:>10} {:>8} {:>9.3} | {:>10} {:>8} {:>9.3}",
            r.instance,
            r.planes,
            r.runways,
            r.optimum,
            cost(r.fcfs.et_cost, r.fcfs.feasible),
            gap(r.fcfs.gap_percent),
            r.fcfs.median_ms,
            cost(r.greedy.et_cost, r.greedy.feasible),
            gap(r.greedy.gap_percent),
            r.greedy.median_ms
        );
        if let Some(d) = &r.deterministic {
            let pick = |best: bool| {
                let runs = d.et_costs.iter().zip(&d.feasible);
                let chosen = if best {
                    runs.min_by(|a, b| a.0.total_cmp(b.0))
                } else {
                    runs.max_by(|a, b| a.0.total_cmp(b.0))
                };
                chosen.map_or("-".to_string(), |(&c, &f)| cost(c, f))
            };
            out += &format!(
                " | {:>10} {:>10} {:>8} {:>7.0}",
                pick(true),
                pick(false),
                format!("{}/{}", d.at_optimum, d.et_costs.len()),
                d.median_ms
            );
        }
        out += "\n";
    }
    if rows.iter().any(|r| !r.fcfs.feasible || !r.greedy.feasible) {
        out += "* = infeasible (a flight past its latest time)\n";
    }
    if searched {
        let hit: usize = rows
            .iter()
            .filter_map(|r| r.deterministic.as_ref())
            .map(|d| d.at_optimum)
            .sum();
        let runs: usize = rows
            .iter()
            .filter_map(|r| r.deterministic.as_ref())
            .map(|d| d.et_costs.len())
            .sum();
        out += &format!("deterministic at the optimum: {hit} of {runs} runs\n");
    }
    out
}

/// `rosa simulate --json`: the schedule's replications summarised. Printed with its keys in
/// alphabetical order at every level, as it always was.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SimulateReport {
    pub instance: String,
    /// The schedule file, or the method whose schedule was simulated.
    pub schedule: String,
    pub airport: String,
    pub flights: usize,
    pub reps: u64,
    pub seed: u64,
    pub antithetic: bool,
    pub deterministic: bool,
    pub threads: usize,
    /// Per metric (makespan_s, mean_delay_s, …) over the replications.
    pub metrics: std::collections::BTreeMap<String, MetricSummary>,
    pub events_per_rep: f64,
    pub elapsed_ms: f64,
    pub flights_detail: Vec<FlightDetail>,
    pub utilisation_5min: Utilisation,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct MetricSummary {
    pub mean: f64,
    pub sd: f64,
    pub ci95: f64,
    pub min: f64,
    pub max: f64,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct FlightDetail {
    pub flight: String,
    pub operation: &'static str,
    pub target_s: f64,
    pub mean_start_s: f64,
    pub mean_delay_s: f64,
}

/// The fraction of each bin (`bin_s` from `origin_s`) each runway is occupied.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Utilisation {
    pub origin_s: f64,
    pub bin_s: f64,
    pub runways: Vec<RunwayUtilisation>,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct RunwayUtilisation {
    pub runway: String,
    pub occupied_fraction: Vec<f64>,
}

impl SimulateReport {
    pub fn new(
        instance: &Instance,
        source: &str,
        airport: &str,
        evaluation: &rosa_core::sim::Evaluation,
        deterministic: bool,
        threads: usize,
    ) -> SimulateReport {
        let metrics = evaluation
            .summaries
            .iter()
            .map(|(name, s)| {
                let summary = MetricSummary {
                    mean: s.mean,
                    sd: s.sd,
                    ci95: s.ci95,
                    min: s.min,
                    max: s.max,
                };
                (name.to_string(), summary)
            })
            .collect();
        let flights_detail = instance
            .flights
            .iter()
            .enumerate()
            .map(|(i, f)| FlightDetail {
                flight: f.id.clone(),
                operation: f.operation.name(),
                target_s: f.target_s,
                mean_start_s: evaluation.mean_start_s[i],
                mean_delay_s: evaluation.mean_delay_s[i],
            })
            .collect();
        let runways = instance
            .runways
            .iter()
            .zip(&evaluation.utilisation)
            .map(|(r, bins)| RunwayUtilisation {
                runway: r.id.clone(),
                occupied_fraction: bins.clone(),
            })
            .collect();
        SimulateReport {
            instance: instance.name.clone(),
            schedule: source.to_owned(),
            airport: airport.to_owned(),
            flights: instance.flights.len(),
            reps: evaluation.replications,
            seed: evaluation.seed,
            antithetic: evaluation.antithetic,
            deterministic,
            threads,
            metrics,
            events_per_rep: evaluation.events_per_replication,
            elapsed_ms: evaluation.elapsed_ms,
            flights_detail,
            utilisation_5min: Utilisation {
                origin_s: evaluation.utilisation_origin_s,
                bin_s: rosa_core::sim::runner::UTILISATION_BIN_S,
                runways,
            },
        }
    }

    /// As printed: keys sorted at every level.
    pub fn to_json(&self) -> Value {
        sorted_keys(self)
    }
}

/// `rosa simulate` without `--json`.
pub fn evaluation_table(
    instance: &Instance,
    source: &str,
    evaluation: &rosa_core::sim::Evaluation,
    deterministic: bool,
) -> String {
    let mut out = format!(
        "instance {} · {} flights · schedule {} · {} replications{}{} · seed {}\n\n",
        instance.name,
        instance.flights.len(),
        source,
        evaluation.replications,
        if evaluation.antithetic {
            " (antithetic pairs)"
        } else {
            ""
        },
        if deterministic {
            " · deterministic"
        } else {
            ""
        },
        evaluation.seed
    );
    out += &format!(
        "{:<22} {:>14} {:>12} {:>12} {:>14} {:>14}\n",
        "metric", "mean", "± ci95", "sd", "min", "max"
    );
    for (name, s) in &evaluation.summaries {
        out += &format!(
            "{:<22} {:>14.2} {:>12.2} {:>12.2} {:>14.2} {:>14.2}\n",
            name, s.mean, s.ci95, s.sd, s.min, s.max
        );
    }
    out += &format!(
        "\n{:.0} events per replication, {:.1} ms in all\n",
        evaluation.events_per_replication, evaluation.elapsed_ms
    );
    out
}

/// `rosa bench sim` without `--json`.
pub fn sim_bench_text(b: &rosa_core::bench::SimBench) -> String {
    format!(
        "simulation of a {}-aircraft IAD window, {} replications (antithetic pairs)\n\
         one thread:   {:>10.0} replications/s  ({:.0} aircraft-replications/s, {:.0} events/replication, {:.1} ns/event)\n\
         {} threads:    {:>10.0} replications/s\n",
        b.aircraft,
        b.replications,
        b.reps_per_s_per_core,
        b.aircraft_reps_per_s_per_core,
        b.events_per_rep,
        b.ns_per_event,
        b.threads,
        b.reps_per_s_all_threads
    )
}

/// `rosa bench moo` table.
pub fn moo_table(rows: &[rosa_core::bench::MooRow]) -> String {
    let mut out = format!(
        "{:<8} {:>6} {:>5} {:>7} {:>9} {:>8} {:>8} {:>8} {:>10}\n",
        "problem", "σ²", "runs", "evals", "HV ratio", "± sd", "raw HV", "archive", "ms/run"
    );
    for r in rows {
        out += &format!(
            "{:<8} {:>6.2} {:>5} {:>7} {:>9.3} {:>8.3} {:>8.3} {:>8.1} {:>10.1}\n",
            r.problem,
            r.noise_var,
            r.runs,
            r.evals,
            r.hv_ratio_mean,
            r.hv_ratio_sd,
            r.hv_raw_mean,
            r.archive_mean,
            r.ms_per_run
        );
    }
    out
}

/// `rosa study --json`.
pub fn study_json(study: &rosa_core::study::Study) -> Value {
    let p = &study.params;
    let mut methods = serde_json::Map::new();
    for m in &study.methods {
        let mut entry = serde_json::Map::new();
        let mut summaries = serde_json::Map::new();
        for (name, s) in &m.evaluation.summaries {
            entry.insert(name.to_string(), json!(s.mean));
            summaries.insert(name.to_string(), json!(s));
        }
        entry.insert("summaries".into(), Value::Object(summaries));
        entry.insert(
            "compute_s_per_window".into(),
            json!(m.compute_s_per_window()),
        );
        entry.insert("windows".into(), json!(m.windows));
        entry.insert("day_violations".into(), json!(m.day_violations));
        if let Some(fcfs) = study.methods.first().filter(|f| f.method != m.method) {
            let mut diffs = serde_json::Map::new();
            for name in rosa_core::study::TABLE_METRICS {
                if let Some(d) = m.difference(fcfs, name) {
                    diffs.insert(name.into(), json!({"mean": d.mean, "ci95": d.ci95}));
                }
            }
            entry.insert("vs_fcfs".into(), Value::Object(diffs));
        }
        methods.insert(m.method.name().to_string(), Value::Object(entry));
    }
    let published = rosa_core::study::published(p.scenario).map(|rows| {
        let mut out = serde_json::Map::new();
        for (m, row) in rosa_core::study::METHODS.iter().zip(rows) {
            let mut entry = serde_json::Map::new();
            for (k, name) in rosa_core::study::TABLE_METRICS.iter().enumerate() {
                entry.insert(name.to_string(), json!(row[k]));
            }
            entry.insert("compute_s_per_window".into(), json!(row[6]));
            out.insert(m.name().to_string(), Value::Object(entry));
        }
        Value::Object(out)
    });
    json!({
        "scenario": p.scenario,
        "seed": p.seed,
        "reps": p.replications,
        "per_flight": study_per_flight(study),
        "window_minutes": p.window_s / 60.0,
        "budget": p.budget,
        "fcfs_timing": study.fcfs_timing,
        "flights": study.day.flights.len(),
        "flights_in_period": study.in_period.iter().filter(|x| **x).count(),
        "floors": rosa_core::study::FLOOR_METRICS
            .iter()
            .map(|m| (m.to_string(), json!(study.floor(m))))
            .collect::<serde_json::Map<_, _>>(),
        "methods": methods,
        "published": published,
    })
}

/// The hour's flights, each with every method's plan (runway, position, planned start) and
/// the mean simulated delay over the replications: which flights a method moved, and what it
/// cost them.
fn study_per_flight(study: &rosa_core::study::Study) -> Value {
    let day = &study.day;
    let rows: Vec<Value> = day
        .flights
        .iter()
        .enumerate()
        .filter(|(j, _)| study.in_period[*j])
        .map(|(j, f)| {
            let mut row = json!({
                "id": f.id,
                "operation": f.operation.to_string(),
                "wake_class": day.classes.name(f.wake_class),
                "ready_s": f.ready_s,
                "target_s": f.target_s,
            });
            for m in &study.methods {
                let slot = m.schedule.slot_of(j);
                row[m.method.name()] = json!({
                    "runway": slot.map(|s| day.runways[s.runway].id.clone()),
                    "position": slot.map(|s| s.position),
                    "planned_s": slot.map(|s| s.time_s),
                    "mean_delay_s": m.evaluation.mean_delay_s.get(j),
                });
            }
            row
        })
        .collect();
    Value::Array(rows)
}

/// `rosa study` without `--json`: the SPEC §5 table, rosa beside the published figures.
pub fn study_table(study: &rosa_core::study::Study) -> String {
    let p = &study.params;
    let budget = match (p.budget.evaluations, p.budget.wall_ms) {
        (Some(e), Some(ms)) => format!("{e} evaluations or {ms} ms"),
        (Some(e), None) => format!("{e} evaluations"),
        (None, Some(ms)) => format!("{ms} ms"),
        (None, None) => "none".into(),
    };
    let mut out = format!(
        "scenario {} · seed {} · {} flights in the period ({} with margins) · {} windows of {} min · {} replications · budget {} per window · FCFS {}\n\n",
        p.scenario,
        p.seed,
        study.in_period.iter().filter(|x| **x).count(),
        study.day.flights.len(),
        study.methods.first().map_or(0, |m| m.windows.len()),
        p.window_s / 60.0,
        p.replications,
        budget,
        match study.fcfs_timing {
            rosa_core::study::FcfsTiming::Earliest => "from ready times",
            rosa_core::study::FcfsTiming::Target => "never before targets",
        }
    );
    let published = rosa_core::study::published(p.scenario);
    out += &format!(
        "{:<22} {:>10} {:>10} {:>10}",
        "metric", "FCFS", "det", "SbO"
    );
    if published.is_some() {
        out += &format!(" │ {:>10} {:>10} {:>10}", "pub FCFS", "pub det", "pub SbO");
    }
    out += "\n";
    let value = |m: &rosa_core::study::MethodResult, name: &str| {
        if name == "compute_s_per_window" {
            m.compute_s_per_window()
        } else {
            m.summary(name).map_or(f64::NAN, |s| s.mean)
        }
    };
    let names: Vec<&str> = rosa_core::study::TABLE_METRICS
        .iter()
        .copied()
        .chain(["compute_s_per_window"])
        .collect();
    for (k, name) in names.iter().enumerate() {
        out += &format!("{name:<22}");
        for m in &study.methods {
            out += &format!(" {:>10.1}", value(m, name));
        }
        if let Some(rows) = &published {
            out += " │";
            for row in rows {
                out += &format!(" {:>10.1}", row[k]);
            }
        }
        out += "\n";
    }
    if let Some(fcfs) = study.methods.first() {
        out += "\nchange vs FCFS          ";
        for m in &study.methods[1..] {
            out += &format!(" {:>24}", m.method.name());
        }
        out += "   (± 95 % interval of the paired difference)\n";
        for name in [
            "makespan_s",
            "avg_landing_delay_s",
            "avg_takeoff_delay_s",
            "max_landing_delay_s",
            "max_takeoff_delay_s",
        ] {
            out += &format!("{name:<24}");
            let base = value(fcfs, name);
            for m in &study.methods[1..] {
                // The paired interval (same streams) says whether the change is real.
                let ci = m.difference(fcfs, name).map_or(f64::NAN, |d| d.ci95);
                let cell = format!(
                    "{:+.1}% ±{:.1}",
                    100.0 * (value(m, name) - base) / base.abs(),
                    100.0 * ci / base.abs()
                );
                out += &format!(" {cell:>24}");
            }
            out += "\n";
        }
        out += "\nfloors (every flight unimpeded on the same draws; no schedule measures lower):\n";
        for name in rosa_core::study::FLOOR_METRICS {
            let (floor, base) = (study.floor(name).unwrap_or(f64::NAN), value(fcfs, name));
            out += &format!(
                "{name:<24} {floor:>9.1}   {:+.1}% vs FCFS at best\n",
                100.0 * (floor - base) / base.abs()
            );
        }
    }
    for m in &study.methods {
        if !m.day_violations.is_empty() {
            out += &format!(
                "\n{}: the joined day breaks {} rule(s); first: {}\n",
                m.method.name(),
                m.day_violations.len(),
                m.day_violations[0]
            );
        }
    }
    out
}

/// `rosa bench study` without `--json`. "sig b/w": seeds where SbO is better / worse than the
/// peer beyond the 95 % interval of the paired difference.
pub fn study_bench_table(rows: &[rosa_core::bench::StudyBenchRow]) -> String {
    let mut out = format!(
        "{:<3} {:<22} {:>5} {:>10} {:>10} {:>10} {:>9} {:>9} {:>11} {:>9} {:>13} {:>12} {:>11}\n",
        "sc",
        "metric",
        "seeds",
        "FCFS",
        "det",
        "SbO",
        "SbO/FCFS",
        "published",
        "SbO<FCFS",
        "SbO<det",
        "sig b/w FCFS",
        "sig b/w det",
        "floor/FCFS"
    );
    for r in rows {
        out += &format!(
            "{:<3} {:<22} {:>5} {:>10.1} {:>10.1} {:>10.1} {:>9} {:>9} {:>11} {:>9} {:>13} {:>12} {:>11}\n",
            r.scenario,
            r.metric,
            r.seeds,
            r.fcfs,
            r.deterministic,
            r.sbo,
            r.sbo_vs_fcfs_pct
                .map_or("—".to_string(), |p| format!("{p:+.1}%")),
            r.published_sbo_vs_fcfs_pct
                .map_or("—".to_string(), |p| format!("{p:+.1}%")),
            format!("{}/{}", r.sbo_better_than_fcfs, r.seeds),
            format!("{}/{}", r.sbo_better_than_deterministic, r.seeds),
            format!(
                "{}/{}",
                r.sbo_significantly_better_than_fcfs, r.sbo_significantly_worse_than_fcfs
            ),
            format!(
                "{}/{}",
                r.sbo_significantly_better_than_deterministic,
                r.sbo_significantly_worse_than_deterministic
            ),
            r.floor_vs_fcfs_pct
                .map_or("—".to_string(), |p| format!("{p:+.1}%")),
        );
    }
    out
}

/// `rosa run` without `--json`.
/// The advice rows of the run and audit tables.
pub fn advice_rows(out: &mut String, a: &rosa_stream::advice::AdviceReport) {
    let v = |x: Option<f64>| x.map_or("—".to_string(), |x| format!("{x:.0}"));
    let mut row = |k: &str, value: String| *out += &format!("{k:<34} {value}\n");
    row(
        "slots planned before their advice",
        format!(
            "{} of {} judged ({} below the minimum lead)",
            a.planned_before_decision, a.judged_slots, a.below_min_lead
        ),
    );
    row(
        "advice lead p5 / p50 / p95",
        format!(
            "{} / {} / {} s",
            v(a.lead_s.p5),
            v(a.lead_s.p50),
            v(a.lead_s.p95)
        ),
    );
    row(
        "wait for first advice p50/p95/max",
        format!(
            "{} / {} / {} s",
            v(a.first_advice_wait_s.p50),
            v(a.first_advice_wait_s.p95),
            v(a.first_advice_wait_s.max)
        ),
    );
    row(
        "revisions (over 1 min)",
        format!("{} ({})", a.revisions, a.revisions_over_60_s),
    );
    row("frozen slots changed", a.frozen_changes.to_string());
    row(
        "flights never advised",
        format!("{} of {}", a.never_advised, a.flights_announced),
    );
}

pub fn run_table(s: &rosa_nodes::run::RunSummary) -> String {
    let time = |ms: Option<i64>| ms.map_or("—".to_string(), rosa_core::utc::format_utc);
    let budget = match (s.budget.evaluations, s.budget.wall_ms) {
        (Some(e), _) => format!("{e} evaluations per window (reproducible)"),
        (None, Some(ms)) => format!("{ms} ms per window (wall clock)"),
        _ => "none".into(),
    };
    let mut out = String::new();
    let row = |out: &mut String, k: &str, v: String| *out += &format!("{k:<34} {v}\n");
    row(
        &mut out,
        "bus time",
        format!("{} → {}", time(s.bus_start_ms), time(s.bus_end_ms)),
    );
    row(
        &mut out,
        "method / budget",
        format!("{} / {budget}", s.method),
    );
    row(&mut out, "windows decided", s.windows.to_string());
    row(&mut out, "flights advised", s.flights.to_string());
    row(
        &mut out,
        "schedules published",
        s.schedules_published.to_string(),
    );
    advice_rows(&mut out, &s.advice);
    row(
        &mut out,
        "late (could not be served in time)",
        s.late_flights.to_string(),
    );
    row(&mut out, "planned after due time", s.due_missed.to_string());
    row(&mut out, "rejected inputs", s.rejected.to_string());
    row(&mut out, "greedy fallbacks", s.fell_back.to_string());
    row(
        &mut out,
        "makespan gain vs FCFS (mean/window)",
        format!("{:+.2} %", s.makespan_gain_vs_fcfs_pct),
    );
    row(
        &mut out,
        "mean planned delay",
        format!(
            "{:.1} s (FCFS {:.1} s)",
            s.mean_delay_s, s.fcfs_mean_delay_s
        ),
    );
    row(
        &mut out,
        "compute per window",
        format!(
            "mean {:.0} ms, max {:.0} ms",
            s.timing.compute_ms_mean, s.timing.compute_ms_max
        ),
    );
    row(
        &mut out,
        "window → publication latency",
        format!(
            "p50 {:.0} ms, p99 {:.0} ms",
            s.timing.latency_ms_p50, s.timing.latency_ms_p99
        ),
    );
    row(&mut out, "deadlines missed", s.deadlines_missed.to_string());
    row(
        &mut out,
        "recording",
        match &s.recording {
            Some(p) => format!("{p} ({} messages)", s.recorded_messages),
            None => "off".into(),
        },
    );
    row(&mut out, "wall time", format!("{:.1} s", s.wall_s));
    out
}

/// `rosa audit` without `--json`.
pub fn audit_table(r: &crate::audit::AuditReport) -> String {
    let mut out = format!(
        "{} · airport {} · {} windows · {} decisions · {} flights · {} rejected inputs · {} deadlines missed · {} windows undecided\n\n",
        r.file,
        r.airport.as_deref().unwrap_or("unknown"),
        r.windows.len(),
        r.decisions,
        r.flights,
        r.rejected,
        r.missed_deadlines,
        r.undecided_windows
    );
    advice_rows(&mut out, &r.advice);
    out += "\n";
    out += &format!(
        "{:>9} {:<21} {:>7} {:>5} {:>6} {:<14} {:>6} {:>9} {:>8} {:>5}\n",
        "window", "start", "flights", "late", "frozen", "method", "pareto", "evals", "ms", "due!"
    );
    for w in &r.windows {
        out += &format!(
            "{:>9} {:<21} {:>7} {:>5} {:>6} {:<14} {:>6} {:>9} {:>8} {:>5}{}\n",
            w.index,
            w.start_utc,
            w.flights,
            w.late_announced,
            w.frozen,
            w.method.as_deref().unwrap_or("UNDECIDED"),
            w.pareto_points,
            w.evaluations,
            w.compute_ms.map_or("—".into(), |m| format!("{m:.0}")),
            w.due_missed,
            if w.fell_back {
                "  (greedy fallback)"
            } else {
                ""
            }
        );
    }
    if r.verified {
        out += &format!(
            "\nverify: {} separation/rule violation(s)\n",
            r.separation_violations.unwrap_or(0)
        );
        for f in &r.findings {
            out += &format!(
                "  {}: {}\n",
                f.window
                    .map_or("joined day".to_string(), |w| format!("window {w}")),
                f.violation
            );
        }
    }
    if let Some(d) = &r.redecided {
        out += &format!(
            "\nredecide: {} of {} reproduced bit for bit; {} wall-clock-budgeted (not reproducible by design); differing: {:?}\n  config digest recorded {:?}, re-decided under {} ({})\n",
            d.identical,
            d.total,
            d.not_reproducible,
            d.differing,
            d.config_digest_recorded,
            d.config_digest_now,
            if r.config_source == "recording" {
                "the configuration the recording holds"
            } else {
                "the current configuration"
            }
        );
    }
    if let Some(k) = &r.kpis {
        out += "\nday KPIs by simulation (means over replications)\n";
        out += &format!("{:<22} {:>10} {:>10}\n", "metric", "rosa", "FCFS");
        for n in rosa_core::study::TABLE_METRICS {
            out += &format!(
                "{n:<22} {:>10.1} {:>10.1}\n",
                k.get("rosa")
                    .and_then(|m| m.metrics.get(n))
                    .copied()
                    .unwrap_or(f64::NAN),
                k.get("fcfs")
                    .and_then(|m| m.metrics.get(n))
                    .copied()
                    .unwrap_or(f64::NAN)
            );
        }
        if let Some(rosa) = k.get("rosa") {
            out += "\nplanned throughput per hour (arrivals / departures)\n";
            for (h, a, d) in &rosa.throughput_per_hour {
                out += &format!("  {h}  {a:>4} / {d:<4}\n");
            }
        }
    }
    out
}

/// `rosa bench adapter`'s table.
pub fn adapter_bench_table(r: &rosa_stream::adapters::bench::AdapterBench) -> String {
    format!(
        "{} SBS lines ({} aircraft, {:.1} MB)\n\
         parse only        {:>12.0} lines/s ({:.3} s)\n\
         parse and track   {:>12.0} lines/s ({:.3} s)   target ≥ 100000 lines/s on one core\n\
         announced {} arrivals, {} departures · {} updates · {} cancellations · peak {} tracks\n",
        r.lines,
        r.aircraft,
        r.bytes as f64 / 1e6,
        r.parse_lines_per_s,
        r.parse_s,
        r.track_lines_per_s,
        r.track_s,
        r.arrivals_announced,
        r.departures_announced,
        r.updates,
        r.cancellations,
        r.tracks_peak
    )
}
