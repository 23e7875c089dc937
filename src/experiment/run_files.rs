//! One run's own files: `runs/run-NN.evals.csv`, the log of every evaluation, and
//! `runs/run-NN.json`, its checkpoint (written atomically, and last at the run's end,
//! so that it is also the run's result), stamped with what it was learned from.
//!
//! The log is appended to and cut back, never removed or replaced: a shard's lock on it
//! ([`RunFiles::lock`]) must stay on the one file every learner of the run opens.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::files;
use crate::learn::{Budget, GenerationReport, Learner, RunObserver};

use super::lock::RunLock;
use super::{Error, Shared, Stamp};

/// Generations between checkpoints (and always at a run's end or an interruption).
const CHECKPOINT_EVERY: usize = 10;

/// A run's checkpoint.
#[derive(Serialize, Deserialize)]
pub(super) struct Checkpoint {
    /// What the run was learned from; absent in checkpoints written before runs were
    /// stamped.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stamp: Option<Stamp>,
    pub learner: Learner,
    /// Length of `run-NN.evals.csv` that matches this state.
    pub evals_bytes: u64,
}

/// Where run `run`'s files are in the directory `runs`.
#[derive(Clone, Debug)]
pub struct RunFiles {
    pub checkpoint: PathBuf,
    pub evals: PathBuf,
}

impl RunFiles {
    pub fn new(runs: &Path, run: usize) -> Self {
        Self {
            checkpoint: runs.join(format!("run-{run:02}.json")),
            evals: runs.join(format!("run-{run:02}.evals.csv")),
        }
    }

    /// The run's checkpoint as it is, changing nothing; `None` if it has none yet.
    pub(super) fn read(&self) -> Result<Option<Checkpoint>, Error> {
        let path = &self.checkpoint;
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(Error::file("read", path, e)),
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| Error::Damaged {
                path: path.display().to_string(),
                reason: e.to_string(),
            })
    }

    /// The run as last checkpointed, its log cut back to match; `None` if it has no
    /// checkpoint yet.
    pub fn load(&self) -> Result<Option<Learner>, Error> {
        let Some(cp) = self.read()? else {
            return Ok(None);
        };
        // Drop log lines written after the checkpoint: they are evaluated again.
        self.cut_log(cp.evals_bytes)?;
        Ok(Some(cp.learner))
    }

    /// Forget a log that no checkpoint vouches for (the run starts afresh).
    pub(crate) fn discard_log(&self) -> Result<(), Error> {
        match std::fs::symlink_metadata(&self.evals) {
            Ok(_) => self.cut_log(0),
            Err(_) => Ok(()),
        }
    }

    /// Cut the log back to `len` bytes. A log shorter than that is damage: the
    /// checkpoint vouches for lines that are not there (lengthening it would pad it
    /// with NUL bytes). A missing log is an empty one: an evolution checkpoints a
    /// structure before it logs its first generation.
    pub(crate) fn cut_log(&self, len: u64) -> Result<(), Error> {
        let f = files::open_owned(
            &self.evals,
            OpenOptions::new().write(true).create(true).truncate(false),
        )
        .map_err(|e| Error::file("open", &self.evals, e))?;
        let held = f
            .metadata()
            .map_err(|e| Error::file("read", &self.evals, e))?
            .len();
        if held < len {
            return Err(Error::Damaged {
                path: self.evals.display().to_string(),
                reason: format!("it holds {held} bytes, its run's checkpoint vouches for {len}"),
            });
        }
        f.set_len(len)
            .map_err(|e| Error::file("truncate", &self.evals, e))
    }

    /// Whether the log holds exactly the `vouched` bytes its checkpoint vouches for (at
    /// a run's end, nothing is written after its last checkpoint).
    pub(crate) fn log_matches(&self, vouched: u64) -> Result<(), Error> {
        let len = match std::fs::metadata(&self.evals) {
            Ok(m) => m.len(),
            // An evolution's run that has logged nothing may have no log.
            Err(e) if e.kind() == std::io::ErrorKind::NotFound && vouched == 0 => 0,
            Err(e) => return Err(Error::file("read", &self.evals, e)),
        };
        if len == vouched {
            Ok(())
        } else {
            Err(Error::Damaged {
                path: self.evals.display().to_string(),
                reason: format!("it holds {len} bytes, its run's checkpoint vouches for {vouched}"),
            })
        }
    }

    /// Take the run for this process alone: an exclusive advisory lock on its log, so
    /// that two shards of one run refuse each other (shards of different runs do not).
    pub(crate) fn lock(&self, dir: &Path, run: usize) -> Result<RunLock, Error> {
        let log = files::open_owned(&self.evals, OpenOptions::new().create(true).append(true))
            .map_err(|e| Error::file("open", &self.evals, e))?;
        RunLock::take(log, dir, run)
    }

    /// Save `learner` with the length of its log so far.
    fn checkpoint(&self, learner: &Learner, log: &File, stamp: &Stamp) -> Result<(), Error> {
        log.sync_data()
            .map_err(|e| Error::file("write", &self.evals, e))?;
        let evals_bytes = log
            .metadata()
            .map_err(|e| Error::file("read", &self.evals, e))?
            .len();
        let cp = Checkpoint {
            stamp: Some(stamp.clone()),
            learner: learner.clone(),
            evals_bytes,
        };
        let text = serde_json::to_string(&cp).expect("plain data");
        files::write_owned(&self.checkpoint, text.as_bytes())
            .map_err(|e| Error::file("write", &self.checkpoint, e))
    }
}

/// The observer of one run of an experiment: logs every evaluation, checkpoints every
/// [`CHECKPOINT_EVERY`] generations and at the end, passes the generations on to the
/// experiment's observer, and stops the run when the experiment is stopped.
pub(super) struct RunRecorder<'a> {
    files: RunFiles,
    stamp: Stamp,
    log: File,
    since_checkpoint: usize,
    /// Set when this run failed: no more checkpoints, its error is with `shared`.
    failed: bool,
    /// Set by this session's first generation: a run that ended before (`--resume`)
    /// is counted among the finished runs already, and must not be counted again.
    stepped: bool,
    shared: &'a Shared<'a>,
}

impl<'a> RunRecorder<'a> {
    pub(super) fn new(
        files: RunFiles,
        stamp: Stamp,
        shared: &'a Shared<'a>,
    ) -> Result<Self, Error> {
        let log = files::open_owned(&files.evals, OpenOptions::new().create(true).append(true))
            .map_err(|e| Error::file("open", &files.evals, e))?;
        Ok(Self {
            files,
            stamp,
            log,
            since_checkpoint: 0,
            failed: false,
            stepped: false,
            shared,
        })
    }

    fn record(&mut self, report: &GenerationReport, learner: &Learner) -> Result<(), Error> {
        let mut lines = String::new();
        for (x, f) in report.candidates.iter().zip(&report.fitness) {
            lines.push_str(&format!("{},{},{:?}", report.run, report.generation, f));
            for v in x.iter().take(self.shared.param_count) {
                lines.push_str(&format!(",{v:?}"));
            }
            lines.push('\n');
        }
        self.log
            .write_all(lines.as_bytes())
            .map_err(|e| Error::file("write", &self.files.evals, e))?;
        self.shared.observer.generation(report);
        self.since_checkpoint += 1;
        if self.since_checkpoint >= CHECKPOINT_EVERY || !learner.has_budget(self.budget()) {
            self.files.checkpoint(learner, &self.log, &self.stamp)?;
            self.since_checkpoint = 0;
        }
        Ok(())
    }

    fn budget(&self) -> Budget {
        self.shared.budget
    }

    fn fail(&mut self, e: Error) {
        self.failed = true;
        self.shared.fail(e);
    }
}

impl RunObserver for RunRecorder<'_> {
    fn proceed(&mut self, _learner: &Learner) -> bool {
        !self.failed && !self.shared.stopped()
    }

    fn generation(&mut self, report: &GenerationReport, learner: &Learner) {
        self.stepped = true;
        if let Err(e) = self.record(report, learner) {
            self.fail(e);
        }
    }

    fn end(&mut self, learner: &Learner) {
        if !self.failed
            && self.since_checkpoint > 0
            && let Err(e) = self.files.checkpoint(learner, &self.log, &self.stamp)
        {
            self.fail(e);
        }
        if self.stepped && !learner.has_budget(self.budget()) {
            self.shared.run_finished(learner);
        }
    }
}
