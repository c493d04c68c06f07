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

/// Summaries of a batch of replications (what `rosa simulate` prints).
#[derive(Debug, Clone)]
pub struct Evaluation {
    pub replications: u64,
    pub seed: u64,
    pub antithetic: bool,
    pub summaries: Vec<(&'static str, crate::sim::metrics::Summary)>,
    pub events_per_replication: f64,
    pub elapsed_ms: f64,
}

/// Runs `count` replications in parallel and summarises them.
pub fn evaluate(sim: &Simulator, seed: u64, antithetic: bool, count: u64) -> Evaluation {
    let started = std::time::Instant::now();
    let reps = replicate(sim, seed, antithetic, count);
    let elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    let metrics: Vec<RepMetrics> = reps.iter().map(|r| r.metrics).collect();
    Evaluation {
        replications: count,
        seed,
        antithetic,
        summaries: crate::sim::metrics::summarise_all(&metrics, antithetic),
        events_per_replication: reps.iter().map(|r| r.events as f64).sum::<f64>()
            / count.max(1) as f64,
        elapsed_ms,
    }
}
