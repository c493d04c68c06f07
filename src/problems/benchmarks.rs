//! Noisy multi-objective benchmark functions (SPEC §5): Fonseca–Fleming and ZDT3, in the
//! published two-variable forms and the standard ones, with their true Pareto fronts for the
//! quality measure. Noise: every objective evaluation returns `f + N(0, σ²)`, σ² the variance,
//! drawn from a counter-based stream keyed by (seed, sample) so runs are reproducible.

use crate::search::pareto::hypervolume;
use crate::sim::random::{mix64, normal_quantile};

/// A benchmark function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    /// Fonseca–Fleming with `n` variables in [−4, 4].
    FonsecaFleming { n: usize },
    /// ZDT3 with `n` variables in [0, 1]; `g = 1 + 9/29·Σ x_i (i ≥ 2)` for the published
    /// two-variable form, `9/(n − 1)` in the standard form.
    Zdt3 { n: usize, published: bool },
}

impl Function {
    /// Parses `ff2`, `ff3`, `zdt3-2`, `zdt3-30`.
    pub fn parse(name: &str) -> Option<Function> {
        match name {
            "ff2" => Some(Function::FonsecaFleming { n: 2 }),
            "ff3" => Some(Function::FonsecaFleming { n: 3 }),
            "zdt3-2" => Some(Function::Zdt3 {
                n: 2,
                published: true,
            }),
            "zdt3-30" => Some(Function::Zdt3 {
                n: 30,
                published: false,
            }),
            _ => None,
        }
    }

    pub const NAMES: [&'static str; 4] = ["ff2", "zdt3-2", "ff3", "zdt3-30"];

    pub fn name(&self) -> String {
        match self {
            Function::FonsecaFleming { n } => format!("ff{n}"),
            Function::Zdt3 { n, .. } => format!("zdt3-{n}"),
        }
    }

    pub fn variables(&self) -> usize {
        match self {
            Function::FonsecaFleming { n } | Function::Zdt3 { n, .. } => *n,
        }
    }

    /// Lower and upper bound of every variable.
    pub fn bounds(&self) -> (f64, f64) {
        match self {
            Function::FonsecaFleming { .. } => (-4.0, 4.0),
            Function::Zdt3 { .. } => (0.0, 1.0),
        }
    }

    /// The noise-free objectives of `x`.
    pub fn evaluate(&self, x: &[f64]) -> [f64; 2] {
        match self {
            Function::FonsecaFleming { n } => {
                let c = 1.0 / (*n as f64).sqrt();
                let a: f64 = x.iter().map(|v| (v - c).powi(2)).sum();
                let b: f64 = x.iter().map(|v| (v + c).powi(2)).sum();
                [1.0 - (-a).exp(), 1.0 - (-b).exp()]
            }
            Function::Zdt3 { n, published } => {
                let f1 = x[0];
                let rest: f64 = x[1..].iter().sum();
                let scale = if *published {
                    9.0 / 29.0
                } else {
                    9.0 / (*n as f64 - 1.0)
                };
                let g = 1.0 + scale * rest;
                let r = f1 / g;
                [
                    f1,
                    g * (1.0 - r.sqrt() - r * (10.0 * std::f64::consts::PI * f1).sin()),
                ]
            }
        }
    }

    /// The objectives plus N(0, `noise_var`) noise; `sample` keys the draw.
    pub fn evaluate_noisy(&self, x: &[f64], noise_var: f64, seed: u64, sample: u64) -> [f64; 2] {
        let mut f = self.evaluate(x);
        if noise_var > 0.0 {
            let sd = noise_var.sqrt();
            for (k, v) in f.iter_mut().enumerate() {
                let bits = mix64(
                    mix64(seed ^ 0x6E01_5E00)
                        ^ mix64(sample.wrapping_mul(2).wrapping_add(k as u64)),
                );
                let u = ((bits >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
                *v += sd * normal_quantile(u);
            }
        }
        f
    }

    /// The true Pareto front, sampled at `points` points.
    pub fn true_front(&self, points: usize) -> Vec<Vec<f64>> {
        let points = points.max(2);
        match self {
            Function::FonsecaFleming { n } => {
                // x_i = t for all i, t ∈ [−1/√n, 1/√n].
                let c = 1.0 / (*n as f64).sqrt();
                (0..points)
                    .map(|i| {
                        let t = -c + 2.0 * c * i as f64 / (points - 1) as f64;
                        self.evaluate(&vec![t; *n]).to_vec()
                    })
                    .collect()
            }
            Function::Zdt3 { n, .. } => {
                // g = 1 (all other variables 0); keep the non-dominated part of f2(f1).
                let curve: Vec<Vec<f64>> = (0..points)
                    .map(|i| {
                        let mut x = vec![0.0; *n];
                        x[0] = i as f64 / (points - 1) as f64;
                        self.evaluate(&x).to_vec()
                    })
                    .collect();
                // Sorted by f1 already: a point is non-dominated iff its f2 is below all before it.
                let mut best = f64::INFINITY;
                curve
                    .into_iter()
                    .filter(|p| {
                        let keep = p[1] < best;
                        best = best.min(p[1]);
                        keep
                    })
                    .collect()
            }
        }
    }
}

/// Normalises objectives by the true front's ideal and nadir points, and measures
/// hypervolume against the reference point (1, 1).
#[derive(Debug, Clone)]
pub struct Quality {
    pub ideal: [f64; 2],
    pub nadir: [f64; 2],
    /// Hypervolume of the normalised true front.
    pub front_hv: f64,
}

impl Quality {
    pub fn new(function: &Function) -> Quality {
        let front = function.true_front(20_001);
        let mut ideal = [f64::INFINITY; 2];
        let mut nadir = [f64::NEG_INFINITY; 2];
        for p in &front {
            for k in 0..2 {
                ideal[k] = ideal[k].min(p[k]);
                nadir[k] = nadir[k].max(p[k]);
            }
        }
        let mut q = Quality {
            ideal,
            nadir,
            front_hv: 0.0,
        };
        q.front_hv = q.normalised_hv(&front);
        q
    }

    /// Hypervolume of `points` (true objective values) after normalisation, reference (1, 1).
    pub fn normalised_hv(&self, points: &[Vec<f64>]) -> f64 {
        let normalised: Vec<Vec<f64>> = points
            .iter()
            .map(|p| {
                (0..2)
                    .map(|k| (p[k] - self.ideal[k]) / (self.nadir[k] - self.ideal[k]))
                    .collect()
            })
            .collect();
        hypervolume(&normalised, &[1.0, 1.0])
    }

    /// Normalised hypervolume as a fraction of the true front's (1.0 = the whole front).
    pub fn ratio(&self, points: &[Vec<f64>]) -> f64 {
        self.normalised_hv(points) / self.front_hv
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn functions_match_their_definitions() {
        let ff = Function::FonsecaFleming { n: 2 };
        let c = 1.0 / 2f64.sqrt();
        let f = ff.evaluate(&[c, c]);
        assert!(f[0].abs() < 1e-15 && (f[1] - (1.0 - (-4.0f64).exp())).abs() < 1e-12);
        let z = Function::Zdt3 {
            n: 2,
            published: true,
        };
        // x2 = 1: g = 1 + 9/29.
        let f = z.evaluate(&[0.25, 1.0]);
        let g: f64 = 1.0 + 9.0 / 29.0;
        let r = 0.25 / g;
        assert!(
            (f[1] - g * (1.0 - r.sqrt() - r * (2.5 * std::f64::consts::PI).sin())).abs() < 1e-12
        );
        assert_eq!(
            Function::parse("zdt3-30"),
            Some(Function::Zdt3 {
                n: 30,
                published: false
            })
        );
        assert!(Function::parse("zdt4").is_none());
    }

    #[test]
    fn the_true_front_scores_one_and_worse_sets_less() {
        for name in Function::NAMES {
            let f = Function::parse(name).unwrap();
            let q = Quality::new(&f);
            assert!(
                (q.ratio(&f.true_front(20_001)) - 1.0).abs() < 1e-9,
                "{name}"
            );
            assert!(
                q.ratio(&f.true_front(200)) > 0.97,
                "{name}: a coarse front still covers most"
            );
            let shifted: Vec<Vec<f64>> = f
                .true_front(500)
                .iter()
                .map(|p| vec![p[0] + 0.1, p[1] + 0.1])
                .collect();
            assert!(
                q.ratio(&shifted) < 0.95,
                "{name}: a dominated copy scores less"
            );
        }
        // ZDT3's front is disconnected: f2 reaches about −0.773 and f1 about 0.852.
        let q = Quality::new(&Function::Zdt3 {
            n: 2,
            published: true,
        });
        assert!(
            (q.ideal[1] + 0.7733).abs() < 1e-3 && (q.nadir[0] - 0.8518).abs() < 1e-3,
            "{q:?}"
        );
    }

    #[test]
    fn noise_has_the_asked_variance_and_is_reproducible() {
        let f = Function::FonsecaFleming { n: 2 };
        let clean = f.evaluate(&[0.1, 0.2]);
        let samples: Vec<f64> = (0..20_000)
            .map(|s| f.evaluate_noisy(&[0.1, 0.2], 0.05, 9, s)[0] - clean[0])
            .collect();
        let (mean, sd) = crate::sim::metrics::mean_sd(&samples);
        let n = samples.len() as f64;
        assert!(mean.abs() < 4.0 * 0.05f64.sqrt() / n.sqrt());
        assert!((sd - 0.05f64.sqrt()).abs() < 4.0 * 0.05f64.sqrt() / (2.0 * n).sqrt());
        assert_eq!(
            f.evaluate_noisy(&[0.1, 0.2], 0.05, 9, 3),
            f.evaluate_noisy(&[0.1, 0.2], 0.05, 9, 3)
        );
        assert_ne!(
            f.evaluate_noisy(&[0.1, 0.2], 0.05, 9, 3),
            f.evaluate_noisy(&[0.1, 0.2], 0.05, 9, 4)
        );
    }
}
