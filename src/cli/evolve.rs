//! `egc evolve`: structure learning; or, with `--run-index`, one run of it as a shard
//! for `egc merge`. The search over graph structures and what it writes is
//! [`egc::evolve`]; this command reads the flags, checks the file and reports, as
//! `egc learn` does (progress display, Ctrl-C, `--resume`, shards).

use std::path::PathBuf;
use std::process::ExitCode;

use egc::evolve::{self, Evolution, EvolveOutcome};
use egc::experiment::{self, Access, DirLock, Kind};
use egc::progress::{Board, Progress};

use super::common::{fail, wrong_file};
use super::learn::compile;
use super::runs::{RunsArgs, shard_already_there, shard_interrupted, stop_on_ctrl_c};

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
    let (evolution, fresh) = match &args.resume {
        Some(dir) => {
            let evolution = Evolution::read(dir).map_err(fail)?;
            if let Some(file) = &args.file {
                Kind::Evolve
                    .same_input(file, dir, evolution.source())
                    .map_err(fail)?;
            }
            (evolution, false)
        }
        None => {
            let file = args
                .file
                .as_ref()
                .expect("clap requires FILE without --resume");
            let name = file.display().to_string();
            let dir = args
                .out
                .clone()
                .unwrap_or_else(|| Kind::Evolve.default_dir(file));
            let source = egc::input::read_copy(file, &dir).map_err(fail)?;
            let program = compile(&name, &source, &dir)?.program;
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
            let plan = evolve::Plan::new(&asked, &program, &name, &mut notes);
            for note in notes {
                eprintln!("note: {note}");
            }
            let plan = plan.map_err(fail)?;
            if program.graph.objective.is_none() {
                return Err(wrong_file(experiment::Error::NoObjective { file: name }));
            }
            (Evolution::new(dir, plan, source), true)
        }
    };
    // Every flag is checked before anything is written.
    let pool = experiment::workers(args.common.jobs).map_err(fail)?;
    if let Some(run) = args.run_index {
        return shard(evolution, run, &pool, args);
    }
    let dir = evolution.dir().to_path_buf();
    if fresh {
        experiment::check_out_fresh(&dir, Kind::Evolve).map_err(fail)?;
    }
    let _lock = DirLock::take(&dir, Access::Exclusive).map_err(fail)?;
    if fresh {
        evolution.create().map_err(fail)?;
    }
    let mut runs = evolution.runs().map_err(fail)?;
    let stop = stop_on_ctrl_c();
    let board = Board::of_evolution(evolution.plan(), &runs);
    let progress = Progress::new(args.common.quiet, board);
    eprintln!("{}", evolution.header(pool.current_num_threads()));
    let outcome = evolution
        .run(&mut runs, &pool, stop, &progress)
        .map_err(fail)?;
    picture(&evolution, &outcome)?;
    let shown = dir.display();
    let s = &outcome.summary.summary;
    if s.interrupted {
        eprintln!(
            "interrupted: what has been done is in `{shown}`; continue with `egc evolve --resume {shown}`"
        );
        return Ok(ExitCode::from(130));
    }
    eprintln!("{}", outcome.results(&shown));
    Ok(failed(&outcome))
}

/// `best.svg`, saying why when Graphviz cannot draw it.
pub(super) fn picture(evolution: &Evolution, outcome: &EvolveOutcome) -> Result<(), ExitCode> {
    if let Some(note) = evolution.write_picture(outcome).map_err(fail)? {
        eprintln!("note: {note}");
    }
    Ok(())
}

/// Exit 1, saying so, when no candidate of any run got a score.
pub(super) fn failed(outcome: &EvolveOutcome) -> ExitCode {
    match outcome.summary.summary.best_fitness {
        Some(_) => ExitCode::SUCCESS,
        None => {
            eprintln!("error: every candidate failed");
            ExitCode::from(super::EXIT_ERRORS)
        }
    }
}

/// Grow run `run` of the evolution as a shard.
fn shard(
    mut evolution: Evolution,
    run: usize,
    pool: &rayon::ThreadPool,
    args: &EvolveArgs,
) -> Result<ExitCode, ExitCode> {
    let mut shard = evolution.join(run).map_err(fail)?;
    let no = shard.no(&evolution);
    if shard.already_there {
        return Ok(shard_already_there(no, evolution.dir()));
    }
    let stop = stop_on_ctrl_c();
    let runs = std::slice::from_ref(&shard.run);
    let progress = Progress::new(
        args.common.quiet,
        Board::of_evolution(evolution.plan(), runs),
    );
    eprintln!(
        "{}",
        evolution.shard_header(&shard, pool.current_num_threads())
    );
    let wall = evolution
        .run_shard(&mut shard, pool, stop, &progress)
        .map_err(fail)?;
    if !shard.run.state.finished {
        return Ok(shard_interrupted(no, evolution.dir()));
    }
    eprintln!("{}", evolution.shard_done(&shard, wall));
    Ok(ExitCode::SUCCESS)
}
