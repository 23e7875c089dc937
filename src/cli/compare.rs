//! `egc compare DIR...`: the final results of learning experiments (or evolutions)
//! side by side, and their mean curves in one plot ([`egc::experiment::compare`]).

use std::path::PathBuf;
use std::process::ExitCode;

use egc::experiment::compare::{self, Compared};

use super::EXIT_FAILURE;

#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    /// Output directories of `egc learn` or `egc evolve`.
    #[arg(required = true, num_args = 1.., value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Also plot each one's mean best so far (solid) and mean best in population
    /// (dashed) against evaluations (SVG).
    #[arg(long, value_name = "SVG")]
    pub svg: Option<PathBuf>,
}

pub fn run(args: &CompareArgs) -> ExitCode {
    let inputs = compare::inputs(&args.dirs);
    if let Err(msg) = egc::files::check_outputs(&[("--svg", args.svg.as_deref())], &inputs) {
        eprintln!("error: {msg}");
        return ExitCode::from(EXIT_FAILURE);
    }
    let mut exps = Vec::new();
    for d in &args.dirs {
        match Compared::load(d) {
            Ok(e) => exps.push(e),
            Err(msg) => {
                eprintln!("error: {msg}");
                return ExitCode::from(EXIT_FAILURE);
            }
        }
    }
    for w in compare::warnings(&exps) {
        eprintln!("warning: {w}");
    }
    print!("{}", compare::table(&exps));
    if let Some(path) = &args.svg {
        let doc = compare::curves_svg(&exps);
        if let Err(e) = egc::files::write(path, doc.to_string().as_bytes()) {
            eprintln!("error: cannot write `{}`: {e}", path.display());
            return ExitCode::from(EXIT_FAILURE);
        }
    }
    ExitCode::SUCCESS
}
