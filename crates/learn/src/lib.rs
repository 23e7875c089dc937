//! Optimisers over a box-bounded parameter vector (thesis 5.2, appendix D): MGG + SPX,
//! CMA-ES, sep-CMA-ES and random search, and the deterministic, resumable driver.
//!
//! The optimisers know nothing of EventGraphs: they see a vector X inside
//! `[lo, hi]` and a fitness to maximise. A failed evaluation (NaN or -inf) ranks
//! below every real one; NaN is stored as -inf so that every state stays totally
//! ordered and serialisable.

pub mod cma;
pub mod driver;
/// Test functions (sphere, Rosenbrock, Rastrigin, ...) for the optimisers' tests and
/// benchmarks: only with the `testing` feature.
#[cfg(feature = "testing")]
pub mod functions;
pub mod mgg;
pub mod random;
pub mod spx;
pub mod stats;

mod score;

use std::fmt;
use std::str::FromStr;

use rand::Rng;
use serde::{Deserialize, Serialize};

pub use cma::Cma;
pub use driver::{
    Budget, GenerationReport, GenerationSummary, Learner, RunObserver, RunResult, run, run_learner,
    run_learners, run_many, run_seed,
};
pub use mgg::Mgg;
pub use random::RandomSearch;

/// The box the parameter vector lives in, and the hand-set starting point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    pub init: Vec<f64>,
}

impl Bounds {
    /// Checked constructor: equal lengths, at least one parameter, finite values,
    /// `lo <= init <= hi` for every parameter.
    pub fn new(lo: Vec<f64>, hi: Vec<f64>, init: Vec<f64>) -> Result<Self, LearnError> {
        let bounds = Self { lo, hi, init };
        bounds.validate()?;
        Ok(bounds)
    }

    /// What [`Bounds::new`] checks, for bounds built field by field.
    pub fn validate(&self) -> Result<(), LearnError> {
        let n = self.lo.len();
        if self.hi.len() != n || self.init.len() != n {
            return Err(LearnError::BoundsLength {
                lo: n,
                hi: self.hi.len(),
                init: self.init.len(),
            });
        }
        if n == 0 {
            return Err(LearnError::NothingToLearn);
        }
        for i in 0..n {
            let (lo, hi, init) = (self.lo[i], self.hi[i], self.init[i]);
            if !(lo.is_finite() && hi.is_finite() && init.is_finite()) {
                return Err(LearnError::NonFiniteBound { index: i });
            }
            if lo > hi {
                return Err(LearnError::InvertedBounds { index: i, lo, hi });
            }
            if init < lo || init > hi {
                return Err(LearnError::InitOutside {
                    index: i,
                    init,
                    lo,
                    hi,
                });
            }
        }
        Ok(())
    }

    /// Number of parameters.
    pub fn dimension(&self) -> usize {
        self.lo.len()
    }

    /// `hi - lo` of parameter `i`.
    pub fn range(&self, i: usize) -> f64 {
        self.hi[i] - self.lo[i]
    }

    /// Clamps every component into its interval (SPX children, Algorithm 19).
    pub fn clamp(&self, x: &mut [f64]) {
        for (i, v) in x.iter_mut().enumerate() {
            *v = v.clamp(self.lo[i], self.hi[i]);
        }
    }

    /// Whether `x` has the right length and lies inside the box.
    pub fn contains(&self, x: &[f64]) -> bool {
        x.len() == self.dimension()
            && x.iter()
                .enumerate()
                .all(|(i, &v)| v >= self.lo[i] && v <= self.hi[i])
    }

    /// The interval parameter `i` of the initial population is drawn from: INIT plus or
    /// minus `spread` times the range, clipped to the bounds (thesis D.2: hand-set values
    /// scattered with uniform noise).
    pub(crate) fn initial_interval(&self, i: usize, spread: f64) -> (f64, f64) {
        let half = spread * self.range(i);
        (
            (self.init[i] - half).max(self.lo[i]),
            (self.init[i] + half).min(self.hi[i]),
        )
    }

    /// One gene from the initial distribution; also the mutation's source (thesis D.2:
    /// mutants are "generated the same way as the initial population").
    pub(crate) fn sample_initial_gene(&self, i: usize, spread: f64, rng: &mut impl Rng) -> f64 {
        let (a, b) = self.initial_interval(i, spread);
        uniform(a, b, rng)
    }

    /// One whole individual from the initial distribution.
    pub(crate) fn sample_initial(&self, spread: f64, rng: &mut impl Rng) -> Vec<f64> {
        (0..self.dimension())
            .map(|i| self.sample_initial_gene(i, spread, rng))
            .collect()
    }

    /// A point uniform in the whole box (random search).
    pub(crate) fn sample_uniform(&self, rng: &mut impl Rng) -> Vec<f64> {
        (0..self.dimension())
            .map(|i| uniform(self.lo[i], self.hi[i], rng))
            .collect()
    }
}

/// Uniform in `[a, b]`, written out so that the stream of values is fixed by this code
/// and not by a library's choice of float sampling.
fn uniform(a: f64, b: f64, rng: &mut impl Rng) -> f64 {
    let u: f64 = rng.random();
    (a + u * (b - a)).clamp(a, b)
}

/// How MGG mutates a child (thesis D.2; docs/optimizers.md, "MGG, minimal generation gap").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MutationMode {
    /// With the mutation probability, the whole child is redrawn from the initial
    /// distribution (the thesis' reading).
    #[default]
    Individual,
    /// Each gene is redrawn from its initial distribution with the mutation probability.
    Gene,
}

impl MutationMode {
    pub fn name(self) -> &'static str {
        match self {
            Self::Individual => "individual",
            Self::Gene => "gene",
        }
    }
}

impl fmt::Display for MutationMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for MutationMode {
    type Err = LearnError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "individual" => Ok(Self::Individual),
            "gene" => Ok(Self::Gene),
            _ => Err(LearnError::UnknownMutationMode { name: s.to_owned() }),
        }
    }
}

/// Which optimiser to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OptimizerKind {
    /// The thesis' GA: minimal generation gap with simplex crossover (Algorithms 18, 19).
    MggSpx,
    /// CMA-ES with full covariance matrix (Hansen's tutorial).
    CmaEs,
    /// Separable CMA-ES, diagonal covariance (Ros & Hansen 2008).
    SepCmaEs,
    /// Uniform random search in the box: the floor.
    Random,
}

impl OptimizerKind {
    pub const ALL: [Self; 4] = [Self::MggSpx, Self::CmaEs, Self::SepCmaEs, Self::Random];

    /// The name the command line and the logs use.
    pub fn name(self) -> &'static str {
        match self {
            Self::MggSpx => "mgg-spx",
            Self::CmaEs => "cma-es",
            Self::SepCmaEs => "sep-cma-es",
            Self::Random => "random",
        }
    }
}

impl fmt::Display for OptimizerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for OptimizerKind {
    type Err = LearnError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let key = s.trim().to_ascii_lowercase().replace('_', "-");
        let kind = match key.as_str() {
            "mgg-spx" | "mgg" | "spx" | "ga" => Self::MggSpx,
            "cma-es" | "cmaes" | "cma" => Self::CmaEs,
            "sep-cma-es" | "sep-cmaes" | "sepcmaes" | "sep-cma" => Self::SepCmaEs,
            "random" | "random-search" => Self::Random,
            _ => {
                let suggestion = Self::ALL
                    .iter()
                    .map(|k| (strsim::normalized_damerau_levenshtein(&key, k.name()), *k))
                    .filter(|(sim, _)| *sim >= 0.6)
                    .max_by(|a, b| a.0.total_cmp(&b.0))
                    .map(|(_, k)| k.name().to_owned());
                return Err(LearnError::UnknownOptimizer {
                    name: s.to_owned(),
                    suggestion,
                });
            }
        };
        Ok(kind)
    }
}

/// The largest value of a count setting (`runs`, `population`, `children`, `lambda`,
/// `generations`, `evaluations`, `restart_every`), in a file's `learn { }` block and on
/// the command line alike (docs/language.md): far above any sensible learning, low
/// enough that a slip of the keyboard is caught before it allocates or runs for ever.
pub fn most(setting: &str) -> Option<usize> {
    match setting {
        "runs" | "worlds" => Some(10_000),
        "population" | "children" | "lambda" => Some(100_000),
        "generations" => Some(10_000_000),
        "evaluations" | "restart_every" => Some(1_000_000_000),
        _ => None,
    }
}

/// Most worker threads a command starts: more than this only adds scheduling.
pub const MAX_JOBS: usize = 1024;

/// Optimiser settings; the defaults are the thesis' (docs/optimizers.md, "MGG + SPX").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// MGG population size N_group; also random search's first batch.
    pub population: usize,
    /// Children per generation N_child; also random search's later batches.
    pub children: usize,
    /// Parents per SPX N_parent.
    pub parents: usize,
    /// Mutation probability (per child or per gene, see `mutation_mode`).
    pub mutation: f64,
    pub mutation_mode: MutationMode,
    /// Half-width of the initial distribution around INIT, as a fraction of the range
    /// (`Bounds::initial_interval`); CMA-ES' initial step size in the same unit.
    pub init_spread: f64,
    /// Seed of the optimiser's random stream; for the driver, the master seed.
    pub seed: u64,
    /// SPX expansion rate ε; `None` = √(parents + 1) (Higuchi et al. 2001).
    pub expansion: Option<f64>,
    /// CMA-ES population λ; `None` = 4 + ⌊3 ln n⌋.
    pub lambda: Option<usize>,
    /// CMA-ES initial step size σ₀ as a fraction of the range; `None` = `init_spread`.
    pub sigma0: Option<f64>,
    /// CMA-ES restarts: after every this many evaluations the search distribution starts
    /// again from the initial one (the best so far is kept), so that one run is the best
    /// of several independent searches; `None` = never.
    pub restart_every: Option<usize>,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            population: 20,
            children: 8,
            parents: 11,
            mutation: 0.01,
            mutation_mode: MutationMode::Individual,
            init_spread: 0.25,
            seed: 0,
            expansion: None,
            lambda: None,
            sigma0: None,
            restart_every: None,
        }
    }
}

impl Settings {
    /// The settings an optimiser of `kind` needs are usable.
    pub fn validate(&self, kind: OptimizerKind) -> Result<(), LearnError> {
        let bad =
            |name: &'static str, reason: &'static str| Err(LearnError::BadSetting { name, reason });
        if !(self.init_spread.is_finite() && self.init_spread > 0.0) {
            return bad("init-spread", "must be a positive number");
        }
        match kind {
            OptimizerKind::MggSpx => {
                if self.parents < 2 {
                    return bad("parents", "SPX needs at least 2 parents");
                }
                if self.population < self.parents {
                    return bad("population", "must be at least the number of parents");
                }
                if self.children == 0 {
                    return bad("children", "must be at least 1");
                }
                if !(0.0..=1.0).contains(&self.mutation) {
                    return bad("mutation", "must be a probability in [0, 1]");
                }
                if let Some(e) = self.expansion
                    && !(e.is_finite() && e > 0.0)
                {
                    return bad("expansion", "must be a positive number");
                }
            }
            OptimizerKind::CmaEs | OptimizerKind::SepCmaEs => {
                if let Some(l) = self.lambda
                    && l < 2
                {
                    return bad("lambda", "CMA-ES needs at least 2 samples per generation");
                }
                if let Some(s) = self.sigma0
                    && !(s.is_finite() && s > 0.0)
                {
                    return bad("sigma0", "must be a positive number");
                }
                if self.restart_every == Some(0) {
                    return bad("restart-every", "must be at least 1 evaluation");
                }
            }
            OptimizerKind::Random => {
                if self.population == 0 || self.children == 0 {
                    return bad("population", "batch sizes must be at least 1");
                }
            }
        }
        Ok(())
    }
}

/// What can go wrong when setting up an optimiser. Messages follow the diagnostics
/// style: lower-case, no final period.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LearnError {
    #[error("there is nothing to learn: the parameter vector is empty")]
    NothingToLearn,
    #[error("bounds of different lengths: lo has {lo}, hi {hi}, init {init}")]
    BoundsLength { lo: usize, hi: usize, init: usize },
    #[error("parameter {index} has a bound or initial value that is not a finite number")]
    NonFiniteBound { index: usize },
    #[error("parameter {index} has its lower bound {lo} above its upper bound {hi}")]
    InvertedBounds { index: usize, lo: f64, hi: f64 },
    #[error("parameter {index} starts at {init}, outside its bounds [{lo}, {hi}]")]
    InitOutside {
        index: usize,
        init: f64,
        lo: f64,
        hi: f64,
    },
    #[error("every parameter has equal lower and upper bounds: CMA-ES has nothing to adapt")]
    NoFreeParameter,
    #[error("setting `{name}` {reason}")]
    BadSetting {
        name: &'static str,
        reason: &'static str,
    },
    #[error("unknown optimiser `{name}`{}", suggestion.as_ref().map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default())]
    UnknownOptimizer {
        name: String,
        suggestion: Option<String>,
    },
    #[error("unknown mutation mode `{name}` (expected `individual` or `gene`)")]
    UnknownMutationMode { name: String },
    #[error("inconsistent optimiser state: {what}")]
    CorruptState { what: &'static str },
}

/// Shorthand for the consistency checks of deserialised states.
pub(crate) fn ensure(ok: bool, what: &'static str) -> Result<(), LearnError> {
    if ok {
        Ok(())
    } else {
        Err(LearnError::CorruptState { what })
    }
}

/// Every vector has length `n`.
pub(crate) fn all_len(vs: &[Vec<f64>], n: usize) -> bool {
    vs.iter().all(|v| v.len() == n)
}

/// An optimiser in ask/tell form. Higher fitness is better (we maximise). A failed
/// evaluation is NaN or -inf and ranks below every real one.
pub trait Optimizer: Send {
    /// The next batch of candidates to evaluate (each inside the bounds). Asking again
    /// before telling returns the same batch.
    fn ask(&mut self) -> Vec<Vec<f64>>;
    /// Fitnesses of the last batch, same order. Missing entries count as failed,
    /// surplus ones are ignored; a tell without a pending batch does nothing.
    fn tell(&mut self, fitness: &[f64]);
    /// Best candidate seen so far and its fitness.
    fn best(&self) -> Option<(&[f64], f64)>;
    /// Best fitness in the current population (the thesis' learning-curve quantity);
    /// -inf before the first tell.
    fn population_best(&self) -> f64;
    fn evaluations(&self) -> usize;
    /// Batches told so far; the batch just told is generation `generations() - 1`
    /// (generation 0 is the initial population).
    fn generations(&self) -> usize;
    /// Size of the batch the next `ask` returns.
    fn batch_size(&self) -> usize;
    fn kind(&self) -> OptimizerKind;
    /// A serialisable copy of the whole state, random stream included: resuming from
    /// it continues bit-identically.
    fn state(&self) -> OptimizerState;
}

/// Every optimiser's state, as one serialisable value (checkpoints).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
// One value per run, held while it runs and written to its checkpoints: boxing the
// larger variants would save nothing that matters.
#[allow(clippy::large_enum_variant)]
pub enum OptimizerState {
    MggSpx(Mgg),
    Cma(Cma),
    Random(RandomSearch),
}

impl OptimizerState {
    /// A fresh optimiser of `kind` seeded with `settings.seed`.
    pub fn new(
        kind: OptimizerKind,
        bounds: &Bounds,
        settings: &Settings,
    ) -> Result<Self, LearnError> {
        bounds.validate()?;
        settings.validate(kind)?;
        Ok(match kind {
            OptimizerKind::MggSpx => Self::MggSpx(Mgg::new(bounds, settings)),
            OptimizerKind::CmaEs => Self::Cma(Cma::new(bounds, settings, false)?),
            OptimizerKind::SepCmaEs => Self::Cma(Cma::new(bounds, settings, true)?),
            OptimizerKind::Random => Self::Random(RandomSearch::new(bounds, settings)),
        })
    }

    /// Checks the invariants the optimisers rely on (lengths, indices), so that a
    /// state read from a damaged or hand-edited checkpoint is an error, not a panic.
    pub fn check(&self) -> Result<(), LearnError> {
        match self {
            Self::MggSpx(o) => o.check(),
            Self::Cma(o) => o.check(),
            Self::Random(o) => o.check(),
        }
    }

    fn inner(&self) -> &dyn Optimizer {
        match self {
            Self::MggSpx(o) => o,
            Self::Cma(o) => o,
            Self::Random(o) => o,
        }
    }

    fn inner_mut(&mut self) -> &mut dyn Optimizer {
        match self {
            Self::MggSpx(o) => o,
            Self::Cma(o) => o,
            Self::Random(o) => o,
        }
    }
}

impl Optimizer for OptimizerState {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        self.inner_mut().ask()
    }
    fn tell(&mut self, fitness: &[f64]) {
        self.inner_mut().tell(fitness);
    }
    fn best(&self) -> Option<(&[f64], f64)> {
        self.inner().best()
    }
    fn population_best(&self) -> f64 {
        self.inner().population_best()
    }
    fn evaluations(&self) -> usize {
        self.inner().evaluations()
    }
    fn generations(&self) -> usize {
        self.inner().generations()
    }
    fn batch_size(&self) -> usize {
        self.inner().batch_size()
    }
    fn kind(&self) -> OptimizerKind {
        self.inner().kind()
    }
    fn state(&self) -> OptimizerState {
        self.clone()
    }
}

/// A fresh optimiser of `kind`, seeded with `settings.seed`.
pub fn make_optimizer(
    kind: OptimizerKind,
    bounds: &Bounds,
    settings: &Settings,
) -> Result<Box<dyn Optimizer>, LearnError> {
    Ok(Box::new(OptimizerState::new(kind, bounds, settings)?))
}

/// Failed evaluations (NaN) become -inf, so fitnesses are totally ordered and a failure
/// ranks below every real value.
pub(crate) fn canonical_fitness(f: f64) -> f64 {
    if f.is_nan() { f64::NEG_INFINITY } else { f }
}

/// The told batch, padded with failures or cut to the batch size.
pub(crate) fn canonical_batch(fitness: &[f64], len: usize) -> Vec<f64> {
    (0..len)
        .map(|i| {
            fitness
                .get(i)
                .copied()
                .map_or(f64::NEG_INFINITY, canonical_fitness)
        })
        .collect()
}

/// Best-so-far bookkeeping shared by the optimisers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct BestSoFar {
    x: Option<Vec<f64>>,
    #[serde(with = "score::one")]
    fitness: f64,
}

impl BestSoFar {
    pub(crate) fn new() -> Self {
        Self {
            x: None,
            fitness: f64::NEG_INFINITY,
        }
    }

    /// Offers a told batch; the first strictly better candidate wins ties.
    pub(crate) fn offer(&mut self, batch: &[Vec<f64>], fitness: &[f64]) {
        for (x, &f) in batch.iter().zip(fitness) {
            if self.x.is_none() || f > self.fitness {
                self.x = Some(x.clone());
                self.fitness = f;
            }
        }
    }

    pub(crate) fn get(&self) -> Option<(&[f64], f64)> {
        self.x.as_deref().map(|x| (x, self.fitness))
    }

    pub(crate) fn check(&self, n: usize) -> Result<(), LearnError> {
        ensure(
            self.x.as_ref().is_none_or(|x| x.len() == n),
            "best candidate of the wrong length",
        )
    }
}
