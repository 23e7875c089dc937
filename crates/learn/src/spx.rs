//! Simplex crossover, SPX (Algorithm 19; Higuchi, Tsutsui, Yamamura 2001).

use rand::Rng;

/// The expansion rate that keeps the children's mean and covariance equal to the
/// parents' (Higuchi et al. 2001): ε = √(m + 1) for m parents.
pub fn default_expansion(parents: usize) -> f64 {
    ((parents + 1) as f64).sqrt()
}

/// One SPX child of `parents` (m ≥ 1 vectors of equal length), uniform in the simplex
/// spanned by the parents expanded by `expansion` around their centroid G.
///
/// y_k = G + ε (x_k − G); C_1 = 0; C_k = r_{k−1} (y_{k−1} − y_k + C_{k−1}) with
/// r_{k−1} = u^(1/(k−1)); child = y_m + C_m. The thesis' pseudo-code writes 1/k for the
/// exponent; the published operator's 1/(k−1) is what makes the child uniform.
pub fn spx_child(parents: &[&[f64]], expansion: f64, rng: &mut impl Rng) -> Vec<f64> {
    let Some(first) = parents.first() else {
        return Vec::new();
    };
    let n = first.len();
    let m = parents.len() as f64;
    let mut centroid = vec![0.0; n];
    for p in parents {
        for (g, &v) in centroid.iter_mut().zip(p.iter()) {
            *g += v;
        }
    }
    for g in &mut centroid {
        *g /= m;
    }
    let expand = |p: &[f64], out: &mut [f64]| {
        for ((o, &v), &g) in out.iter_mut().zip(p).zip(&centroid) {
            *o = g + expansion * (v - g);
        }
    };
    // y_prev = y_{k-1}, y = y_k, c = C_k
    let mut y_prev = vec![0.0; n];
    expand(first, &mut y_prev);
    let mut y = y_prev.clone();
    let mut c = vec![0.0; n];
    for (k, p) in parents.iter().enumerate().skip(1) {
        expand(p, &mut y);
        // k here is the 0-based index of parent k+1, so the exponent 1/(k−1) of the
        // 1-based formula is 1/k.
        let u: f64 = rng.random();
        let r = u.powf(1.0 / k as f64);
        for i in 0..n {
            c[i] = r * (y_prev[i] - y[i] + c[i]);
        }
        std::mem::swap(&mut y_prev, &mut y);
    }
    // after the loop y_prev holds y_m
    y_prev.iter().zip(&c).map(|(a, b)| a + b).collect()
}
