//! `egc evolve`: structure learning. The search over graph structures and what it
//! writes is [`crate::evolve`]; this command reads the flags, checks the file and
//! reports, as `egc learn` does (progress display, Ctrl-C, `--resume`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::diag::count;
use crate::evolve::{self, Evolution, Status, Structure};
use crate::experiment::{self, Access, DirLock, Request, RunNo};

use super::learn::{compile, fail};
use super::progress::{Board, Progress};
use super::runs::{RunsArgs, stop_on_ctrl_c};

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
    #[command(flatten)]
    pub common: RunsArgs,
}

pub fn run(args: &EvolveArgs) -> ExitCode {
    run_inner(args).unwrap_or_else(|code| code)
}

fn run_inner(args: &EvolveArgs) -> Result<ExitCode, ExitCode> {
    let read = |file: &PathBuf, dir: &Path| super::common::read_copy(file, dir).map_err(fail);
    let (evolution, fresh) = match &args.resume {
        Some(dir) => {
            let evolution = Evolution::read(dir).map_err(fail)?;
            if let Some(file) = &args.file
                && read(file, dir)? != evolution.source()
            {
                return Err(fail(format!(
                    "`{}` differs from the file the evolution in `{}` grows from; resume without FILE, or start a new evolution",
                    file.display(),
                    dir.display()
                )));
            }
            (evolution, false)
        }
        None => {
            let file = args
                .file
                .as_ref()
                .expect("clap requires FILE without --resume");
            let name = file.display().to_string();
            let dir = args.out.clone().unwrap_or_else(|| {
                let stem = file.file_stem().map(|s| s.to_string_lossy().into_owned());
                PathBuf::from(format!("{}.evolve", stem.unwrap_or_else(|| "egc".into())))
            });
            let source = read(file, &dir)?;
            let (program, _, _) = compile(&name, &source, &dir)?;
            let plan = new_plan(args, &program, &name).map_err(fail)?;
            if program.graph.objective.is_none() {
                return Err(super::learn::wrong_file(experiment::Error::NoObjective {
                    file: name,
                }));
            }
            (Evolution::new(dir, plan, source), true)
        }
    };
    // Every flag is checked before anything is written.
    let pool = experiment::workers(args.common.jobs).map_err(fail)?;
    let dir = evolution.dir().to_path_buf();
    if fresh {
        // Before the lock, which would leave `.lock` in a directory that is not ours.
        // An evolution is refused under the lock (a busy one is then said to be busy).
        match experiment::check_out(&dir, experiment::Kind::Evolve, false) {
            Ok(()) | Err(experiment::Error::Exists { .. }) => {}
            Err(e) => return Err(fail(e)),
        }
    }
    let _lock = DirLock::take(&dir, Access::Exclusive).map_err(fail)?;
    if fresh {
        evolution.create().map_err(fail)?;
    }
    let mut runs = evolution.runs().map_err(fail)?;
    let stop = stop_on_ctrl_c();

    let plan = evolution.plan();
    let earlier = runs.iter().map(|r| (r.state.run, r.evaluations()));
    let finished = runs.iter().filter(|r| r.state.finished).count();
    let board = Board::new(plan.learn.runs, plan.total(), earlier, finished);
    let progress = Progress::new(args.common.quiet, board);
    let shown = dir.display();
    eprintln!(
        "evolving `{}` -> {shown}\n  {} x {} evaluations, {}: half for the given graph,\n  the rest shared by {}\n{}",
        plan.learn.file,
        count(plan.learn.runs, "run"),
        plan.total(),
        count(pool.current_num_threads(), "thread"),
        count(plan.structures, "mutated structure"),
        super::common::indented(&format!("inner loop {}", plan.learn.optimizer_text()), 80),
    );
    let outcome = evolution
        .run(&mut runs, &pool, stop, &progress)
        .map_err(fail)?;
    if let Some(dot) = &outcome.best_dot {
        match super::graph::render_svg(dot) {
            Ok(svg) => crate::files::write_owned(&dir.join("best.svg"), &svg)
                .map_err(|e| fail(format!("cannot write `{shown}/best.svg`: {e}")))?,
            Err(why) => eprintln!("note: no `best.svg` ({why}); `best.dot` is there"),
        }
    }
    let s = &outcome.summary;
    if s.summary.interrupted {
        eprintln!(
            "interrupted: what has been done is in `{shown}`; continue with `egc evolve --resume {shown}`"
        );
        return Ok(ExitCode::from(130));
    }
    let changed = s
        .evolve
        .runs
        .iter()
        .filter(|r| !r.best_mutations.is_empty())
        .count();
    eprintln!(
        "done in {:.1} s: best objective {}; results in `{shown}`\n  {} tried, {} rejected by the checker\n  {}",
        s.summary.wall_time_s,
        crate::sim::fixed(s.summary.best_fitness.unwrap_or(f64::NAN), 4),
        count(s.evolve.tried, "structure"),
        s.evolve.rejected,
        match (s.evolve.runs.len(), changed) {
            (1, 1) => "the best graph differs from the given one".to_string(),
            (1, _) => "the best graph is the given one".to_string(),
            (n, _) => format!("{changed} of the {n} runs' best graphs differ from the given one"),
        },
    );
    // The clean hops of the runs' best motions, as `egc learn` tells them (none for a
    // robot whose motions are not judged hops).
    let judged = s.summary.runs.iter().any(|r| r.motion.is_some());
    if judged {
        eprintln!(
            "  clean hops: {} of the {} runs' best motions (`egc simulate` says why)",
            s.summary.clean_hops(),
            s.summary.runs.len()
        );
    }
    if s.summary.best_fitness.is_none() {
        eprintln!("error: every candidate failed");
        return Ok(ExitCode::from(super::EXIT_ERRORS));
    }
    Ok(ExitCode::SUCCESS)
}

/// The command line over the file's `learn { }` block over evolve's defaults.
fn new_plan(
    args: &EvolveArgs,
    program: &crate::graph::Program,
    file_name: &str,
) -> Result<evolve::Plan, String> {
    let request = Request {
        runs: args.common.runs,
        evaluations: Some(
            args.evaluations
                .or(program.learn.evaluations)
                .unwrap_or(6000),
        ),
        seed: args.common.seed,
        optimizer: Some(
            args.optimizer
                .clone()
                .or(program.learn.optimizer.clone())
                .unwrap_or_else(|| "cmaes".into()),
        ),
        missed_objective: args.common.missed_objective,
        ..Request::default()
    };
    let mut learn =
        experiment::Plan::new(&request, &program.learn, file_name).map_err(|e| e.to_string())?;
    if learn.worlds > 1 {
        eprintln!(
            "note: `evolve` scores every structure in the file's own world; `worlds` is for `egc learn`"
        );
        learn.worlds = 1;
        learn.score = experiment::Score::Mean;
    }
    let structures = args.structures.unwrap_or(3);
    if structures == 0 {
        return Err(
            "`--structures` must be at least 1 (with none, `egc learn` is the command)".into(),
        );
    }
    let child_sigma0 = args.child_sigma0.unwrap_or(0.1);
    if !(child_sigma0 > 0.0 && child_sigma0 <= 1.0) {
        return Err(format!(
            "`--child-sigma0` is {child_sigma0}; it is a fraction of each range, in (0, 1]"
        ));
    }
    let plan = evolve::Plan {
        version: 1,
        learn,
        structures,
        child_sigma0,
    };
    let share = plan.allotted(1) - plan.allotted(0);
    if share == 0 {
        return Err(format!(
            "`--evaluations {}` leaves no evaluation for each of the {structures} mutated structures",
            plan.total()
        ));
    }
    Ok(plan)
}

/// The progress display watches the evolution's runs.
impl evolve::Observer for Progress {
    fn generation(&self, run: usize, evaluations: usize, best: Option<f64>) {
        self.advance(run, None, evaluations, best);
    }

    fn structure_done(&self, run: usize, s: &Structure) {
        let what = s
            .mutation
            .as_ref()
            .map_or("the given graph".to_string(), |m| m.describe());
        let runs = self.runs();
        let no = RunNo { index: run, runs };
        let line = match s.status {
            Status::Rejected => format!(
                "{no} structure {}: {what}: rejected ({})",
                s.id,
                s.rejection.as_deref().unwrap_or("")
            ),
            _ => format!(
                "{no} structure {}: {what}: best {}",
                s.id,
                crate::sim::fixed(s.best_fitness.unwrap_or(f64::NAN), 4)
            ),
        };
        self.say(&line);
    }

    fn run_finished(&self, run: usize, best: Option<f64>, finished: usize, _runs: usize) {
        self.finish(run, best, finished);
    }

    fn runs_ended(&self) {
        self.end();
    }
}
