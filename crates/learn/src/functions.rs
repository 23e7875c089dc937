//! Test functions for the optimisers, written as fitnesses to maximise (the negated
//! textbook minimisation problems; each optimum is 0 at x = 0, Rosenbrock's at x = 1).

/// −Σ x_i².
pub fn sphere(x: &[f64]) -> f64 {
    -x.iter().map(|v| v * v).sum::<f64>()
}

/// −Σ 10^(6 (i−1)/(n−1)) x_i²: condition number 10⁶.
pub fn ellipsoid(x: &[f64]) -> f64 {
    let n = x.len();
    let denom = (n.max(2) - 1) as f64;
    -x.iter()
        .enumerate()
        .map(|(i, v)| 10f64.powf(6.0 * i as f64 / denom) * v * v)
        .sum::<f64>()
}

/// −Σ [100 (x_{i+1} − x_i²)² + (1 − x_i)²].
pub fn rosenbrock(x: &[f64]) -> f64 {
    -x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum::<f64>()
}

/// −(10 n + Σ [x_i² − 10 cos(2π x_i)]).
pub fn rastrigin(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    -(10.0 * n
        + x.iter()
            .map(|v| v * v - 10.0 * (std::f64::consts::TAU * v).cos())
            .sum::<f64>())
}
