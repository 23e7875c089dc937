//! Statistics for comparing learning experiments: mean, standard deviation, median,
//! quartiles, and the Mann-Whitney U (Wilcoxon rank-sum) test.
//!
//! Conventions follow numpy/scipy so results can be checked against them: sample
//! standard deviation (n − 1), quantiles by linear interpolation (numpy's default,
//! Hyndman & Fan type 7), U of the first sample, two-sided p-values. NaN values are
//! failed evaluations and count as -inf.

use serde::{Deserialize, Serialize};

fn clean(x: &[f64]) -> Vec<f64> {
    x.iter().map(|&v| super::canonical_fitness(v)).collect()
}

/// Arithmetic mean; NaN for an empty sample.
pub fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    x.iter().sum::<f64>() / x.len() as f64
}

/// Sample variance (divisor n − 1); NaN for fewer than 2 values.
pub fn variance(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return f64::NAN;
    }
    let m = mean(x);
    x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64
}

/// Sample standard deviation (divisor n − 1); NaN for fewer than 2 values.
pub fn std_dev(x: &[f64]) -> f64 {
    variance(x).sqrt()
}

/// The q-quantile (0 ≤ q ≤ 1) by linear interpolation between order statistics
/// (numpy's default); NaN for an empty sample or q outside [0, 1].
pub fn quantile(x: &[f64], q: f64) -> f64 {
    if x.is_empty() || !(0.0..=1.0).contains(&q) {
        return f64::NAN;
    }
    let mut s = clean(x);
    s.sort_by(f64::total_cmp);
    let h = q * (s.len() - 1) as f64;
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    let frac = h - lo as f64;
    if lo == hi || s[lo] == s[hi] {
        s[lo]
    } else {
        s[lo] + frac * (s[hi] - s[lo])
    }
}

pub fn median(x: &[f64]) -> f64 {
    quantile(x, 0.5)
}

/// First and third quartiles.
pub fn quartiles(x: &[f64]) -> (f64, f64) {
    (quantile(x, 0.25), quantile(x, 0.75))
}

/// The five-number summary plus mean and standard deviation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub n: usize,
    pub mean: f64,
    pub std_dev: f64,
    pub min: f64,
    pub q1: f64,
    pub median: f64,
    pub q3: f64,
    pub max: f64,
}

pub fn summary(x: &[f64]) -> Summary {
    let c = clean(x);
    Summary {
        n: c.len(),
        mean: mean(&c),
        std_dev: std_dev(&c),
        min: quantile(&c, 0.0),
        q1: quantile(&c, 0.25),
        median: quantile(&c, 0.5),
        q3: quantile(&c, 0.75),
        max: quantile(&c, 1.0),
    }
}

/// How the p-value of the rank-sum test is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Exact when there are no ties and a sample has at most 8 values, otherwise
    /// the normal approximation (scipy's `method="auto"`).
    Auto,
    /// The exact null distribution of U (ties are ignored by it).
    Exact,
    /// The normal approximation with tie and continuity corrections.
    Asymptotic,
}

/// Result of [`mann_whitney_u`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RankSum {
    /// U statistic of the first sample: R₁ − n₁(n₁ + 1)/2, with mid-ranks for ties.
    pub u: f64,
    /// Standardised statistic of the normal approximation (with continuity
    /// correction, sign of U₁ − n₁n₂/2); NaN when the exact method was used.
    pub z: f64,
    /// Two-sided p-value.
    pub p_value: f64,
    /// Whether the exact distribution was used.
    pub exact: bool,
}

/// Mid-ranks (1-based) of the pooled sample, and Σ (t³ − t) over tie groups.
fn ranks(pooled: &[f64]) -> (Vec<f64>, f64) {
    let mut order: Vec<usize> = (0..pooled.len()).collect();
    order.sort_by(|&a, &b| pooled[a].total_cmp(&pooled[b]));
    let mut r = vec![0.0; pooled.len()];
    let mut ties = 0.0;
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && pooled[order[j + 1]] == pooled[order[i]] {
            j += 1;
        }
        let mid = (i + j) as f64 / 2.0 + 1.0;
        for &k in &order[i..=j] {
            r[k] = mid;
        }
        let t = (j - i + 1) as f64;
        ties += t * t * t - t;
        i = j + 1;
    }
    (r, ties)
}

/// P(U ≥ u) under the null hypothesis, from the exact distribution of U for sample
/// sizes n₁, n₂: counts of arrangements by the recurrence
/// f(m, n, k) = f(m − 1, n, k − n) + f(m, n − 1, k).
fn exact_sf(u: f64, n1: usize, n2: usize) -> f64 {
    let max_u = n1 * n2;
    // table[n][k] for the current m
    let mut unit = vec![0.0; max_u + 1];
    unit[0] = 1.0;
    let mut prev: Vec<Vec<f64>> = vec![unit; n2 + 1];
    for _m in 1..=n1 {
        let mut cur: Vec<Vec<f64>> = vec![vec![0.0; max_u + 1]; n2 + 1];
        cur[0][0] = 1.0;
        for n in 1..=n2 {
            for k in 0..=max_u {
                let a = if k >= n { prev[n][k - n] } else { 0.0 };
                cur[n][k] = a + cur[n - 1][k];
            }
        }
        prev = cur;
    }
    let counts = &prev[n2];
    let total: f64 = counts.iter().sum();
    let start = u.ceil().max(0.0) as usize;
    let tail: f64 = counts.iter().skip(start).sum();
    tail / total
}

/// Two-sided Mann-Whitney U test of `x` against `y` (scipy's `mannwhitneyu` with
/// `use_continuity=True`). `None` if a sample is empty.
pub fn mann_whitney_u(x: &[f64], y: &[f64]) -> Option<RankSum> {
    mann_whitney_u_with(x, y, Method::Auto)
}

pub fn mann_whitney_u_with(x: &[f64], y: &[f64], method: Method) -> Option<RankSum> {
    let (n1, n2) = (x.len(), y.len());
    if n1 == 0 || n2 == 0 {
        return None;
    }
    let mut pooled = clean(x);
    pooled.extend(clean(y));
    let (r, ties) = ranks(&pooled);
    let r1: f64 = r[..n1].iter().sum();
    let (f1, f2) = (n1 as f64, n2 as f64);
    let u1 = r1 - f1 * (f1 + 1.0) / 2.0;
    let u2 = f1 * f2 - u1;
    let exact = match method {
        Method::Exact => true,
        Method::Asymptotic => false,
        Method::Auto => ties == 0.0 && n1.min(n2) <= 8,
    };
    let big = u1.max(u2);
    if exact {
        let p = (2.0 * exact_sf(big, n1, n2)).min(1.0);
        return Some(RankSum {
            u: u1,
            z: f64::NAN,
            p_value: p,
            exact: true,
        });
    }
    let n = f1 + f2;
    let mu = f1 * f2 / 2.0;
    let s = (f1 * f2 / 12.0 * ((n + 1.0) - ties / (n * (n - 1.0)))).sqrt();
    // Continuity correction: U is discrete.
    let z_big = (big - mu - 0.5) / s;
    let p = if s > 0.0 {
        (2.0 * normal_sf(z_big)).min(1.0)
    } else {
        1.0
    };
    let z = if s > 0.0 {
        (u1 - mu).signum() * z_big.max(0.0)
    } else {
        0.0
    };
    Some(RankSum {
        u: u1,
        z,
        p_value: p,
        exact: false,
    })
}

/// P(Z > z) for a standard normal Z.
pub fn normal_sf(z: f64) -> f64 {
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

/// Complementary error function, accurate to about 1e-15 relative: a series without
/// cancellation, erf(x) = 2/√π e^(−x²) Σ 2ⁿ x^(2n+1) / (2n+1)!!, below 2, and the
/// continued fraction for erfc above (Abramowitz & Stegun 7.1.6, 7.1.14).
pub fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x < 2.0 {
        let x2 = x * x;
        let mut term = x;
        let mut sum = x;
        let mut k = 0.0;
        // the terms grow while 2x² > 2k + 1, then fall faster than geometrically;
        // 200 terms are far more than x < 2 needs
        while k < 200.0 {
            k += 1.0;
            term *= 2.0 * x2 / (2.0 * k + 1.0);
            sum += term;
            if term <= sum * 1e-17 {
                break;
            }
        }
        return 1.0 - 2.0 / std::f64::consts::PI.sqrt() * (-x2).exp() * sum;
    }
    if x > 27.0 {
        return 0.0;
    }
    // erfc(x) = e^(−x²)/√π · 1/(x + (1/2)/(x + 1/(x + (3/2)/(x + 2/(x + …))))),
    // evaluated bottom-up; 80 terms reach full precision for x ≥ 2.
    let mut frac = x;
    for k in (1..=80).rev() {
        frac = x + (k as f64 / 2.0) / frac;
    }
    (-x * x).exp() / std::f64::consts::PI.sqrt() / frac
}
