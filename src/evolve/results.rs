//! The results of an evolution, built from its runs' states alone: `lineage.csv`,
//! `curve.csv` (in `learn`'s columns, so `egc compare` reads an evolution as it reads
//! an experiment: a run's "population best" is its best so far), `curve.svg` (the
//! runs' best so far against evaluations), `best.egraph` (the best structure of all
//! runs with its best values, in the `egc fmt` layout), `best.dot` (its picture, as
//! `egc graph` draws it) and `summary.json` (`learn`'s summary, and evolve's own part).

use serde::{Deserialize, Serialize};

use crate::experiment::{FinalStats, RunCurve, RunSummary, Summary, file_name, panels, runs_chart};
use crate::files;
use crate::learn::stats;
use crate::plot::{Band, Chart, PALETTE, Series};

use super::Evolution;
use super::Structure;
use super::lineage::lineage_csv;
use super::run::{Run, Status, check_in, seeded_source};

/// `summary.json`: `learn`'s summary (so `compare` reads it), and evolve's part.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvolveSummary {
    #[serde(flatten)]
    pub summary: Summary,
    pub evolve: EvolveStats,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvolveStats {
    pub structures_per_run: usize,
    pub child_sigma0: f64,
    /// Structures tried in all runs, the given graphs included.
    pub tried: usize,
    /// Of those, refused by the checker (never evaluated).
    pub rejected: usize,
    pub runs: Vec<RunEvolution>,
    /// The structure `best.egraph` is: (run, structure).
    pub best_structure: Option<(usize, usize)>,
}

/// One run's structures in brief.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunEvolution {
    pub run: usize,
    pub tried: usize,
    pub rejected: usize,
    /// Its best structure, and the mutations from the given graph to it, in order.
    pub best_structure: Option<usize>,
    pub best_mutations: Vec<String>,
}

/// What writing the results found out, besides the files.
pub struct EvolveOutcome {
    pub summary: EvolveSummary,
    /// `best.dot`'s text, for the picture.
    pub best_dot: Option<String>,
}

/// The mutations from the given graph to structure `id` of `run`, oldest first.
fn ancestry(run: &Run, id: usize) -> Vec<String> {
    let mut out = Vec::new();
    let mut at = Some(id);
    while let Some(i) = at {
        let s = &run.state.structures[i];
        if let Some(m) = &s.mutation {
            out.push(format!("{}: {}", m.kind(), m.describe()));
        }
        at = s.parent;
    }
    out.reverse();
    out
}

/// Each run's best so far against evaluations, and over all runs on a grid of 100
/// steps of the budget.
fn curve_svg(file: &str, runs: &[Run], total: usize) -> svg::Document {
    let steps = 100;
    let mut rows: Vec<(f64, stats::Summary)> = Vec::new();
    for k in 1..=steps {
        let at = total * k / steps;
        let values: Vec<f64> = runs
            .iter()
            .filter_map(|r| {
                r.state
                    .curve
                    .iter()
                    .take_while(|p| p.evaluations <= at)
                    .last()
                    .and_then(|p| p.best)
            })
            .collect();
        if !values.is_empty() {
            rows.push((at as f64, stats::summary(&values)));
        }
    }
    let name = file_name(file);
    let curves: Vec<RunCurve> = runs
        .iter()
        .map(|r| RunCurve {
            run: r.state.run,
            best_so_far: r
                .state
                .curve
                .iter()
                .filter_map(|p| Some((p.evaluations as f64, p.best?)))
                .collect(),
            // A run keeps its best so far only.
            population_best: None,
        })
        .collect();
    let each = runs_chart(format!("{name}: each evolution run"), &curves);
    let over_runs = Chart {
        title: format!("{name}: best so far over {} evolution runs", runs.len()),
        x_label: "evaluations".into(),
        y_label: "objective".into(),
        series: vec![Series {
            name: "median".into(),
            points: rows.iter().map(|r| (r.0, r.1.median)).collect(),
            color: PALETTE[1].into(),
            ..Series::default()
        }],
        bands: vec![
            Band {
                name: "quartiles".into(),
                points: rows.iter().map(|r| (r.0, r.1.q1, r.1.q3)).collect(),
                color: PALETTE[1].into(),
            },
            Band {
                name: "min-max".into(),
                points: rows.iter().map(|r| (r.0, r.1.min, r.1.max)).collect(),
                color: PALETTE[0].into(),
            },
        ],
        ..Chart::default()
    };
    panels(&[each, over_runs])
}

impl Evolution {
    /// Write the results of `runs`, this evolution's runs in run order.
    pub(crate) fn write_results(
        &self,
        runs: &[Run],
        wall_time_s: f64,
        jobs: usize,
    ) -> std::io::Result<EvolveOutcome> {
        let (dir, plan) = (&self.dir, &self.plan.learn);
        files::write_owned(&dir.join("lineage.csv"), lineage_csv(runs).as_bytes())?;
        let mut curve = String::from("run,generation,evaluations,population_best,best\n");
        for r in runs {
            for (g, p) in r.state.curve.iter().enumerate() {
                let best = p.best.unwrap_or(f64::NEG_INFINITY);
                curve.push_str(&format!(
                    "{},{g},{},{best:?},{best:?}\n",
                    r.state.run, p.evaluations
                ));
            }
        }
        files::write_owned(&dir.join("curve.csv"), curve.as_bytes())?;
        let chart = curve_svg(&plan.file, runs, self.plan.total());
        files::write_owned(&dir.join("curve.svg"), chart.to_string().as_bytes())?;

        // The best of all runs: the highest value, the lowest run among equals.
        let mut best: Option<(&Run, &super::Structure)> = None;
        for r in runs {
            if let Some(s) = r.best()
                && best.is_none_or(|(_, b)| s.best_fitness > b.best_fitness)
            {
                best = Some((r, s));
            }
        }
        let mut best_dot = None;
        let mut parameters = Vec::new();
        if let Some((_, s)) = best {
            let text = seeded_source(&s.source, &s.best_x, dir);
            files::write_owned(&dir.join("best.egraph"), text.as_bytes())?;
            let checked = check_in(&text, dir);
            if let Some(program) = &checked.program {
                parameters = program
                    .graph
                    .params
                    .iter()
                    .map(|p| p.name.clone())
                    .collect();
                let dot = crate::fmt::dot::to_dot("best", &text, &checked.file, program);
                files::write_owned(&dir.join("best.dot"), dot.as_bytes())?;
                best_dot = Some(dot);
            }
        }
        let finals: Vec<f64> = runs
            .iter()
            .filter_map(|r| r.best().and_then(|s| s.best_fitness))
            .collect();
        let final_best = FinalStats::of(&finals);
        let run_summaries = runs
            .iter()
            .map(|r| RunSummary {
                run: r.state.run,
                seed: r.state.seed,
                evaluations: r.evaluations(),
                generations: r.state.curve.len(),
                best_fitness: r.best().and_then(|s| s.best_fitness),
                finished: r.state.finished,
                motion: r.best().and_then(|s| structure_motion(s, dir)),
            })
            .collect();
        let rejected = |r: &Run| {
            let s = &r.state.structures;
            s.iter().filter(|s| s.status == Status::Rejected).count()
        };
        let evolve = EvolveStats {
            structures_per_run: self.plan.structures,
            child_sigma0: self.plan.child_sigma0,
            tried: runs.iter().map(|r| r.state.structures.len()).sum(),
            rejected: runs.iter().map(rejected).sum(),
            runs: runs
                .iter()
                .map(|r| RunEvolution {
                    run: r.state.run,
                    tried: r.state.structures.len(),
                    rejected: rejected(r),
                    best_structure: r.best().map(|s| s.id),
                    best_mutations: r.best().map_or(Vec::new(), |s| ancestry(r, s.id)),
                })
                .collect(),
            best_structure: best.map(|(r, s)| (r.state.run, s.id)),
        };
        // An evolution scores each candidate on the file's own world.
        let summary = Summary {
            worlds: 1,
            score: crate::experiment::Score::Mean,
            runs: run_summaries,
            final_best,
            best_run: best.map(|(r, _)| r.state.run),
            best_fitness: best.and_then(|(_, s)| s.best_fitness),
            parameters,
            interrupted: runs.iter().any(|r| !r.state.finished),
            wall_time_s,
            jobs,
            ..Summary::planned(plan)
        };
        let summary = EvolveSummary { summary, evolve };
        let text = serde_json::to_string_pretty(&summary).expect("plain data");
        files::write_owned(&dir.join("summary.json"), text.as_bytes())?;
        Ok(EvolveOutcome { summary, best_dot })
    }
}

/// What a run's best structure does with its best values, as `egc learn` tells each
/// run's (a robot whose motions are not judged hops has none to tell).
fn structure_motion(s: &Structure, dir: &std::path::Path) -> Option<crate::experiment::RunMotion> {
    let program = check_in(&s.source, dir).program?;
    if !crate::sim::motion::judged(&program.world) || s.best_x.len() != program.graph.params.len() {
        return None;
    }
    let (_, m) = crate::report::kept::replay(&program, &s.best_x).ok()?;
    Some(crate::experiment::RunMotion {
        clean_hop: m.clean_hop.is_some(),
        flight: m.telling_flight().copied(),
    })
}
