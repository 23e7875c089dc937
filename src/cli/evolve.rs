//! `egc evolve`: structure learning; or, with `--run-index`, one run of it as a shard
//! for `egc merge`. The search over graph structures and what it writes is
//! [`egc::evolve`]; this command reads the flags, checks the file and reports, as
//! `egc learn` does (progress display, Ctrl-C, `--resume`, shards).

use std::path::PathBuf;
use std::process::ExitCode;

use egc::evolve::{self, Evolution};
use egc::experiment;
use egc::search::Opened;

use super::common::{fail, wrong_file};
use super::learn::compile;
use super::runs::{RunsArgs, search};

#[derive(clap::Args, Debug)]
pub struct EvolveArgs {
    /// The `.egraph` file to grow structures from (not needed with `--resume`).
    #[arg(required_unless_present = "resume")]
    pub file: Option<PathBuf>,
    /// Evaluations per run, over all its structures [default: the file's
    /// `learn { evaluations }`, else 6000].
    #[arg(long)]
    pub evaluations: Option<usize>,
    /// Mutated structures per run: half the evaluations tune the given graph, the
    /// other half is shared equally by these [default: 3].
    #[arg(long, value_name = "K")]
    pub structures: Option<usize>,
    /// Initial step size of a mutated structure's search, as a fraction of each range
    /// (it starts at its parent's tuned values) [default: 0.1].
    #[arg(long, value_name = "S")]
    pub child_sigma0: Option<f64>,
    /// The inner loop's optimiser: `cmaes`, `sep-cmaes`, `mgg-spx` or `random`
    /// [default: file, else cmaes].
    #[arg(long)]
    pub optimizer: Option<String>,
    /// Output directory [default: `<file stem>.evolve`].
    #[arg(short = 'o', long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the interrupted evolution in DIR, with its own settings.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "runs", "evaluations", "structures", "child_sigma0", "seed", "optimizer", "missed_objective"])]
    pub resume: Option<PathBuf>,
    /// Grow only the run of index I (0 to `--runs` - 1: index 2 is run 3), with the seed
    /// it has among them, into `--out` beside the other runs' shards; `egc merge DIR`
    /// writes the results.
    #[arg(long, value_name = "I", conflicts_with = "resume")]
    pub run_index: Option<usize>,
    #[command(flatten)]
    pub common: RunsArgs,
}

pub fn run(args: &EvolveArgs) -> ExitCode {
    run_inner(args).unwrap_or_else(|code| code)
}

fn run_inner(args: &EvolveArgs) -> Result<ExitCode, ExitCode> {
    let (resume, out) = (args.resume.as_deref(), args.out.as_deref());
    let opened = Opened::<evolve::Plan>::new(resume, args.file.as_deref(), out).map_err(fail)?;
    let fresh = opened.stored.is_none();
    let plan = match opened.stored {
        Some(plan) => plan,
        None => {
            let (file, source) = (&opened.file, &opened.source);
            let program = compile(file, source, &opened.dir)?.program;
            let asked = evolve::Asked {
                runs: args.common.runs,
                evaluations: args.evaluations,
                structures: args.structures,
                child_sigma0: args.child_sigma0,
                optimizer: args.optimizer.clone(),
                seed: args.common.seed,
                missed_objective: args.common.missed_objective,
            };
            let mut notes = Vec::new();
            let plan = evolve::Plan::new(&asked, &program, file, &mut notes);
            for note in notes {
                eprintln!("note: {note}");
            }
            let plan = plan.map_err(fail)?;
            if program.graph.objective.is_none() {
                let file = file.clone();
                return Err(wrong_file(experiment::Error::NoObjective { file }));
            }
            plan
        }
    };
    let evolution = Evolution::new(opened.dir, plan, opened.source);
    search(evolution, fresh, args.run_index, &args.common)
}
