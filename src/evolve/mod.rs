//! Structure learning (`egc evolve`): a search over graph structures whose inner loop
//! is the learner. Two timescales, as in EANT2 (Kassahun & Sommer 2005): structural
//! mutations on the slow one, and for each structure a parameter search (the plan's
//! optimiser, CMA-ES by default) seeded from its parent's tuned values; with NEAT's
//! ideas (Stanley & Miikkulainen 2002) where they help: innovation numbers for nodes
//! and edges, niches that protect a new structure until its values are tuned, and
//! growth from the given graph rather than from scratch ([`niche`]).
//!
//! A run starts from the given graph and tunes it with half of its evaluations; the
//! other half is shared equally by the `structures` mutated structures that follow
//! ([`Plan::allotted`]; what a structure leaves unspent goes to the next). Each next
//! structure is a mutation ([`mutation`]) of a parent chosen by [`niche`], written with
//! the parent's best values as its INITs, so that its search starts where the parent's
//! ended; a new node starts with no torque (peak 0), so the child's search starts at its
//! parent's best motion. Every candidate structure passes the checker before it is simulated; one
//! that does not is recorded as rejected and never evaluated.
//!
//! The directory holds `input.egraph` and `settings.json` (the [`Plan`]), `.lock`,
//! `runs/run-NN.json` (each run's checkpoint, [`RunState`]) and `runs/run-NN.evals.csv`
//! (its log: structure, generation, fitness), and the results ([`results`]):
//! `lineage.csv`, `curve.csv`, `curve.svg`, `best.egraph`, `best.dot` and
//! `summary.json`. Each checkpoint is stamped with what its run was grown from, as a
//! learning run's is ([`experiment::Stamp`]).
//!
//! A run depends only on the plan and its index, so the runs can also be grown one by
//! one as shards, on other machines, and merged ([`shard`]): the results are those of
//! one evolution of all runs.

mod facts;
mod lineage;
mod messages;
pub mod mutation;
pub mod niche;
mod results;
mod run;
mod shard;

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::experiment::{self, Error};
use crate::learn::Budget;

pub use facts::Facts;
pub use messages::Asked;
pub use mutation::Mutation;
pub use results::{EvolveOutcome, EvolveStats, EvolveSummary};
pub use run::{CurvePoint, Run, RunState, Status, Structure};
pub use shard::EvolveShard;

/// The comment that opens every line evolve writes into a graph.
pub(crate) const COMMENT: &str = "// evolve:";

/// Everything that fixes an evolution's result (`settings.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub version: u32,
    /// The inner loop's plan: optimiser, settings, the total budget of a run (in
    /// evaluations), the number of runs, what a missed objective is worth.
    pub learn: experiment::Plan,
    /// Mutated structures tuned per run after the given graph.
    pub structures: usize,
    /// CMA-ES' initial step size for a mutated structure, as a fraction of each range:
    /// its search starts at its parent's tuned values, so narrower than the first.
    pub child_sigma0: f64,
}

impl Plan {
    /// Evaluations of a run.
    pub fn total(&self) -> usize {
        match self.learn.budget {
            Budget::Evaluations(e) => e,
            Budget::Generations(_) => 0,
        }
    }

    /// The evaluations the first `tuned + 1` structures of a run may have spent in all:
    /// half of the total for the given graph, then equal shares of the rest.
    pub(crate) fn allotted(&self, tuned: usize) -> usize {
        let total = self.total();
        if self.structures == 0 {
            return total;
        }
        let first = total / 2;
        first + (total - first) * tuned.min(self.structures) / self.structures
    }
}

/// What an evolution tells its watcher as it goes; runs go on in parallel.
pub trait Observer: Sync {
    /// After each generation of any run: its size, and the run's best so far.
    fn generation(&self, run: usize, evaluations: usize, best: Option<f64>);
    /// When a structure has been tuned or rejected.
    fn structure_done(&self, run: usize, structure: &Structure);
    /// When run `run` has ended: the `finished`-th of `runs`.
    fn run_finished(&self, run: usize, best: Option<f64>, finished: usize, runs: usize);
    /// When the runs have stopped, before the results are written.
    fn runs_ended(&self) {}
}

impl Observer for () {
    fn generation(&self, _: usize, _: usize, _: Option<f64>) {}
    fn structure_done(&self, _: usize, _: &Structure) {}
    fn run_finished(&self, _: usize, _: Option<f64>, _: usize, _: usize) {}
}

impl experiment::KindPlan for Plan {
    const KIND: experiment::Kind = experiment::Kind::Evolve;
    fn runs(&self) -> usize {
        self.learn.runs
    }
    fn file(&self) -> &str {
        &self.learn.file
    }
    fn file_mut(&mut self) -> &mut String {
        &mut self.learn.file
    }
}

/// An evolution: its plan, the given graph, and its directory.
pub struct Evolution {
    dir: PathBuf,
    plan: Plan,
    source: String,
    /// SHA-256 of `source`, for the runs' stamps.
    input_sha256: String,
    /// The robot files `source` imports, which every run's checkpoint is checked
    /// against.
    robots: Vec<experiment::RobotFile>,
}

impl Evolution {
    pub fn new(dir: PathBuf, plan: Plan, source: String) -> Self {
        let robots = experiment::robot_files(&run::check_in(&source, &dir));
        Evolution {
            dir,
            plan,
            input_sha256: experiment::sha256_hex(source.as_bytes()),
            source,
            robots,
        }
    }

    /// What run `run` is stamped with when it starts.
    fn stamp(&self, run: usize) -> experiment::Stamp<Plan> {
        experiment::Stamp {
            egc: experiment::EGC_VERSION.to_string(),
            input_sha256: self.input_sha256.clone(),
            robots_sha256: self.robots.iter().map(|r| r.sha256.clone()).collect(),
            plan: self.plan.clone(),
            run,
        }
    }

    /// The evolution stored in `dir` (for `--resume`).
    pub fn read(dir: &Path) -> Result<Self, Error> {
        let (source, plan) = experiment::read_layout(dir, experiment::Kind::Evolve)?;
        Ok(Evolution::new(dir.to_path_buf(), plan, source))
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    pub fn source(&self) -> &str {
        &self.source
    }

    fn runs_dir(&self) -> PathBuf {
        experiment::runs_dir(&self.dir)
    }

    /// Lay out a new evolution's directory ([`experiment::lay_out`]).
    pub fn create(&self) -> Result<(), Error> {
        experiment::lay_out(
            &self.dir,
            &self.source,
            &self.plan,
            experiment::Kind::Evolve,
        )
    }

    /// Every run, as last checkpointed or from its start, in run order; a checkpoint
    /// that is damaged, or was not grown from this directory's input and robot files,
    /// is an error.
    pub fn runs(&self) -> Result<Vec<Run>, Error> {
        (0..self.plan.learn.runs).map(|r| self.run_of(r)).collect()
    }

    /// Run `run`, as last checkpointed or from its start, checked as [`Self::runs`].
    fn run_of(&self, run: usize) -> Result<Run, Error> {
        let run = Run::load_or_new(self, run)?;
        run.verify(self)?;
        Ok(run)
    }

    /// Continue every run in parallel on `pool` until it ends or `stop` is set, then
    /// write the results (an interrupted evolution's are those of what has been done).
    pub fn run(
        &self,
        runs: &mut [Run],
        pool: &rayon::ThreadPool,
        stop: &AtomicBool,
        observer: &dyn Observer,
    ) -> Result<EvolveOutcome, Error> {
        let started = Instant::now();
        let finished = AtomicUsize::new(runs.iter().filter(|r| r.state.finished).count());
        let error: Mutex<Option<Error>> = Mutex::new(None);
        let failed = AtomicBool::new(false);
        // Either flag stops every run.
        let halt = || stop.load(Ordering::SeqCst) || failed.load(Ordering::SeqCst);
        let count = runs.len();
        pool.install(|| {
            runs.par_iter_mut().for_each(|run| {
                if run.state.finished || halt() {
                    return;
                }
                let watch = Halt(stop, &failed);
                match run.advance(&self.plan, &self.source, &watch, observer) {
                    Ok(()) if run.state.finished => {
                        let n = finished.fetch_add(1, Ordering::SeqCst) + 1;
                        let best = run.best().and_then(|s| s.best_fitness);
                        observer.run_finished(run.state.run, best, n, count);
                    }
                    Ok(()) => {}
                    Err(e) => {
                        error.lock().expect("no panics").get_or_insert(e);
                        failed.store(true, Ordering::SeqCst);
                    }
                }
            });
        });
        observer.runs_ended();
        if let Some(e) = error.into_inner().expect("no panics") {
            return Err(e);
        }
        let wall = started.elapsed().as_secs_f64();
        self.write_results(runs, wall, pool.current_num_threads())
            .map_err(Error::results_in(&self.dir))
    }
}

/// The stop flag a run watches: Ctrl-C's, or another run's failure.
struct Halt<'a>(&'a AtomicBool, &'a AtomicBool);

impl run::Stop for Halt<'_> {
    fn stopped(&self) -> bool {
        self.0.load(Ordering::SeqCst) || self.1.load(Ordering::SeqCst)
    }
}
