//! `egc merge DIR`: the results of an experiment learned as shards (`egc learn
//! --run-index`), as one `egc learn` of all its runs writes them
//! ([`Experiment::merge`]).

use std::path::PathBuf;
use std::process::ExitCode;

use egc::experiment::{Compiled, Experiment, Merged, Stored, array_spec};

use super::EXIT_ERRORS;
use super::common::fail;
use super::learn::compile;

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// The experiment's directory: the `--out` its shards learned into.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
}

pub fn run(args: &MergeArgs) -> ExitCode {
    run_inner(args).unwrap_or_else(|code| code)
}

fn run_inner(args: &MergeArgs) -> Result<ExitCode, ExitCode> {
    let dir = &args.dir;
    let Stored { source, plan } = Stored::read(dir).map_err(fail)?;
    let Compiled {
        program,
        init_spans,
        robots,
    } = compile(&plan.file, &source, dir)?;
    let runs = plan.runs;
    let exp =
        Experiment::new(dir.clone(), plan, source, program, init_spans, robots).map_err(fail)?;
    match exp.merge().map_err(fail)? {
        Merged::Written(outcome) => {
            let s = &outcome.summary;
            eprintln!(
                "merged {runs} runs ({:.1} s of learning, at most {} threads a shard): {}",
                s.wall_time_s,
                s.jobs,
                outcome.results(&dir.display())
            );
            Ok(super::learn::failed(&outcome))
        }
        Merged::Missing(missing) => {
            let list: Vec<String> = missing.iter().map(|r| r.to_string()).collect();
            eprintln!(
                "error: {} of the {runs} runs are not finished in `{}`: {}",
                missing.len(),
                dir.display(),
                list.join(", ")
            );
            eprintln!(
                "learn just those (`--run-index` each), e.g. as a Slurm array: --array={}",
                array_spec(&missing)
            );
            Ok(ExitCode::from(EXIT_ERRORS))
        }
    }
}
