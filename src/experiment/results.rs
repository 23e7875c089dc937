//! The results of all runs, built from the runs' own results (their final learners and
//! logs): `curve.csv`, `curve.svg`, `evaluations.csv`, `best.params.json`,
//! `best.egraph`, `best-motion.svg` and `summary.json`; and reading them back.

use std::path::Path;

use crate::exec::RuntimeDiagnostic;
use crate::exec::episode::{Episode, StopReason};
use crate::files;
use crate::graph::Program;
use crate::learn::{Learner, Optimizer};
use crate::sim::motion::Motion;

use super::summary::{FinalStats, RunMotion, RunSummary, Summary};
use super::{Error, Experiment, MissedObjective, ParamsFile, RunFiles, curve, rewrite};

/// What writing the results found out, besides the files.
pub struct Outcome {
    pub summary: Summary,
    /// The runtime warnings of the best candidate's run: what only running it shows
    /// (a joint past its range, say) is worth knowing before one trusts its number.
    pub best_warnings: Vec<RuntimeDiagnostic>,
    /// Why no candidate of any run got a score, when none did: learning found nothing.
    pub failure: Option<String>,
}

/// Why every candidate failed, as the run at the initial values shows it: a divergence,
/// an error of the run (a NaN objective, say), or an objective event that never came.
fn why_nothing_scored(program: &Program, missed_fails: bool) -> String {
    let x = program.graph.initial_params();
    let at_init = "at the initial values";
    match replay(program, &x) {
        None => format!("the world cannot be run {at_init}"),
        Some((ep, _)) => {
            if let StopReason::Diverged(e) = &ep.stop {
                format!("{at_init}, {e}")
            } else if let Some(d) = ep.diagnostics.iter().find(|d| d.is_error()) {
                format!(
                    "{at_init}, error[{}] at {:.3} s: {}",
                    d.code, d.time, d.message
                )
            } else if missed_fails && !ep.objective_event_occurred {
                format!(
                    "{at_init}, the objective's event never occurred, and `missed_objective = fail`"
                )
            } else {
                "no evaluation gave a number".to_string()
            }
        }
    }
}

/// The best candidate over all runs (the lowest run index wins a tie, so the choice
/// does not depend on scheduling).
fn best_of(learners: &[Learner]) -> Option<(Vec<f64>, f64)> {
    let mut best: Option<(Vec<f64>, f64)> = None;
    for l in learners {
        if let Some((x, f)) = l.optimizer().best()
            && f.is_finite()
            && best.as_ref().is_none_or(|(_, b)| f > *b)
        {
            best = Some((x.to_vec(), f));
        }
    }
    best
}

/// A run of the program to the time limit, its steps kept in bounded memory (a long
/// run's are thinned out, as `egc simulate` thins them), and its motion.
fn replay(program: &Program, x: &[f64]) -> Option<(Episode, Motion)> {
    crate::report::kept::replay(program, x).ok()
}

/// Run the best candidate of `learner` and say what its motion is.
fn run_motion(program: &Program, learner: &Learner) -> Option<RunMotion> {
    // A robot whose motions are not judged hops (a fixed arm) has none to tell.
    if !crate::sim::motion::judged(&program.world) {
        return None;
    }
    let (x, _) = learner.optimizer().best()?;
    let (_, m) = replay(program, x)?;
    Some(RunMotion {
        clean_hop: m.clean_hop.is_some(),
        flight: m.telling_flight().copied(),
    })
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

impl Experiment {
    /// Write the results of `learners`, the runs of this experiment in run order (a
    /// run that stopped early counts with what it reached).
    pub(crate) fn write_results(
        &self,
        learners: &[Learner],
        wall_time_s: f64,
        jobs: usize,
    ) -> std::io::Result<Outcome> {
        let (dir, plan, program) = (&self.dir, &self.plan, &self.program);
        let names: Vec<String> = program
            .graph
            .params
            .iter()
            .map(|p| p.name.clone())
            .collect();
        let mut curve = String::from("run,generation,evaluations,population_best,best\n");
        for l in learners {
            for h in l.history() {
                curve.push_str(&format!(
                    "{},{},{},{:?},{:?}\n",
                    l.run(),
                    h.generation,
                    h.evaluations,
                    h.population_best,
                    h.best
                ));
            }
        }
        files::write_owned(&dir.join("curve.csv"), curve.as_bytes())?;
        // evaluations.csv: the per-run logs, in run order.
        let mut evals = String::from("run,generation,fitness");
        for n in &names {
            evals.push(',');
            evals.push_str(&csv_field(n));
        }
        evals.push('\n');
        for l in learners {
            if let Ok(text) =
                std::fs::read_to_string(RunFiles::new(&self.runs_dir(), l.run()).evals)
            {
                evals.push_str(&text);
            }
        }
        files::write_owned(&dir.join("evaluations.csv"), evals.as_bytes())?;
        let chart = curve::curve_svg(plan, learners);
        files::write_owned(&dir.join("curve.svg"), chart.to_string().as_bytes())?;
        // The best of all runs.
        let best = best_of(learners);
        let mut best_warnings = Vec::new();
        if let Some((x, f)) = &best {
            let params = ParamsFile::new(&program.graph, x, Some(*f));
            let text = serde_json::to_string_pretty(&params).expect("plain data");
            files::write_owned(&dir.join("best.params.json"), text.as_bytes())?;
            let best_source = rewrite::with_values(&self.source, &self.init_spans, x);
            // In the canonical layout: the learned values are longer than the INITs.
            let best_source = crate::fmt::format_source(&best_source).unwrap_or(best_source);
            files::write_owned(&dir.join("best.egraph"), best_source.as_bytes())?;
            if let Some((ep, _)) = replay(program, x) {
                let doc = crate::report::motion_svg(program, &ep);
                files::write_owned(&dir.join("best-motion.svg"), doc.to_string().as_bytes())?;
                best_warnings = ep.diagnostics;
            }
        }
        let finals: Vec<f64> = learners
            .iter()
            .filter_map(|l| l.optimizer().best().map(|(_, f)| f))
            .filter(|f| f.is_finite())
            .collect();
        let final_best = FinalStats::of(&finals);
        let best_run = learners
            .iter()
            .filter_map(|l| l.optimizer().best().map(|(_, f)| (l.run(), f)))
            .filter(|(_, f)| f.is_finite())
            .fold(None::<(usize, f64)>, |acc, (r, f)| match acc {
                Some((_, b)) if b >= f => acc,
                _ => Some((r, f)),
            });
        let runs = learners
            .iter()
            .map(|l| RunSummary {
                run: l.run(),
                seed: l.seed(),
                evaluations: l.optimizer().evaluations(),
                generations: l.history().len(),
                best_fitness: l
                    .optimizer()
                    .best()
                    .map(|(_, f)| f)
                    .filter(|f| f.is_finite()),
                motion: run_motion(program, l),
                finished: !l.has_budget(plan.budget),
            })
            .collect();
        let summary = Summary {
            runs,
            final_best,
            best_run: best_run.map(|(r, _)| r),
            best_fitness: best.as_ref().map(|(_, f)| *f),
            parameters: names,
            interrupted: learners.iter().any(|l| l.has_budget(plan.budget)),
            wall_time_s,
            jobs,
            ..Summary::planned(plan)
        };
        let text = serde_json::to_string_pretty(&summary).expect("plain data");
        files::write_owned(&dir.join("summary.json"), text.as_bytes())?;
        let scored = summary.best_fitness.is_some_and(f64::is_finite);
        let failure = (!scored)
            .then(|| why_nothing_scored(program, plan.missed_objective == MissedObjective::Fail));
        Ok(Outcome {
            summary,
            best_warnings,
            failure,
        })
    }
}

/// The results of an experiment (or an evolution) as `compare` reads them.
pub struct Results {
    pub summary: Summary,
    /// (evaluations, mean over runs of the best so far), per generation: over the
    /// same [`Results::mean_runs`] runs at every point (from the first generation at
    /// which each has a value; a run that ended keeps its last), so it never falls.
    pub mean_best_so_far: Vec<(f64, f64)>,
    /// How many runs the mean best so far holds: those with a finite value.
    pub mean_runs: usize,
    /// (evaluations, mean over runs of the population's best), per generation.
    pub mean_population_best: Vec<(f64, f64)>,
    /// Written by `egc evolve` (its summary has evolve's part), not `egc learn`.
    pub evolved: bool,
}

impl Results {
    /// Read `summary.json` and `curve.csv` in `dir`.
    pub fn read(dir: &Path) -> Result<Self, Error> {
        let damaged = |name: &str, reason: String| Error::Damaged {
            path: format!("{}/{name}", dir.display()),
            reason,
        };
        let text =
            std::fs::read_to_string(dir.join("summary.json")).map_err(|e| Error::NoResults {
                dir: dir.to_path_buf(),
                source: e,
            })?;
        let summary: Summary =
            serde_json::from_str(&text).map_err(|e| damaged("summary.json", e.to_string()))?;
        let evolved = serde_json::from_str::<serde_json::Value>(&text)
            .is_ok_and(|v| v.get("evolve").is_some());
        let mut reader =
            csv::Reader::from_path(dir.join("curve.csv")).map_err(|e| Error::Unreadable {
                path: format!("{}/curve.csv", dir.display()),
                reason: e.to_string(),
            })?;
        /// One generation over runs: its evaluations, and the sum and count of the
        /// population's finite bests.
        #[derive(Clone, Default)]
        struct Sums {
            evaluations: f64,
            population: (f64, usize),
        }
        let mut rows: Vec<Sums> = Vec::new();
        // Each run's best so far by generation (`None` before its first finite value).
        let mut runs: std::collections::BTreeMap<String, Vec<(f64, Option<f64>)>> =
            std::collections::BTreeMap::new();
        for rec in reader.records() {
            let rec = rec.map_err(|e| damaged("curve.csv", e.to_string()))?;
            let num = |i: usize| rec.get(i).and_then(|s| s.parse::<f64>().ok());
            let (Some(g), Some(evals)) = (num(1), num(2)) else {
                continue;
            };
            let g = g as usize;
            if rows.len() <= g {
                rows.resize(g + 1, Sums::default());
            }
            let row = &mut rows[g];
            if let Some(v) = num(3).filter(|v| v.is_finite()) {
                row.evaluations = row.evaluations.max(evals);
                row.population.0 += v;
                row.population.1 += 1;
            }
            let run = runs
                .entry(rec.get(0).unwrap_or("").to_string())
                .or_default();
            if run.len() <= g {
                run.resize(g + 1, (evals, None));
            }
            run[g] = (evals, num(4).filter(|v| v.is_finite()));
        }
        // The mean best so far over the same runs at every point, so that it never
        // falls because a run joined: every run that reaches a finite value counts,
        // from the first generation at which all of them have one; a run that has
        // ended keeps its last best so far.
        let counted: Vec<&Vec<(f64, Option<f64>)>> = runs
            .values()
            .filter(|r| r.iter().any(|(_, v)| v.is_some()))
            .collect();
        let generations = counted.iter().map(|r| r.len()).max().unwrap_or(0);
        let mut mean_best_so_far = Vec::new();
        for g in 0..generations {
            let at = |r: &Vec<(f64, Option<f64>)>| {
                let k = g.min(r.len() - 1);
                (r[k].0, r[..=k].iter().rev().find_map(|(_, v)| *v))
            };
            let values: Option<Vec<f64>> = counted.iter().map(|r| at(r).1).collect();
            let Some(values) = values else { continue };
            let evaluations = counted.iter().map(|r| at(r).0).fold(0.0, f64::max);
            mean_best_so_far.push((
                evaluations,
                values.iter().sum::<f64>() / values.len() as f64,
            ));
        }
        let mean_runs = counted.len();
        let mean = |of: fn(&Sums) -> (f64, usize)| {
            rows.iter()
                .filter(|r| of(r).1 > 0)
                .map(|r| (r.evaluations, of(r).0 / of(r).1 as f64))
                .collect()
        };
        Ok(Results {
            mean_best_so_far,
            mean_runs,
            mean_population_best: mean(|r| r.population),
            summary,
            evolved,
        })
    }
}
