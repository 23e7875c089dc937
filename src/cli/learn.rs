//! `egc learn`: tune a file's `learn` values with MGG + SPX (or CMA-ES, random search),
//! several independent runs in parallel, checkpointed so an interrupted experiment can
//! be resumed; or, with `--run-index`, one run of them as a shard for `egc merge`. The
//! experiment itself, and what it writes, is [`egc::experiment`]; this command reads
//! the flags, compiles the file and reports.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use egc::experiment::{self, Access, Compiled, Experiment, Kind, Outcome, Plan, Request, Stored};
use egc::graph::Program;
use egc::progress::{Board, Progress};

use super::EXIT_ERRORS;
use super::common::{fail, wrong_file};
use super::runs::{RunsArgs, shard_already_there, shard_interrupted, stop_on_ctrl_c};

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

pub fn run(args: &LearnArgs) -> ExitCode {
    run_inner(args).unwrap_or_else(|code| code)
}

fn run_inner(args: &LearnArgs) -> Result<ExitCode, ExitCode> {
    let (dir, source, plan) = match &args.resume {
        Some(dir) => {
            if args.common.missed_objective.is_some() {
                return Err(fail(
                    "`--resume` continues with the experiment's own settings; drop `--missed-objective`",
                ));
            }
            let Stored { source, plan } = Stored::read(dir).map_err(fail)?;
            if let Some(file) = &args.file {
                Kind::Learn.same_input(file, dir, &source).map_err(fail)?;
            }
            (dir.clone(), source, Some(plan))
        }
        None => {
            let file = args
                .file
                .as_ref()
                .expect("clap requires FILE without --resume");
            let dir = args
                .out
                .clone()
                .unwrap_or_else(|| Kind::Learn.default_dir(file));
            let source = egc::input::read_copy(file, &dir).map_err(fail)?;
            (dir, source, None)
        }
    };
    let file_name = match (&plan, &args.file) {
        (Some(p), _) => p.file.clone(),
        (None, Some(f)) => f.display().to_string(),
        (None, None) => unreachable!("clap requires FILE without --resume"),
    };
    let Compiled {
        program,
        init_spans,
        robots,
    } = compile(&file_name, &source, &dir)?;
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
        experiment::check_out_fresh(exp.dir(), Kind::Learn).map_err(fail)?;
    }
    // Held until the command ends: no other egc writes the directory meanwhile.
    let _lock = exp.lock(Access::Exclusive).map_err(fail)?;
    match fresh {
        true => exp.create().map_err(fail)?,
        false => exp.verify_runs().map_err(fail)?,
    }
    let mut learners = exp.learners().map_err(fail)?;
    let stop = stop_on_ctrl_c();
    let progress = Progress::new(args.common.quiet, Board::of_learners(&exp, &learners));
    eprintln!("{}", exp.header(&learners, pool.current_num_threads()));
    let outcome = exp
        .run(&mut learners, &pool, stop, &progress)
        .map_err(fail)?;
    let dir = exp.dir().display();
    if outcome.summary.interrupted {
        eprintln!(
            "interrupted: what has finished is in `{dir}`; continue with `egc learn --resume {dir}`"
        );
        return Ok(ExitCode::from(130));
    }
    eprintln!(
        "done in {:.1} s: {}",
        outcome.summary.wall_time_s,
        outcome.results(&dir)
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
    let no = experiment::RunNo {
        index: run,
        runs: exp.plan().runs,
    };
    if shard.already_there {
        return Ok(shard_already_there(no, exp.dir()));
    }
    let stop = stop_on_ctrl_c();
    let learners = std::slice::from_ref(&shard.learner);
    let progress = Progress::new(args.common.quiet, Board::of_learners(&exp, learners));
    eprintln!("{}", exp.shard_header(&shard, pool.current_num_threads()));
    let wall = exp
        .run_shard(&mut shard, pool, stop, &progress)
        .map_err(fail)?;
    if shard.learner.has_budget(exp.plan().budget) {
        return Ok(shard_interrupted(no, exp.dir()));
    }
    eprintln!("{}", exp.shard_done(&shard, wall));
    Ok(ExitCode::SUCCESS)
}

/// Check and compile `source`, the experiment's copy in `dir`, saying why it cannot be
/// learned (exit 1 for a wrong file).
pub(super) fn compile(file_name: &str, source: &str, dir: &Path) -> Result<Compiled, ExitCode> {
    experiment::compile(source, dir).map_err(|checked| {
        if !checked.has_errors() {
            return fail(format!("`{file_name}` could not be compiled"));
        }
        eprint!(
            "{}",
            checked.render_human(file_name, source, super::common::style())
        );
        wrong_file(format!("`{file_name}` has errors; nothing was learned"))
    })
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
