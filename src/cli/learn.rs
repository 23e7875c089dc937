//! `egc learn`: tune a file's `learn` values with MGG + SPX (or CMA-ES, random search),
//! several independent runs in parallel, checkpointed so an interrupted experiment can
//! be resumed; or, with `--run-index`, one run of them as a shard for `egc merge`. The
//! experiment itself, and what it writes, is [`egc::experiment`]; this command reads
//! the flags, compiles the file and reports.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use egc::experiment::{self, Compiled, Experiment, Plan, Request};
use egc::graph::Program;
use egc::search::Opened;

use super::common::{fail, wrong_file};
use super::runs::{RunsArgs, search};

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
    if args.resume.is_some() && args.common.missed_objective.is_some() {
        return Err(fail(
            "`--resume` continues with the experiment's own settings; drop `--missed-objective`",
        ));
    }
    let (resume, out) = (args.resume.as_deref(), args.out.as_deref());
    let opened = Opened::<Plan>::new(resume, args.file.as_deref(), out).map_err(fail)?;
    let Compiled {
        program,
        init_spans,
        robots,
    } = compile(&opened.file, &opened.source, &opened.dir)?;
    let fresh = opened.stored.is_none();
    let plan = match opened.stored {
        Some(p) => p,
        None => new_plan(args, &program, &opened.file).map_err(fail)?,
    };
    if program.graph.objective.is_none() {
        // The file is wrong (exit 1), as `egc check` warns (EG207); a bad flag (exit 2)
        // is said first.
        let file = opened.file;
        return Err(wrong_file(experiment::Error::NoObjective { file }));
    }
    let (dir, source) = (opened.dir, opened.source);
    let exp = Experiment::new(dir, plan, source, program, init_spans, robots).map_err(fail)?;
    search(exp, fresh, args.run_index, &args.common)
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
