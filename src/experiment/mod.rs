//! A learning experiment on disk: a file's `learn` values tuned in several independent
//! runs of the [`learn`](crate::learn) driver, checkpointed so that an interrupted
//! experiment can be resumed, and its results written.
//!
//! The experiment's directory holds:
//! - `input.egraph`, `settings.json`: what is being learned, and how (for resuming);
//! - `.lock`: the file whose advisory lock says who writes the directory ([`DirLock`]);
//! - `runs/run-NN.json`, `runs/run-NN.evals.csv`: each run's checkpoint (at the run's
//!   end, its result), stamped with what it was learned from ([`Stamp`]), and log
//!   ([`RunFiles`]); NN is the run's index, from 00 (run 1/15's files are `run-00`,
//!   [`RunNo`]);
//! - `curve.csv`, `curve.svg`: the learning curves (thesis Fig. 5.3);
//! - `evaluations.csv`: every evaluation (run, generation, fitness, parameters);
//! - `best.params.json`, `best.egraph`, `best-motion.svg`: the best candidate of all runs;
//! - `summary.json`: settings, seeds, best fitness per run, wall time ([`Summary`]).
//!
//! A run depends only on the plan and its index (its seed is the one it has among all
//! runs), and writes only its own files; the results are built from the runs' results
//! alone. So [`Experiment::run_one`] and [`Experiment::write_results`] are separate
//! steps, and [`Experiment::run`] is the two of them for every run at once. A shard
//! ([`Experiment::join`], [`Experiment::run_shard`]) is one run learned by its own
//! process, perhaps on another machine, and [`Experiment::merge`] writes the results
//! once all are there. An evolution ([`crate::evolve`]) lays out its directory, shards
//! and merges with the same code ([`KindPlan`]).

pub mod compare;
mod curve;
mod lock;
mod merge;
mod messages;
mod owner;
mod params;
mod plan;
mod results;
mod rewrite;
mod run_files;
mod run_no;
mod shard;
mod stamp;
mod summary;
pub mod worlds;

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use crate::exec::episode::{EpisodeOptions, run_episode};
use crate::files;
use crate::graph::{EventGraph, Program};
use crate::learn::{self, Bounds, Budget, GenerationReport, LearnError, Learner, Optimizer};
use crate::syntax::ast::Span;

pub use curve::file_name;
pub(crate) use curve::{MeanCurves, RunCurve, mean_curves_svg, panels, runs_chart};
pub use lock::{Access, DirLock};
pub(crate) use merge::merge_runs;
pub use merge::{Merged, array_spec, missing_runs};
pub(crate) use messages::indented;
pub use messages::{check_out_fresh, shard_done};
pub use owner::Kind;
pub(crate) use owner::check_out;
pub use params::ParamsFile;
pub use plan::{MissedObjective, Plan, Request, Score};
pub use results::{Outcome, Results};
pub(crate) use rewrite::with_values;
pub(crate) use run_files::RunFiles;
pub use run_no::RunNo;
pub use shard::Shard;
pub(crate) use shard::join as join_shard;
pub use stamp::KindPlan;
pub use stamp::RobotFile;
pub(crate) use stamp::{
    EGC_VERSION, Stamp, plan_differences, robot_differences, robot_files, sha256_hex,
};
pub use summary::{FinalStats, RunMotion, RunSummary, Summary};

use run_files::RunRecorder;

/// What can go wrong. Messages follow the diagnostics style: lower-case, no final period.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Learn(#[from] LearnError),
    #[error("`--runs` must be at least 1")]
    NoRuns,
    #[error("`--worlds` must be at least 1")]
    NoWorlds,
    #[error(
        "`worlds` = {0}: the worlds are drawn from the world block's spreads (`drop_height = 2.4 +/- 0.3;`) or a MuJoCo world's `reset_noise`, and this file declares none"
    )]
    WorldsWithoutSpreads(usize),
    #[error("`--jobs` must be at least 1")]
    NoJobs,
    #[error(
        "a budget of {evaluations} evaluations is less than the first generation of {first}: a run would evaluate nothing (give `--evaluations` at least {first})"
    )]
    BudgetBelowOneGeneration { evaluations: usize, first: usize },
    #[error("`{flag}` is {value}, more than the {most} it may be")]
    TooMany {
        flag: String,
        value: usize,
        most: usize,
    },
    #[error("cannot start {jobs} worker threads: {reason}")]
    Threads { jobs: usize, reason: String },
    #[error("`{file}` has no `maximize` statement: there is nothing to learn for")]
    NoObjective { file: String },
    #[error("`{}` holds no experiment to resume: {source}", dir.display())]
    NoExperiment {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("`{}` already holds an experiment: continue it with `--resume {}` or choose another `--out`", dir.display(), dir.display())]
    Exists { dir: PathBuf },
    #[error("`{}` is not empty and holds no experiment ({found} is there): egc writes only into a new or empty directory, or one of its own experiments; choose another `--out`", dir.display())]
    NotEmpty { dir: PathBuf, found: String },
    #[error("`{}` holds {}, not {}: continue it with `{} --resume {}`, or choose another directory", dir.display(), held.what(), wanted.what(), held.command(), dir.display())]
    OtherKind {
        dir: PathBuf,
        held: Kind,
        wanted: Kind,
    },
    #[error("`{}` holds no learning results: {source}", dir.display())]
    NoResults {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot {action} `{path}`: {source}")]
    File {
        action: &'static str,
        path: String,
        source: std::io::Error,
    },
    #[error("cannot read `{path}`: {reason}")]
    Unreadable { path: String, reason: String },
    #[error("`{path}` is damaged: {reason}")]
    Damaged { path: String, reason: String },
    #[error("cannot write into `{}`: {source}", dir.display())]
    Layout {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write the results into `{}`: {source}", dir.display())]
    Results {
        dir: PathBuf,
        source: std::io::Error,
    },
    #[error("`{}` is locked by {by} writing it: wait until it ends, or choose another directory", dir.display())]
    Locked { dir: PathBuf, by: &'static str },
    #[error("`--run-index {run}` of `{}` is being learned by another shard", dir.display())]
    RunBusy { dir: PathBuf, run: usize },
    #[error("`--run-index {run}` is not a run of this experiment: its {runs} runs are 0 to {}", runs - 1)]
    RunIndex { run: usize, runs: usize },
    #[error("`{}` holds another experiment: {what}; nothing was learned", dir.display())]
    Differs { dir: PathBuf, what: String },
    #[error("`{}` does not hold what its runs were learned from: {what}", dir.display())]
    Disagrees { dir: PathBuf, what: String },
}

impl Error {
    /// What writing the results into `dir` makes of an I/O error there.
    pub(crate) fn results_in(dir: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
        move |source| Error::Results {
            dir: dir.to_path_buf(),
            source,
        }
    }

    fn file(action: &'static str, path: &Path, source: std::io::Error) -> Self {
        Error::File {
            action,
            path: path.display().to_string(),
            source,
        }
    }
}

/// What an experiment tells its watcher as it goes (the command line draws a progress
/// display). Runs go on in parallel, so it is called from several threads.
pub trait Observer: Sync {
    /// After each generation of any run.
    fn generation(&self, report: &GenerationReport);
    /// When run `learner.run()` has spent its budget: the `finished`-th of `runs`.
    fn run_finished(&self, learner: &Learner, finished: usize, runs: usize);
    /// When the runs have stopped, before the results are written.
    fn runs_ended(&self) {}
}

/// The observer that watches nothing.
impl Observer for () {
    fn generation(&self, _report: &GenerationReport) {}
    fn run_finished(&self, _learner: &Learner, _finished: usize, _runs: usize) {}
}

/// The stored experiment in a directory: its source and plan.
pub struct Stored {
    pub source: String,
    pub plan: Plan,
}

impl Stored {
    /// Read `input.egraph` and `settings.json` in `dir`.
    pub fn read(dir: &Path) -> Result<Self, Error> {
        let (source, plan) = read_layout(dir, Kind::Learn)?;
        Ok(Stored { source, plan })
    }
}

/// Lay out a new experiment directory (of `learn` or `evolve`): the file as given
/// (`input.egraph`), the plan (`settings.json`) and `runs/`. A directory that holds an
/// experiment already, or anything else, is left alone ([`check_out`]).
pub(crate) fn lay_out(
    dir: &Path,
    source: &str,
    plan: &impl serde::Serialize,
    kind: Kind,
) -> Result<(), Error> {
    check_out(dir, kind, false)?;
    // The directory itself is the user's path: links to it are followed.
    std::fs::create_dir_all(dir).map_err(|e| Error::file("create", dir, e))?;
    let plan = serde_json::to_string_pretty(plan).expect("plain data");
    files::write_owned(&dir.join("input.egraph"), source.as_bytes())
        .and_then(|_| files::write_owned(&dir.join("settings.json"), plan.as_bytes()))
        .map_err(|e| Error::Layout {
            dir: dir.to_path_buf(),
            source: e,
        })?;
    let runs = runs_dir(dir);
    files::dir_owned(&runs).map_err(|e| Error::file("create", &runs, e))
}

/// Where the experiment directory `dir` keeps its runs' files.
pub(crate) fn runs_dir(dir: &Path) -> PathBuf {
    dir.join("runs")
}

/// The file and the plan of the experiment directory `dir` ([`lay_out`]), an
/// experiment of `kind`.
pub(crate) fn read_layout<P: serde::de::DeserializeOwned>(
    dir: &Path,
    kind: Kind,
) -> Result<(String, P), Error> {
    let source =
        std::fs::read_to_string(dir.join("input.egraph")).map_err(|e| Error::NoExperiment {
            dir: dir.to_path_buf(),
            source: e,
        })?;
    let settings = dir.join("settings.json");
    let text = std::fs::read_to_string(&settings).map_err(|e| Error::file("read", &settings, e))?;
    let plan = serde_json::from_str(&text).map_err(|e| match Kind::of_settings(&text) {
        Some(held) if held != kind => Error::OtherKind {
            dir: dir.to_path_buf(),
            held,
            wanted: kind,
        },
        _ => Error::Damaged {
            path: settings.display().to_string(),
            reason: e.to_string(),
        },
    })?;
    Ok((source, plan))
}

/// An experiment: a plan for a checked program, and the directory it lives in.
pub struct Experiment {
    dir: PathBuf,
    plan: Plan,
    source: String,
    program: Program,
    /// The worlds each candidate is scored on when the plan asks for more than one.
    worlds: Vec<Program>,
    /// The span of each parameter's INIT in `source` (for `best.egraph`).
    init_spans: Vec<Span>,
    bounds: Bounds,
    /// SHA-256 of `source`, for the runs' stamps.
    input_sha256: String,
    /// The robot files `source` imports, for the runs' stamps.
    robots: Vec<RobotFile>,
}

/// What the runs of one [`Experiment::run`] share.
struct Shared<'a> {
    budget: Budget,
    param_count: usize,
    runs: usize,
    observer: &'a dyn Observer,
    stop: &'a AtomicBool,
    /// The first error of any run; it stops every run.
    error: Mutex<Option<Error>>,
    failed: AtomicBool,
    finished: AtomicUsize,
}

impl Shared<'_> {
    fn stopped(&self) -> bool {
        self.stop.load(Ordering::SeqCst) || self.failed.load(Ordering::SeqCst)
    }

    fn fail(&self, e: Error) {
        self.error
            .lock()
            .expect("no panics while holding it")
            .get_or_insert(e);
        self.failed.store(true, Ordering::SeqCst);
    }

    fn run_finished(&self, learner: &Learner) {
        let n = self.finished.fetch_add(1, Ordering::SeqCst) + 1;
        self.observer.run_finished(learner, n, self.runs);
    }
}

/// A file checked and compiled for an experiment: the program, its parameters' INIT
/// spans (for `best.egraph`) and the robot files it imports (for the runs' stamps).
pub struct Compiled {
    pub program: Program,
    pub init_spans: Vec<Span>,
    pub robots: Vec<RobotFile>,
}

/// Check and compile `source`, the experiment's copy in `dir` (its imports named from
/// there); `Err` is the check that found errors or gave no program, for the caller to
/// report.
pub fn compile(source: &str, dir: &Path) -> Result<Compiled, Box<crate::check::Checked>> {
    let mut checked = crate::check::check_source_at(source, Some(&dir.join("input.egraph")));
    if checked.has_errors() {
        return Err(Box::new(checked));
    }
    let init_spans = checked.param_spans.iter().map(|s| s.init).collect();
    let robots = robot_files(&checked);
    match checked.program.take() {
        Some(program) => Ok(Compiled {
            program,
            init_spans,
            robots,
        }),
        None => Err(Box::new(checked)),
    }
}

/// The box of a compiled graph's `learn` parameters, each starting at its initial value
/// (checked as [`Bounds::new`]). Here, not in `learn`, because the optimisers know
/// nothing of graphs: every search over a graph's parameters (`learn`, `evolve`) takes
/// its box from this.
pub(crate) fn bounds_of(graph: &EventGraph) -> Result<Bounds, LearnError> {
    let params = &graph.params;
    Bounds::new(
        params.iter().map(|p| p.lo).collect(),
        params.iter().map(|p| p.hi).collect(),
        graph.initial_params(),
    )
}

/// A candidate's fitness: the objective of one episode of `program` at `x`, stopped at
/// the objective's event; NaN (a failed evaluation) if the run diverges, or if the
/// event never occurs and `missed` says such a candidate fails. Every search that
/// scores candidates (`learn`, `evolve`) scores them with this.
pub fn fitness(program: &Program, missed: MissedObjective, x: &[f64]) -> f64 {
    let options = EpisodeOptions {
        record: false,
        stop_at_objective: true,
    };
    run_episode(program, x, options).map_or(f64::NAN, |e| {
        if missed == MissedObjective::Fail && !e.objective_event_occurred {
            f64::NAN
        } else {
            e.fitness()
        }
    })
}

/// A thread pool of `jobs` workers [default: all cores]. Results do not depend on it.
pub fn workers(jobs: Option<usize>) -> Result<rayon::ThreadPool, Error> {
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        return Err(Error::NoJobs);
    }
    if jobs > crate::learn::MAX_JOBS {
        return Err(Error::TooMany {
            flag: "--jobs".into(),
            value: jobs,
            most: crate::learn::MAX_JOBS,
        });
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| Error::Threads {
            jobs,
            reason: e.to_string(),
        })
}

impl Experiment {
    /// The experiment `plan` for `program` (checked from `source`, importing `robots`)
    /// in `dir`; the program must have an objective and parameters with valid bounds.
    pub fn new(
        dir: PathBuf,
        plan: Plan,
        source: String,
        program: Program,
        init_spans: Vec<Span>,
        robots: Vec<RobotFile>,
    ) -> Result<Self, Error> {
        if program.graph.objective.is_none() {
            return Err(Error::NoObjective { file: plan.file });
        }
        if plan.worlds > 1 && !worlds::vary(&program) {
            return Err(Error::WorldsWithoutSpreads(plan.worlds));
        }
        let bounds = bounds_of(&program.graph)?;
        // A budget below the optimiser's first batch would make runs of no evaluation
        // at all (and a best objective of NaN): refused before anything is written.
        if let crate::learn::Budget::Evaluations(e) = plan.budget {
            let fresh = Learner::new(plan.optimizer, &bounds, &plan.settings, 0)?;
            if plan.evaluations_per_run(fresh.optimizer().batch_size()) == 0 {
                let first = match plan.optimizer {
                    crate::learn::OptimizerKind::MggSpx | crate::learn::OptimizerKind::Random => {
                        plan.settings.population
                    }
                    _ => fresh.optimizer().batch_size(),
                };
                return Err(Error::BudgetBelowOneGeneration {
                    evaluations: e,
                    first,
                });
            }
        }
        let worlds = if plan.worlds > 1 {
            worlds::draw(
                &program,
                plan.settings.seed,
                worlds::Stream::Learning,
                plan.worlds,
            )
        } else {
            Vec::new()
        };
        Ok(Self {
            dir,
            plan,
            worlds,
            input_sha256: sha256_hex(source.as_bytes()),
            source,
            program,
            init_spans,
            bounds,
            robots,
        })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    pub fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    fn runs_dir(&self) -> PathBuf {
        runs_dir(&self.dir)
    }

    /// Lay out a new experiment's directory ([`lay_out`]).
    pub fn create(&self) -> Result<(), Error> {
        lay_out(&self.dir, &self.source, &self.plan, Kind::Learn)
    }

    /// Run `run` as last checkpointed, or from its start.
    pub fn learner(&self, run: usize) -> Result<Learner, Error> {
        let files = RunFiles::new(&self.runs_dir(), run);
        match files.load()? {
            Some(l) => Ok(l),
            None => {
                files.discard_log()?;
                let plan = &self.plan;
                Ok(Learner::new(
                    plan.optimizer,
                    &self.bounds,
                    &plan.settings,
                    run,
                )?)
            }
        }
    }

    /// What run `run`'s results are stamped with.
    fn stamp(&self, run: usize) -> Stamp {
        Stamp {
            egc: EGC_VERSION.to_string(),
            input_sha256: self.input_sha256.clone(),
            robots_sha256: self.robots.iter().map(|r| r.sha256.clone()).collect(),
            plan: self.plan.clone(),
            run,
        }
    }

    /// Every run, as last checkpointed or from its start, in run order.
    pub fn learners(&self) -> Result<Vec<Learner>, Error> {
        (0..self.plan.runs).map(|r| self.learner(r)).collect()
    }

    /// Evaluations one run makes in all.
    /// [`Plan::rounding_note`] for this experiment's optimiser.
    pub(crate) fn rounding_note(&self, learners: &[Learner]) -> Option<String> {
        let l = learners.first()?;
        self.plan.rounding_note(l.optimizer().batch_size())
    }

    pub fn evaluations_per_run(&self, learners: &[Learner]) -> usize {
        learners.first().map_or(0, |l| {
            self.plan.evaluations_per_run(l.optimizer().batch_size())
        })
    }

    /// A candidate's fitness: the objective of one episode, stopped at the objective's
    /// event; NaN (a failed evaluation) if the run diverges, or if the event never
    /// occurs and the plan says such a candidate fails.
    fn evaluate(&self, x: &[f64]) -> f64 {
        if self.worlds.is_empty() {
            return fitness(&self.program, self.plan.missed_objective, x);
        }
        // One world failing fails the candidate (NaN ranks below every number).
        let scores = self
            .worlds
            .iter()
            .map(|p| fitness(p, self.plan.missed_objective, x));
        match self.plan.score {
            Score::Mean => scores.sum::<f64>() / self.worlds.len() as f64,
            Score::Worst => {
                scores.fold(f64::INFINITY, |a, b| if b.is_nan() { b } else { a.min(b) })
            }
        }
    }

    fn shared<'a>(
        &self,
        observer: &'a dyn Observer,
        stop: &'a AtomicBool,
        finished: usize,
    ) -> Shared<'a> {
        Shared {
            budget: self.plan.budget,
            param_count: self.bounds.dimension(),
            runs: self.plan.runs,
            observer,
            stop,
            error: Mutex::new(None),
            failed: AtomicBool::new(false),
            finished: AtomicUsize::new(finished),
        }
    }

    /// Continue one run until its budget is spent or `stop` is set, logging and
    /// checkpointing it into its own files (at its end, its checkpoint is its result).
    pub fn run_one(
        &self,
        learner: &mut Learner,
        stop: &AtomicBool,
        observer: &dyn Observer,
    ) -> Result<(), Error> {
        let mut shared = self.shared(observer, stop, 0);
        // The observer hears of this run alone: the first of one.
        shared.runs = 1;
        let files = RunFiles::new(&self.runs_dir(), learner.run());
        let recorder = RunRecorder::new(files, self.stamp(learner.run()), &shared)?;
        learn::run_learner(
            learner,
            self.plan.budget,
            |x: &[f64]| self.evaluate(x),
            recorder,
        );
        shared
            .error
            .into_inner()
            .expect("no panics")
            .map_or(Ok(()), Err)
    }

    /// Continue every run in parallel on `pool` until its budget is spent or `stop` is
    /// set (or a run fails, which stops them all), then write the results. An
    /// interrupted experiment's results are those of what has been done.
    pub fn run(
        &self,
        learners: &mut [Learner],
        pool: &rayon::ThreadPool,
        stop: &AtomicBool,
        observer: &dyn Observer,
    ) -> Result<Outcome, Error> {
        let budget = self.plan.budget;
        let done = learners.iter().filter(|l| !l.has_budget(budget)).count();
        let shared = self.shared(observer, stop, done);
        let started = Instant::now();
        let recorders = learners
            .iter()
            .map(|l| {
                let files = RunFiles::new(&self.runs_dir(), l.run());
                RunRecorder::new(files, self.stamp(l.run()), &shared)
            })
            .collect::<Result<Vec<_>, _>>()?;
        pool.install(|| {
            learn::run_learners(learners, budget, |x: &[f64]| self.evaluate(x), recorders)
        });
        observer.runs_ended();
        let wall = started.elapsed().as_secs_f64();
        if let Some(e) = shared.error.into_inner().expect("no panics") {
            return Err(e);
        }
        self.write_results(learners, wall, pool.current_num_threads())
            .map_err(Error::results_in(&self.dir))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hop example with a short time limit, so each evaluation is cheap.
    pub(super) fn experiment(dir: &Path) -> Experiment {
        let source = std::fs::read_to_string("examples/thesis/hop.egraph")
            .expect("the example")
            .replace("duration = 4.0;", "duration = 0.9;");
        let mut checked = crate::check::check_source(&source);
        let program = checked.program.take().expect("the example checks");
        let request = Request {
            runs: Some(3),
            generations: Some(2),
            seed: Some(11),
            optimizer: Some("random".into()),
            ..Request::default()
        };
        let plan = Plan::new(&request, &program.learn, "hop.egraph").expect("a valid plan");
        let spans = checked.param_spans.iter().map(|s| s.init).collect();
        let robots = robot_files(&checked);
        let exp = Experiment::new(dir.to_path_buf(), plan, source, program, spans, robots)
            .expect("valid");
        exp.create().expect("a fresh directory");
        exp
    }

    fn read(dir: &Path, name: &str) -> String {
        std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
    }

    /// Stops the experiment after the first generation it sees.
    struct StopAtOnce<'a>(&'a AtomicBool);

    impl Observer for StopAtOnce<'_> {
        fn generation(&self, _report: &GenerationReport) {
            self.0.store(true, Ordering::SeqCst);
        }
        fn run_finished(&self, _learner: &Learner, _finished: usize, _runs: usize) {}
    }

    /// Records what `run_finished` was told.
    #[derive(Default)]
    struct Finished(Mutex<Vec<(usize, usize, usize)>>);

    impl Observer for Finished {
        fn generation(&self, _report: &GenerationReport) {}
        fn run_finished(&self, learner: &Learner, finished: usize, runs: usize) {
            let mut heard = self.0.lock().expect("no panics");
            heard.push((learner.run(), finished, runs));
        }
    }

    #[test]
    fn a_resumed_experiment_counts_each_finished_run_once() {
        let tmp = tempfile::tempdir().expect("a temporary directory");
        let (go, stop) = (AtomicBool::new(false), AtomicBool::new(false));
        let one = workers(Some(1)).expect("a thread");
        let exp = experiment(tmp.path());
        // Run 0 alone to its end, the others not begun.
        let mut first = exp.learner(0).expect("a fresh run");
        exp.run_one(&mut first, &go, &()).expect("the run");
        let mut learners = exp.learners().expect("the runs");
        let heard = Finished::default();
        exp.run(&mut learners, &one, &stop, &heard)
            .expect("the rest");
        let mut heard = heard.0.into_inner().expect("no panics");
        heard.sort();
        // Runs 1 and 2 end in this session, as the 2nd and 3rd of 3; run 0 is not heard
        // of again.
        let mut counts: Vec<usize> = heard.iter().map(|h| h.1).collect();
        counts.sort();
        assert_eq!(heard.iter().map(|h| h.0).collect::<Vec<_>>(), [1, 2]);
        assert_eq!(counts, [2, 3]);
        assert!(heard.iter().all(|h| h.2 == 3));
        // Resumed once more, nothing is left to finish.
        let heard = Finished::default();
        let mut learners = exp.learners().expect("the runs");
        exp.run(&mut learners, &one, &stop, &heard)
            .expect("nothing to do");
        assert_eq!(heard.0.into_inner().expect("no panics"), []);
    }

    /// Every file a run or the results leave, alike in two directories (but the wall
    /// time in the summary).
    fn assert_same_results(a: &Path, b: &Path, what: &str) {
        for run in 0..3 {
            let files = RunFiles::new(Path::new("runs"), run);
            for f in [files.checkpoint, files.evals] {
                let f = f.to_str().expect("a plain path");
                assert_eq!(read(a, f), read(b, f), "{what}: {f}");
            }
        }
        for f in [
            "curve.csv",
            "evaluations.csv",
            "best.params.json",
            "best.egraph",
        ] {
            assert_eq!(read(a, f), read(b, f), "{what}: {f}");
        }
        let summary = |d: &Path| -> Summary {
            let mut s = Results::read(d).expect("results").summary;
            s.wall_time_s = 0.0;
            s
        };
        assert_eq!(summary(a), summary(b), "{what}: summary.json");
    }

    #[test]
    fn runs_one_by_one_and_resumed_runs_give_the_results_of_all_runs_at_once() {
        let tmp = tempfile::tempdir().expect("a temporary directory");
        let dir = |name: &str| tmp.path().join(name);
        let go = AtomicBool::new(false);
        let pool = workers(Some(2)).expect("threads");

        let whole = experiment(&dir("all"));
        let mut learners = whole.learners().expect("fresh runs");
        let outcome = whole.run(&mut learners, &pool, &go, &()).expect("the runs");
        let s = &outcome.summary;
        assert!(!s.interrupted);
        // Every run made its 20 + 2 x 8 evaluations, with its own seed.
        let seeds: Vec<u64> = s.runs.iter().map(|r| r.seed).collect();
        assert_eq!(
            seeds,
            (0..3).map(|r| learn::run_seed(11, r)).collect::<Vec<_>>()
        );
        assert!(s.runs.iter().all(|r| r.evaluations == 36 && r.finished));

        // Each run on its own, in reverse order, then the results from the runs' files.
        let single = experiment(&dir("each"));
        for run in (0..3).rev() {
            let mut learner = single.learner(run).expect("a fresh run");
            single.run_one(&mut learner, &go, &()).expect("the run");
        }
        let learners = single.learners().expect("the runs' results");
        single
            .write_results(&learners, 0.0, 2)
            .expect("the results");
        assert_same_results(&dir("all"), &dir("each"), "run by run");

        // Stopped after the first generation on one thread (one run has begun, the
        // others have not), then resumed.
        let cut = experiment(&dir("cut"));
        let stop = AtomicBool::new(false);
        let mut learners = cut.learners().expect("fresh runs");
        let one = workers(Some(1)).expect("a thread");
        let partial = cut
            .run(&mut learners, &one, &stop, &StopAtOnce(&stop))
            .expect("the runs so far");
        assert!(partial.summary.interrupted);
        let made: Vec<usize> = partial.summary.runs.iter().map(|r| r.evaluations).collect();
        assert_eq!(made.iter().filter(|&&n| n == 20).count(), 1, "{made:?}");
        assert_eq!(made.iter().filter(|&&n| n == 0).count(), 2, "{made:?}");
        let stored = Stored::read(&dir("cut")).expect("the stored experiment");
        assert_eq!(&stored.plan, cut.plan());
        assert!(matches!(cut.create(), Err(Error::Exists { .. })));
        let mut learners = cut.learners().expect("the checkpoints");
        cut.run(&mut learners, &pool, &go, &()).expect("the rest");
        assert_same_results(&dir("all"), &dir("cut"), "resumed");
    }
}
