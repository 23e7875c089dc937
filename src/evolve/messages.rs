//! What `egc evolve` asks for and tells, as data and text: its plan from the command
//! line over the file's `learn { }` block, what is being evolved (before the runs
//! start), and the results with the best graph's picture (after).

use crate::diag::count;
use crate::experiment::{self, Error, MissedObjective, Request, indented};
use crate::graph::Program;

use super::{Evolution, EvolveOutcome, Plan};

/// What the command line asks of an evolution; each `None` leaves the choice to the
/// file's `learn { }` block, then to evolve's defaults.
#[derive(Clone, Debug, Default)]
pub struct Asked {
    pub runs: Option<usize>,
    pub evaluations: Option<usize>,
    pub structures: Option<usize>,
    pub child_sigma0: Option<f64>,
    pub optimizer: Option<String>,
    pub seed: Option<u64>,
    pub missed_objective: Option<MissedObjective>,
}

impl Plan {
    /// The request over the file's `learn { }` block over evolve's defaults (6,000
    /// evaluations a run, CMA-ES, 3 mutated structures, a child step size of 0.1).
    /// What the file asks that evolve leaves aside is added to `notes`, for the caller
    /// to print, whether or not an error follows.
    pub fn new(
        asked: &Asked,
        program: &Program,
        file_name: &str,
        notes: &mut Vec<String>,
    ) -> Result<Plan, String> {
        let request = Request {
            runs: asked.runs,
            evaluations: Some(
                asked
                    .evaluations
                    .or(program.learn.evaluations)
                    .unwrap_or(6000),
            ),
            seed: asked.seed,
            optimizer: Some(
                asked
                    .optimizer
                    .clone()
                    .or(program.learn.optimizer.clone())
                    .unwrap_or_else(|| "cmaes".into()),
            ),
            missed_objective: asked.missed_objective,
            ..Request::default()
        };
        let mut learn = experiment::Plan::new(&request, &program.learn, file_name)
            .map_err(|e| e.to_string())?;
        if learn.worlds > 1 {
            notes.push(
                "`evolve` scores every structure in the file's own world; `worlds` is for `egc learn`"
                    .to_string(),
            );
            learn.worlds = 1;
            learn.score = experiment::Score::Mean;
        }
        let structures = asked.structures.unwrap_or(3);
        if structures == 0 {
            return Err(
                "`--structures` must be at least 1 (with none, `egc learn` is the command)".into(),
            );
        }
        let child_sigma0 = asked.child_sigma0.unwrap_or(0.1);
        if !(child_sigma0 > 0.0 && child_sigma0 <= 1.0) {
            return Err(format!(
                "`--child-sigma0` is {child_sigma0}; it is a fraction of each range, in (0, 1]"
            ));
        }
        let plan = Plan {
            version: 1,
            learn,
            structures,
            child_sigma0,
        };
        let share = plan.allotted(1) - plan.allotted(0);
        if share == 0 {
            return Err(format!(
                "`--evaluations {}` leaves no evaluation for each of the {structures} mutated structures",
                plan.total()
            ));
        }
        Ok(plan)
    }
}

impl Evolution {
    /// What is being evolved, and how, as `egc evolve` says it before its runs start
    /// (`threads`: the workers').
    pub fn header(&self, threads: usize) -> String {
        let plan = self.plan();
        let what = format!(
            "{} x {} evaluations",
            count(plan.learn.runs, "run"),
            plan.total()
        );
        self.header_of(&what, threads)
    }

    /// The header around `what` is grown: all runs, or a shard's one.
    pub(super) fn header_of(&self, what: &str, threads: usize) -> String {
        let plan = self.plan();
        format!(
            "evolving `{}` -> {}\n  {what}, {}: half for the given graph,\n  the rest shared by {}\n{}",
            plan.learn.file,
            self.dir().display(),
            count(threads, "thread"),
            count(plan.structures, "mutated structure"),
            indented(&format!("inner loop {}", plan.learn.optimizer_text()), 80),
        )
    }

    /// `best.svg`, the best graph's picture, drawn from `best.dot` by Graphviz: `Ok` with
    /// a note to print when Graphviz cannot draw it (`best.dot` is there all the same).
    pub fn write_picture(&self, outcome: &EvolveOutcome) -> Result<Option<String>, Error> {
        let Some(dot) = &outcome.best_dot else {
            return Ok(None);
        };
        match crate::fmt::dot::render_svg(dot) {
            Ok(svg) => crate::files::write_owned(&self.dir().join("best.svg"), &svg)
                .map(|()| None)
                .map_err(|source| Error::File {
                    action: "write",
                    path: format!("{}/best.svg", self.dir().display()),
                    source,
                }),
            Err(why) => Ok(Some(format!("no `best.svg` ({why}); `best.dot` is there"))),
        }
    }
}

impl EvolveOutcome {
    /// What the command says when no candidate of any run got a score (exit 1).
    pub fn failed(&self) -> Option<String> {
        let best = self.summary.summary.best_fitness;
        best.is_none().then(|| "every candidate failed".to_string())
    }

    /// The results just written into `dir`: the best objective, the structures tried,
    /// whether the best graphs differ from the given one and, for a robot whose motions
    /// are judged hops, the clean hops of the runs' best motions, as `egc learn` tells
    /// them.
    pub fn results(&self, dir: &impl std::fmt::Display) -> String {
        let s = &self.summary;
        let changed = s
            .evolve
            .runs
            .iter()
            .filter(|r| !r.best_mutations.is_empty())
            .count();
        let mut text = format!(
            "done in {:.1} s: best objective {}; results in `{dir}`\n  {} tried, {} rejected by the checker\n  {}",
            s.summary.wall_time_s,
            crate::sim::fixed(s.summary.best_fitness.unwrap_or(f64::NAN), 4),
            count(s.evolve.tried, "structure"),
            s.evolve.rejected,
            match (s.evolve.runs.len(), changed) {
                (1, 1) => "the best graph differs from the given one".to_string(),
                (1, _) => "the best graph is the given one".to_string(),
                (n, _) =>
                    format!("{changed} of the {n} runs' best graphs differ from the given one"),
            },
        );
        if s.summary.runs.iter().any(|r| r.motion.is_some()) {
            text.push_str(&format!(
                "\n  clean hops: {} of the {} runs' best motions (`egc simulate` says why)",
                s.summary.clean_hops(),
                s.summary.runs.len()
            ));
        }
        text
    }
}
