//! `rosa bench airland`: FCFS and greedy on the OR-Library airland instances for every runway
//! count with a published optimum, side by side with that optimum. The optima are read from
//! the data directory's README table (`| airlandN | planes | 1 runway | 2 runways | … |`), so
//! nothing here is hard-coded.

use serde::Serialize;
use std::path::Path;

use crate::config::RosaConfig;
use crate::io::{Format, LoadError, load_instance};
use crate::solve::{Method, Objective, solve};

#[derive(Debug, Clone, Serialize)]
pub struct MethodResult {
    pub et_cost: f64,
    pub feasible: bool,
    /// Median wall time over the repeats, milliseconds.
    pub median_ms: f64,
    /// Cost above the optimum, percent of the optimum (None when the optimum is 0).
    pub gap_percent: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct AirlandRow {
    pub instance: String,
    pub planes: usize,
    pub runways: usize,
    pub optimum: f64,
    pub fcfs: MethodResult,
    pub greedy: MethodResult,
}

/// `(instance, [(runways, optimum)])` from the README's markdown table.
pub fn known_optima(readme: &str) -> Vec<(String, Vec<(usize, f64)>)> {
    readme
        .lines()
        .filter_map(|line| {
            let cells: Vec<&str> = line
                .trim()
                .trim_matches('|')
                .split('|')
                .map(str::trim)
                .collect();
            let name = cells.first()?;
            if !name.starts_with("airland") {
                return None;
            }
            let optima = cells
                .iter()
                .skip(2)
                .enumerate()
                .filter_map(|(r, c)| c.parse::<f64>().ok().map(|v| (r + 1, v)))
                .collect();
            Some((name.to_string(), optima))
        })
        .collect()
}

#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error("{0}: cannot read the optima table: {1}")]
    Readme(String, std::io::Error),
    #[error("{0}")]
    Load(#[from] LoadError),
    #[error("{0}")]
    Unsafe(#[from] crate::solve::UnsafeSchedule),
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs the benchmark over `dir` (holding README.md and airlandN.txt), `repeats` timings each.
pub fn airland(
    dir: &Path,
    config: &RosaConfig,
    repeats: usize,
) -> Result<Vec<AirlandRow>, BenchError> {
    let readme_path = dir.join("README.md");
    let readme = std::fs::read_to_string(&readme_path)
        .map_err(|e| BenchError::Readme(readme_path.display().to_string(), e))?;
    let mut rows = Vec::new();
    for (name, optima) in known_optima(&readme) {
        for (runways, optimum) in optima {
            let instance = load_instance(
                &dir.join(format!("{name}.txt")),
                Format::Airland,
                Some(runways),
                config,
            )?;
            let run = |method| -> Result<MethodResult, BenchError> {
                let mut times = Vec::with_capacity(repeats.max(1));
                let mut last = None;
                for _ in 0..repeats.max(1) {
                    let outcome = solve(&instance, method, Objective::EtCost, config)?;
                    times.push(outcome.elapsed_ms);
                    last = Some(outcome);
                }
                let outcome = last.expect("at least one repeat");
                let et_cost = outcome.objectives.et_cost.unwrap_or(f64::NAN);
                Ok(MethodResult {
                    et_cost,
                    feasible: outcome.feasible(),
                    median_ms: median(times),
                    gap_percent: (optimum > 0.0).then(|| 100.0 * (et_cost - optimum) / optimum),
                })
            };
            let fcfs = run(Method::Fcfs)?;
            let greedy = run(Method::Greedy)?;
            rows.push(AirlandRow {
                instance: name.clone(),
                planes: instance.flights.len(),
                runways,
                optimum,
                fcfs,
                greedy,
            });
        }
    }
    Ok(rows)
}
