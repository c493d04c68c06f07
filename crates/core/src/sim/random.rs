//! Random variables for the simulation, drawn by inverse transform from counter-based
//! uniforms. A uniform is a hash of (seed, replication pair, flight key, variable), so:
//!
//! - replication k of every candidate schedule sees the same draws (common random numbers);
//! - draws are keyed by flight, so adding or moving one flight leaves the others' untouched;
//! - the two replications of an antithetic pair use U and 1 − U, which inverse transforms turn
//!   into negatively correlated values for every variable (normal, truncated normal, Beta).

/// SplitMix64 finaliser: a bijective 64-bit mixer.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A stable 64-bit key for a flight id (FNV-1a, then mixed), independent of its index.
pub fn flight_key(id: &str) -> u64 {
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    for b in id.as_bytes() {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    mix64(h)
}

/// The random variables a flight draws, one uniform each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Variable {
    Release = 1,
    Transit = 2,
    Rot = 3,
}

/// The uniforms of one replication: `seed` and replication index fixed.
#[derive(Debug, Clone, Copy)]
pub struct Stream {
    base: u64,
    antithetic: bool,
}

impl Stream {
    /// Replication `rep` of a run seeded `seed`. With antithetic pairs, replications 2m and
    /// 2m + 1 share their draws, the second mirrored.
    pub fn new(seed: u64, rep: u64, antithetic: bool) -> Stream {
        let (unit, mirrored) = if antithetic {
            (rep / 2, rep % 2 == 1)
        } else {
            (rep, false)
        };
        Stream {
            base: mix64(mix64(seed ^ 0x005E_ED0F_A110_C8ED).wrapping_add(unit)),
            antithetic: mirrored,
        }
    }

    /// A uniform in the open interval (0, 1).
    #[inline]
    pub fn uniform(&self, flight: u64, variable: Variable) -> f64 {
        let bits = mix64(self.base ^ mix64(flight.wrapping_add(variable as u64)));
        let u = ((bits >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64);
        if self.antithetic { 1.0 - u } else { u }
    }
}

/// Inverse of the standard normal CDF (Acklam's rational approximation: relative error
/// below 1.2e-9 on (0, 1), far finer than any time the simulation resolves, and cheap — no
/// transcendental call in the central 95 %).
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.38357751867269e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    const LOW: f64 = 0.02425;
    if p < LOW {
        let q = (-2.0 * p.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else if p <= 1.0 - LOW {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        let q = (-2.0 * (1.0 - p).ln()).sqrt();
        -(((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    }
}

/// Standard normal CDF, via the complementary error function.
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// Complementary error function (musl's implementation, via `libm`).
pub fn erfc(x: f64) -> f64 {
    libm::erfc(x)
}

/// A normal distribution truncated to `mean ± k·sd`, sampled by inverse transform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruncatedNormal {
    mean: f64,
    sd: f64,
    lo_p: f64,
    span_p: f64,
}

impl TruncatedNormal {
    /// `k` = truncation half-width in standard deviations (None or ∞: no truncation).
    pub fn new(mean: f64, sd: f64, k: f64) -> TruncatedNormal {
        let (lo_p, hi_p) = if k.is_finite() {
            (normal_cdf(-k), normal_cdf(k))
        } else {
            (0.0, 1.0)
        };
        TruncatedNormal {
            mean,
            sd,
            lo_p,
            span_p: hi_p - lo_p,
        }
    }

    #[inline]
    pub fn quantile(&self, u: f64) -> f64 {
        if self.sd == 0.0 {
            return self.mean;
        }
        self.mean + self.sd * normal_quantile(self.lo_p + u * self.span_p)
    }
}

fn ln_gamma(x: f64) -> f64 {
    libm::lgamma(x)
}

/// Regularised incomplete beta function I_x(a, b) (continued fraction, modified Lentz).
pub fn incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - incomplete_beta(1.0 - x, b, a);
    }
    const TINY: f64 = 1e-300;
    let (mut c, mut d) = (1.0, 1.0 - (a + b) * x / (a + 1.0));
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut f = d;
    for m in 1..500 {
        let m = m as f64;
        for step in 0..2 {
            let num = if step == 0 {
                m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m))
            } else {
                -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0))
            };
            d = 1.0 + num * d;
            if d.abs() < TINY {
                d = TINY;
            }
            c = 1.0 + num / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            f *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-15 {
            break;
        }
    }
    front * f / a
}

/// Quantiles of Beta(α, β) tabulated on a uniform grid of probabilities, interpolated
/// linearly: an exact-to-1e-6 inverse transform at the cost of one table lookup.
#[derive(Debug, Clone, PartialEq)]
pub struct BetaQuantiles {
    alpha: f64,
    beta: f64,
    table: Vec<f64>,
}

const BETA_TABLE: usize = 4096;

impl BetaQuantiles {
    pub fn new(alpha: f64, beta: f64) -> BetaQuantiles {
        let mut table = Vec::with_capacity(BETA_TABLE + 1);
        let ln_beta = ln_gamma(alpha) + ln_gamma(beta) - ln_gamma(alpha + beta);
        let mut prev: f64 = 0.0;
        for i in 0..=BETA_TABLE {
            let p = i as f64 / BETA_TABLE as f64;
            table.push(if i == 0 {
                0.0
            } else if i == BETA_TABLE {
                1.0
            } else {
                // Newton on I_x − p from the previous quantile (they increase with p),
                // kept inside a shrinking bracket; a step leaving it bisects instead.
                let (mut lo, mut hi) = (prev, 1.0);
                let mut x = prev.max(1e-12);
                for _ in 0..100 {
                    let f = incomplete_beta(x, alpha, beta) - p;
                    if f.abs() < 1e-14 {
                        break;
                    }
                    if f < 0.0 {
                        lo = x
                    } else {
                        hi = x
                    }
                    let pdf =
                        ((alpha - 1.0) * x.ln() + (beta - 1.0) * (1.0 - x).ln() - ln_beta).exp();
                    let next = x - f / pdf;
                    x = if pdf > 0.0 && next > lo && next < hi {
                        next
                    } else {
                        0.5 * (lo + hi)
                    };
                    if hi - lo < 1e-15 {
                        break;
                    }
                }
                prev = x;
                x
            });
        }
        BetaQuantiles { alpha, beta, table }
    }

    pub fn mean(&self) -> f64 {
        self.alpha / (self.alpha + self.beta)
    }

    #[inline]
    pub fn quantile(&self, u: f64) -> f64 {
        let x = u * BETA_TABLE as f64;
        let i = (x as usize).min(BETA_TABLE - 1);
        let frac = x - i as f64;
        self.table[i] + frac * (self.table[i + 1] - self.table[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_quantile_inverts_the_cdf() {
        for x in [-6.0, -3.0, -2.1, -1.5, -0.3, 0.0, 0.7, 2.0, 3.5] {
            let back = normal_quantile(normal_cdf(x));
            assert!(
                (back - x).abs() < 2e-9 * f64::max(x.abs(), 1.0),
                "x = {x}, back {back}"
            );
        }
        assert!((normal_cdf(1.959963984540054) - 0.975).abs() < 1e-14);
        assert!((normal_quantile(0.5)).abs() < 1e-15);
    }

    #[test]
    fn incomplete_beta_matches_closed_forms() {
        // I_x(1, b) = 1 − (1 − x)^b and I_x(a, 1) = x^a.
        for x in [0.1, 0.5, 0.9] {
            assert!((incomplete_beta(x, 1.0, 3.0) - (1.0 - (1.0f64 - x).powi(3))).abs() < 1e-13);
            assert!((incomplete_beta(x, 2.5, 1.0) - x.powf(2.5)).abs() < 1e-13);
        }
        let q = BetaQuantiles::new(27.48, 12.03);
        for u in [0.01, 0.3, 0.5, 0.77, 0.99] {
            assert!(
                (incomplete_beta(q.quantile(u), 27.48, 12.03) - u).abs() < 2e-5,
                "u = {u}"
            );
        }
    }

    #[test]
    fn antithetic_streams_mirror_and_streams_differ() {
        let a = Stream::new(7, 4, true);
        let b = Stream::new(7, 5, true);
        let c = Stream::new(7, 6, true);
        let key = flight_key("UAL12");
        let u = a.uniform(key, Variable::Rot);
        assert!((u + b.uniform(key, Variable::Rot) - 1.0).abs() < 1e-15);
        assert_ne!(u, c.uniform(key, Variable::Rot));
        assert_ne!(u, a.uniform(key, Variable::Release));
        assert_ne!(u, a.uniform(flight_key("UAL13"), Variable::Rot));
        assert_eq!(u, Stream::new(7, 4, true).uniform(key, Variable::Rot));
    }
}
