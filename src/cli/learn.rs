//! `egc learn`: tune a file's `learn` values with MGG + SPX (or CMA-ES, random search),
//! several independent runs in parallel, checkpointed so an interrupted experiment can
//! be resumed.
//!
//! The output directory holds:
//! - `input.egraph`, `settings.json`: what is being learned, and how (for `--resume`);
//! - `runs/run-NN.json`, `runs/run-NN.evals.csv`: per-run checkpoints and logs;
//! - `curve.csv`, `curve.svg`: the learning curves (thesis Fig. 5.3);
//! - `evaluations.csv`: every evaluation (run, generation, fitness, parameters);
//! - `best.params.json`, `best.egraph`, `best-motion.svg`: the best candidate of all runs;
//! - `summary.json`: settings, seeds, best fitness per run, wall time.

use std::fs::OpenOptions;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::check::{Checked, check_source};
use crate::exec::RuntimeDiagnostic;
use crate::exec::episode::{EpisodeOptions, run_episode};
use crate::graph::Program;
use crate::learn::{
    self, Bounds, Budget, Learner, MutationMode, Optimizer, OptimizerKind, Settings,
};
use crate::plot::{self, Band, Chart, PALETTE, Series};

use super::params::ParamsFile;
use super::{EXIT_ERRORS, EXIT_FAILURE, write_atomic};

/// Set by Ctrl-C: every run stops after its current generation.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Generations between checkpoints (and always at a run's end or an interruption).
const CHECKPOINT_EVERY: usize = 10;

#[derive(clap::Args, Debug)]
pub struct LearnArgs {
    /// The `.egraph` file whose `learn` values to tune (not needed with `--resume`).
    #[arg(required_unless_present = "resume")]
    pub file: Option<PathBuf>,
    /// Independent learning runs [default: the file's `learn { runs }`, else 15].
    #[arg(long)]
    pub runs: Option<usize>,
    /// Generations per run after the initial population [default: file, else 400].
    #[arg(long, conflicts_with = "evaluations")]
    pub generations: Option<usize>,
    /// Evaluations per run instead of generations (compares optimisers fairly).
    #[arg(long)]
    pub evaluations: Option<usize>,
    /// Master seed; run r's seed derives from it [default: file, else 1].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads [default: all cores]. Results do not depend on it.
    #[arg(long, short = 'j')]
    pub jobs: Option<usize>,
    /// `mgg-spx` (the thesis' GA), `cmaes`, `sep-cmaes` or `random` [default: file,
    /// else mgg-spx].
    #[arg(long)]
    pub optimizer: Option<String>,
    /// MGG mutation: `individual` (redraw the child, thesis D.2) or `gene`.
    #[arg(long)]
    pub mutation_mode: Option<String>,
    /// Initial spread around each INIT, as a fraction of its range [default: 0.25].
    #[arg(long)]
    pub init_spread: Option<f64>,
    /// CMA-ES samples per generation [default: file, else 4 + 3 ln(parameters)].
    #[arg(long)]
    pub lambda: Option<usize>,
    /// CMA-ES initial step size as a fraction of each range [default: file, else the
    /// initial spread].
    #[arg(long)]
    pub sigma0: Option<f64>,
    /// CMA-ES restarts: start the search again from the initial distribution after
    /// every N evaluations, keeping the best so far [default: file, else never].
    #[arg(long, value_name = "N")]
    pub restart_every: Option<usize>,
    /// Output directory [default: `<file stem>.learn`].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the interrupted experiment in DIR, with its own settings.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "runs", "generations", "evaluations", "seed", "optimizer", "mutation_mode", "init_spread", "lambda", "sigma0", "restart_every"])]
    pub resume: Option<PathBuf>,
    /// What a candidate whose objective event never occurs is worth: `end` reads the
    /// objective at the time limit (as `simulate` does); `fail` ranks it below every
    /// candidate whose event occurred (the thesis evaluates at the apex only)
    /// [default: the file's `learn { missed_objective }`, else end].
    #[arg(long, value_enum)]
    pub missed_objective: Option<MissedObjective>,
    /// No progress display.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// The value of a candidate whose objective event did not occur.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MissedObjective {
    /// The objective read at the time limit.
    #[default]
    End,
    /// A failed evaluation: below every candidate whose event occurred.
    Fail,
}

/// Everything that fixes an experiment's result (`settings.json`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
struct Plan {
    version: u32,
    /// The file as given, for reports; the source itself is `input.egraph`.
    file: String,
    optimizer: OptimizerKind,
    settings: Settings,
    budget: Budget,
    runs: usize,
    #[serde(default)]
    missed_objective: MissedObjective,
}

/// A run's checkpoint (`runs/run-NN.json`).
#[derive(Serialize, Deserialize)]
struct Checkpoint {
    learner: Learner,
    /// Length of `run-NN.evals.csv` that matches this state.
    evals_bytes: u64,
}

fn fail(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(EXIT_FAILURE)
}

pub fn run(args: &LearnArgs) -> ExitCode {
    match run_inner(args) {
        Ok(code) => code,
        Err(e) => e,
    }
}

fn run_inner(args: &LearnArgs) -> Result<ExitCode, ExitCode> {
    if args.resume.is_some() && args.missed_objective.is_some() {
        return Err(fail(
            "`--resume` continues with the experiment's own settings; drop `--missed-objective`",
        ));
    }
    let (dir, source, plan) = match &args.resume {
        Some(dir) => {
            let source = std::fs::read_to_string(dir.join("input.egraph")).map_err(|e| {
                fail(format!(
                    "`{}` holds no experiment to resume: {e}",
                    dir.display()
                ))
            })?;
            let text = std::fs::read_to_string(dir.join("settings.json")).map_err(|e| {
                fail(format!(
                    "cannot read `{}/settings.json`: {e}",
                    dir.display()
                ))
            })?;
            let plan: Plan = serde_json::from_str(&text)
                .map_err(|e| fail(format!("`{}/settings.json` is damaged: {e}", dir.display())))?;
            if let Some(file) = &args.file {
                let given = std::fs::read_to_string(file)
                    .map_err(|e| fail(format!("cannot read `{}`: {e}", file.display())))?;
                if given != source {
                    return Err(fail(format!(
                        "`{}` differs from the file the experiment in `{}` learns; resume without FILE, or start a new experiment",
                        file.display(),
                        dir.display()
                    )));
                }
            }
            (dir.clone(), source, Some(plan))
        }
        None => {
            let file = args
                .file
                .as_ref()
                .expect("clap requires FILE without --resume");
            let source = std::fs::read_to_string(file)
                .map_err(|e| fail(format!("cannot read `{}`: {e}", file.display())))?;
            let dir = args.out.clone().unwrap_or_else(|| {
                let stem = file.file_stem().map(|s| s.to_string_lossy().into_owned());
                PathBuf::from(format!("{}.learn", stem.unwrap_or_else(|| "egc".into())))
            });
            (dir, source, None)
        }
    };
    let file_name = match (&plan, &args.file) {
        (Some(p), _) => p.file.clone(),
        (None, Some(f)) => f.display().to_string(),
        (None, None) => unreachable!("clap requires FILE without --resume"),
    };
    let (program, checked) = compile(&file_name, &source)?;
    let plan = match plan {
        Some(p) => p,
        None => make_plan(args, &program, &file_name).map_err(fail)?,
    };
    if program.graph.objective.is_none() {
        return Err(fail(format!(
            "`{file_name}` has no `maximize` statement: there is nothing to learn for"
        )));
    }
    let bounds = Bounds::new(
        program.graph.params.iter().map(|p| p.lo).collect(),
        program.graph.params.iter().map(|p| p.hi).collect(),
        program.graph.initial_params(),
    )
    .map_err(fail)?;

    // Lay out the directory; a fresh experiment refuses to overwrite another one.
    let runs_dir = dir.join("runs");
    if args.resume.is_none() {
        if dir.join("settings.json").exists() {
            return Err(fail(format!(
                "`{}` already holds an experiment: continue it with `--resume {}` or choose another `--out`",
                dir.display(),
                dir.display()
            )));
        }
        std::fs::create_dir_all(&runs_dir)
            .map_err(|e| fail(format!("cannot create `{}`: {e}", runs_dir.display())))?;
        write_atomic(&dir.join("input.egraph"), source.as_bytes())
            .and_then(|_| {
                write_atomic(
                    &dir.join("settings.json"),
                    serde_json::to_string_pretty(&plan)
                        .expect("plain data")
                        .as_bytes(),
                )
            })
            .map_err(|e| fail(format!("cannot write into `{}`: {e}", dir.display())))?;
    }

    let mut learners = Vec::with_capacity(plan.runs);
    for r in 0..plan.runs {
        let learner = match load_checkpoint(&runs_dir, r).map_err(fail)? {
            Some(l) => l,
            None => {
                let _ = std::fs::remove_file(evals_path(&runs_dir, r));
                Learner::new(plan.optimizer, &bounds, &plan.settings, r).map_err(fail)?
            }
        };
        learners.push(learner);
    }

    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        return Err(fail("`--jobs` must be at least 1"));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| fail(format!("cannot start {jobs} worker threads: {e}")))?;
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));

    let per_run = evaluations_per_run(&plan, &learners);
    let total = per_run * plan.runs;
    let done_before: usize = learners.iter().map(|l| l.optimizer().evaluations()).sum();
    let progress = Progress::new(args.quiet, total as u64, done_before as u64, plan.runs);
    eprintln!(
        "learning `{file_name}`: {} parameters, {} x {} with {} ({} evaluations per run), {} threads -> {}",
        bounds.dimension(),
        plan.runs,
        budget_text(plan.budget),
        optimizer_text(&plan),
        per_run,
        jobs,
        dir.display()
    );

    let started = Instant::now();
    let evaluate = |x: &[f64]| -> f64 {
        run_episode(
            &program,
            x,
            EpisodeOptions {
                record: false,
                stop_at_objective: true,
            },
        )
        .map_or(f64::NAN, |e| {
            if plan.missed_objective == MissedObjective::Fail && !e.objective_event_occurred {
                f64::NAN
            } else {
                e.fitness()
            }
        })
    };
    let io_error: Mutex<Option<String>> = Mutex::new(None);
    let finished = AtomicUsize::new(
        learners
            .iter()
            .filter(|l| !l.has_budget(plan.budget))
            .count(),
    );
    let param_count = bounds.dimension();
    pool.install(|| {
        use rayon::prelude::*;
        learners.par_iter_mut().for_each(|learner| {
            if let Err(e) = drive_run(learner, &plan, &runs_dir, &evaluate, &progress, param_count)
            {
                io_error
                    .lock()
                    .expect("no panics while holding it")
                    .get_or_insert(e);
                INTERRUPTED.store(true, Ordering::SeqCst);
            }
            if !learner.has_budget(plan.budget) {
                let n = finished.fetch_add(1, Ordering::SeqCst) + 1;
                progress.run_done(learner, n, plan.runs);
            }
        });
    });
    progress.finish();
    let wall = started.elapsed().as_secs_f64();
    if let Some(e) = io_error.into_inner().expect("no panics while holding it") {
        return Err(fail(e));
    }
    let interrupted = learners.iter().any(|l| l.has_budget(plan.budget));
    let (best_warnings, clean) = write_results(
        &dir,
        &plan,
        &program,
        &checked.param_spans,
        &source,
        &learners,
        wall,
        jobs,
        interrupted,
    )
    .map_err(|e| {
        fail(format!(
            "cannot write the results into `{}`: {e}",
            dir.display()
        ))
    })?;
    if interrupted {
        eprintln!(
            "interrupted: what has finished is in `{}`; continue with `egc learn --resume {}`",
            dir.display(),
            dir.display()
        );
        return Ok(ExitCode::from(130));
    }
    let best = best_of(&learners).map(|(_, f)| f).unwrap_or(f64::NAN);
    eprintln!(
        "done in {wall:.1} s: best objective {best:.4}; results in `{}`",
        dir.display()
    );
    eprintln!(
        "clean hops: {clean} of {} runs' best motions (`egc simulate` says why for each)",
        plan.runs
    );
    // What only running the best candidate shows (a joint past its range, say) is worth
    // knowing before one trusts its number.
    for d in &best_warnings {
        eprintln!(
            "the best candidate's run: warning[{}] at {:.3} s: {}",
            d.code, d.time, d.message
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn compile(file_name: &str, source: &str) -> Result<(Program, Checked), ExitCode> {
    let mut checked = check_source(source);
    if checked.has_errors() {
        let style = crate::diag::HumanStyle {
            color: super::common::use_color(),
            width: None,
        };
        eprint!(
            "{}",
            crate::diag::render_human(&checked.diagnostics, file_name, source, style)
        );
        eprintln!("error: `{file_name}` has errors; nothing was learned");
        return Err(ExitCode::from(EXIT_ERRORS));
    }
    match checked.program.take() {
        Some(program) => Ok((program, checked)),
        None => Err(fail(format!("`{file_name}` could not be compiled"))),
    }
}

/// Command line over the file's `learn { }` block over the thesis' defaults.
fn make_plan(args: &LearnArgs, program: &Program, file_name: &str) -> Result<Plan, String> {
    let file = &program.learn;
    let mut s = Settings::default();
    if let Some(v) = file.population {
        s.population = v;
    }
    if let Some(v) = file.children {
        s.children = v;
    }
    if let Some(v) = file.parents {
        s.parents = v;
    }
    if let Some(v) = file.mutation {
        s.mutation = v;
    }
    if let Some(v) = args.init_spread.or(file.init_spread) {
        s.init_spread = v;
    }
    s.lambda = args.lambda.or(file.lambda);
    s.sigma0 = args.sigma0.or(file.sigma0);
    s.restart_every = args.restart_every.or(file.restart_every);
    s.seed = args.seed.or(file.seed).unwrap_or(1);
    if let Some(m) = args
        .mutation_mode
        .as_deref()
        .or(file.mutation_mode.as_deref())
    {
        s.mutation_mode = m.parse::<MutationMode>().map_err(|e| e.to_string())?;
    }
    let optimizer = match args.optimizer.as_deref().or(file.optimizer.as_deref()) {
        Some(name) => name.parse::<OptimizerKind>().map_err(|e| e.to_string())?,
        None => OptimizerKind::MggSpx,
    };
    let budget = match (args.generations, args.evaluations) {
        (Some(g), _) => Budget::Generations(g),
        (None, Some(e)) => Budget::Evaluations(e),
        (None, None) => match (file.generations, file.evaluations) {
            (Some(g), _) => Budget::Generations(g),
            (None, Some(e)) => Budget::Evaluations(e),
            (None, None) => Budget::Generations(400),
        },
    };
    let runs = args.runs.or(file.runs).unwrap_or(15);
    if runs == 0 {
        return Err("`--runs` must be at least 1".into());
    }
    s.validate(optimizer).map_err(|e| e.to_string())?;
    let cma = matches!(optimizer, OptimizerKind::CmaEs | OptimizerKind::SepCmaEs);
    if !cma && (s.lambda.is_some() || s.sigma0.is_some() || s.restart_every.is_some()) {
        eprintln!(
            "note: `lambda`, `sigma0` and `restart_every` are CMA-ES settings; {} ignores them",
            optimizer.name()
        );
    }
    Ok(Plan {
        version: 1,
        file: file_name.to_string(),
        optimizer,
        settings: s,
        budget,
        runs,
        missed_objective: match (args.missed_objective, file.missed_objective.as_deref()) {
            (Some(m), _) => m,
            (None, Some("fail")) => MissedObjective::Fail,
            (None, _) => MissedObjective::End,
        },
    })
}

fn budget_text(b: Budget) -> String {
    match b {
        Budget::Generations(g) => format!("{g} generations"),
        Budget::Evaluations(e) => format!("{e} evaluations"),
    }
}

fn optimizer_text(plan: &Plan) -> String {
    match plan.optimizer {
        OptimizerKind::MggSpx => format!(
            "mgg-spx (population {}, {} children, {} parents, mutation {} per {})",
            plan.settings.population,
            plan.settings.children,
            plan.settings.parents,
            plan.settings.mutation,
            plan.settings.mutation_mode
        ),
        k => k.name().to_string(),
    }
}

/// Evaluations one run makes under the plan's budget (for the progress bar).
fn evaluations_per_run(plan: &Plan, learners: &[Learner]) -> usize {
    let Some(l) = learners.first() else { return 0 };
    // MGG and random search evaluate a whole population first, then fixed batches;
    // CMA-ES' batch size never changes.
    let (first, later) = match plan.optimizer {
        OptimizerKind::MggSpx | OptimizerKind::Random => {
            (plan.settings.population, plan.settings.children)
        }
        _ => (l.optimizer().batch_size(), l.optimizer().batch_size()),
    };
    match plan.budget {
        Budget::Generations(g) => first + g * later,
        Budget::Evaluations(e) if e < first => 0,
        Budget::Evaluations(e) => first + (e - first) / later.max(1) * later,
    }
}

fn run_file(dir: &Path, run: usize, ext: &str) -> PathBuf {
    dir.join(format!("run-{run:02}.{ext}"))
}

fn evals_path(dir: &Path, run: usize) -> PathBuf {
    run_file(dir, run, "evals.csv")
}

fn load_checkpoint(dir: &Path, run: usize) -> Result<Option<Learner>, String> {
    let path = run_file(dir, run, "json");
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("cannot read `{}`: {e}", path.display())),
    };
    let cp: Checkpoint =
        serde_json::from_str(&text).map_err(|e| format!("`{}` is damaged: {e}", path.display()))?;
    // Drop log lines written after the checkpoint: they are evaluated again.
    let evals = evals_path(dir, run);
    let f = OpenOptions::new()
        .write(true)
        .open(&evals)
        .map_err(|e| format!("cannot open `{}`: {e}", evals.display()))?;
    f.set_len(cp.evals_bytes)
        .map_err(|e| format!("cannot truncate `{}`: {e}", evals.display()))?;
    Ok(Some(cp.learner))
}

/// Run one learner until its budget is spent or Ctrl-C; log every evaluation and
/// checkpoint regularly.
fn drive_run(
    learner: &mut Learner,
    plan: &Plan,
    dir: &Path,
    evaluate: &(dyn Fn(&[f64]) -> f64 + Sync),
    progress: &Progress,
    param_count: usize,
) -> Result<(), String> {
    let path = evals_path(dir, learner.run());
    let mut log = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(|e| format!("cannot open `{}`: {e}", path.display()))?;
    let mut since_checkpoint = 0;
    while learner.has_budget(plan.budget) && !INTERRUPTED.load(Ordering::SeqCst) {
        let report = learner.step(&evaluate);
        let mut lines = String::new();
        for (x, f) in report.candidates.iter().zip(&report.fitness) {
            lines.push_str(&format!("{},{},{:?}", report.run, report.generation, f));
            for v in x.iter().take(param_count) {
                lines.push_str(&format!(",{v:?}"));
            }
            lines.push('\n');
        }
        log.write_all(lines.as_bytes())
            .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
        progress.generation(&report);
        since_checkpoint += 1;
        if since_checkpoint >= CHECKPOINT_EVERY || !learner.has_budget(plan.budget) {
            checkpoint(learner, dir, &log, &path)?;
            since_checkpoint = 0;
        }
    }
    if since_checkpoint > 0 {
        checkpoint(learner, dir, &log, &path)?;
    }
    Ok(())
}

fn checkpoint(
    learner: &Learner,
    dir: &Path,
    log: &std::fs::File,
    log_path: &Path,
) -> Result<(), String> {
    log.sync_data()
        .map_err(|e| format!("cannot write `{}`: {e}", log_path.display()))?;
    let evals_bytes = log
        .metadata()
        .map_err(|e| format!("cannot read `{}`: {e}", log_path.display()))?
        .len();
    let cp = Checkpoint {
        learner: learner.clone(),
        evals_bytes,
    };
    let path = run_file(dir, learner.run(), "json");
    write_atomic(
        &path,
        serde_json::to_string(&cp).expect("plain data").as_bytes(),
    )
    .map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}

/// The best candidate over all runs (the lowest run index wins a tie, so the choice
/// does not depend on scheduling).
fn best_of(learners: &[Learner]) -> Option<(Vec<f64>, f64)> {
    let mut best: Option<(Vec<f64>, f64)> = None;
    for l in learners {
        if let Some((x, f)) = l.optimizer().best()
            && f.is_finite()
            && best.as_ref().is_none_or(|(_, b)| f > *b)
        {
            best = Some((x.to_vec(), f));
        }
    }
    best
}

#[derive(Serialize)]
struct RunSummary {
    run: usize,
    seed: u64,
    evaluations: usize,
    generations: usize,
    best_fitness: Option<f64>,
    finished: bool,
    /// What the run's best candidate does, as `egc simulate` reports it.
    #[serde(skip_serializing_if = "Option::is_none")]
    motion: Option<RunMotion>,
}

/// A run's best motion in brief: whether it is a clean hop, and its clean (else its
/// longest) flight.
#[derive(Serialize)]
struct RunMotion {
    clean_hop: bool,
    flight: Option<crate::sim::motion::Flight>,
}

/// Run the best candidate of `learner` and say what its motion is.
fn run_motion(program: &Program, learner: &Learner) -> Option<RunMotion> {
    let (x, _) = learner.optimizer().best()?;
    let options = EpisodeOptions {
        record: true,
        stop_at_objective: false,
    };
    let ep = run_episode(program, x, options).ok()?;
    let m = crate::sim::motion::Motion::of(&program.world, ep.trajectory.iter().map(|s| &s.obs));
    let flight = m.telling_flight().copied();
    Some(RunMotion {
        clean_hop: m.clean_hop.is_some(),
        flight,
    })
}

#[derive(Serialize)]
struct FinalStats {
    mean: f64,
    std_dev: f64,
    min: f64,
    q1: f64,
    median: f64,
    q3: f64,
    max: f64,
}

#[derive(Serialize)]
struct Summary<'a> {
    version: u32,
    file: &'a str,
    optimizer: &'a str,
    mutation_mode: &'a str,
    missed_objective: MissedObjective,
    settings: &'a Settings,
    budget: Budget,
    master_seed: u64,
    runs: Vec<RunSummary>,
    final_best: Option<FinalStats>,
    best_run: Option<usize>,
    best_fitness: Option<f64>,
    parameters: Vec<&'a str>,
    interrupted: bool,
    wall_time_s: f64,
    jobs: usize,
}

#[expect(
    clippy::too_many_arguments,
    reason = "one call site, all of it is the result"
)]
fn write_results(
    dir: &Path,
    plan: &Plan,
    program: &Program,
    spans: &[crate::check::ParamSpans],
    source: &str,
    learners: &[Learner],
    wall: f64,
    jobs: usize,
    interrupted: bool,
) -> std::io::Result<(Vec<RuntimeDiagnostic>, usize)> {
    let names: Vec<&str> = program
        .graph
        .params
        .iter()
        .map(|p| p.name.as_str())
        .collect();
    // curve.csv
    let mut curve = String::from("run,generation,evaluations,population_best,best\n");
    for l in learners {
        for h in l.history() {
            curve.push_str(&format!(
                "{},{},{},{:?},{:?}\n",
                l.run(),
                h.generation,
                h.evaluations,
                h.population_best,
                h.best
            ));
        }
    }
    write_atomic(&dir.join("curve.csv"), curve.as_bytes())?;
    // evaluations.csv: the per-run logs, in run order.
    let mut evals = String::from("run,generation,fitness");
    for n in &names {
        evals.push(',');
        evals.push_str(&csv_field(n));
    }
    evals.push('\n');
    for l in learners {
        if let Ok(text) = std::fs::read_to_string(evals_path(&dir.join("runs"), l.run())) {
            evals.push_str(&text);
        }
    }
    write_atomic(&dir.join("evaluations.csv"), evals.as_bytes())?;
    write_atomic(
        &dir.join("curve.svg"),
        curve_svg(plan, learners).to_string().as_bytes(),
    )?;
    // The best of all runs; its run's runtime warnings go back to the caller.
    let best = best_of(learners);
    let mut best_warnings = Vec::new();
    if let Some((x, f)) = &best {
        let params = ParamsFile::new(&program.graph, x, Some(*f));
        write_atomic(
            &dir.join("best.params.json"),
            serde_json::to_string_pretty(&params)
                .expect("plain data")
                .as_bytes(),
        )?;
        let init_spans: Vec<_> = spans.iter().map(|s| s.init).collect();
        let best_source = super::rewrite::with_values(source, &init_spans, x);
        write_atomic(&dir.join("best.egraph"), best_source.as_bytes())?;
        if let Ok(ep) = run_episode(
            program,
            x,
            EpisodeOptions {
                record: true,
                stop_at_objective: false,
            },
        ) {
            let doc = super::simulate::motion_svg(program, &ep);
            write_atomic(&dir.join("best-motion.svg"), doc.to_string().as_bytes())?;
            best_warnings = ep.diagnostics;
        }
    }
    let finals: Vec<f64> = learners
        .iter()
        .filter_map(|l| l.optimizer().best().map(|(_, f)| f))
        .filter(|f| f.is_finite())
        .collect();
    let final_best = (!finals.is_empty()).then(|| {
        let s = learn::stats::summary(&finals);
        FinalStats {
            mean: s.mean,
            std_dev: s.std_dev,
            min: s.min,
            q1: s.q1,
            median: s.median,
            q3: s.q3,
            max: s.max,
        }
    });
    let best_run = learners
        .iter()
        .filter_map(|l| l.optimizer().best().map(|(_, f)| (l.run(), f)))
        .filter(|(_, f)| f.is_finite())
        .fold(None::<(usize, f64)>, |acc, (r, f)| match acc {
            Some((_, b)) if b >= f => acc,
            _ => Some((r, f)),
        });
    let summary = Summary {
        version: 1,
        file: &plan.file,
        optimizer: plan.optimizer.name(),
        mutation_mode: plan.settings.mutation_mode.name(),
        missed_objective: plan.missed_objective,
        settings: &plan.settings,
        budget: plan.budget,
        master_seed: plan.settings.seed,
        runs: learners
            .iter()
            .map(|l| RunSummary {
                run: l.run(),
                seed: l.seed(),
                evaluations: l.optimizer().evaluations(),
                generations: l.history().len(),
                best_fitness: l
                    .optimizer()
                    .best()
                    .map(|(_, f)| f)
                    .filter(|f| f.is_finite()),
                motion: run_motion(program, l),
                finished: !l.has_budget(plan.budget),
            })
            .collect(),
        final_best,
        best_run: best_run.map(|(r, _)| r),
        best_fitness: best.as_ref().map(|(_, f)| *f),
        parameters: names,
        interrupted,
        wall_time_s: wall,
        jobs,
    };
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&summary)
            .expect("plain data")
            .as_bytes(),
    )?;
    let clean = summary
        .runs
        .iter()
        .filter(|r| r.motion.as_ref().is_some_and(|m| m.clean_hop))
        .count();
    Ok((best_warnings, clean))
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Mean, median, quartile band and min-max band of the runs' best-so-far, against
/// generations and against evaluations (thesis Fig. 5.3).
fn curve_svg(plan: &Plan, learners: &[Learner]) -> svg::Document {
    let len = learners
        .iter()
        .map(|l| l.history().len())
        .max()
        .unwrap_or(0);
    let mut rows = Vec::new();
    for g in 0..len {
        let values: Vec<f64> = learners
            .iter()
            .filter_map(|l| l.history().get(g))
            .map(|h| h.population_best)
            .filter(|v| v.is_finite())
            .collect();
        let evals = learners
            .iter()
            .filter_map(|l| l.history().get(g))
            .map(|h| h.evaluations)
            .max()
            .unwrap_or(0);
        if !values.is_empty() {
            rows.push((g as f64, evals as f64, learn::stats::summary(&values)));
        }
    }
    let chart = |x_of: &dyn Fn(&(f64, f64, learn::stats::Summary)) -> f64, x_label: &str| Chart {
        title: format!(
            "{}: best in population over {} runs ({})",
            plan.file,
            learners.len(),
            plan.optimizer.name()
        ),
        x_label: x_label.into(),
        y_label: "objective".into(),
        series: vec![
            Series {
                name: "mean".into(),
                points: rows.iter().map(|r| (x_of(r), r.2.mean)).collect(),
                color: PALETTE[0].into(),
            },
            Series {
                name: "median".into(),
                points: rows.iter().map(|r| (x_of(r), r.2.median)).collect(),
                color: PALETTE[1].into(),
            },
        ],
        bands: vec![
            Band {
                name: "quartiles".into(),
                points: rows.iter().map(|r| (x_of(r), r.2.q1, r.2.q3)).collect(),
                color: PALETTE[1].into(),
            },
            Band {
                name: "min-max".into(),
                points: rows.iter().map(|r| (x_of(r), r.2.min, r.2.max)).collect(),
                color: PALETTE[0].into(),
            },
        ],
        ..Chart::default()
    };
    let (w, h) = (760.0, 340.0);
    plot::stack(vec![
        (chart(&|r| r.0, "generation").render(0.0, 0.0, w, h), w, h),
        (chart(&|r| r.1, "evaluations").render(0.0, 0.0, w, h), w, h),
    ])
}

/// The progress display: a bar on a terminal, plain lines otherwise.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    plain: bool,
    total: u64,
    done: AtomicUsize,
    next_line: AtomicUsize,
    best: Mutex<f64>,
}

impl Progress {
    fn new(quiet: bool, total: u64, done: u64, _runs: usize) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let bar = (!quiet && terminal).then(|| {
            let bar = indicatif::ProgressBar::new(total);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30.cyan/blue}] {pos}/{len} evaluations  {msg}  ETA {eta}",
                )
                .expect("a valid template")
                .progress_chars("=> "),
            );
            bar.set_position(done);
            bar
        });
        Progress {
            bar,
            plain: !quiet && !terminal,
            total,
            done: AtomicUsize::new(done as usize),
            next_line: AtomicUsize::new(0),
            best: Mutex::new(f64::NEG_INFINITY),
        }
    }

    fn generation(&self, report: &learn::GenerationReport) {
        let n = report.candidates.len();
        let done = self.done.fetch_add(n, Ordering::SeqCst) + n;
        let best = {
            let mut b = self.best.lock().expect("no panics while holding it");
            if report.best > *b {
                *b = report.best;
            }
            *b
        };
        if let Some(bar) = &self.bar {
            bar.set_position(done as u64);
            bar.set_message(format!(
                "run {} gen {}  best {best:.3}",
                report.run, report.generation
            ));
        } else if self.plain && self.total > 0 {
            // A line at every tenth of the work.
            let tenth = (done as u64 * 10 / self.total) as usize;
            if tenth > self.next_line.load(Ordering::SeqCst) {
                self.next_line.store(tenth, Ordering::SeqCst);
                eprintln!(
                    "{:>3}% ({done}/{} evaluations), best so far {best:.4}",
                    tenth * 10,
                    self.total
                );
            }
        }
    }

    fn run_done(&self, learner: &Learner, n: usize, runs: usize) {
        let best = learner.optimizer().best().map_or(f64::NAN, |(_, f)| f);
        let line = format!(
            "run {} finished ({n}/{runs}): best {best:.4}",
            learner.run()
        );
        match &self.bar {
            Some(bar) => bar.println(line),
            None if self.plain => eprintln!("{line}"),
            None => {}
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
