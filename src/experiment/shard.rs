//! One run of an experiment learned on its own (`egc learn --run-index`), beside the
//! other runs' shards, on this machine or on others sharing the directory. An
//! evolution's shards (`egc evolve --run-index`) join their directory with the same
//! code ([`join`]), their runs being their own.
//!
//! The first shard lays out the directory's shared files; every later one checks that
//! they are its own. Each is created whole or not at all, and never replaced: it is
//! written to a temporary file that is then linked to its name, which fails if a file
//! of that name is there already (also over NFS, where `link` is atomic at the server).
//! A shard writes only its run's files, the result stamped as in a single `learn`, and
//! `runs/run-NN.shard.json`, the time it spent, which `merge` folds into the summary.

use std::io::Write;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::files;
use crate::learn::Learner;

use super::lock::{Access, DirLock, RunLock};
use super::stamp::{KindPlan, plan_differences};
use super::{Error, Experiment, Observer, RunFiles, runs_dir};

/// A shard that has joined its experiment's directory, holding its locks: of a
/// learning experiment (its run a [`Learner`]) or of an evolution (an evolution's run).
pub struct Shard<R = Learner> {
    /// The run, as last checkpointed or from its start.
    pub run: R,
    /// Whether the run had ended there already (same input, settings and index).
    pub already_there: bool,
    pub(crate) joined: Joined,
}

/// What a shard of either kind holds once it has joined its experiment's directory
/// ([`join`]): the directory shared with the other shards, its run for itself alone.
pub struct Joined {
    run: usize,
    /// What earlier shards of this run spent on it (one that was stopped, then resumed).
    spent: ShardTime,
    _dir: DirLock,
    _run: RunLock,
}

/// `runs/run-NN.shard.json`: what the shards of one run have spent on it.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub(super) struct ShardTime {
    /// Wall time of learning the run, summed over the shards that learned part of it.
    pub wall_time_s: f64,
    /// The most worker threads any of them had.
    pub jobs: usize,
}

impl ShardTime {
    pub(super) fn path(runs: &Path, run: usize) -> std::path::PathBuf {
        runs.join(format!("run-{run:02}.shard.json"))
    }

    /// What is wrong with these figures, if they cannot be a record of a run's shards
    /// (`least_jobs`: the fewest threads a record may say, 0 where unknown).
    pub(super) fn fault(&self, least_jobs: usize) -> Option<String> {
        let most = crate::learn::MAX_JOBS;
        if !(self.wall_time_s.is_finite() && self.wall_time_s >= 0.0) {
            Some(format!("`wall_time_s` is {}, not a time", self.wall_time_s))
        } else if !(least_jobs..=most).contains(&self.jobs) {
            Some(format!(
                "`jobs` is {}, not {least_jobs} to {most} threads",
                self.jobs
            ))
        } else {
            None
        }
    }

    /// The run's record, if it has one.
    pub(super) fn read(runs: &Path, run: usize) -> Result<Option<Self>, Error> {
        let path = Self::path(runs, run);
        let damaged = |reason: String| Error::Damaged {
            path: path.display().to_string(),
            reason,
        };
        match std::fs::read_to_string(&path) {
            Ok(text) => {
                let time: Self = serde_json::from_str(&text).map_err(|e| damaged(e.to_string()))?;
                // A shard has at least one thread.
                match time.fault(1) {
                    Some(fault) => Err(damaged(fault)),
                    None => Ok(Some(time)),
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(Error::file("read", &path, e)),
        }
    }
}

/// Create `path` holding `bytes` if there is no such file; else leave it and return
/// what it holds.
fn create_or_read(path: &Path, bytes: &[u8]) -> std::io::Result<Option<Vec<u8>>> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path.file_name().map_or("".into(), |n| n.to_string_lossy());
    // Shards on several machines may have the same process id: a random name.
    let tmp = dir.join(format!(".{name}.{:016x}.new", rand::random::<u64>()));
    let linked = (|| {
        let mut f = std::fs::File::create_new(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::hard_link(&tmp, path)
    })();
    let _ = std::fs::remove_file(&tmp);
    match linked {
        Ok(()) => Ok(None),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            // Compared, never read through a link someone planted.
            if std::fs::symlink_metadata(path)?.file_type().is_symlink() {
                return Err(std::io::Error::other(format!(
                    "`{}` is a symbolic link: egc follows none in an experiment's directory",
                    path.display()
                )));
            }
            std::fs::read(path).map(Some)
        }
        Err(e) => Err(e),
    }
}

/// Join `dir` as the shard of run `run` of the experiment `plan` on `source`: lay out
/// the shared files or check them, and take the run. A directory that holds another
/// experiment is refused and left as it was; so is a run that another shard is
/// learning. The directory's plan, if it had one, replaces `plan`: the same experiment,
/// its file perhaps named another way, and the plan every run is stamped with.
pub(crate) fn join<P: KindPlan>(
    dir: &Path,
    source: &str,
    plan: &mut P,
    run: usize,
) -> Result<Joined, Error> {
    let runs = plan.runs();
    if run >= runs {
        return Err(Error::RunIndex { run, runs });
    }
    // Before the lock, which would leave `.lock` in a directory that is not ours.
    super::check_out(dir, P::KIND, true)?;
    let dir_lock = DirLock::take(dir, Access::Shared)?;
    if let Some(held) = lay_out_shared(dir, source, plan)? {
        *plan = held;
    }
    let files = RunFiles::new(&runs_dir(dir), run);
    let run_lock = files.lock(dir, run)?;
    let spent = ShardTime::read(&runs_dir(dir), run)?.unwrap_or_default();
    Ok(Joined {
        run,
        spent,
        _dir: dir_lock,
        _run: run_lock,
    })
}

/// `input.egraph` and `settings.json`, created by the first shard and checked by every
/// other; returns the plan the directory held already, if it did. The input comes
/// first: a shard writes settings only into a directory whose input is its own, so the
/// two always belong together.
fn lay_out_shared<P: KindPlan>(dir: &Path, source: &str, plan: &P) -> Result<Option<P>, Error> {
    let runs = runs_dir(dir);
    let layout = |e| Error::Layout {
        dir: dir.to_path_buf(),
        source: e,
    };
    // Again under the lock: the directory may have changed since it was looked at.
    super::check_out(dir, P::KIND, true)?;
    if let Some(held) =
        create_or_read(&dir.join("input.egraph"), source.as_bytes()).map_err(layout)?
        && held != source.as_bytes()
    {
        return Err(Error::Differs {
            dir: dir.to_path_buf(),
            what: format!("its `input.egraph` is not `{}`", plan.file()),
        });
    }
    let text = serde_json::to_string_pretty(plan).expect("plain data");
    // `runs/` last, so that a directory with it always has its input and settings.
    let runs_dir = || files::dir_owned(&runs).map_err(|e| Error::file("create", &runs, e));
    let Some(held) = create_or_read(&dir.join("settings.json"), text.as_bytes()).map_err(layout)?
    else {
        runs_dir()?;
        return Ok(None);
    };
    let held: P = serde_json::from_slice(&held).map_err(|e| {
        match super::Kind::of_settings(&String::from_utf8_lossy(&held)) {
            Some(other) if other != P::KIND => Error::OtherKind {
                dir: dir.to_path_buf(),
                held: other,
                wanted: P::KIND,
            },
            _ => Error::Damaged {
                path: dir.join("settings.json").display().to_string(),
                reason: e.to_string(),
            },
        }
    })?;
    let differ = plan_differences(&held, plan, ["there", "here"]);
    if !differ.is_empty() {
        return Err(Error::Differs {
            dir: dir.to_path_buf(),
            what: format!("its settings differ: {}", differ.join(", ")),
        });
    }
    runs_dir()?;
    Ok(Some(held))
}

impl Joined {
    /// Record the time this shard has spent on its run in `dir`, learning since
    /// `started` on `threads` workers; returns the time all shards of the run have
    /// spent.
    pub(crate) fn record_time(
        &self,
        dir: &Path,
        started: Instant,
        threads: usize,
    ) -> Result<f64, Error> {
        let time = ShardTime {
            wall_time_s: self.spent.wall_time_s + started.elapsed().as_secs_f64(),
            jobs: self.spent.jobs.max(threads),
        };
        let path = ShardTime::path(&runs_dir(dir), self.run);
        let text = serde_json::to_string_pretty(&time).expect("plain data");
        files::write_owned(&path, text.as_bytes()).map_err(|e| Error::file("write", &path, e))?;
        Ok(time.wall_time_s)
    }
}

impl Experiment {
    /// Join the directory as the shard of run `run` ([`join`]), its run as last
    /// checkpointed or from its start.
    pub fn join(&mut self, run: usize) -> Result<Shard, Error> {
        let joined = join(&self.dir, &self.source, &mut self.plan, run)?;
        let files = RunFiles::new(&self.runs_dir(), run);
        let (learner, already_there) = match files.read()? {
            Some(cp) => {
                self.verify(run, &cp)?;
                match cp.learner.has_budget(self.plan.budget) {
                    true => (self.learner(run)?, false),
                    false => (cp.learner, true),
                }
            }
            None => (self.learner(run)?, false),
        };
        Ok(Shard {
            run: learner,
            already_there,
            joined,
        })
    }

    /// Learn the shard's run until its budget is spent or `stop` is set, on `pool`, and
    /// record the time it took; returns the time all shards of the run have spent.
    pub fn run_shard(
        &self,
        shard: &mut Shard,
        pool: &rayon::ThreadPool,
        stop: &AtomicBool,
        observer: &dyn Observer,
    ) -> Result<f64, Error> {
        let started = Instant::now();
        pool.install(|| self.run_one(&mut shard.run, stop, observer))?;
        shard
            .joined
            .record_time(&self.dir, started, pool.current_num_threads())
    }
}
