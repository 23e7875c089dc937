//! `summary.json`: an experiment's results in brief, as `learn` writes them and
//! `compare` reads them.

use serde::{Deserialize, Serialize};

use crate::learn::{Budget, MutationMode, OptimizerKind, Settings};
use crate::sim::motion;

use super::MissedObjective;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub version: u32,
    /// The file as given.
    pub file: String,
    pub optimizer: OptimizerKind,
    pub mutation_mode: MutationMode,
    #[serde(default)]
    pub missed_objective: MissedObjective,
    /// Worlds each candidate was scored on, and how (left out at 1, as in the plan).
    #[serde(
        default = "super::plan::one",
        skip_serializing_if = "super::plan::is_one"
    )]
    pub worlds: usize,
    #[serde(default, skip_serializing_if = "super::plan::is_mean")]
    pub score: super::Score,
    pub settings: Settings,
    pub budget: Budget,
    pub master_seed: u64,
    pub runs: Vec<RunSummary>,
    /// Statistics of the runs' best values (those that are finite).
    pub final_best: Option<FinalStats>,
    /// The run with the best value (the lowest index among equals), and the value.
    pub best_run: Option<usize>,
    pub best_fitness: Option<f64>,
    /// The parameters' names, in the order of every vector in the results.
    pub parameters: Vec<String>,
    /// Whether some run stopped before its budget was spent.
    pub interrupted: bool,
    pub wall_time_s: f64,
    pub jobs: usize,
}

impl Summary {
    /// What `plan` asked for, with nothing run yet: `egc learn` and `egc evolve` fill in
    /// what their runs reached.
    pub(crate) fn planned(plan: &super::Plan) -> Summary {
        Summary {
            version: 1,
            file: plan.file.clone(),
            optimizer: plan.optimizer,
            mutation_mode: plan.settings.mutation_mode,
            missed_objective: plan.missed_objective,
            worlds: plan.worlds,
            score: plan.score,
            settings: plan.settings.clone(),
            budget: plan.budget,
            master_seed: plan.settings.seed,
            runs: Vec::new(),
            final_best: None,
            best_run: None,
            best_fitness: None,
            parameters: Vec::new(),
            interrupted: false,
            wall_time_s: 0.0,
            jobs: 0,
        }
    }

    /// The runs' best values that are finite, in run order.
    pub fn finals(&self) -> Vec<f64> {
        self.runs.iter().filter_map(|r| r.best_fitness).collect()
    }

    /// How many runs' best candidates make a clean hop.
    pub(crate) fn clean_hops(&self) -> usize {
        let clean = |r: &&RunSummary| r.motion.as_ref().is_some_and(|m| m.clean_hop);
        self.runs.iter().filter(clean).count()
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    pub run: usize,
    pub seed: u64,
    pub evaluations: usize,
    pub generations: usize,
    /// `None` when no evaluation of the run had a finite value.
    pub best_fitness: Option<f64>,
    pub finished: bool,
    /// What the run's best candidate does, as `egc simulate` reports it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<RunMotion>,
}

/// A run's best motion in brief: whether it is a clean hop, and its clean (else its
/// longest) flight.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunMotion {
    pub clean_hop: bool,
    pub flight: Option<motion::Flight>,
}

/// Statistics of the runs' final best values (`learn::stats::summary`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FinalStats {
    pub mean: f64,
    /// The sample standard deviation (n - 1); 0 for a single run, whose value varies
    /// from nothing. (Before, a single run's was written as `null`: read as 0.)
    #[serde(deserialize_with = "number_or_null")]
    pub std_dev: f64,
    pub min: f64,
    pub q1: f64,
    pub median: f64,
    pub q3: f64,
    pub max: f64,
}

impl FinalStats {
    /// The statistics of `finals`, the runs' final best values; none without any.
    pub fn of(finals: &[f64]) -> Option<Self> {
        (!finals.is_empty()).then(|| {
            let s = crate::learn::stats::summary(finals);
            FinalStats {
                mean: s.mean,
                // JSON has no NaN: it would be written as `null`.
                std_dev: if finals.len() < 2 { 0.0 } else { s.std_dev },
                min: s.min,
                q1: s.q1,
                median: s.median,
                q3: s.q3,
                max: s.max,
            }
        })
    }
}

/// A number, or `null` read as 0 (what a single run's standard deviation was written as).
fn number_or_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_single_runs_spread_is_zero_and_is_written_as_a_number() {
        let one = FinalStats::of(&[2.5]).expect("one value");
        assert_eq!(one.std_dev, 0.0);
        let text = serde_json::to_string(&one).unwrap();
        assert!(text.contains(r#""std_dev":0.0"#), "{text}");
        let old = text.replace(r#""std_dev":0.0"#, r#""std_dev":null"#);
        assert_eq!(serde_json::from_str::<FinalStats>(&old).unwrap(), one);
        let two = FinalStats::of(&[1.0, 3.0]).expect("two values");
        assert_eq!(two.std_dev, 2f64.sqrt());
    }
}
