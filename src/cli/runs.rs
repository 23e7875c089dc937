//! What `egc learn` and `egc evolve` share: the flags of their independent runs,
//! Ctrl-C, which stops every run after its current generation, and what their shards
//! say.

use std::path::Path;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use egc::experiment::{MissedObjective, RunNo};

/// The flags of a search made of independent runs in parallel.
#[derive(clap::Args, Debug)]
pub struct RunsArgs {
    /// Independent runs, each with its own seed [default: the file's `learn { runs }`,
    /// else 15].
    #[arg(long)]
    pub runs: Option<usize>,
    /// Master seed; each run's seed derives from it and the run's index [default: file,
    /// else 1].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads [default: all cores]. Results do not depend on it.
    #[arg(long, short = 'j')]
    pub jobs: Option<usize>,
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

/// Set by Ctrl-C: every run stops after its current generation.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// From now on Ctrl-C stops the runs (and does not end the process): the flag they
/// watch.
pub fn stop_on_ctrl_c() -> &'static AtomicBool {
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
    &INTERRUPTED
}

/// A shard whose run `no` had ended in `dir` already: exit 0, saying so.
pub fn shard_already_there(no: RunNo, dir: &Path) -> ExitCode {
    eprintln!(
        "{no} (`--run-index {}`) is in `{}` already (same input, settings and index): nothing to do",
        no.index,
        dir.display()
    );
    ExitCode::SUCCESS
}

/// A shard stopped by Ctrl-C before its run `no` ended: exit 130, saying how to go on.
pub fn shard_interrupted(no: RunNo, dir: &Path) -> ExitCode {
    eprintln!(
        "interrupted: {no} is checkpointed in `{}`; the same command continues it",
        dir.display()
    );
    ExitCode::from(130)
}
