//! What `egc learn` and `egc evolve` share: the flags of their independent runs, and
//! running them (Ctrl-C stops every run after its current generation).

use std::process::ExitCode;

use egc::experiment::{self, MissedObjective};
use egc::search::{Ended, Search};

use super::common::fail;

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

/// Every run of `search` (`fresh`: a new one), or with `--run-index` one of them as a
/// shard ([`egc::search`]), once every flag is checked; exit 0 when done, 1 when every
/// candidate failed, 130 when interrupted.
pub fn search<S: Search>(
    mut search: S,
    fresh: bool,
    run_index: Option<usize>,
    common: &RunsArgs,
) -> Result<ExitCode, ExitCode> {
    // Every flag is checked before anything is written.
    let pool = experiment::workers(common.jobs).map_err(fail)?;
    let say = |text: &str| eprintln!("{text}");
    let ended = match run_index {
        Some(run) => egc::search::shard(&mut search, run, &pool, common.quiet, &say),
        None => egc::search::run(&search, fresh, &pool, common.quiet, &say),
    };
    Ok(match ended.map_err(fail)? {
        Ended::Done { text, failed } => {
            eprintln!("{text}");
            super::common::failed(failed)
        }
        Ended::Interrupted(text) => {
            eprintln!("{text}");
            ExitCode::from(130)
        }
    })
}
