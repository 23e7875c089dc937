//! The plan of an experiment (`settings.json`): everything that fixes its result, from
//! what the caller asks for over the file's `learn { }` block over the thesis' defaults.

use serde::{Deserialize, Serialize};

use crate::graph::LearnSettings;
use crate::learn::{Budget, MutationMode, OptimizerKind, Settings};

use super::Error;

/// The value of a candidate whose objective event did not occur (`--missed-objective`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum MissedObjective {
    /// The objective read at the time limit.
    #[default]
    End,
    /// A failed evaluation: below every candidate whose event occurred.
    Fail,
}

/// How a candidate's scores on several worlds make its fitness (`learn { score }`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Score {
    /// The mean over the worlds.
    #[default]
    Mean,
    /// The lowest score of any world.
    Worst,
}

pub(super) fn one() -> usize {
    1
}

pub(super) fn is_one(n: &usize) -> bool {
    *n == 1
}

pub(super) fn is_mean(s: &Score) -> bool {
    *s == Score::Mean
}

/// What the caller asks for; each `None` leaves the choice to the file's `learn { }`
/// block, else to the thesis' default.
#[derive(Clone, Debug, Default)]
pub struct Request {
    pub runs: Option<usize>,
    pub generations: Option<usize>,
    pub evaluations: Option<usize>,
    pub seed: Option<u64>,
    pub optimizer: Option<String>,
    pub mutation_mode: Option<String>,
    pub init_spread: Option<f64>,
    pub lambda: Option<usize>,
    pub sigma0: Option<f64>,
    pub restart_every: Option<usize>,
    pub missed_objective: Option<MissedObjective>,
    pub worlds: Option<usize>,
}

/// Everything that fixes an experiment's result.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Plan {
    pub version: u32,
    /// The file as given, for reports; the source itself is `input.egraph`.
    pub file: String,
    pub optimizer: OptimizerKind,
    pub settings: Settings,
    pub budget: Budget,
    pub runs: usize,
    #[serde(default)]
    pub missed_objective: MissedObjective,
    /// Worlds each candidate is scored on, drawn from the file's spreads (1: the
    /// file's own world). Left out of `settings.json` at 1, as before worlds varied.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub worlds: usize,
    #[serde(default, skip_serializing_if = "is_mean")]
    pub score: Score,
}

impl Plan {
    /// The request over the file's `learn { }` block over the thesis' defaults.
    pub fn new(request: &Request, file: &LearnSettings, file_name: &str) -> Result<Self, Error> {
        let flags = [
            ("runs", request.runs),
            ("generations", request.generations),
            ("evaluations", request.evaluations),
            ("lambda", request.lambda),
            ("restart_every", request.restart_every),
            ("worlds", request.worlds),
        ];
        for (setting, value) in flags {
            if let (Some(v), Some(most)) = (value, crate::learn::most(setting))
                && v > most
            {
                let flag = format!("--{}", setting.replace('_', "-"));
                return Err(Error::TooMany {
                    flag,
                    value: v,
                    most,
                });
            }
        }
        let mut s = Settings::default();
        if let Some(v) = file.population {
            s.population = v;
        }
        if let Some(v) = file.children {
            s.children = v;
        }
        if let Some(v) = file.parents {
            s.parents = v;
        }
        if let Some(v) = file.mutation {
            s.mutation = v;
        }
        if let Some(v) = request.init_spread.or(file.init_spread) {
            s.init_spread = v;
        }
        s.lambda = request.lambda.or(file.lambda);
        s.sigma0 = request.sigma0.or(file.sigma0);
        s.restart_every = request.restart_every.or(file.restart_every);
        s.seed = request.seed.or(file.seed).unwrap_or(1);
        let mode = request.mutation_mode.as_deref();
        if let Some(m) = mode.or(file.mutation_mode.as_deref()) {
            s.mutation_mode = m.parse::<MutationMode>()?;
        }
        let optimizer = match request.optimizer.as_deref().or(file.optimizer.as_deref()) {
            Some(name) => name.parse::<OptimizerKind>()?,
            None => OptimizerKind::MggSpx,
        };
        let budget = match (request.generations, request.evaluations) {
            (Some(g), _) => Budget::Generations(g),
            (None, Some(e)) => Budget::Evaluations(e),
            (None, None) => match (file.generations, file.evaluations) {
                (Some(g), _) => Budget::Generations(g),
                (None, Some(e)) => Budget::Evaluations(e),
                (None, None) => Budget::Generations(400),
            },
        };
        let runs = request.runs.or(file.runs).unwrap_or(15);
        if runs == 0 {
            return Err(Error::NoRuns);
        }
        let worlds = request.worlds.or(file.worlds).unwrap_or(1);
        if worlds == 0 {
            return Err(Error::NoWorlds);
        }
        s.validate(optimizer)?;
        Ok(Plan {
            version: 1,
            file: file_name.to_string(),
            optimizer,
            settings: s,
            budget,
            runs,
            missed_objective: match (request.missed_objective, file.missed_objective.as_deref()) {
                (Some(m), _) => m,
                (None, Some("fail")) => MissedObjective::Fail,
                (None, _) => MissedObjective::End,
            },
            worlds,
            score: match file.score.as_deref() {
                Some("worst") => Score::Worst,
                _ => Score::Mean,
            },
        })
    }

    /// Whether the plan sets CMA-ES settings for an optimiser that is not CMA-ES.
    pub fn ignores_cma_settings(&self) -> bool {
        let s = &self.settings;
        let cma = matches!(
            self.optimizer,
            OptimizerKind::CmaEs | OptimizerKind::SepCmaEs
        );
        !cma && (s.lambda.is_some() || s.sigma0.is_some() || s.restart_every.is_some())
    }

    /// The optimiser with the settings that matter to it, for reports.
    pub(crate) fn optimizer_text(&self) -> String {
        let s = &self.settings;
        match self.optimizer {
            OptimizerKind::MggSpx => format!(
                "mgg-spx (population {}, {} children, {} parents, mutation {} per {})",
                s.population, s.children, s.parents, s.mutation, s.mutation_mode
            ),
            k => k.name().to_string(),
        }
    }

    /// The first generation's size and every later one's; `batch` is the optimiser's
    /// batch size. MGG and random search evaluate a whole population first, then fixed
    /// batches.
    fn generation_sizes(&self, batch: usize) -> (usize, usize) {
        match self.optimizer {
            OptimizerKind::MggSpx | OptimizerKind::Random => {
                (self.settings.population, self.settings.children)
            }
            _ => (batch, batch),
        }
    }

    /// When an `--evaluations` budget is not a whole number of generations: what it is
    /// rounded down to, and why, for the header people read.
    pub(crate) fn rounding_note(&self, batch: usize) -> Option<String> {
        let Budget::Evaluations(asked) = self.budget else {
            return None;
        };
        let made = self.evaluations_per_run(batch);
        let (first, later) = self.generation_sizes(batch);
        (made != asked && made > 0).then(|| {
            let sizes = if first == later {
                format!("{first} each")
            } else {
                format!("{first} then {later} each")
            };
            format!("{asked} evaluations round down to {made}: whole generations, {sizes}")
        })
    }

    /// Evaluations one run makes under the plan's budget; `batch` is the optimiser's
    /// batch size (CMA-ES' never changes).
    pub(crate) fn evaluations_per_run(&self, batch: usize) -> usize {
        let (first, later) = self.generation_sizes(batch);
        match self.budget {
            Budget::Generations(g) => first + g * later,
            Budget::Evaluations(e) if e < first => 0,
            Budget::Evaluations(e) => first + (e - first) / later.max(1) * later,
        }
    }
}
