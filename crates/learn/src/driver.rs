//! The learning driver: runs an optimiser generation by generation, evaluates each
//! batch in parallel, reports every generation, checkpoints and resumes, and runs
//! several independent runs in parallel with seeds derived from one master seed.
//!
//! Results are bit-identical whatever the thread count: the optimiser is sequential,
//! a batch's fitnesses are collected in candidate order, and each candidate's fitness
//! depends only on the candidate.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{Bounds, LearnError, Optimizer, OptimizerKind, OptimizerState, Settings, score};

/// When a run stops.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Budget {
    /// Generations after generation 0: `Generations(400)` evaluates generations
    /// 0..=400 (for MGG 20 + 400 × 8 = 3,220 evaluations, thesis 5.4).
    Generations(usize),
    /// Evaluations: whole batches only, never more than this many.
    Evaluations(usize),
}

impl std::fmt::Display for Budget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Generations(g) => write!(f, "{g} generations"),
            Self::Evaluations(e) => write!(f, "{e} evaluations"),
        }
    }
}

/// What the observer sees after each generation: enough to redraw a learning curve and
/// to log every evaluation (run, generation, fitness, parameters). Handed to the
/// observer and not kept: what a checkpoint or a result holds of a generation is its
/// [`GenerationSummary`].
#[derive(Clone, Debug, PartialEq)]
pub struct GenerationReport {
    pub run: usize,
    /// 0 for the initial batch.
    pub generation: usize,
    /// Evaluations so far, this generation's included.
    pub evaluations: usize,
    pub population_best: f64,
    /// Best fitness so far.
    pub best: f64,
    /// The batch evaluated in this generation, and its fitnesses in the same order.
    pub candidates: Vec<Vec<f64>>,
    pub fitness: Vec<f64>,
}

/// One point of a learning curve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationSummary {
    pub generation: usize,
    pub evaluations: usize,
    #[serde(with = "score::one")]
    pub population_best: f64,
    #[serde(with = "score::one")]
    pub best: f64,
}

/// The outcome of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    pub run: usize,
    pub seed: u64,
    pub history: Vec<GenerationSummary>,
    pub best_x: Vec<f64>,
    #[serde(with = "score::one")]
    pub best_fitness: f64,
    pub evaluations: usize,
}

/// The seed of run `run`: output number `run + 1` of a SplitMix64 generator seeded with
/// `master` (Steele, Lea, Flood 2014). Consecutive runs get decorrelated seeds, and run
/// r's seed does not depend on how many runs there are.
pub fn run_seed(master: u64, run: usize) -> u64 {
    const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut z = master.wrapping_add(GAMMA.wrapping_mul(run as u64 + 1));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// One run in progress: its index, seed, optimiser state and curve so far. Serialise it
/// after a generation to checkpoint; deserialise it and call [`run_learner`] to resume.
/// Deserialising checks the state's consistency ([`OptimizerState::check`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(try_from = "LearnerRepr")]
pub struct Learner {
    run: usize,
    seed: u64,
    optimizer: OptimizerState,
    history: Vec<GenerationSummary>,
}

/// `Learner` as read, before its consistency is checked.
#[derive(Deserialize)]
struct LearnerRepr {
    run: usize,
    seed: u64,
    optimizer: OptimizerState,
    history: Vec<GenerationSummary>,
}

impl TryFrom<LearnerRepr> for Learner {
    type Error = LearnError;
    fn try_from(r: LearnerRepr) -> Result<Self, LearnError> {
        r.optimizer.check()?;
        Ok(Self {
            run: r.run,
            seed: r.seed,
            optimizer: r.optimizer,
            history: r.history,
        })
    }
}

impl Learner {
    /// Run `run` of an experiment whose master seed is `settings.seed`.
    pub fn new(
        kind: OptimizerKind,
        bounds: &Bounds,
        settings: &Settings,
        run: usize,
    ) -> Result<Self, LearnError> {
        let seed = run_seed(settings.seed, run);
        let per_run = Settings {
            seed,
            ..settings.clone()
        };
        Ok(Self {
            run,
            seed,
            optimizer: OptimizerState::new(kind, bounds, &per_run)?,
            history: Vec::new(),
        })
    }

    pub fn run(&self) -> usize {
        self.run
    }

    pub fn seed(&self) -> u64 {
        self.seed
    }

    pub fn optimizer(&self) -> &OptimizerState {
        &self.optimizer
    }

    pub fn history(&self) -> &[GenerationSummary] {
        &self.history
    }

    /// Whether the budget leaves room for another generation.
    pub fn has_budget(&self, budget: Budget) -> bool {
        match budget {
            Budget::Generations(g) => self.optimizer.generations() <= g,
            Budget::Evaluations(e) => {
                self.optimizer.evaluations() + self.optimizer.batch_size() <= e
            }
        }
    }

    /// One generation: ask, evaluate the batch in parallel (rayon), tell.
    pub fn step<E>(&mut self, evaluate: &E) -> GenerationReport
    where
        E: Fn(&[f64]) -> f64 + Sync,
    {
        let candidates = self.optimizer.ask();
        let fitness: Vec<f64> = candidates.par_iter().map(|x| evaluate(x)).collect();
        self.optimizer.tell(&fitness);
        let summary = GenerationSummary {
            generation: self.optimizer.generations().saturating_sub(1),
            evaluations: self.optimizer.evaluations(),
            population_best: self.optimizer.population_best(),
            best: self.optimizer.best().map_or(f64::NEG_INFINITY, |(_, f)| f),
        };
        self.history.push(summary);
        GenerationReport {
            run: self.run,
            generation: summary.generation,
            evaluations: summary.evaluations,
            population_best: summary.population_best,
            best: summary.best,
            candidates,
            fitness,
        }
    }

    /// The result so far.
    pub fn result(&self) -> RunResult {
        let (best_x, best_fitness) = self
            .optimizer
            .best()
            .map_or((Vec::new(), f64::NEG_INFINITY), |(x, f)| (x.to_vec(), f));
        RunResult {
            run: self.run,
            seed: self.seed,
            history: self.history.clone(),
            best_x,
            best_fitness,
            evaluations: self.optimizer.evaluations(),
        }
    }
}

/// Watches one run generation by generation, and may stop it between generations (an
/// interruption, an error elsewhere): the learner it leaves behind can be resumed.
/// A closure `FnMut(&GenerationReport, &Learner)` is an observer that never stops a run.
pub trait RunObserver {
    /// Before each generation the budget allows: `false` stops the run there.
    fn proceed(&mut self, _learner: &Learner) -> bool {
        true
    }
    /// After each generation, with its report and the learner (which it may serialise
    /// as a checkpoint).
    fn generation(&mut self, report: &GenerationReport, learner: &Learner);
    /// Once, when the run stops: its budget spent, or stopped by [`Self::proceed`].
    fn end(&mut self, _learner: &Learner) {}
}

impl<F: FnMut(&GenerationReport, &Learner)> RunObserver for F {
    fn generation(&mut self, report: &GenerationReport, learner: &Learner) {
        self(report, learner)
    }
}

/// The observer that watches nothing.
impl RunObserver for () {
    fn generation(&mut self, _report: &GenerationReport, _learner: &Learner) {}
}

/// Runs (or resumes) `learner` until the budget is spent or the observer stops it.
pub fn run_learner<E, O>(
    learner: &mut Learner,
    budget: Budget,
    evaluate: E,
    mut observer: O,
) -> RunResult
where
    E: Fn(&[f64]) -> f64 + Sync,
    O: RunObserver,
{
    while learner.has_budget(budget) && observer.proceed(learner) {
        let report = learner.step(&evaluate);
        observer.generation(&report, learner);
    }
    observer.end(learner);
    learner.result()
}

/// Runs (or resumes) every learner in parallel (rayon), each watched by its own
/// observer (`observers[i]` watches `learners[i]`); results in the learners' order.
/// This is the one parallel loop over runs: an experiment's runs are independent, so
/// how they are scheduled changes nothing but the order the observers are called in.
pub fn run_learners<E, O>(
    learners: &mut [Learner],
    budget: Budget,
    evaluate: E,
    observers: Vec<O>,
) -> Vec<RunResult>
where
    E: Fn(&[f64]) -> f64 + Sync,
    O: RunObserver + Send,
{
    assert_eq!(learners.len(), observers.len(), "one observer per learner");
    learners
        .par_iter_mut()
        .zip(observers)
        .map(|(learner, observer)| run_learner(learner, budget, &evaluate, observer))
        .collect()
}

/// One run (run index 0 of master seed `settings.seed`).
pub fn run<E, O>(
    kind: OptimizerKind,
    bounds: &Bounds,
    settings: &Settings,
    budget: Budget,
    evaluate: E,
    mut observer: O,
) -> Result<RunResult, LearnError>
where
    E: Fn(&[f64]) -> f64 + Sync,
    O: FnMut(&GenerationReport),
{
    let mut learner = Learner::new(kind, bounds, settings, 0)?;
    Ok(run_learner(
        &mut learner,
        budget,
        evaluate,
        |r: &GenerationReport, _: &Learner| observer(r),
    ))
}

/// `runs` independent runs in parallel, run r seeded with [`run_seed`]`(settings.seed,
/// r)`; results in run order. The observer may be called from several threads at once
/// (reports of different runs interleave; each report's content is deterministic).
pub fn run_many<E, O>(
    kind: OptimizerKind,
    bounds: &Bounds,
    settings: &Settings,
    budget: Budget,
    runs: usize,
    evaluate: E,
    observer: O,
) -> Result<Vec<RunResult>, LearnError>
where
    E: Fn(&[f64]) -> f64 + Sync,
    O: Fn(&GenerationReport) + Sync,
{
    let mut learners = (0..runs)
        .map(|r| Learner::new(kind, bounds, settings, r))
        .collect::<Result<Vec<_>, _>>()?;
    let observer = &observer;
    let observers = vec![move |r: &GenerationReport, _: &Learner| observer(r); runs];
    Ok(run_learners(&mut learners, budget, evaluate, observers))
}
