//! `egc compare DIR...`, as data and text: experiments' final results side by side, the
//! rank-sum test between each pair, their mean curves in one plot, and warnings where
//! they are not comparable as they stand (different budgets, an unfinished one,
//! different objectives or robots).

use std::path::{Path, PathBuf};

use crate::learn::stats::{self, mann_whitney_u};

use super::{Error, MeanCurves, Results, mean_curves_svg};

/// The files [`Compared::load`] reads in each of `dirs`: an output must not replace one.
pub fn inputs(dirs: &[PathBuf]) -> Vec<PathBuf> {
    dirs.iter()
        .flat_map(|d| [d.join("summary.json"), d.join("curve.csv")])
        .collect()
}

/// A difference between two experiments' final values is called significant below
/// this p-value of the rank-sum test.
const SIGNIFICANT: f64 = 0.05;

/// An experiment (or evolution) as the table, the warnings and the plot name it.
pub struct Compared {
    /// Its directory's name and its optimiser.
    name: String,
    /// Its directory as given.
    dir: String,
    finals: Vec<f64>,
    runs: usize,
    finished: usize,
    interrupted: bool,
    /// The fewest and the most evaluations a run made.
    evaluations: (usize, usize),
    evolved: bool,
    best_so_far: Vec<(f64, f64)>,
    /// How many runs the mean best so far holds.
    mean_runs: usize,
    population_best: Vec<(f64, f64)>,
    /// What its file learned for: the world (robot) it runs and its objective, as
    /// written in its copy of the file (`None`: the copy cannot be read).
    task: Option<Task>,
}

/// The world and the objective of an experiment's file.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Task {
    world: String,
    objective: String,
}

impl Task {
    /// The task of an experiment's copy of its file (`input.egraph`).
    fn read(dir: &Path) -> Option<Task> {
        let source = std::fs::read_to_string(dir.join("input.egraph")).ok()?;
        let file = crate::syntax::parse(&source);
        let mut world = "hopper".to_string();
        let mut objective = None;
        for item in &file.items {
            match item {
                crate::syntax::ast::Item::World(w) => world = w.name.name.clone(),
                crate::syntax::ast::Item::Maximize(m) => {
                    let text = source.get(m.span.start..m.span.end)?;
                    objective = Some(text.split_whitespace().collect::<Vec<_>>().join(" "));
                }
                _ => {}
            }
        }
        Some(Task {
            world,
            objective: objective?,
        })
    }
}

impl Compared {
    pub fn load(dir: &Path) -> Result<Self, Error> {
        let results = Results::read(dir)?;
        let s = &results.summary;
        let name = format!(
            "{} ({})",
            dir.file_name().map_or_else(
                || dir.display().to_string(),
                |n| n.to_string_lossy().into_owned()
            ),
            s.optimizer.name()
        );
        let evaluations = s.runs.iter().map(|r| r.evaluations);
        Ok(Compared {
            name,
            dir: dir.display().to_string(),
            finals: s.finals(),
            runs: s.runs.len(),
            finished: s.runs.iter().filter(|r| r.finished).count(),
            interrupted: s.interrupted,
            evaluations: (
                evaluations.clone().min().unwrap_or(0),
                evaluations.max().unwrap_or(0),
            ),
            evolved: results.evolved,
            best_so_far: results.mean_best_so_far,
            mean_runs: results.mean_runs,
            population_best: results.mean_population_best,
            task: Task::read(dir),
        })
    }

    /// Its budget as the warnings name it: runs, and evaluations per run.
    fn budget(&self) -> String {
        format!("{} runs x {} evaluations", self.runs, self.evaluations.1)
    }

    fn evaluations_text(&self) -> String {
        match self.evaluations {
            (lo, hi) if lo == hi => hi.to_string(),
            (lo, hi) => format!("{lo}-{hi}"),
        }
    }
}

/// What makes the comparison unfair, one line each: unfinished experiments, unequal
/// budgets.
pub fn warnings(exps: &[Compared]) -> Vec<String> {
    let mut out = Vec::new();
    for e in exps {
        if e.finished < e.runs || e.interrupted {
            let command = if e.evolved { "evolve" } else { "learn" };
            out.push(format!(
                "`{}` is unfinished: {} of its {} runs spent their budget; `egc {command} --resume {}` continues it",
                e.dir, e.finished, e.runs, e.dir
            ));
        }
    }
    // A run stops at the end of the generation that reaches its budget, so equal
    // budgets can end a few evaluations apart (6,000 against 5,996): only a difference
    // of more than 1% is unequal.
    let unequal = |a: &Compared, b: &Compared| {
        let (x, y) = (a.evaluations.1 as f64, b.evaluations.1 as f64);
        a.runs != b.runs || (x - y).abs() > 0.01 * x.max(y)
    };
    if exps.windows(2).any(|w| unequal(&w[0], &w[1])) {
        let each: Vec<String> = exps
            .iter()
            .map(|e| format!("{}: {}", e.name, e.budget()))
            .collect();
        out.push(format!(
            "the budgets differ ({}); compare at equal `--runs` and `--evaluations`",
            each.join(", ")
        ));
    }
    // Values of different objectives, or of one objective on different robots, are
    // not on one scale: the rank-sum test says nothing of them.
    let tasks: Vec<&Task> = exps.iter().filter_map(|e| e.task.as_ref()).collect();
    if tasks.windows(2).any(|w| w[0] != w[1]) {
        let what = if tasks.windows(2).any(|w| w[0].world != w[1].world) {
            "worlds (robots) and objectives"
        } else {
            "objectives"
        };
        let each: Vec<String> = exps
            .iter()
            .filter_map(|e| {
                let t = e.task.as_ref()?;
                Some(format!(
                    "{}: world `{}`, `{}`",
                    e.name, t.world, t.objective
                ))
            })
            .collect();
        out.push(format!(
            "the experiments' files have different {what} ({}): their values are not comparable, and neither is the test",
            each.join("; ")
        ));
    }
    out
}

/// The table of final values, then the rank-sum test of each pair.
pub fn table(exps: &[Compared]) -> String {
    let mut out = format!(
        "{:<40} {:>4} {:>11} {:>9} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9}\n",
        "experiment", "runs", "evals/run", "mean", "std", "min", "q1", "median", "q3", "max"
    );
    for e in exps {
        let s = stats::summary(&e.finals);
        out.push_str(&format!(
            "{:<40} {:>4} {:>11} {:>9.4} {:>8.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4}\n",
            e.name,
            s.n,
            e.evaluations_text(),
            s.mean,
            s.std_dev,
            s.min,
            s.q1,
            s.median,
            s.q3,
            s.max
        ));
    }
    if exps.len() > 1 {
        out.push_str("\nrank-sum test (Mann-Whitney U, two-sided) of the final best values:\n");
        for (i, a) in exps.iter().enumerate() {
            for b in &exps[i + 1..] {
                let Some(r) = mann_whitney_u(&a.finals, &b.finals) else {
                    continue;
                };
                let (ma, mb) = (stats::median(&a.finals), stats::median(&b.finals));
                let verdict = if ma == mb {
                    "equal medians".to_string()
                } else if r.p_value >= SIGNIFICANT {
                    format!("no significant difference (p >= {SIGNIFICANT})")
                } else {
                    let higher = if ma > mb { a } else { b };
                    format!("higher median: {}", higher.name)
                };
                out.push_str(&format!(
                    "  {} vs {}: U = {}, p = {:.4}{}: {verdict}\n",
                    a.name,
                    b.name,
                    r.u,
                    r.p_value,
                    if r.exact { " exact" } else { "" },
                ));
            }
        }
    }
    out
}

/// Each experiment's mean best so far (and, for a learning experiment, its mean best in
/// population) against evaluations, the legend saying how many runs each mean holds.
pub fn curves_svg(exps: &[Compared]) -> svg::Document {
    let names: Vec<String> = exps
        .iter()
        .map(|e| {
            format!(
                "{}, mean of {}",
                e.name,
                crate::diag::count(e.mean_runs, "run")
            )
        })
        .collect();
    let curves: Vec<MeanCurves> = exps
        .iter()
        .zip(&names)
        .map(|(e, name)| MeanCurves {
            name,
            best_so_far: &e.best_so_far,
            population_best: (!e.evolved).then_some(&e.population_best[..]),
        })
        .collect();
    mean_curves_svg(&curves)
}
