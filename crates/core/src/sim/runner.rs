//! Running replications: in parallel with rayon, each replication a pure function of
//! (model, seed, replication index), so results are identical on any number of threads; and
//! standard-error dynamic resampling (SEDR, SPEC §4.4) for noisy objective estimates.

use rayon::prelude::*;

use crate::sim::engine::{Scratch, Simulator};
use crate::sim::metrics::{RepMetrics, mean_sd};
use crate::sim::random::Stream;

/// One replication's measures and how many events it processed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Replication {
    pub metrics: RepMetrics,
    pub events: u64,
}

/// Replications `first..first + count`, in index order.
pub fn replicate_range(
    sim: &Simulator,
    seed: u64,
    antithetic: bool,
    first: u64,
    count: u64,
) -> Vec<Replication> {
    (first..first + count)
        .into_par_iter()
        .map_init(Scratch::default, |scratch, rep| {
            let metrics = sim.run(&Stream::new(seed, rep, antithetic), scratch);
            Replication {
                metrics,
                events: scratch.trace().events,
            }
        })
        .collect()
}

/// Replications `0..count`.
pub fn replicate(sim: &Simulator, seed: u64, antithetic: bool, count: u64) -> Vec<Replication> {
    replicate_range(sim, seed, antithetic, 0, count)
}

/// SEDR parameters: start with `t_min` replications; while the mean over objectives of the
/// relative standard error exceeds `threshold` and fewer than `cap` were run, add one more
/// sampling unit (an antithetic pair counts as one unit of two replications).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sedr {
    pub t_min: u64,
    pub cap: u64,
    pub threshold: f64,
    pub antithetic: bool,
}

/// An objective estimate and what it cost.
#[derive(Debug, Clone, PartialEq)]
pub struct SedrEstimate {
    pub means: Vec<f64>,
    /// Relative standard error of each objective's mean.
    pub rel_se: Vec<f64>,
    pub replications: u64,
    pub infeasible_fraction: f64,
}

impl Sedr {
    /// Estimates the objectives read by `objectives` from a replication. Runs sequentially on
    /// the calling thread (the optimizer parallelises across candidates instead).
    pub fn estimate(
        &self,
        sim: &Simulator,
        seed: u64,
        scratch: &mut Scratch,
        objectives: &dyn Fn(&RepMetrics) -> Vec<f64>,
    ) -> SedrEstimate {
        let step = if self.antithetic { 2 } else { 1 };
        let t_min = self.t_min.max(step).div_ceil(step) * step;
        let cap = self.cap.max(t_min);
        let mut samples: Vec<Vec<f64>> = Vec::new();
        let mut infeasible = 0u64;
        let mut rep = 0u64;
        loop {
            let mut unit: Option<Vec<f64>> = None;
            for _ in 0..step {
                let m = sim.run(&Stream::new(seed, rep, self.antithetic), scratch);
                rep += 1;
                infeasible += m.infeasible as u64;
                let values = objectives(&m);
                unit = Some(match unit {
                    None => values,
                    Some(acc) => acc.iter().zip(&values).map(|(a, b)| a + b).collect(),
                });
            }
            samples.push(
                unit.expect("a unit has replications")
                    .iter()
                    .map(|v| v / step as f64)
                    .collect(),
            );
            if rep < t_min {
                continue;
            }
            let (means, rel_se) = Self::stats(&samples);
            let mean_rel = rel_se.iter().sum::<f64>() / rel_se.len().max(1) as f64;
            if mean_rel <= self.threshold || rep >= cap {
                return SedrEstimate {
                    means,
                    rel_se,
                    replications: rep,
                    infeasible_fraction: infeasible as f64 / rep as f64,
                };
            }
        }
    }

    fn stats(samples: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
        let k = samples.first().map_or(0, Vec::len);
        (0..k)
            .map(|i| {
                let column: Vec<f64> = samples.iter().map(|s| s[i]).collect();
                let (mean, sd) = mean_sd(&column);
                let se = sd / (column.len() as f64).sqrt();
                let rel = if mean.abs() > 0.0 {
                    se / mean.abs()
                } else if se == 0.0 {
                    0.0
                } else {
                    f64::INFINITY
                };
                (mean, rel)
            })
            .unzip()
    }
}

/// Utilisation bins are five minutes long (SPEC §4.3).
pub const UTILISATION_BIN_S: f64 = 300.0;

/// Summaries of a batch of replications (what `rosa simulate` prints).
#[derive(Debug, Clone)]
pub struct Evaluation {
    pub replications: u64,
    pub seed: u64,
    pub antithetic: bool,
    pub summaries: Vec<(&'static str, crate::sim::metrics::Summary)>,
    /// Each replication's measures, in replication order (replication k of two evaluations
    /// with the same seed ran on the same streams, so they can be compared pairwise).
    pub replication_metrics: Vec<RepMetrics>,
    pub events_per_replication: f64,
    pub elapsed_ms: f64,
    /// Per flight, over replications: mean realised start and mean delay (start − target).
    pub mean_start_s: Vec<f64>,
    pub mean_delay_s: Vec<f64>,
    /// Start of the first utilisation bin, and the mean occupied fraction `[runway][bin]`.
    pub utilisation_origin_s: f64,
    pub utilisation: Vec<Vec<f64>>,
}

/// Runs `count` replications in parallel and summarises them, with per-flight means and the
/// runways' five-minute utilisation.
pub fn evaluate(sim: &Simulator, seed: u64, antithetic: bool, count: u64) -> Evaluation {
    let model = sim.model();
    let runways = model.sequences.len();
    let runway_of: Vec<usize> = model.flights.iter().map(|f| f.runway).collect();
    let first_plan = model
        .flights
        .iter()
        .map(|f| f.planned_s.min(f.target_s))
        .fold(f64::INFINITY, f64::min);
    let origin = if first_plan.is_finite() {
        (first_plan / UTILISATION_BIN_S).floor() * UTILISATION_BIN_S
    } else {
        0.0
    };
    let started = std::time::Instant::now();
    let reps: Vec<(Replication, Vec<f64>, Vec<Vec<f64>>)> = (0..count)
        .into_par_iter()
        .map_init(Scratch::default, |scratch, rep| {
            let metrics = sim.run(&Stream::new(seed, rep, antithetic), scratch);
            let trace = scratch.trace();
            let last = trace
                .start_s
                .iter()
                .zip(&trace.rot_s)
                .map(|(s, r)| s + r)
                .fold(origin, f64::max);
            let bins = ((last - origin) / UTILISATION_BIN_S).floor() as usize + 1;
            let busy = crate::sim::metrics::utilisation(
                trace,
                &runway_of,
                runways,
                origin,
                UTILISATION_BIN_S,
                bins,
            );
            (
                Replication {
                    metrics,
                    events: trace.events,
                },
                trace.start_s.clone(),
                busy,
            )
        })
        .collect();
    let elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    let metrics: Vec<RepMetrics> = reps.iter().map(|r| r.0.metrics).collect();
    let n = model.flights.len();
    let k = count.max(1) as f64;
    let mut mean_start_s = vec![0.0; n];
    for (_, starts, _) in &reps {
        for (m, s) in mean_start_s.iter_mut().zip(starts) {
            *m += s / k;
        }
    }
    let mean_delay_s = mean_start_s
        .iter()
        .zip(&model.flights)
        .map(|(s, f)| s - f.target_s)
        .collect();
    let bins = reps
        .iter()
        .map(|r| r.2.first().map_or(0, Vec::len))
        .max()
        .unwrap_or(0);
    let mut utilisation = vec![vec![0.0; bins]; runways];
    for (_, _, busy) in &reps {
        for (acc, row) in utilisation.iter_mut().zip(busy) {
            for (a, b) in acc.iter_mut().zip(row) {
                *a += b / k;
            }
        }
    }
    Evaluation {
        replications: count,
        seed,
        antithetic,
        summaries: crate::sim::metrics::summarise_all(&metrics, antithetic),
        replication_metrics: metrics,
        events_per_replication: reps.iter().map(|r| r.0.events as f64).sum::<f64>() / k,
        elapsed_ms,
        mean_start_s,
        mean_delay_s,
        utilisation_origin_s: origin,
        utilisation,
    }
}
