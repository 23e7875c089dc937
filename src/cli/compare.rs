//! `egc compare DIR...`: the final results of learning experiments side by side, the
//! rank-sum test between each pair, and their mean curves against evaluations in one
//! plot (learning.md "What to report").

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::learn::stats::{self, mann_whitney_u};
use crate::plot::{self, Chart, PALETTE, Series};

use super::{EXIT_FAILURE, write_atomic};

#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    /// Output directories of `egc learn` runs.
    #[arg(required = true, num_args = 1.., value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Also plot the mean best-so-far of each against evaluations (SVG).
    #[arg(long, value_name = "SVG")]
    pub svg: Option<PathBuf>,
}

struct Experiment {
    name: String,
    finals: Vec<f64>,
    /// (evaluations, mean over runs of the population's best), per generation.
    curve: Vec<(f64, f64)>,
}

fn load(dir: &Path) -> Result<Experiment, String> {
    let text = std::fs::read_to_string(dir.join("summary.json"))
        .map_err(|e| format!("`{}` holds no learning results: {e}", dir.display()))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| format!("`{}/summary.json` is damaged: {e}", dir.display()))?;
    let finals = v["runs"]
        .as_array()
        .map(|runs| {
            runs.iter()
                .filter_map(|r| r["best_fitness"].as_f64())
                .collect()
        })
        .unwrap_or_default();
    let mut reader = csv::Reader::from_path(dir.join("curve.csv"))
        .map_err(|e| format!("cannot read `{}/curve.csv`: {e}", dir.display()))?;
    // generation -> (evaluations, sum, count)
    let mut rows: Vec<(f64, f64, usize)> = Vec::new();
    for rec in reader.records() {
        let rec = rec.map_err(|e| format!("`{}/curve.csv` is damaged: {e}", dir.display()))?;
        let num = |i: usize| rec.get(i).and_then(|s| s.parse::<f64>().ok());
        let (Some(g), Some(evals), Some(best)) = (num(1), num(2), num(3)) else {
            continue;
        };
        let g = g as usize;
        if rows.len() <= g {
            rows.resize(g + 1, (0.0, 0.0, 0));
        }
        if best.is_finite() {
            rows[g].0 = rows[g].0.max(evals);
            rows[g].1 += best;
            rows[g].2 += 1;
        }
    }
    let curve = rows
        .iter()
        .filter(|r| r.2 > 0)
        .map(|r| (r.0, r.1 / r.2 as f64))
        .collect();
    let name = format!(
        "{} ({})",
        dir.file_name().map_or_else(
            || dir.display().to_string(),
            |n| n.to_string_lossy().into_owned()
        ),
        v["optimizer"].as_str().unwrap_or("?")
    );
    Ok(Experiment {
        name,
        finals,
        curve,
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
        let chart = Chart {
            title: "mean best in population over runs".into(),
            x_label: "evaluations".into(),
            y_label: "objective".into(),
            series: exps
                .iter()
                .enumerate()
                .map(|(i, e)| Series {
                    name: e.name.clone(),
                    points: e.curve.clone(),
                    color: PALETTE[i % PALETTE.len()].into(),
                })
                .collect(),
            ..Chart::default()
        };
        let (w, h) = (900.0, 380.0);
        let doc = plot::stack(vec![(chart.render(0.0, 0.0, w, h), w, h)]);
        if let Err(e) = write_atomic(path, doc.to_string().as_bytes()) {
            eprintln!("error: cannot write `{}`: {e}", path.display());
            return ExitCode::from(EXIT_FAILURE);
        }
    }
    ExitCode::SUCCESS
}
