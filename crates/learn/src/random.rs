//! Uniform random search in the box: the floor every optimiser must beat.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::mgg;
use super::{
    BestSoFar, Bounds, LearnError, Optimizer, OptimizerKind, OptimizerState, Settings, all_len,
    canonical_batch, ensure,
};

/// Random search state. Its batches have MGG's sizes (`population` first, then
/// `children`), so both spend the same evaluations per generation; its "population"
/// is everything seen, so its population best is the best so far.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RandomSearch {
    bounds: Bounds,
    first_batch: usize,
    batch: usize,
    rng: ChaCha8Rng,
    pending: Option<Vec<Vec<f64>>>,
    best: BestSoFar,
    evaluations: usize,
    generations: usize,
}

impl RandomSearch {
    pub(crate) fn new(bounds: &Bounds, settings: &Settings) -> Self {
        Self {
            bounds: bounds.clone(),
            first_batch: settings.population,
            batch: settings.children,
            rng: ChaCha8Rng::seed_from_u64(settings.seed),
            pending: None,
            best: BestSoFar::new(),
            evaluations: 0,
            generations: 0,
        }
    }
}

impl RandomSearch {
    pub(crate) fn check(&self) -> Result<(), LearnError> {
        self.bounds.validate()?;
        let n = self.bounds.dimension();
        ensure(self.first_batch >= 1 && self.batch >= 1, "empty batches")?;
        self.best.check(n)?;
        ensure(
            self.pending.as_ref().is_none_or(|p| all_len(p, n)),
            "pending candidate of the wrong length",
        )
    }
}

impl Optimizer for RandomSearch {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        if let Some(batch) = &self.pending {
            return batch.clone();
        }
        let n = self.batch_size();
        let batch: Vec<Vec<f64>> = (0..n)
            .map(|_| self.bounds.sample_uniform(&mut self.rng))
            .collect();
        self.pending = Some(batch.clone());
        batch
    }

    fn tell(&mut self, fitness: &[f64]) {
        if let Some(batch) = self.pending.take() {
            let fitness = canonical_batch(fitness, batch.len());
            self.best.offer(&batch, &fitness);
            self.evaluations += batch.len();
            self.generations += 1;
        }
    }

    fn best(&self) -> Option<(&[f64], f64)> {
        self.best.get()
    }

    fn population_best(&self) -> f64 {
        self.best.get().map_or(f64::NEG_INFINITY, |(_, f)| f)
    }

    fn evaluations(&self) -> usize {
        self.evaluations
    }

    fn generations(&self) -> usize {
        self.generations
    }

    fn batch_size(&self) -> usize {
        mgg::batch_size(self.generations, self.first_batch, self.batch)
    }

    fn kind(&self) -> OptimizerKind {
        OptimizerKind::Random
    }

    fn state(&self) -> OptimizerState {
        OptimizerState::Random(self.clone())
    }
}
