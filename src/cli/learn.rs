//! `egc learn`: tune a file's `learn` values with MGG + SPX (or CMA-ES, random search),
//! several independent runs in parallel, checkpointed so an interrupted experiment can
//! be resumed; or, with `--run-index`, one run of them as a shard for `egc merge`. The
//! experiment itself, and what it writes, is [`crate::experiment`]; this command reads
//! the flags, compiles the file and reports.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::check::check_source_at;
use crate::diag::count;
use crate::experiment::{self, Access, Experiment, Outcome, Plan, Request, RunNo, Stored};
use crate::graph::Program;
use crate::learn::{GenerationReport, Learner, Optimizer};
use crate::syntax::ast::Span;

use super::progress::{Board, Progress};
use super::runs::{RunsArgs, stop_on_ctrl_c};
use super::{EXIT_ERRORS, EXIT_FAILURE};

#[derive(clap::Args, Debug)]
pub struct LearnArgs {
    /// The `.egraph` file whose `learn` values to tune (not needed with `--resume`).
    #[arg(required_unless_present = "resume")]
    pub file: Option<PathBuf>,
    /// Generations per run after the initial population [default: file, else 400].
    #[arg(long, conflicts_with = "evaluations")]
    pub generations: Option<usize>,
    /// Evaluations per run instead of generations (compares optimisers fairly).
    #[arg(long)]
    pub evaluations: Option<usize>,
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
    /// Score each candidate on N worlds drawn from the file's spreads
    /// (`drop_height = 2.4 +/- 0.3;`), by their mean or worst (`learn { score }`)
    /// [default: file, else 1: the file's own world].
    #[arg(long, value_name = "N")]
    pub worlds: Option<usize>,
    /// Output directory [default: `<file stem>.learn`].
    #[arg(short = 'o', long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the interrupted experiment in DIR, with its own settings.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "runs", "generations", "evaluations", "seed", "optimizer", "mutation_mode", "init_spread", "lambda", "sigma0", "restart_every", "worlds"])]
    pub resume: Option<PathBuf>,
    /// Learn only the run of index I (0 to `--runs` - 1: index 2 is run 3), with the seed
    /// it has among them, into `--out` beside the other runs' shards; `egc merge DIR`
    /// writes the results.
    #[arg(long, value_name = "I", conflicts_with = "resume")]
    pub run_index: Option<usize>,
    #[command(flatten)]
    pub common: RunsArgs,
}

pub(super) fn fail(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(EXIT_FAILURE)
}

/// Exit 1, saying why: the file is wrong.
pub(super) fn wrong_file(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(EXIT_ERRORS)
}

pub fn run(args: &LearnArgs) -> ExitCode {
    run_inner(args).unwrap_or_else(|code| code)
}

fn run_inner(args: &LearnArgs) -> Result<ExitCode, ExitCode> {
    let read = |file: &PathBuf, dir: &Path| super::common::read_copy(file, dir).map_err(fail);
    let (dir, source, plan) = match &args.resume {
        Some(dir) => {
            if args.common.missed_objective.is_some() {
                return Err(fail(
                    "`--resume` continues with the experiment's own settings; drop `--missed-objective`",
                ));
            }
            let Stored { source, plan } = Stored::read(dir).map_err(fail)?;
            if let Some(file) = &args.file
                && read(file, dir)? != source
            {
                return Err(fail(format!(
                    "`{}` differs from the file the experiment in `{}` learns; resume without FILE, or start a new experiment",
                    file.display(),
                    dir.display()
                )));
            }
            (dir.clone(), source, Some(plan))
        }
        None => {
            let file = args
                .file
                .as_ref()
                .expect("clap requires FILE without --resume");
            let dir = args.out.clone().unwrap_or_else(|| {
                let stem = file.file_stem().map(|s| s.to_string_lossy().into_owned());
                PathBuf::from(format!("{}.learn", stem.unwrap_or_else(|| "egc".into())))
            });
            let source = read(file, &dir)?;
            (dir, source, None)
        }
    };
    let file_name = match (&plan, &args.file) {
        (Some(p), _) => p.file.clone(),
        (None, Some(f)) => f.display().to_string(),
        (None, None) => unreachable!("clap requires FILE without --resume"),
    };
    let (program, init_spans, robots) = compile(&file_name, &source, &dir)?;
    let fresh = plan.is_none();
    let plan = match plan {
        Some(p) => p,
        None => new_plan(args, &program, &file_name).map_err(fail)?,
    };
    if program.graph.objective.is_none() {
        // The file is wrong (exit 1), as `egc check` warns (EG207); a bad flag (exit 2)
        // is said first.
        return Err(wrong_file(experiment::Error::NoObjective {
            file: file_name,
        }));
    }
    let exp = Experiment::new(dir, plan, source, program, init_spans, robots).map_err(fail)?;
    // Every flag is checked before anything is written.
    let pool = experiment::workers(args.common.jobs).map_err(fail)?;
    if let Some(run) = args.run_index {
        return shard(exp, run, &pool, args);
    }
    if fresh {
        // Before the lock, which would leave `.lock` in a directory that is not ours.
        // An experiment of its own is refused under the lock (a busy one is then said
        // to be busy).
        match experiment::check_out(exp.dir(), experiment::Kind::Learn, false) {
            Ok(()) | Err(experiment::Error::Exists { .. }) => {}
            Err(e) => return Err(fail(e)),
        }
    }
    // Held until the command ends: no other egc writes the directory meanwhile.
    let _lock = exp.lock(Access::Exclusive).map_err(fail)?;
    match fresh {
        true => exp.create().map_err(fail)?,
        false => exp.verify_runs().map_err(fail)?,
    }
    let mut learners = exp.learners().map_err(fail)?;
    let stop = stop_on_ctrl_c();

    let (plan, dir) = (exp.plan(), exp.dir().display());
    let per_run = exp.evaluations_per_run(&learners);
    let earlier = learners
        .iter()
        .map(|l| (l.run(), l.optimizer().evaluations()));
    let finished = learners
        .iter()
        .filter(|l| !l.has_budget(plan.budget))
        .count();
    let board = Board::new(plan.runs, per_run, earlier, finished);
    let progress = Progress::new(args.common.quiet, board);
    eprintln!(
        "learning `{file_name}` -> {dir}\n  {} x {} ({per_run} evaluations per run), {}, {}\n{}",
        count(plan.runs, "run"),
        plan.budget,
        count(exp.bounds().dimension(), "parameter"),
        count(pool.current_num_threads(), "thread"),
        super::common::indented(&format!("with {}", plan.optimizer_text()), 80),
    );
    if let Some(note) = exp.rounding_note(&learners) {
        eprintln!("{}", super::common::indented(&format!("note: {note}"), 80));
    }
    let outcome = exp
        .run(&mut learners, &pool, stop, &progress)
        .map_err(fail)?;
    let summary = &outcome.summary;
    if summary.interrupted {
        eprintln!(
            "interrupted: what has finished is in `{dir}`; continue with `egc learn --resume {dir}`"
        );
        return Ok(ExitCode::from(130));
    }
    eprintln!(
        "done in {:.1} s: {}",
        summary.wall_time_s,
        results(&outcome, &dir)
    );
    Ok(failed(&outcome))
}

/// Exit 1, saying why, when no candidate of any run got a score.
pub(super) fn failed(outcome: &Outcome) -> ExitCode {
    match &outcome.failure {
        Some(why) => {
            eprintln!("error: every candidate failed: {why}");
            ExitCode::from(EXIT_ERRORS)
        }
        None => ExitCode::SUCCESS,
    }
}

/// Learn run `run` of the experiment as a shard.
fn shard(
    mut exp: Experiment,
    run: usize,
    pool: &rayon::ThreadPool,
    args: &LearnArgs,
) -> Result<ExitCode, ExitCode> {
    let mut shard = exp.join(run).map_err(fail)?;
    let (plan, dir) = (exp.plan(), exp.dir().display());
    let no = RunNo {
        index: run,
        runs: plan.runs,
    };
    if shard.already_there {
        eprintln!(
            "{no} (`--run-index {run}`) is in `{dir}` already (same input, settings and index): nothing to do"
        );
        return Ok(ExitCode::SUCCESS);
    }
    let stop = stop_on_ctrl_c();
    let per_run = exp.evaluations_per_run(std::slice::from_ref(&shard.learner));
    let done = shard.learner.optimizer().evaluations();
    let board = Board::new(plan.runs, per_run, [(run, done)], 0);
    let progress = Progress::new(args.common.quiet, board);
    eprintln!(
        "learning `{}` -> {dir}\n  {no} (`--run-index {run}`, seed {})\n  {} ({per_run} evaluations), {}, {}\n{}",
        plan.file,
        shard.learner.seed(),
        plan.budget,
        count(exp.bounds().dimension(), "parameter"),
        count(pool.current_num_threads(), "thread"),
        super::common::indented(&format!("with {}", plan.optimizer_text()), 80),
    );
    if let Some(note) = exp.rounding_note(std::slice::from_ref(&shard.learner)) {
        eprintln!("{}", super::common::indented(&format!("note: {note}"), 80));
    }
    let wall = exp
        .run_shard(&mut shard, pool, stop, &progress)
        .map_err(fail)?;
    if shard.learner.has_budget(plan.budget) {
        eprintln!("interrupted: {no} is checkpointed in `{dir}`; the same command continues it");
        return Ok(ExitCode::from(130));
    }
    let best = shard
        .learner
        .optimizer()
        .best()
        .map_or(f64::NAN, |(_, f)| f);
    eprintln!(
        "{no} done in {wall:.1} s: best objective {}\n  once all {} are there, `egc merge {dir}` writes the results",
        crate::sim::fixed(best, 4),
        count(plan.runs, "run")
    );
    Ok(ExitCode::SUCCESS)
}

/// Report the results just written into `dir`: the best objective and, on the lines
/// after, the clean hops and the best run's warnings.
pub(super) fn results(outcome: &Outcome, dir: &impl std::fmt::Display) -> String {
    let s = &outcome.summary;
    // A robot whose motions are not judged hops (a fixed arm, a tree) has no motion
    // told per run, and no verdict to count.
    let judged = s.runs.iter().any(|r| r.motion.is_some());
    let hops = match s.runs.len() {
        _ if !judged => String::new(),
        1 if s.clean_hops() == 1 => "\nthe best motion is a clean hop".to_string(),
        1 => "\nthe best motion is not a clean hop (`egc simulate` says why)".to_string(),
        n => format!(
            "\nclean hops: {} of the {n} runs' best motions (`egc simulate` says why for each)",
            s.clean_hops()
        ),
    };
    let mut text = format!(
        "best objective {}; results in `{dir}`{hops}",
        crate::sim::fixed(s.best_fitness.unwrap_or(f64::NAN), 4),
    );
    for d in &outcome.best_warnings {
        text.push_str(&format!(
            "\nthe best candidate's run: warning[{}] at {:.3} s: `{}`: {}",
            d.code, d.time, d.subject, d.message
        ));
    }
    text
}

/// Check and compile `source`, the experiment's copy in `dir`; the program, its
/// parameters' INIT spans and the robot files it imports.
pub(super) fn compile(
    file_name: &str,
    source: &str,
    dir: &Path,
) -> Result<(Program, Vec<Span>, Vec<experiment::RobotFile>), ExitCode> {
    let mut checked = check_source_at(source, Some(&dir.join("input.egraph")));
    if checked.has_errors() {
        let style = crate::diag::HumanStyle {
            color: super::common::use_color(),
            width: None,
        };
        let text = checked.render_human(file_name, source, style);
        eprint!("{text}");
        eprintln!("error: `{file_name}` has errors; nothing was learned");
        return Err(ExitCode::from(EXIT_ERRORS));
    }
    let spans = checked.param_spans.iter().map(|s| s.init).collect();
    let robots = experiment::robot_files(&checked);
    match checked.program.take() {
        Some(program) => Ok((program, spans, robots)),
        None => Err(fail(format!("`{file_name}` could not be compiled"))),
    }
}

/// The command line over the file's `learn { }` block over the thesis' defaults.
fn new_plan(
    args: &LearnArgs,
    program: &Program,
    file_name: &str,
) -> Result<Plan, experiment::Error> {
    let request = Request {
        runs: args.common.runs,
        generations: args.generations,
        evaluations: args.evaluations,
        seed: args.common.seed,
        optimizer: args.optimizer.clone(),
        mutation_mode: args.mutation_mode.clone(),
        init_spread: args.init_spread,
        lambda: args.lambda,
        sigma0: args.sigma0,
        restart_every: args.restart_every,
        missed_objective: args.common.missed_objective,
        worlds: args.worlds,
    };
    let plan = Plan::new(&request, &program.learn, file_name)?;
    if plan.ignores_cma_settings() {
        eprintln!(
            "note: `lambda`, `sigma0` and `restart_every` are CMA-ES settings; {} ignores them",
            plan.optimizer.name()
        );
    }
    Ok(plan)
}

/// The progress display watches the experiment's runs.
impl experiment::Observer for Progress {
    fn generation(&self, report: &GenerationReport) {
        let best = Some(report.best);
        self.advance(
            report.run,
            Some(report.generation),
            report.candidates.len(),
            best,
        );
    }

    fn run_finished(&self, learner: &Learner, finished: usize, _runs: usize) {
        let best = learner.optimizer().best().map(|(_, f)| f);
        self.finish(learner.run(), best, finished);
    }

    fn runs_ended(&self) {
        self.end();
    }
}
