//! `merge`: the results of an experiment whose runs were learned as shards, written as
//! one `learn` (or `evolve`) of all runs writes them, once every run is there.
//!
//! The results are built from the runs' files alone, so they are those of a single
//! `learn` (or `evolve`) byte for byte, but for two figures of `summary.json` that describe the
//! machines rather than the learning: `wall_time_s` is the wall time the shards spent
//! learning, added up over the shards (the machine time the experiment took, not how
//! long one waited for it), and `jobs` is the most worker threads a shard had. Each
//! shard's time is in `runs/run-NN.shard.json` until a merge folds it into the summary
//! and removes it; a later merge starts from the summary's figures, so merging again,
//! or after a shard found its run done, changes nothing.

use std::path::Path;

use super::lock::{Access, DirLock};
use super::shard::ShardTime;
use super::{Error, Experiment, Outcome, RunFiles, Summary, runs_dir};

/// What a merge did.
pub enum Merged<O = Outcome> {
    /// Wrote the results.
    Written(Box<O>),
    /// Wrote nothing: these runs (in order) are not finished.
    Missing(Vec<usize>),
}

/// Merge the `runs` runs of the experiment (of either kind) in `dir`: `finished` reads
/// run `run` as its files hold it, checked against the experiment (`None` when it is
/// not finished); once every run is, `write` writes the results of all of them, in run
/// order, with the time the shards spent and the most threads one had. Holds the
/// directory exclusively meanwhile.
pub(crate) fn merge_runs<R, O>(
    dir: &Path,
    runs: usize,
    mut finished: impl FnMut(usize) -> Result<Option<R>, Error>,
    write: impl FnOnce(&[R], f64, usize) -> std::io::Result<O>,
) -> Result<Merged<O>, Error> {
    let _lock = DirLock::take(dir, Access::Exclusive)?;
    let mut done = Vec::new();
    let mut missing = Vec::new();
    for run in 0..runs {
        match finished(run)? {
            Some(r) => done.push(r),
            None => missing.push(run),
        }
    }
    if !missing.is_empty() {
        return Ok(Merged::Missing(missing));
    }
    let runs_dir = runs_dir(dir);
    let mut spent = summarised_time(dir)?;
    let mut records = Vec::new();
    for run in 0..runs {
        if let Some(t) = ShardTime::read(&runs_dir, run)? {
            spent.wall_time_s += t.wall_time_s;
            spent.jobs = spent.jobs.max(t.jobs);
            let path = ShardTime::path(&runs_dir, run);
            if !spent.wall_time_s.is_finite() {
                return Err(Error::Damaged {
                    path: path.display().to_string(),
                    reason: format!(
                        "its `wall_time_s` of {} makes the experiment's time overflow",
                        t.wall_time_s
                    ),
                });
            }
            records.push(path);
        }
    }
    let outcome = write(&done, spent.wall_time_s, spent.jobs).map_err(Error::results_in(dir))?;
    for path in records {
        std::fs::remove_file(&path).map_err(|e| Error::file("remove", &path, e))?;
    }
    Ok(Merged::Written(Box::new(outcome)))
}

impl Experiment {
    /// Write the results of every run, if all are finished ([`merge_runs`]).
    pub fn merge(&self) -> Result<Merged, Error> {
        let runs = self.runs_dir();
        merge_runs(
            &self.dir,
            self.plan.runs,
            |run| {
                let files = RunFiles::new(&runs, run);
                let Some(cp) = files.read()? else {
                    return Ok(None);
                };
                self.verify(run, &cp)?;
                if cp.learner.has_budget(self.plan.budget) {
                    return Ok(None);
                }
                files.log_matches(cp.evals_bytes)?;
                Ok(Some(cp.learner))
            },
            |learners, wall_time_s, jobs| self.write_results(learners, wall_time_s, jobs),
        )
    }
}

/// The time in the summary of the experiment in `dir`, if it has one: what earlier
/// merges (or a single `learn` or `evolve`) have counted. A summary that cannot be
/// read, or whose figures are no time, is damage: starting again from 0 would lose
/// what it counted.
fn summarised_time(dir: &Path) -> Result<ShardTime, Error> {
    let path = dir.join("summary.json");
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Ok(ShardTime::default());
        }
        Err(e) => return Err(Error::file("read", &path, e)),
    };
    let damaged = |reason: String| Error::Damaged {
        path: path.display().to_string(),
        reason,
    };
    // An evolution's summary is a learning summary with a part of its own.
    let s: Summary = serde_json::from_str(&text).map_err(|e| damaged(e.to_string()))?;
    let time = ShardTime {
        wall_time_s: s.wall_time_s,
        jobs: s.jobs,
    };
    // 0 threads: a merge that found no shard's record.
    match time.fault(0) {
        Some(fault) => Err(damaged(fault)),
        None => Ok(time),
    }
}

/// What a merge that found the `missing` runs of the `runs` in `dir` unfinished says: the
/// list, and the job array that does just those with `egc COMMAND --run-index`.
pub fn missing_runs(dir: &Path, runs: usize, missing: &[usize], command: &str) -> String {
    let list: Vec<String> = missing.iter().map(|r| r.to_string()).collect();
    format!(
        "{} of the {runs} runs are not finished in `{}`: {}\n{command} just those (`--run-index` each), e.g. as a Slurm array: --array={}",
        missing.len(),
        dir.display(),
        list.join(", "),
        array_spec(missing)
    )
}

/// Runs as a job array's index list, consecutive runs as ranges: `3-5,7` (the form
/// of Slurm's `--array`).
pub fn array_spec(runs: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < runs.len() {
        let mut j = i;
        while j + 1 < runs.len() && runs[j + 1] == runs[j] + 1 {
            j += 1;
        }
        parts.push(match j - i {
            0 => runs[i].to_string(),
            _ => format!("{}-{}", runs[i], runs[j]),
        });
        i = j + 1;
    }
    parts.join(",")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consecutive_runs_make_ranges() {
        assert_eq!(array_spec(&[]), "");
        assert_eq!(array_spec(&[3]), "3");
        assert_eq!(array_spec(&[3, 7]), "3,7");
        assert_eq!(array_spec(&[0, 1, 2, 5, 7, 8]), "0-2,5,7-8");
    }
}
