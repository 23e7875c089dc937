//! `egc compare DIR...`: the final results of learning experiments side by side, the
//! rank-sum test between each pair, and their mean curves against evaluations in one
//! plot.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::experiment::{self, Results};
use crate::learn::stats::{self, mann_whitney_u};

use super::EXIT_FAILURE;

#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    /// Output directories of `egc learn` runs.
    #[arg(required = true, num_args = 1.., value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Also plot the mean best-so-far of each against evaluations (SVG).
    #[arg(long, value_name = "SVG")]
    pub svg: Option<PathBuf>,
}

/// An experiment as the table and the plot name it: its directory and optimiser.
struct Experiment {
    name: String,
    finals: Vec<f64>,
    curve: Vec<(f64, f64)>,
}

fn load(dir: &Path) -> Result<Experiment, experiment::Error> {
    let results = Results::read(dir)?;
    let name = format!(
        "{} ({})",
        dir.file_name().map_or_else(
            || dir.display().to_string(),
            |n| n.to_string_lossy().into_owned()
        ),
        results.summary.optimizer.name()
    );
    Ok(Experiment {
        name,
        finals: results.summary.finals(),
        curve: results.mean_curve,
    })
}

pub fn run(args: &CompareArgs) -> ExitCode {
    let mut exps = Vec::new();
    for d in &args.dirs {
        match load(d) {
            Ok(e) => exps.push(e),
            Err(msg) => {
                eprintln!("error: {msg}");
                return ExitCode::from(EXIT_FAILURE);
            }
        }
    }
    println!(
        "{:<40} {:>4} {:>9} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "experiment", "runs", "mean", "std", "min", "q1", "median", "q3", "max"
    );
    for e in &exps {
        let s = stats::summary(&e.finals);
        println!(
            "{:<40} {:>4} {:>9.4} {:>8.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4}",
            e.name, s.n, s.mean, s.std_dev, s.min, s.q1, s.median, s.q3, s.max
        );
    }
    if exps.len() > 1 {
        println!("\nrank-sum test (Mann-Whitney U, two-sided) of the final best values:");
        for i in 0..exps.len() {
            for j in i + 1..exps.len() {
                if let Some(r) = mann_whitney_u(&exps[i].finals, &exps[j].finals) {
                    let higher = if stats::median(&exps[i].finals) >= stats::median(&exps[j].finals)
                    {
                        &exps[i].name
                    } else {
                        &exps[j].name
                    };
                    println!(
                        "  {} vs {}: U = {}, p = {:.4}{} (higher median: {})",
                        exps[i].name,
                        exps[j].name,
                        r.u,
                        r.p_value,
                        if r.exact { " exact" } else { "" },
                        higher
                    );
                }
            }
        }
    }
    if let Some(path) = &args.svg {
        let curves: Vec<_> = exps
            .iter()
            .map(|e| (e.name.as_str(), &e.curve[..]))
            .collect();
        let doc = experiment::mean_curves_svg(&curves);
        if let Err(e) = crate::files::write(path, doc.to_string().as_bytes()) {
            eprintln!("error: cannot write `{}`: {e}", path.display());
            return ExitCode::from(EXIT_FAILURE);
        }
    }
    ExitCode::SUCCESS
}
