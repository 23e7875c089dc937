//! What `egc learn` and `egc evolve` do alike with their directory: open it as the
//! command line says (`--resume DIR`, or FILE and `--out`), then continue every run
//! under the progress display until they are done or Ctrl-C stops them ([`run`]), or
//! one run of them as a shard (`--run-index`, [`shard`]). What is an experiment's or an
//! evolution's own in these is [`Search`]; the commands print what they are told and
//! return the exit status it makes.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use crate::evolve::{self, Evolution};
use crate::experiment::{self, Access, DirLock, Error, Experiment, Kind, KindPlan, RunNo, Shard};
use crate::learn::Learner;
use crate::progress::{Board, Progress};

/// An experiment's directory and input as the command line gives them, before its plan
/// is made or checked.
pub struct Opened<P> {
    pub dir: PathBuf,
    /// The input, as its copy in `dir` says it.
    pub source: String,
    /// The file's name as it was given (on `--resume`, when the experiment started).
    pub file: String,
    /// On `--resume`, the plan the directory holds; `None` for a new experiment.
    pub stored: Option<P>,
}

impl<P: KindPlan> Opened<P> {
    /// With `resume`, the experiment stored there (refusing a `file` that is not its
    /// input); else `file`, as its copy in `out` (or the default directory) says it.
    pub fn new(
        resume: Option<&Path>,
        file: Option<&Path>,
        out: Option<&Path>,
    ) -> Result<Self, String> {
        if let Some(dir) = resume {
            let (source, plan): (String, P) =
                experiment::read_layout(dir, P::KIND).map_err(|e| e.to_string())?;
            if let Some(file) = file {
                P::KIND.same_input(file, dir, &source)?;
            }
            return Ok(Opened {
                dir: dir.to_path_buf(),
                source,
                file: plan.file().to_string(),
                stored: Some(plan),
            });
        }
        let file = file.expect("clap requires FILE without --resume");
        let dir = out.map_or_else(|| P::KIND.default_dir(file), Path::to_path_buf);
        let source = crate::input::read_copy(file, &dir)?;
        Ok(Opened {
            dir,
            source,
            file: file.display().to_string(),
            stored: None,
        })
    }
}

/// How a search, or a shard of one, ended: what it says last.
pub enum Ended {
    /// Its runs are done (or a shard's run was already); `failed` is what it says when
    /// no candidate of any run got a score (exit 1).
    Done {
        text: String,
        failed: Option<String>,
    },
    /// Ctrl-C stopped it before its runs ended (exit 130).
    Interrupted(String),
}

/// What is an experiment's (`egc learn`) or an evolution's (`egc evolve`) own in
/// [`run`] and [`shard`].
pub trait Search {
    /// A run as it goes: a learner, or an evolution's run.
    type Run;
    const KIND: Kind;
    fn dir(&self) -> &Path;
    /// Lay out a new directory (`fresh`), or check the runs there; every run, as last
    /// checkpointed or from its start.
    fn open_runs(&self, fresh: bool) -> Result<Vec<Self::Run>, Error>;
    /// The progress display of `runs` (all, or a shard's one).
    fn board(&self, runs: &[Self::Run]) -> Board;
    /// What is being done, said before the runs start (`threads`: the workers').
    fn opening(&self, runs: &[Self::Run], threads: usize) -> String;
    /// Continue every run until they are done or `stop` is set, write the results and
    /// say how it ended (`say`: a note on the way).
    fn run_all(
        &self,
        runs: &mut [Self::Run],
        pool: &rayon::ThreadPool,
        stop: &AtomicBool,
        progress: &Progress,
        say: &dyn Fn(&str),
    ) -> Result<Ended, Error>;
    /// Join the directory as the shard of run `run`.
    fn join_run(&mut self, run: usize) -> Result<Shard<Self::Run>, Error>;
    fn shard_no(&self, shard: &Shard<Self::Run>) -> RunNo;
    /// What is being done, said before the shard's run starts.
    fn shard_opening(&self, shard: &Shard<Self::Run>, threads: usize) -> String;
    /// Continue the shard's run until it ends or `stop` is set; the time all shards of
    /// the run have spent.
    fn run_one_shard(
        &self,
        shard: &mut Shard<Self::Run>,
        pool: &rayon::ThreadPool,
        stop: &AtomicBool,
        progress: &Progress,
    ) -> Result<f64, Error>;
    /// Whether the shard's run has ended.
    fn shard_finished(&self, shard: &Shard<Self::Run>) -> bool;
    /// What a shard whose run has ended says.
    fn shard_ended(&self, shard: &Shard<Self::Run>, wall_time_s: f64) -> String;
}

/// Set by Ctrl-C: every run stops after its current generation.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// From now on Ctrl-C stops the runs (and does not end the process): the flag they
/// watch.
fn stop_on_ctrl_c() -> &'static AtomicBool {
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
    &INTERRUPTED
}

/// Continue every run of `search` (`fresh`: a new one, its directory laid out) on
/// `pool` under the progress display (none if `quiet`) until they are done or Ctrl-C
/// stops them, and write the results; `say` is told what is said on the way.
pub fn run<S: Search>(
    search: &S,
    fresh: bool,
    pool: &rayon::ThreadPool,
    quiet: bool,
    say: &dyn Fn(&str),
) -> Result<Ended, Error> {
    if fresh {
        experiment::check_out_fresh(search.dir(), S::KIND)?;
    }
    // Held until the results are written: no other egc writes the directory meanwhile.
    let _lock = DirLock::take(search.dir(), Access::Exclusive)?;
    let mut runs = search.open_runs(fresh)?;
    let stop = stop_on_ctrl_c();
    let progress = Progress::new(quiet, search.board(&runs));
    say(&search.opening(&runs, pool.current_num_threads()));
    search.run_all(&mut runs, pool, stop, &progress, say)
}

/// Learn or grow run `run` of `search` alone, as a shard beside the other runs' (`egc
/// merge` writes the results), as [`run`] does every run.
pub fn shard<S: Search>(
    search: &mut S,
    run: usize,
    pool: &rayon::ThreadPool,
    quiet: bool,
    say: &dyn Fn(&str),
) -> Result<Ended, Error> {
    let mut shard = search.join_run(run)?;
    let no = search.shard_no(&shard);
    let dir = search.dir().display().to_string();
    if shard.already_there {
        let text = format!(
            "{no} (`--run-index {}`) is in `{dir}` already (same input, settings and index): nothing to do",
            no.index
        );
        return Ok(Ended::Done { text, failed: None });
    }
    let stop = stop_on_ctrl_c();
    let progress = Progress::new(quiet, search.board(std::slice::from_ref(&shard.run)));
    say(&search.shard_opening(&shard, pool.current_num_threads()));
    let wall = search.run_one_shard(&mut shard, pool, stop, &progress)?;
    if !search.shard_finished(&shard) {
        return Ok(Ended::Interrupted(format!(
            "interrupted: {no} is checkpointed in `{dir}`; the same command continues it"
        )));
    }
    let text = search.shard_ended(&shard, wall);
    Ok(Ended::Done { text, failed: None })
}

impl Search for Experiment {
    type Run = Learner;
    const KIND: Kind = Kind::Learn;

    fn dir(&self) -> &Path {
        Experiment::dir(self)
    }

    fn open_runs(&self, fresh: bool) -> Result<Vec<Learner>, Error> {
        match fresh {
            true => self.create()?,
            false => self.verify_runs()?,
        }
        self.learners()
    }

    fn board(&self, learners: &[Learner]) -> Board {
        Board::of_learners(self, learners)
    }

    fn opening(&self, learners: &[Learner], threads: usize) -> String {
        self.header(learners, threads)
    }

    fn run_all(
        &self,
        learners: &mut [Learner],
        pool: &rayon::ThreadPool,
        stop: &AtomicBool,
        progress: &Progress,
        _say: &dyn Fn(&str),
    ) -> Result<Ended, Error> {
        let outcome = self.run(learners, pool, stop, progress)?;
        let dir = Experiment::dir(self).display();
        if outcome.summary.interrupted {
            return Ok(Ended::Interrupted(format!(
                "interrupted: what has finished is in `{dir}`; continue with `egc learn --resume {dir}`"
            )));
        }
        Ok(Ended::Done {
            text: format!(
                "done in {:.1} s: {}",
                outcome.summary.wall_time_s,
                outcome.results(&dir)
            ),
            failed: outcome.failed(),
        })
    }

    fn join_run(&mut self, run: usize) -> Result<Shard, Error> {
        self.join(run)
    }

    fn shard_no(&self, shard: &Shard) -> RunNo {
        RunNo {
            index: shard.run.run(),
            runs: self.plan().runs,
        }
    }

    fn shard_opening(&self, shard: &Shard, threads: usize) -> String {
        self.shard_header(shard, threads)
    }

    fn run_one_shard(
        &self,
        shard: &mut Shard,
        pool: &rayon::ThreadPool,
        stop: &AtomicBool,
        progress: &Progress,
    ) -> Result<f64, Error> {
        self.run_shard(shard, pool, stop, progress)
    }

    fn shard_finished(&self, shard: &Shard) -> bool {
        !shard.run.has_budget(self.plan().budget)
    }

    fn shard_ended(&self, shard: &Shard, wall_time_s: f64) -> String {
        self.shard_done(shard, wall_time_s)
    }
}

impl Search for Evolution {
    type Run = evolve::Run;
    const KIND: Kind = Kind::Evolve;

    fn dir(&self) -> &Path {
        Evolution::dir(self)
    }

    fn open_runs(&self, fresh: bool) -> Result<Vec<evolve::Run>, Error> {
        if fresh {
            self.create()?;
        }
        self.runs()
    }

    fn board(&self, runs: &[evolve::Run]) -> Board {
        Board::of_evolution(self.plan(), runs)
    }

    fn opening(&self, _runs: &[evolve::Run], threads: usize) -> String {
        self.header(threads)
    }

    fn run_all(
        &self,
        runs: &mut [evolve::Run],
        pool: &rayon::ThreadPool,
        stop: &AtomicBool,
        progress: &Progress,
        say: &dyn Fn(&str),
    ) -> Result<Ended, Error> {
        let outcome = self.run(runs, pool, stop, progress)?;
        if let Some(note) = self.write_picture(&outcome)? {
            say(&format!("note: {note}"));
        }
        let dir = Evolution::dir(self).display();
        if outcome.summary.summary.interrupted {
            return Ok(Ended::Interrupted(format!(
                "interrupted: what has been done is in `{dir}`; continue with `egc evolve --resume {dir}`"
            )));
        }
        Ok(Ended::Done {
            text: outcome.results(&dir),
            failed: outcome.failed(),
        })
    }

    fn join_run(&mut self, run: usize) -> Result<Shard<evolve::Run>, Error> {
        self.join(run)
    }

    fn shard_no(&self, shard: &Shard<evolve::Run>) -> RunNo {
        shard.no(self)
    }

    fn shard_opening(&self, shard: &Shard<evolve::Run>, threads: usize) -> String {
        self.shard_header(shard, threads)
    }

    fn run_one_shard(
        &self,
        shard: &mut Shard<evolve::Run>,
        pool: &rayon::ThreadPool,
        stop: &AtomicBool,
        progress: &Progress,
    ) -> Result<f64, Error> {
        self.run_shard(shard, pool, stop, progress)
    }

    fn shard_finished(&self, shard: &Shard<evolve::Run>) -> bool {
        shard.run.state.finished
    }

    fn shard_ended(&self, shard: &Shard<evolve::Run>, wall_time_s: f64) -> String {
        self.shard_done(shard, wall_time_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_experiment_is_opened_from_its_file_and_a_resumed_one_from_its_directory() {
        let file = Path::new("examples/thesis/hop.egraph");
        let fresh = Opened::<experiment::Plan>::new(None, Some(file), None).expect("the example");
        assert_eq!(fresh.dir, PathBuf::from("hop.learn"));
        assert_eq!(fresh.file, "examples/thesis/hop.egraph");
        assert!(fresh.stored.is_none());
        let out = Path::new("elsewhere/hop.evolve");
        let into = Opened::<evolve::Plan>::new(None, Some(file), Some(out)).expect("the example");
        assert_eq!(into.dir, out);
        let tmp = tempfile::tempdir().expect("a temporary directory");
        let missing = tmp.path().join("none");
        let resumed = Opened::<experiment::Plan>::new(Some(&missing), Some(file), None);
        let why = resumed.err().expect("no experiment there");
        assert!(why.contains("holds no experiment to resume"), "{why}");
    }
}
