//! CMA-ES with full covariance (Hansen, "The CMA Evolution Strategy: A Tutorial",
//! default parameters) and its separable variant sep-CMA-ES (Ros & Hansen 2008).
//!
//! The search runs in normalised coordinates u = (x − lo) / (hi − lo) over the
//! parameters whose range is not empty. Box bounds are handled by mirroring: a sample u
//! is reflected into [0, 1] (period 2) before it is evaluated, and the unreflected
//! sample drives the update. Mirroring needs no penalty weight (the fitness scale is
//! unknown: it is whatever the objective makes it), keeps the evaluated distribution
//! continuous, lets an optimum on a bound be approached from both sides, and every
//! candidate handed out lies inside the box.

use std::f64::consts::TAU;

use nalgebra::{DMatrix, SymmetricEigen};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{
    BestSoFar, Bounds, LearnError, Optimizer, OptimizerKind, OptimizerState, Settings, all_len,
    canonical_batch, ensure, score,
};

/// The batch asked and not yet told: the steps y_k = B D z_k (normalised units, without
/// σ) and the mirrored candidates handed out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Pending {
    steps: Vec<Vec<f64>>,
    candidates: Vec<Vec<f64>>,
}

/// CMA-ES state (strategy parameters, distribution, random stream, pending batch).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cma {
    separable: bool,
    bounds: Bounds,
    /// Indices of the parameters with `hi > lo`; the others stay at `lo`.
    free: Vec<usize>,
    lambda: usize,
    weights: Vec<f64>,
    mueff: f64,
    cs: f64,
    ds: f64,
    cc: f64,
    c1: f64,
    cmu: f64,
    chi_n: f64,
    eigen_gap: usize,
    rng: ChaCha8Rng,
    mean: Vec<f64>,
    sigma: f64,
    ps: Vec<f64>,
    pc: Vec<f64>,
    /// Full: n×n row-major C; separable: its diagonal.
    cov: Vec<f64>,
    /// Eigenvectors of C as columns, n×n row-major (unused when separable).
    basis: Vec<f64>,
    /// Square roots of C's eigenvalues (separable: of its diagonal).
    scales: Vec<f64>,
    last_eigen: usize,
    pending: Option<Pending>,
    best: BestSoFar,
    #[serde(with = "score::one")]
    population_best: f64,
    evaluations: usize,
    generations: usize,
    /// Start the distribution again after every this many evaluations (`None`: never).
    /// Absent from states written before restarts existed, which never restart.
    #[serde(default)]
    restart_every: Option<usize>,
    /// σ₀, for restarts.
    #[serde(default)]
    sigma0: f64,
}

/// Largest σ allowed, in range units: beyond a few ranges mirrored samples are uniform
/// in the box anyway, and the cap keeps the state finite on flat objectives.
const SIGMA_MAX: f64 = 1e3;
/// Largest condition number of C allowed (as in Hansen's reference code).
const CONDITION_MAX: f64 = 1e14;

impl Cma {
    /// Expects validated bounds and settings (see [`OptimizerState::new`]).
    pub(crate) fn new(
        bounds: &Bounds,
        settings: &Settings,
        separable: bool,
    ) -> Result<Self, LearnError> {
        let free: Vec<usize> = (0..bounds.dimension())
            .filter(|&i| bounds.range(i) > 0.0)
            .collect();
        if free.is_empty() {
            return Err(LearnError::NoFreeParameter);
        }
        let n = free.len();
        let nf = n as f64;
        // Tutorial, Table 1 (default strategy parameters).
        let lambda = settings
            .lambda
            .unwrap_or(4 + (3.0 * nf.ln()).floor() as usize);
        let mu = lambda / 2;
        let raw: Vec<f64> = (0..mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - ((i + 1) as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mueff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let cs = (mueff + 2.0) / (nf + mueff + 5.0);
        let ds = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let mut c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
        let mut cmu =
            (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
        if separable {
            // Ros & Hansen 2008: a diagonal C can learn (n + 1.5) / 3 times faster.
            let factor = ((nf + 1.5) / 3.0).max(1.0);
            c1 = (c1 * factor).min(1.0);
            cmu = (1.0 - c1).min(cmu * factor);
        }
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        // Tutorial B.2: decompose C every 1 / ((c1 + cμ) n 10) generations.
        let eigen_gap = ((1.0 / ((c1 + cmu) * nf * 10.0)).floor() as usize).max(1);
        let mean: Vec<f64> = free
            .iter()
            .map(|&i| (bounds.init[i] - bounds.lo[i]) / bounds.range(i))
            .collect();
        let cov = if separable { vec![1.0; n] } else { identity(n) };
        Ok(Self {
            separable,
            bounds: bounds.clone(),
            free,
            lambda,
            weights,
            mueff,
            cs,
            ds,
            cc,
            c1,
            cmu,
            chi_n,
            eigen_gap,
            rng: ChaCha8Rng::seed_from_u64(settings.seed),
            mean,
            sigma: settings.sigma0.unwrap_or(settings.init_spread),
            ps: vec![0.0; n],
            pc: vec![0.0; n],
            cov,
            basis: if separable { Vec::new() } else { identity(n) },
            scales: vec![1.0; n],
            last_eigen: 0,
            pending: None,
            best: BestSoFar::new(),
            population_best: f64::NEG_INFINITY,
            evaluations: 0,
            generations: 0,
            restart_every: settings.restart_every,
            sigma0: settings.sigma0.unwrap_or(settings.init_spread),
        })
    }

    /// A restart: the distribution as `new` made it (mean at INIT, σ₀, C = I, no
    /// evolution paths), with the random stream, the counters and the best so far
    /// carried on, so the next search is independent of the last one but not a copy.
    fn restart(&mut self) {
        let n = self.n();
        self.mean = self
            .free
            .iter()
            .map(|&i| (self.bounds.init[i] - self.bounds.lo[i]) / self.bounds.range(i))
            .collect();
        self.sigma = self.sigma0;
        self.ps = vec![0.0; n];
        self.pc = vec![0.0; n];
        self.cov = if self.separable {
            vec![1.0; n]
        } else {
            identity(n)
        };
        if !self.separable {
            self.basis = identity(n);
        }
        self.scales = vec![1.0; n];
        self.last_eigen = self.generations;
    }

    pub(crate) fn check(&self) -> Result<(), LearnError> {
        self.bounds.validate()?;
        let d = self.bounds.dimension();
        let n = self.free.len();
        ensure(
            n >= 1
                && self
                    .free
                    .iter()
                    .all(|&i| i < d && self.bounds.range(i) > 0.0),
            "free parameter index out of range",
        )?;
        ensure(
            self.lambda >= 2 && !self.weights.is_empty() && self.weights.len() <= self.lambda,
            "population and weights do not match",
        )?;
        let square = if self.separable { n } else { n * n };
        ensure(
            self.mean.len() == n
                && self.ps.len() == n
                && self.pc.len() == n
                && self.scales.len() == n
                && self.cov.len() == square
                && (self.separable || self.basis.len() == n * n),
            "distribution of the wrong dimension",
        )?;
        self.best.check(d)?;
        if let Some(p) = &self.pending {
            ensure(
                p.steps.len() == self.lambda
                    && p.candidates.len() == self.lambda
                    && all_len(&p.steps, n)
                    && all_len(&p.candidates, d),
                "pending samples of the wrong shape",
            )?;
        }
        Ok(())
    }

    /// Current step size σ (range units).
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Current mean, mapped into the box the way candidates are.
    pub fn mean(&self) -> Vec<f64> {
        self.to_candidate(&self.mean)
    }

    /// Samples per generation λ.
    pub fn lambda(&self) -> usize {
        self.lambda
    }

    fn n(&self) -> usize {
        self.free.len()
    }

    /// Mirrors normalised coordinates into the box and fills in the fixed parameters.
    fn to_candidate(&self, u: &[f64]) -> Vec<f64> {
        let mut x = self.bounds.lo.clone();
        for (k, &i) in self.free.iter().enumerate() {
            let t = mirror(u[k]).unwrap_or_else(|| {
                (self.bounds.init[i] - self.bounds.lo[i]) / self.bounds.range(i)
            });
            x[i] = self.bounds.lo[i] + t * self.bounds.range(i);
        }
        self.bounds.clamp(&mut x);
        x
    }

    /// y = B D z (separable: D z).
    fn step(&self, z: &[f64]) -> Vec<f64> {
        let n = self.n();
        if self.separable {
            return z.iter().zip(&self.scales).map(|(a, d)| a * d).collect();
        }
        let dz: Vec<f64> = z.iter().zip(&self.scales).map(|(a, d)| a * d).collect();
        (0..n)
            .map(|i| (0..n).map(|j| self.basis[i * n + j] * dz[j]).sum())
            .collect()
    }

    /// C^(−1/2) y = B D⁻¹ Bᵀ y (separable: D⁻¹ y).
    fn inv_sqrt_c(&self, y: &[f64]) -> Vec<f64> {
        let n = self.n();
        if self.separable {
            return y.iter().zip(&self.scales).map(|(a, d)| a / d).collect();
        }
        let bty: Vec<f64> = (0..n)
            .map(|j| (0..n).map(|i| self.basis[i * n + j] * y[i]).sum::<f64>() / self.scales[j])
            .collect();
        (0..n)
            .map(|i| (0..n).map(|j| self.basis[i * n + j] * bty[j]).sum())
            .collect()
    }

    /// Refreshes B and D from C (tutorial B.2), flooring eigenvalues so that the
    /// condition number stays below `CONDITION_MAX`.
    fn decompose(&mut self) {
        let n = self.n();
        if self.separable {
            let max = self.cov.iter().copied().fold(0.0, f64::max);
            let floor = (max / CONDITION_MAX).max(f64::MIN_POSITIVE);
            for (s, c) in self.scales.iter_mut().zip(&mut self.cov) {
                *c = c.max(floor);
                *s = c.sqrt();
            }
            return;
        }
        let c = DMatrix::from_fn(n, n, |i, j| {
            0.5 * (self.cov[i * n + j] + self.cov[j * n + i])
        });
        let eig = SymmetricEigen::new(c);
        let max = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
        let floor = (max / CONDITION_MAX).max(f64::MIN_POSITIVE);
        for j in 0..n {
            self.scales[j] = eig.eigenvalues[j].max(floor).sqrt();
            for i in 0..n {
                self.basis[i * n + j] = eig.eigenvectors[(i, j)];
            }
        }
        self.last_eigen = self.generations;
    }

    /// A non-finite C or path (it should not happen, but the objective is arbitrary)
    /// resets the shape of the distribution, keeping its mean.
    fn repair(&mut self) {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if finite(&self.cov) && finite(&self.ps) && finite(&self.pc) && finite(&self.mean) {
            return;
        }
        let n = self.n();
        self.cov = if self.separable {
            vec![1.0; n]
        } else {
            identity(n)
        };
        self.ps = vec![0.0; n];
        self.pc = vec![0.0; n];
        for (m, &i) in self.mean.iter_mut().zip(&self.free) {
            if !m.is_finite() {
                *m = (self.bounds.init[i] - self.bounds.lo[i]) / self.bounds.range(i);
            }
        }
        self.decompose();
    }
}

fn identity(n: usize) -> Vec<f64> {
    let mut m = vec![0.0; n * n];
    for i in 0..n {
        m[i * n + i] = 1.0;
    }
    m
}

/// Reflection into [0, 1] with period 2; `None` for a non-finite coordinate.
fn mirror(u: f64) -> Option<f64> {
    if !u.is_finite() {
        return None;
    }
    let t = u.rem_euclid(2.0);
    Some(if t > 1.0 { 2.0 - t } else { t })
}

/// Standard normal deviates by Box–Muller, written out so that the stream is fixed by
/// this code.
fn standard_normals(rng: &mut impl Rng, n: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(n + 1);
    while out.len() < n {
        let u1 = 1.0 - rng.random::<f64>(); // in (0, 1]: ln is finite
        let u2: f64 = rng.random();
        let r = (-2.0 * u1.ln()).sqrt();
        out.push(r * (TAU * u2).cos());
        out.push(r * (TAU * u2).sin());
    }
    out.truncate(n);
    out
}

impl Optimizer for Cma {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        if let Some(p) = &self.pending {
            return p.candidates.clone();
        }
        let n = self.n();
        let mut steps = Vec::with_capacity(self.lambda);
        let mut candidates = Vec::with_capacity(self.lambda);
        for _ in 0..self.lambda {
            let z = standard_normals(&mut self.rng, n);
            let y = self.step(&z);
            let u: Vec<f64> = self
                .mean
                .iter()
                .zip(&y)
                .map(|(m, yi)| m + self.sigma * yi)
                .collect();
            candidates.push(self.to_candidate(&u));
            steps.push(y);
        }
        self.pending = Some(Pending {
            steps,
            candidates: candidates.clone(),
        });
        candidates
    }

    fn tell(&mut self, fitness: &[f64]) {
        let Some(Pending { steps, candidates }) = self.pending.take() else {
            return;
        };
        let n = self.n();
        let f = canonical_batch(fitness, candidates.len());
        self.best.offer(&candidates, &f);
        self.population_best = f.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let before = self.evaluations;
        self.evaluations += candidates.len();
        self.generations += 1;
        if let Some(every) = self.restart_every
            && before / every != self.evaluations / every
        {
            // This batch ends a search; its samples do not update the next one.
            self.restart();
            return;
        }

        // Selection: stable descending sort, so equal fitnesses keep sampling order.
        let mut order: Vec<usize> = (0..steps.len()).collect();
        order.sort_by(|&a, &b| f[b].total_cmp(&f[a]));
        let selected: Vec<&[f64]> = order
            .iter()
            .take(self.weights.len())
            .map(|&k| steps[k].as_slice())
            .collect();
        // Tutorial eq. (41): y_w = Σ w_i y_{i:λ}; m ← m + σ y_w (c_m = 1).
        let mut yw = vec![0.0; n];
        for (w, y) in self.weights.iter().zip(&selected) {
            for i in 0..n {
                yw[i] += w * y[i];
            }
        }
        for (m, y) in self.mean.iter_mut().zip(&yw) {
            *m += self.sigma * y;
        }
        // Eq. (43): cumulation for σ.
        let cs_factor = (self.cs * (2.0 - self.cs) * self.mueff).sqrt();
        let white = self.inv_sqrt_c(&yw);
        for (p, w) in self.ps.iter_mut().zip(&white) {
            *p = (1.0 - self.cs) * *p + cs_factor * w;
        }
        let ps_norm = self.ps.iter().map(|v| v * v).sum::<f64>().sqrt();
        // h_σ stalls p_c while ‖p_σ‖ is large (tutorial, after eq. 45).
        let decay = 1.0 - (1.0 - self.cs).powf(2.0 * self.generations as f64);
        let hsig = ps_norm / decay.sqrt() < (1.4 + 2.0 / (n as f64 + 1.0)) * self.chi_n;
        let hsig_f = if hsig { 1.0 } else { 0.0 };
        // Eq. (45): cumulation for C.
        let cc_factor = (self.cc * (2.0 - self.cc) * self.mueff).sqrt();
        for (p, y) in self.pc.iter_mut().zip(&yw) {
            *p = (1.0 - self.cc) * *p + hsig_f * cc_factor * y;
        }
        // Eq. (47), positive weights only (Σ w = 1).
        let delta = (1.0 - hsig_f) * self.cc * (2.0 - self.cc);
        let keep = 1.0 - self.c1 - self.cmu + self.c1 * delta;
        if self.separable {
            for i in 0..n {
                let rank_mu: f64 = self
                    .weights
                    .iter()
                    .zip(&selected)
                    .map(|(w, y)| w * y[i] * y[i])
                    .sum();
                self.cov[i] =
                    keep * self.cov[i] + self.c1 * self.pc[i] * self.pc[i] + self.cmu * rank_mu;
            }
        } else {
            for i in 0..n {
                for j in 0..=i {
                    let rank_mu: f64 = self
                        .weights
                        .iter()
                        .zip(&selected)
                        .map(|(w, y)| w * y[i] * y[j])
                        .sum();
                    let v = keep * self.cov[i * n + j]
                        + self.c1 * self.pc[i] * self.pc[j]
                        + self.cmu * rank_mu;
                    self.cov[i * n + j] = v;
                    self.cov[j * n + i] = v;
                }
            }
        }
        // Eq. (44): step-size control; the exponent is capped at 1 as in Hansen's
        // reference code, against a blow-up after a lucky step.
        let exponent = ((self.cs / self.ds) * (ps_norm / self.chi_n - 1.0)).min(1.0);
        self.sigma = (self.sigma * exponent.exp()).min(SIGMA_MAX);
        if !(self.sigma.is_finite() && self.sigma > 0.0) {
            self.sigma = f64::MIN_POSITIVE;
        }
        self.repair();
        if self.separable || self.generations - self.last_eigen >= self.eigen_gap {
            self.decompose();
        }
    }

    fn best(&self) -> Option<(&[f64], f64)> {
        self.best.get()
    }

    fn population_best(&self) -> f64 {
        self.population_best
    }

    fn evaluations(&self) -> usize {
        self.evaluations
    }

    fn generations(&self) -> usize {
        self.generations
    }

    fn batch_size(&self) -> usize {
        self.lambda
    }

    fn kind(&self) -> OptimizerKind {
        if self.separable {
            OptimizerKind::SepCmaEs
        } else {
            OptimizerKind::CmaEs
        }
    }

    fn state(&self) -> OptimizerState {
        OptimizerState::Cma(self.clone())
    }
}
