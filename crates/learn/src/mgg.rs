//! Minimal generation gap with simplex crossover (Algorithm 18; Sato, Ono, Kobayashi
//! 1997, with Higuchi et al.'s adjustment for SPX).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::spx::{default_expansion, spx_child};
use super::{
    BestSoFar, Bounds, LearnError, MutationMode, Optimizer, OptimizerKind, OptimizerState,
    Settings, all_len, canonical_batch, ensure, score,
};

/// The batch asked and not yet told.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
enum Pending {
    None,
    /// Generation 0: the initial population itself.
    Initial,
    /// A generation's children and the population indices of their parents.
    Children {
        parents: Vec<usize>,
        children: Vec<Vec<f64>>,
    },
}

/// MGG + SPX state: population, fitnesses, random stream, pending batch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mgg {
    bounds: Bounds,
    children: usize,
    parents: usize,
    mutation: f64,
    mutation_mode: MutationMode,
    init_spread: f64,
    expansion: f64,
    rng: ChaCha8Rng,
    population: Vec<Vec<f64>>,
    #[serde(with = "score::many")]
    fitness: Vec<f64>,
    pending: Pending,
    best: BestSoFar,
    evaluations: usize,
    generations: usize,
}

impl Mgg {
    /// Expects validated bounds and settings (see [`OptimizerState::new`]).
    pub(crate) fn new(bounds: &Bounds, settings: &Settings) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
        // Algorithm 18, first loop: N_group individuals scattered around INIT.
        let population: Vec<Vec<f64>> = (0..settings.population)
            .map(|_| bounds.sample_initial(settings.init_spread, &mut rng))
            .collect();
        Self {
            bounds: bounds.clone(),
            children: settings.children,
            parents: settings.parents,
            mutation: settings.mutation,
            mutation_mode: settings.mutation_mode,
            init_spread: settings.init_spread,
            expansion: settings
                .expansion
                .unwrap_or_else(|| default_expansion(settings.parents)),
            rng,
            fitness: vec![f64::NEG_INFINITY; population.len()],
            population,
            pending: Pending::None,
            best: BestSoFar::new(),
            evaluations: 0,
            generations: 0,
        }
    }

    pub(crate) fn check(&self) -> Result<(), LearnError> {
        self.bounds.validate()?;
        let n = self.bounds.dimension();
        let size = self.population.len();
        ensure(
            size >= self.parents && self.parents >= 2,
            "too few individuals",
        )?;
        ensure(self.children >= 1, "no children per generation")?;
        ensure(
            self.fitness.len() == size,
            "fitnesses do not match the population",
        )?;
        ensure(
            all_len(&self.population, n),
            "individual of the wrong length",
        )?;
        self.best.check(n)?;
        if let Pending::Children { parents, children } = &self.pending {
            ensure(
                parents.len() >= 2 && parents.iter().all(|&p| p < size),
                "parent index out of range",
            )?;
            ensure(
                children.len() == self.children && all_len(children, n),
                "pending children of the wrong shape",
            )?;
        }
        Ok(())
    }

    /// The current population (after the last tell).
    pub fn population(&self) -> &[Vec<f64>] {
        &self.population
    }

    /// The current population's fitnesses (-inf before generation 0 is told).
    pub fn fitness(&self) -> &[f64] {
        &self.fitness
    }

    /// SPX expansion rate in use.
    pub fn expansion(&self) -> f64 {
        self.expansion
    }

    /// `count` distinct indices of `0..n` in draw order (partial Fisher-Yates).
    fn draw_without_replacement(&mut self, n: usize, count: usize) -> Vec<usize> {
        let mut pool: Vec<usize> = (0..n).collect();
        for i in 0..count.min(n) {
            let j = self.rng.random_range(i..n);
            pool.swap(i, j);
        }
        pool.truncate(count.min(n));
        pool
    }

    fn make_children(&mut self) -> (Vec<usize>, Vec<Vec<f64>>) {
        let parents = self.draw_without_replacement(self.population.len(), self.parents);
        let mut children = Vec::with_capacity(self.children);
        for _ in 0..self.children {
            let refs: Vec<&[f64]> = parents
                .iter()
                .map(|&i| self.population[i].as_slice())
                .collect();
            let mut child = spx_child(&refs, self.expansion, &mut self.rng);
            self.bounds.clamp(&mut child);
            self.mutate(&mut child);
            children.push(child);
        }
        (parents, children)
    }

    /// Thesis D.2: a mutant is generated the same way as the initial population.
    fn mutate(&mut self, child: &mut [f64]) {
        match self.mutation_mode {
            MutationMode::Individual => {
                if self.rng.random::<f64>() < self.mutation {
                    let fresh = self.bounds.sample_initial(self.init_spread, &mut self.rng);
                    child.copy_from_slice(&fresh);
                }
            }
            MutationMode::Gene => {
                for (i, gene) in child.iter_mut().enumerate() {
                    if self.rng.random::<f64>() < self.mutation {
                        *gene = self
                            .bounds
                            .sample_initial_gene(i, self.init_spread, &mut self.rng);
                    }
                }
            }
        }
    }

    /// Algorithm 18, survivor selection: 2 of the parents, drawn without replacement,
    /// are replaced by the best of {children ∪ those 2} and one more chosen from the
    /// rest by rank-based roulette.
    fn replace(&mut self, parents: &[usize], children: Vec<Vec<f64>>, fitness: &[f64]) {
        let picks = self.draw_without_replacement(parents.len(), 2);
        let slots: Vec<usize> = picks.iter().map(|&p| parents[p]).collect();
        // The family: the selected parents first, then the children.
        let mut family: Vec<(Vec<f64>, f64)> = slots
            .iter()
            .map(|&s| (self.population[s].clone(), self.fitness[s]))
            .collect();
        family.extend(children.into_iter().zip(fitness.iter().copied()));
        // Stable descending sort: among equals the earlier family member ranks higher.
        let mut order: Vec<usize> = (0..family.len()).collect();
        order.sort_by(|&a, &b| family[b].1.total_cmp(&family[a].1));
        let mut chosen = vec![order[0]];
        if slots.len() > 1 {
            // Linear ranking over the rest: rank r (1 = best) has weight K − r + 1.
            let rest = &order[1..];
            let k = rest.len();
            let total = (k * (k + 1) / 2) as f64;
            let mut ticket = self.rng.random::<f64>() * total;
            let mut pick = rest[k - 1];
            for (r, &member) in rest.iter().enumerate() {
                let weight = (k - r) as f64;
                if ticket < weight {
                    pick = member;
                    break;
                }
                ticket -= weight;
            }
            chosen.push(pick);
        }
        for (&slot, &member) in slots.iter().zip(&chosen) {
            self.population[slot] = family[member].0.clone();
            self.fitness[slot] = family[member].1;
        }
    }
}

/// The size of MGG's batch after `generations` told: the initial population of
/// `population`, then a generation's `children`.
pub(crate) fn batch_size(generations: usize, population: usize, children: usize) -> usize {
    if generations == 0 {
        population
    } else {
        children
    }
}

impl Optimizer for Mgg {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        match &self.pending {
            Pending::Initial => return self.population.clone(),
            Pending::Children { children, .. } => return children.clone(),
            Pending::None => {}
        }
        if self.generations == 0 {
            self.pending = Pending::Initial;
            return self.population.clone();
        }
        let (parents, children) = self.make_children();
        let batch = children.clone();
        self.pending = Pending::Children { parents, children };
        batch
    }

    fn tell(&mut self, fitness: &[f64]) {
        match std::mem::replace(&mut self.pending, Pending::None) {
            Pending::None => {}
            Pending::Initial => {
                self.fitness = canonical_batch(fitness, self.population.len());
                self.best.offer(&self.population, &self.fitness);
                self.evaluations += self.population.len();
                self.generations += 1;
            }
            Pending::Children { parents, children } => {
                let fitness = canonical_batch(fitness, children.len());
                self.best.offer(&children, &fitness);
                self.evaluations += children.len();
                self.generations += 1;
                self.replace(&parents, children, &fitness);
            }
        }
    }

    fn best(&self) -> Option<(&[f64], f64)> {
        self.best.get()
    }

    fn population_best(&self) -> f64 {
        self.fitness
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    fn evaluations(&self) -> usize {
        self.evaluations
    }

    fn generations(&self) -> usize {
        self.generations
    }

    fn batch_size(&self) -> usize {
        batch_size(self.generations, self.population.len(), self.children)
    }

    fn kind(&self) -> OptimizerKind {
        OptimizerKind::MggSpx
    }

    fn state(&self) -> OptimizerState {
        OptimizerState::MggSpx(self.clone())
    }
}
