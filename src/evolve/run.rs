//! One evolution run: structures tried one after another, each tuned by the learner
//! for its share of the run's evaluations (EANT2's two timescales: a slow one of
//! structures, a fast one of values), its state checkpointed after every generation.

use std::io::Write;
use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::check::check_source_at;
use crate::experiment::{self, Error, with_values};
use crate::graph::Program;
use crate::learn::{Budget, Learner, Optimizer, Settings, run_seed};

use super::facts::Facts;
use super::mutation::{self, Mutation};
use super::niche::{self, Innovations, Member};
use super::{Observer, Plan};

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
    /// SHA-256 of each robot file the given graph imports (as a learning run's stamp
    /// has them); absent when it imports none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub robots_sha256: Vec<String>,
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
    files: RunPaths,
    /// The evolution's directory: its structures name their robot files from there,
    /// as its `input.egraph` does.
    dir: PathBuf,
}

struct RunPaths {
    checkpoint: PathBuf,
    log: PathBuf,
}

impl RunPaths {
    fn new(runs: &Path, run: usize) -> Self {
        RunPaths {
            checkpoint: runs.join(format!("run-{run:02}.json")),
            log: runs.join(format!("run-{run:02}.evals.csv")),
        }
    }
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
    /// Run `run` of `plan` as last checkpointed in `runs_dir`, or from its start (with
    /// the given graph importing `robots`).
    pub(crate) fn load_or_new(
        runs_dir: &Path,
        plan: &Plan,
        run: usize,
        robots: &[experiment::RobotFile],
    ) -> Result<Run, Error> {
        let files = RunPaths::new(runs_dir, run);
        let dir = runs_dir.parent().unwrap_or(Path::new("")).to_path_buf();
        let damaged = |reason: String| Error::Damaged {
            path: files.checkpoint.display().to_string(),
            reason,
        };
        let state = match std::fs::read_to_string(&files.checkpoint) {
            Ok(text) => {
                let state: RunState =
                    serde_json::from_str(&text).map_err(|e| damaged(e.to_string()))?;
                state.check(run).map_err(damaged)?;
                // The log may hold a generation the checkpoint does not: cut it off.
                let log = crate::files::open_owned(
                    &files.log,
                    std::fs::OpenOptions::new()
                        .write(true)
                        .create(true)
                        .truncate(false),
                )
                .map_err(|e| file_error("open", &files.log, e))?;
                let held = log
                    .metadata()
                    .map_err(|e| file_error("read", &files.log, e))?
                    .len();
                if held < state.log_len {
                    // Lengthening it would pad it with NUL bytes.
                    return Err(Error::Damaged {
                        path: files.log.display().to_string(),
                        reason: format!(
                            "it holds {held} bytes, its run's checkpoint vouches for {}",
                            state.log_len
                        ),
                    });
                }
                log.set_len(state.log_len)
                    .map_err(|e| file_error("truncate", &files.log, e))?;
                state
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                let _ = std::fs::remove_file(&files.log);
                RunState {
                    run,
                    seed: run_seed(plan.learn.settings.seed, run),
                    innovations: Innovations::default(),
                    structures: Vec::new(),
                    learner: None,
                    curve: Vec::new(),
                    draws: 0,
                    failed_draws: 0,
                    log_len: 0,
                    finished: false,
                    robots_sha256: robots.iter().map(|r| r.sha256.clone()).collect(),
                }
            }
            Err(e) => return Err(file_error("read", &files.checkpoint, e)),
        };
        let program = state
            .learner
            .as_ref()
            .and_then(|_| state.structures.last())
            .and_then(|s| compile(&s.source, &dir))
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
            dir,
        })
    }

    /// Check the run's checkpoint against the evolution in `dir` it belongs to (of
    /// `runs` runs): grown from `input`, its robot files `robots`.
    pub(crate) fn verify(
        &self,
        dir: &Path,
        runs: usize,
        input: &str,
        robots: &[experiment::RobotFile],
    ) -> Result<(), Error> {
        let no = experiment::RunNo {
            index: self.state.run,
            runs,
        };
        let mut what = Vec::new();
        if self
            .state
            .structures
            .first()
            .is_some_and(|s| s.source != input)
        {
            what.push(format!("`input.egraph` is not the file {no} grew from"));
        }
        if let Some(d) =
            experiment::robot_differences(robots, &self.state.robots_sha256, &no.to_string())
        {
            what.push(d);
        }
        match what.is_empty() {
            true => Ok(()),
            false => Err(Error::Disagrees {
                dir: dir.to_path_buf(),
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
        let mut f = crate::files::open_owned(
            &self.files.log,
            std::fs::OpenOptions::new().create(true).append(true),
        )
        .map_err(|e| file_error("open", &self.files.log, e))?;
        f.write_all(lines.as_bytes())
            .map_err(|e| file_error("write", &self.files.log, e))?;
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

fn file_error(action: &'static str, path: &Path, source: std::io::Error) -> Error {
    Error::File {
        action,
        path: path.display().to_string(),
        source,
    }
}
