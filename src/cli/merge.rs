//! `egc merge DIR`: the results of an experiment learned as shards (`egc learn
//! --run-index`, [`Experiment::merge`]) or of an evolution grown as shards (`egc evolve
//! --run-index`, [`Evolution::merge`]), as one `egc learn` or `egc evolve` of all its
//! runs writes them. Which of the two DIR holds, its `settings.json` tells.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use egc::evolve::Evolution;
use egc::experiment::{Compiled, Experiment, Kind, Merged, Stored, missing_runs};

use super::common::{fail, failed, wrong_file};
use super::learn::compile;

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// The experiment's directory: the `--out` its shards learned into.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
}

pub fn run(args: &MergeArgs) -> ExitCode {
    let merged = match Kind::of_dir(&args.dir) {
        Some(Kind::Evolve) => merge_evolution(&args.dir),
        // Anything else is read as a learning experiment, which says what is wrong.
        _ => merge_experiment(&args.dir),
    };
    merged.unwrap_or_else(|code| code)
}

fn merge_experiment(dir: &Path) -> Result<ExitCode, ExitCode> {
    let Stored { source, plan } = Stored::read(dir).map_err(fail)?;
    let Compiled {
        program,
        init_spans,
        robots,
    } = compile(&plan.file, &source, dir)?;
    let runs = plan.runs;
    let exp = Experiment::new(dir.to_path_buf(), plan, source, program, init_spans, robots)
        .map_err(fail)?;
    match exp.merge().map_err(fail)? {
        Merged::Written(outcome) => {
            let s = &outcome.summary;
            eprintln!(
                "merged {runs} runs ({:.1} s of learning, at most {} threads a shard): {}",
                s.wall_time_s,
                s.jobs,
                outcome.results(&dir.display())
            );
            Ok(failed(outcome.failed()))
        }
        Merged::Missing(missing) => Ok(wrong_file(missing_runs(dir, runs, &missing, "learn"))),
    }
}

fn merge_evolution(dir: &Path) -> Result<ExitCode, ExitCode> {
    let evolution = Evolution::read(dir).map_err(fail)?;
    let runs = evolution.plan().learn.runs;
    match evolution.merge().map_err(fail)? {
        Merged::Written(outcome) => {
            if let Some(note) = evolution.write_picture(&outcome).map_err(fail)? {
                eprintln!("note: {note}");
            }
            let s = &outcome.summary.summary;
            eprintln!(
                "merged {runs} runs (at most {} threads a shard): {}",
                s.jobs,
                outcome.results(&dir.display())
            );
            Ok(failed(outcome.failed()))
        }
        Merged::Missing(missing) => Ok(wrong_file(missing_runs(dir, runs, &missing, "evolve"))),
    }
}
