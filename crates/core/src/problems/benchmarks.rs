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
    /// ZDT1 with `n` variables in [0, 1] (a convex front, f2 = 1 − √f1; for engine tests).
    Zdt1 { n: usize },
}

impl Function {
    /// Parses `ff2`, `ff3`, `zdt3-2`, `zdt3-30` (and `zdt1-2`, `zdt1-30` for tests).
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
            "zdt1-2" => Some(Function::Zdt1 { n: 2 }),
            "zdt1-30" => Some(Function::Zdt1 { n: 30 }),
            _ => None,
        }
    }

    pub const NAMES: [&'static str; 4] = ["ff2", "zdt3-2", "ff3", "zdt3-30"];

    pub fn name(&self) -> String {
        match self {
            Function::FonsecaFleming { n } => format!("ff{n}"),
            Function::Zdt3 { n, .. } => format!("zdt3-{n}"),
            Function::Zdt1 { n } => format!("zdt1-{n}"),
        }
    }

    pub fn variables(&self) -> usize {
        match self {
            Function::FonsecaFleming { n } | Function::Zdt3 { n, .. } | Function::Zdt1 { n } => *n,
        }
    }

    /// Lower and upper bound of every variable.
    pub fn bounds(&self) -> (f64, f64) {
        match self {
            Function::FonsecaFleming { .. } => (-4.0, 4.0),
            Function::Zdt3 { .. } | Function::Zdt1 { .. } => (0.0, 1.0),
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
            Function::Zdt1 { n } => {
                let g = 1.0 + 9.0 / (*n as f64 - 1.0).max(1.0) * x[1..].iter().sum::<f64>();
                [x[0], g * (1.0 - (x[0] / g).sqrt())]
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
            Function::Zdt3 { n, .. } | Function::Zdt1 { n } => {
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
    fn sbx_and_polynomial_mutation_stay_in_bounds_and_vary() {
        let mut rng = crate::rng::seeded(3);
        let (x, y) = (vec![0.0, 0.5, 1.0, 0.2], vec![1.0, 0.5, 0.0, 0.25]);
        let mut moved = 0;
        for _ in 0..2000 {
            let (a, b) = sbx(&x, &y, 0.0, 1.0, CROSSOVER_ETA, &mut rng);
            assert!(a.iter().chain(&b).all(|v| (0.0..=1.0).contains(v)));
            // Equal parent values are inherited unchanged.
            assert_eq!((a[1], b[1]), (0.5, 0.5));
            // Crossing keeps the pair's mean (before clamping, which these values avoid).
            assert!((a[3] + b[3] - 0.45).abs() < 1e-9);
            let mut z = x.clone();
            let first = polynomial_mutation(&mut z, 0.0, 1.0, MUTATION_ETA, &mut rng);
            assert!(z.iter().all(|v| (0.0..=1.0).contains(v)));
            assert!(first < z.len() && z[..first] == x[..first]);
            // Off the bounds, every mutation moves the point.
            let inner = vec![0.3, 0.5, 0.7, 0.2];
            let mut w = inner.clone();
            polynomial_mutation(&mut w, 0.0, 1.0, MUTATION_ETA, &mut rng);
            moved += (w != inner) as usize;
        }
        assert_eq!(moved, 2000);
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

/// Distribution indices of the SBX crossover and the polynomial mutation (the usual ones,
/// also pymoo's defaults).
const CROSSOVER_ETA: f64 = 15.0;
const MUTATION_ETA: f64 = 20.0;

/// Range buckets per variable in the frequency memory.
const BUCKETS: u64 = 8;

/// A benchmark function as a search problem: real vectors, frequency-biased generation,
/// Scatter-Search linear combinations with SBX, polynomial-mutation moves, noisy evaluation.
#[derive(Debug, Clone)]
pub struct BenchmarkProblem {
    pub function: Function,
    pub noise_var: f64,
    /// Keys the noise stream.
    pub seed: u64,
}

impl BenchmarkProblem {
    pub fn new(function: Function, noise_var: f64, seed: u64) -> BenchmarkProblem {
        BenchmarkProblem {
            function,
            noise_var,
            seed,
        }
    }

    fn clamp(&self, v: f64) -> f64 {
        let (lo, hi) = self.function.bounds();
        v.clamp(lo, hi)
    }

    fn bucket(&self, v: f64) -> u64 {
        let (lo, hi) = self.function.bounds();
        (((v - lo) / (hi - lo) * BUCKETS as f64) as u64).min(BUCKETS - 1)
    }
}

impl crate::search::Problem for BenchmarkProblem {
    type Solution = Vec<f64>;

    fn objectives(&self) -> usize {
        2
    }

    fn generate(
        &self,
        _index: usize,
        rng: &mut crate::rng::SeededRng,
        memory: &crate::search::FrequencyMemory,
    ) -> Vec<f64> {
        use rand::Rng;
        let (lo, hi) = self.function.bounds();
        let width = (hi - lo) / BUCKETS as f64;
        (0..self.function.variables())
            .map(|i| {
                // Buckets seen less often are likelier: weight 1 / (1 + count).
                let weights: Vec<f64> = (0..BUCKETS)
                    .map(|b| 1.0 / (1.0 + memory.count(i as u64 * BUCKETS + b) as f64))
                    .collect();
                let total: f64 = weights.iter().sum();
                let mut pick = rng.random::<f64>() * total;
                let mut bucket = BUCKETS - 1;
                for (b, w) in weights.iter().enumerate() {
                    if pick < *w {
                        bucket = b as u64;
                        break;
                    }
                    pick -= w;
                }
                lo + width * (bucket as f64 + rng.random::<f64>())
            })
            .collect()
    }

    fn attributes(&self, x: &Vec<f64>) -> Vec<u64> {
        x.iter()
            .enumerate()
            .map(|(i, v)| i as u64 * BUCKETS + self.bucket(*v))
            .collect()
    }

    /// Root-mean-square difference of the variables, in percent of their range.
    fn distance(&self, a: &Vec<f64>, b: &Vec<f64>) -> f64 {
        let (lo, hi) = self.function.bounds();
        let sum: f64 = a
            .iter()
            .zip(b)
            .map(|(x, y)| ((x - y) / (hi - lo)).powi(2))
            .sum();
        100.0 * (sum / a.len() as f64).sqrt()
    }

    /// Scatter Search's linear combinations x − r(y − x), x + r(y − x) and y + r(y − x), r
    /// uniform in (0, 1) per child, plus the two SBX children (then polynomial mutation): a
    /// line through two parents cannot mix their good coordinates, which in 30 dimensions
    /// is what finds the front.
    fn combine(
        &self,
        x: &Vec<f64>,
        y: &Vec<f64>,
        rng: &mut crate::rng::SeededRng,
    ) -> Vec<Vec<f64>> {
        use rand::Rng;
        let mut children = Vec::with_capacity(5);
        for kind in 0..3 {
            let r: f64 = rng.random();
            children.push(
                x.iter()
                    .zip(y)
                    .map(|(a, b)| {
                        let d = b - a;
                        self.clamp(match kind {
                            0 => a - r * d,
                            1 => a + r * d,
                            _ => b + r * d,
                        })
                    })
                    .collect(),
            );
        }
        {
            let (lo, hi) = self.function.bounds();
            let (mut c1, mut c2) = sbx(x, y, lo, hi, CROSSOVER_ETA, rng);
            polynomial_mutation(&mut c1, lo, hi, MUTATION_ETA, rng);
            polynomial_mutation(&mut c2, lo, hi, MUTATION_ETA, rng);
            children.push(c1);
            children.push(c2);
        }
        children
    }

    /// Polynomial mutation: each variable with probability 1/n (at least one), mostly small
    /// steps with a heavy tail.
    fn neighbours(
        &self,
        x: &Vec<f64>,
        count: usize,
        rng: &mut crate::rng::SeededRng,
    ) -> Vec<(u64, Vec<f64>)> {
        let (lo, hi) = self.function.bounds();
        (0..count)
            .map(|_| {
                let mut y = x.clone();
                let i = polynomial_mutation(&mut y, lo, hi, MUTATION_ETA, rng);
                // The attribute is the (first) variable moved and the direction of the move.
                (i as u64 * 2 + (y[i] > x[i]) as u64, y)
            })
            .collect()
    }

    fn hash(&self, x: &Vec<f64>) -> u64 {
        x.iter()
            .fold(0x243F_6A88_85A3_08D3, |h, v| mix64(h ^ v.to_bits()))
    }

    type Prepared = Vec<f64>;

    fn prepare(&self, x: &Vec<f64>) -> Vec<f64> {
        x.clone()
    }

    /// Without noise one sample tells all.
    fn exact(&self, _x: &Vec<f64>) -> bool {
        self.noise_var == 0.0
    }

    /// Independent noise per sample of the run.
    fn sample(&self, x: &Vec<f64>, sample: crate::search::Sample) -> Vec<f64> {
        self.function
            .evaluate_noisy(x, self.noise_var, self.seed, sample.global)
            .to_vec()
    }
}

/// Simulated binary crossover (Deb & Agrawal), as in NSGA-II: each variable is crossed with
/// probability ½ with spread index `eta`; the two children swap the variable with
/// probability ½.
pub fn sbx(
    x: &[f64],
    y: &[f64],
    lo: f64,
    hi: f64,
    eta: f64,
    rng: &mut crate::rng::SeededRng,
) -> (Vec<f64>, Vec<f64>) {
    use rand::Rng;
    let mut c1 = x.to_vec();
    let mut c2 = y.to_vec();
    for i in 0..x.len() {
        if rng.random::<f64>() > 0.5 || (x[i] - y[i]).abs() < 1e-14 {
            continue;
        }
        let (y1, y2) = (x[i].min(y[i]), x[i].max(y[i]));
        let u: f64 = rng.random();
        let spread = |beta: f64| {
            let alpha = 2.0 - beta.powf(-(eta + 1.0));
            if u <= 1.0 / alpha {
                (u * alpha).powf(1.0 / (eta + 1.0))
            } else {
                (1.0 / (2.0 - u * alpha)).powf(1.0 / (eta + 1.0))
            }
        };
        let bq1 = spread(1.0 + 2.0 * (y1 - lo) / (y2 - y1));
        let bq2 = spread(1.0 + 2.0 * (hi - y2) / (y2 - y1));
        let mut a = (0.5 * ((y1 + y2) - bq1 * (y2 - y1))).clamp(lo, hi);
        let mut b = (0.5 * ((y1 + y2) + bq2 * (y2 - y1))).clamp(lo, hi);
        if rng.random::<f64>() < 0.5 {
            std::mem::swap(&mut a, &mut b);
        }
        c1[i] = a;
        c2[i] = b;
    }
    (c1, c2)
}

/// Polynomial mutation (Deb) with index `eta`, each variable with probability 1/n, at least
/// one; returns the index of the first variable changed.
pub fn polynomial_mutation(
    x: &mut [f64],
    lo: f64,
    hi: f64,
    eta: f64,
    rng: &mut crate::rng::SeededRng,
) -> usize {
    use rand::Rng;
    let n = x.len();
    let forced = rng.random_range(0..n);
    let mut first = forced;
    let mut any = false;
    let range = hi - lo;
    let power = 1.0 / (eta + 1.0);
    for (i, v) in x.iter_mut().enumerate() {
        if i != forced && rng.random::<f64>() >= 1.0 / n as f64 {
            continue;
        }
        if !any {
            first = i;
            any = true;
        }
        let (d1, d2) = ((*v - lo) / range, (hi - *v) / range);
        let u: f64 = rng.random();
        let dq = if u < 0.5 {
            let t = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1).powf(eta + 1.0);
            t.powf(power) - 1.0
        } else {
            let t = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2).powf(eta + 1.0);
            1.0 - t.powf(power)
        };
        *v = (*v + dq * range).clamp(lo, hi);
    }
    first
}
