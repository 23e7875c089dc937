//! One evolution run: structures tried one after another, each tuned by the learner
//! for its share of the run's evaluations (EANT2's two timescales: a slow one of
//! structures, a fast one of values), its state checkpointed after every generation.

use std::io::Write;
use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::check::check_source_at;
use crate::experiment::{self, Error, RunFiles, Stamp, with_values};
use crate::graph::Program;
use crate::learn::{Budget, Learner, Optimizer, Settings, run_seed};

use super::facts::Facts;
use super::mutation::{self, Mutation};
use super::niche::{self, Innovations, Member};
use super::{Evolution, Observer, Plan};

/// Draws of mutations in a row that give no valid structure before a run gives up
/// looking (its remaining evaluations stay unspent).
const MAX_FAILED_DRAWS: usize = 1000;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    /// The checker found errors in it: never evaluated.
    Rejected,
    /// Its values are being tuned.
    Tuning,
    /// Its share of evaluations is spent.
    Tuned,
}

impl Status {
    pub fn name(self) -> &'static str {
        match self {
            Status::Rejected => "rejected",
            Status::Tuning => "tuning",
            Status::Tuned => "tuned",
        }
    }
}

/// One structure tried by a run: a row of the lineage file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Structure {
    pub id: usize,
    pub parent: Option<usize>,
    /// What made it from its parent; `None` for the given graph.
    pub mutation: Option<Mutation>,
    pub status: Status,
    /// Why the checker refused it: its first error.
    pub rejection: Option<String>,
    pub niche: Option<usize>,
    /// Its genes' innovation numbers, sorted.
    pub genes: Vec<usize>,
    pub nodes: usize,
    pub edges: usize,
    pub parameters: usize,
    pub evaluations: usize,
    /// Its best value, when some evaluation gave a number.
    pub best_fitness: Option<f64>,
    pub best_x: Vec<f64>,
    /// Its source; each INIT is the value its search started from (its parent's).
    pub source: String,
}

/// A point of a run's curve: after a generation of structure `structure`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    pub structure: usize,
    /// The run's evaluations so far.
    pub evaluations: usize,
    /// The run's best value so far.
    pub best: Option<f64>,
}

/// Everything a run is: its checkpoint.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunState {
    pub run: usize,
    pub seed: u64,
    pub innovations: Innovations,
    pub structures: Vec<Structure>,
    /// The search of the last structure, while it is tuned.
    pub learner: Option<Learner>,
    pub curve: Vec<CurvePoint>,
    /// Mutations drawn so far (each draws from its own stream).
    pub draws: usize,
    /// Draws since the last valid structure.
    pub failed_draws: usize,
    /// Bytes of the evaluation log that belong to this state.
    pub log_len: u64,
    pub finished: bool,
    /// SHA-256 of each robot file the given graph imports, in checkpoints written
    /// before runs were stamped (a stamp holds them now); absent when it imports none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub robots_sha256: Vec<String>,
    /// What the run was grown from, as a learning run's stamp says it: so that shards,
    /// `merge` and `--resume` tell it from a run of another evolution. Absent in
    /// checkpoints written before runs were stamped.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stamp: Option<Stamp<Plan>>,
}

impl RunState {
    /// What a checkpoint of run `run` must be for the run to go on from it: its own
    /// run, at least the given graph, every structure a child of an earlier one (so an
    /// ancestry ends), and a curve of its structures. Says what is wrong.
    fn check(&self, run: usize) -> Result<(), String> {
        if self.run != run {
            return Err(format!("it holds run {}, not run {run}", self.run));
        }
        if self.structures.is_empty() {
            return Err("it holds no structure, not even the given graph".into());
        }
        for (i, s) in self.structures.iter().enumerate() {
            if s.id != i {
                return Err(format!("its structure {i} says it is structure {}", s.id));
            }
            match (i, s.parent) {
                (0, None) => {}
                (0, Some(p)) => return Err(format!("the given graph has a parent ({p})")),
                (_, None) => return Err(format!("structure {i} has no parent")),
                (_, Some(p)) if p >= i => {
                    return Err(format!(
                        "structure {i}'s parent is {p}, not one of the structures before it"
                    ));
                }
                _ => {}
            }
        }
        let count = self.structures.len();
        if let Some(p) = self.curve.iter().find(|p| p.structure >= count) {
            return Err(format!(
                "its curve names structure {}, of {count}",
                p.structure
            ));
        }
        Ok(())
    }
}

/// What tells a run to stop after its current generation.
pub trait Stop {
    fn stopped(&self) -> bool;
}

/// A run: its state, and the compiled program of the structure being tuned.
pub struct Run {
    pub state: RunState,
    program: Option<Program>,
    /// Its checkpoint and log, where a learning run has them.
    files: RunFiles,
    /// The evolution's directory: its structures name their robot files from there,
    /// as its `input.egraph` does.
    dir: PathBuf,
}

/// Check a structure of the evolution in `dir` (its robot files named from there).
pub(crate) fn check_in(source: &str, dir: &Path) -> crate::check::Checked {
    check_source_at(source, Some(&dir.join("input.egraph")))
}

fn compile(source: &str, dir: &Path) -> Option<(Program, Vec<crate::syntax::ast::Span>)> {
    let mut checked = check_in(source, dir);
    let spans = checked.param_spans.iter().map(|s| s.init).collect();
    checked.program.take().map(|p| (p, spans))
}

/// `source` with the values `x` as its INITs, in the `egc fmt` layout.
pub(crate) fn seeded_source(source: &str, x: &[f64], dir: &Path) -> String {
    let Some((_, spans)) = compile(source, dir) else {
        return source.to_string();
    };
    let text = with_values(source, &spans, x);
    crate::fmt::format_source(&text).unwrap_or(text)
}

impl Run {
    /// Run `run` of `evolution` as last checkpointed, or from its start.
    pub(crate) fn load_or_new(evolution: &Evolution, run: usize) -> Result<Run, Error> {
        let files = RunFiles::new(&evolution.runs_dir(), run);
        let state = match read_state(&files, run)? {
            Some(state) => {
                // The log may hold a generation the checkpoint does not: cut it off.
                files.cut_log(state.log_len)?;
                state
            }
            None => {
                // Cut back, not removed: a shard's lock is on the log (`RunFiles::lock`).
                files.discard_log()?;
                RunState {
                    run,
                    seed: run_seed(evolution.plan.learn.settings.seed, run),
                    innovations: Innovations::default(),
                    structures: Vec::new(),
                    learner: None,
                    curve: Vec::new(),
                    draws: 0,
                    failed_draws: 0,
                    log_len: 0,
                    finished: false,
                    robots_sha256: Vec::new(),
                    stamp: Some(evolution.stamp(run)),
                }
            }
        };
        Run::of_state(state, files, evolution.dir())
    }

    /// Run `run` of `evolution` if its files hold it finished, changing nothing (for
    /// `merge`); `None` if it has not ended. A finished run whose log is not the one
    /// its checkpoint vouches for is damaged.
    pub(crate) fn finished(evolution: &Evolution, run: usize) -> Result<Option<Run>, Error> {
        let files = RunFiles::new(&evolution.runs_dir(), run);
        let Some(state) = read_state(&files, run)?.filter(|s| s.finished) else {
            return Ok(None);
        };
        files.log_matches(state.log_len)?;
        let run = Run::of_state(state, files, evolution.dir())?;
        run.verify(evolution)?;
        Ok(Some(run))
    }

    /// The run whose checkpoint is `state`, the structure it is tuning compiled.
    fn of_state(state: RunState, files: RunFiles, dir: &Path) -> Result<Run, Error> {
        let damaged = |reason: String| Error::Damaged {
            path: files.checkpoint.display().to_string(),
            reason,
        };
        let program = state
            .learner
            .as_ref()
            .and_then(|_| state.structures.last())
            .and_then(|s| compile(&s.source, dir))
            .map(|(p, _)| p);
        if let Some(learner) = &state.learner {
            let last = state.structures.last().expect("checked: not empty");
            let Some(program) = &program else {
                return Err(damaged(format!(
                    "structure {}, being tuned, does not compile",
                    last.id
                )));
            };
            let dimension = learner.optimizer().best().map(|(x, _)| x.len());
            let params = program.graph.params.len();
            if last.status != Status::Tuning || dimension.is_some_and(|n| n != params) {
                return Err(damaged(format!(
                    "its search does not fit structure {}, being tuned",
                    last.id
                )));
            }
        }
        Ok(Run {
            state,
            program,
            files,
            dir: dir.to_path_buf(),
        })
    }

    /// Check the run's checkpoint against `evolution`, the one it is found in: grown
    /// from its input, its robot files and its settings, as the run's index says.
    pub(crate) fn verify(&self, evolution: &Evolution) -> Result<(), Error> {
        let runs = evolution.plan.learn.runs;
        let no = experiment::RunNo {
            index: self.state.run,
            runs,
        };
        let stamp = self.state.stamp.as_ref();
        let mut what = Vec::new();
        let grown_elsewhere = self
            .state
            .structures
            .first()
            .is_some_and(|s| s.source != evolution.source)
            || stamp.is_some_and(|s| s.input_sha256 != evolution.input_sha256);
        if grown_elsewhere {
            what.push(format!("`input.egraph` is not the file {no} grew from"));
        }
        let robots = stamp.map_or(&self.state.robots_sha256, |s| &s.robots_sha256);
        if let Some(d) = experiment::robot_differences(&evolution.robots, robots, &no.to_string()) {
            what.push(d);
        }
        if let Some(stamp) = stamp {
            let names = ["in `settings.json`", "in the run"];
            let differ = experiment::plan_differences(&evolution.plan, &stamp.plan, names);
            if !differ.is_empty() {
                what.push(format!(
                    "`settings.json` is not what {no} was grown with: {}",
                    differ.join(", ")
                ));
            }
            if stamp.run != self.state.run {
                let other = experiment::RunNo {
                    index: stamp.run,
                    runs,
                };
                what.push(format!(
                    "`runs/run-{:02}.json`, {no}'s file, is stamped as {other}",
                    self.state.run
                ));
            }
        }
        match what.is_empty() {
            true => Ok(()),
            false => Err(Error::Disagrees {
                dir: evolution.dir().to_path_buf(),
                what: what.join("; "),
            }),
        }
    }

    /// The run's evaluations so far.
    pub fn evaluations(&self) -> usize {
        self.state.structures.iter().map(|s| s.evaluations).sum()
    }

    /// The run's best structure: the highest value, the earliest among equals.
    pub fn best(&self) -> Option<&Structure> {
        let mut best: Option<&Structure> = None;
        for s in &self.state.structures {
            if let Some(f) = s.best_fitness
                && best.is_none_or(|b| b.best_fitness.is_some_and(|bf| f > bf))
            {
                best = Some(s);
            }
        }
        best
    }

    fn checkpoint(&self) -> Result<(), Error> {
        let text = serde_json::to_string(&self.state).expect("plain data");
        crate::files::write_owned(&self.files.checkpoint, text.as_bytes())
            .map_err(|e| file_error("write", &self.files.checkpoint, e))
    }

    fn log(&mut self, lines: &str) -> Result<(), Error> {
        let log = &self.files.evals;
        let mut f =
            crate::files::open_owned(log, std::fs::OpenOptions::new().create(true).append(true))
                .map_err(|e| file_error("open", log, e))?;
        f.write_all(lines.as_bytes())
            .map_err(|e| file_error("write", log, e))?;
        self.state.log_len += lines.len() as u64;
        Ok(())
    }

    /// Go on until the run's budget is spent, no valid structure can be found, or
    /// `stop` is set.
    pub(crate) fn advance(
        &mut self,
        plan: &Plan,
        input: &str,
        stop: &dyn Stop,
        observer: &dyn Observer,
    ) -> Result<(), Error> {
        while !self.state.finished && !stop.stopped() {
            match self.state.learner.is_some() {
                true => self.tune(plan, observer)?,
                false => self.next_structure(plan, input, observer)?,
            }
        }
        Ok(())
    }

    /// One generation of the structure being tuned, or its end.
    fn tune(&mut self, plan: &Plan, observer: &dyn Observer) -> Result<(), Error> {
        let id = self.state.structures.len() - 1;
        let tuned_before = self.state.structures[..id]
            .iter()
            .filter(|s| s.status == Status::Tuned)
            .count();
        let spent_before: usize = self.state.structures[..id]
            .iter()
            .map(|s| s.evaluations)
            .sum();
        let budget = Budget::Evaluations(plan.allotted(tuned_before).saturating_sub(spent_before));
        let learner = self
            .state
            .learner
            .as_mut()
            .expect("a structure being tuned");
        if learner.has_budget(budget) {
            let program = self.program.as_ref().expect("compiled with its learner");
            let missed = plan.learn.missed_objective;
            let report = learner.step(&|x: &[f64]| experiment::fitness(program, missed, x));
            let evaluations = learner.optimizer().evaluations();
            let s = &mut self.state.structures[id];
            s.evaluations = evaluations;
            if let Some((x, f)) = learner.optimizer().best().filter(|(_, f)| f.is_finite()) {
                s.best_fitness = Some(f);
                s.best_x = x.to_vec();
            }
            let mut lines = String::new();
            for f in &report.fitness {
                lines.push_str(&format!("{id},{},{f:?}\n", report.generation));
            }
            self.log(&lines)?;
            let best = self.best().and_then(|b| b.best_fitness);
            let point = CurvePoint {
                structure: id,
                evaluations: self.evaluations(),
                best,
            };
            self.state.curve.push(point);
            observer.generation(self.state.run, report.fitness.len(), best);
        } else {
            self.state.structures[id].status = Status::Tuned;
            self.state.learner = None;
            self.program = None;
            observer.structure_done(self.state.run, &self.state.structures[id]);
            if tuned_before + 1 > plan.structures {
                self.state.finished = true;
            }
        }
        self.checkpoint()
    }

    /// The members niche sorting and parent choice see.
    fn members(&self) -> Vec<Member<'_>> {
        self.state
            .structures
            .iter()
            .map(|s| Member {
                genes: &s.genes,
                niche: s.niche,
                best: (s.status == Status::Tuned)
                    .then_some(s.best_fitness)
                    .flatten(),
            })
            .collect()
    }

    /// Start tuning the given graph, or draw a mutation of a parent: a structure the
    /// checker refuses is recorded as rejected and never evaluated.
    fn next_structure(
        &mut self,
        plan: &Plan,
        input: &str,
        observer: &dyn Observer,
    ) -> Result<(), Error> {
        let id = self.state.structures.len();
        let (parent, mutation, source) = if id == 0 {
            (None, None, input.to_string())
        } else {
            if self.state.failed_draws >= MAX_FAILED_DRAWS {
                self.state.finished = true;
                return self.checkpoint();
            }
            // Each draw has its own stream, so a resumed run draws what it would have.
            let mut rng = ChaCha8Rng::seed_from_u64(run_seed(self.state.seed, self.state.draws));
            self.state.draws += 1;
            self.state.failed_draws += 1;
            let Some(p) = niche::choose_parent(&self.members(), &mut rng) else {
                // Nothing tuned has a value: no parent to grow from.
                self.state.finished = true;
                return self.checkpoint();
            };
            let parent = &self.state.structures[p];
            let seeded = seeded_source(&parent.source, &parent.best_x, &self.dir);
            let Some(facts) = Facts::of(&seeded) else {
                return Ok(());
            };
            let innovations = &mut self.state.innovations;
            let mut name_of = |key: &str| format!("X{}", innovations.number(key));
            let Some(m) = mutation::propose(&facts, &mut rng, &mut name_of) else {
                return Ok(());
            };
            let Some(child) = mutation::apply(&seeded, &facts, &m, id) else {
                return Ok(());
            };
            (Some(p), Some(m), child)
        };
        let checked = check_in(&source, &self.dir);
        let facts = Facts::of(&source).unwrap_or_default();
        let genes = self.state.innovations.numbers(&facts.genes());
        let (nodes, edges) = facts.size();
        let mut s = Structure {
            id,
            parent,
            mutation,
            status: Status::Rejected,
            rejection: None,
            niche: None,
            genes,
            nodes,
            edges,
            parameters: 0,
            evaluations: 0,
            best_fitness: None,
            best_x: Vec::new(),
            source,
        };
        let program = match checked.program {
            Some(p) if !checked.has_errors() => p,
            _ => {
                let first = checked.diagnostics.iter().find(|d| d.is_error());
                s.rejection = Some(first.map_or_else(
                    || "it cannot be compiled".to_string(),
                    |d| format!("{}: {}", d.code, d.message),
                ));
                observer.structure_done(self.state.run, &s);
                self.state.structures.push(s);
                return self.checkpoint();
            }
        };
        let bounds = experiment::bounds_of(&program.graph)?;
        let mut settings = Settings {
            seed: self.state.seed,
            ..plan.learn.settings.clone()
        };
        if id > 0 {
            settings.sigma0 = Some(plan.child_sigma0);
        }
        let learner = Learner::new(plan.learn.optimizer, &bounds, &settings, id)?;
        s.parameters = bounds.dimension();
        s.status = Status::Tuning;
        s.niche = Some(niche::niche_of(&s.genes, &self.members()));
        self.state.failed_draws = 0;
        self.state.structures.push(s);
        self.state.learner = Some(learner);
        self.program = Some(program);
        self.checkpoint()
    }
}

/// Run `run`'s checkpoint in `files` as it is, checked to be one a run can go on from
/// (a damaged one is an error); `None` if it has none yet.
fn read_state(files: &RunFiles, run: usize) -> Result<Option<RunState>, Error> {
    let damaged = |reason: String| Error::Damaged {
        path: files.checkpoint.display().to_string(),
        reason,
    };
    match std::fs::read_to_string(&files.checkpoint) {
        Ok(text) => {
            let state: RunState =
                serde_json::from_str(&text).map_err(|e| damaged(e.to_string()))?;
            state.check(run).map_err(damaged)?;
            Ok(Some(state))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(file_error("read", &files.checkpoint, e)),
    }
}

fn file_error(action: &'static str, path: &Path, source: std::io::Error) -> Error {
    Error::File {
        action,
        path: path.display().to_string(),
        source,
    }
}
