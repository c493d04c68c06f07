//! `rosa simulate`: a schedule's replications summarised.

use serde_json::Value;

use rosa_core::model::Instance;

use super::sorted_keys;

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
            .flights()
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
            .runways()
            .iter()
            .zip(&evaluation.utilisation)
            .map(|(r, bins)| RunwayUtilisation {
                runway: r.id.clone(),
                occupied_fraction: bins.clone(),
            })
            .collect();
        SimulateReport {
            instance: instance.name().to_owned(),
            schedule: source.to_owned(),
            airport: airport.to_owned(),
            flights: instance.flights().len(),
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
        instance.name(),
        instance.flights().len(),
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
