//! Who may write an experiment's directory at once. A `learn`, an `evolve`, a
//! `--resume` and a `merge` write all of it and take `.lock` exclusively; a shard
//! (`--run-index`) writes only its own run, so shards share `.lock` and each takes its
//! run's log exclusively
//! ([`RunFiles::lock`](super::RunFiles)). A writer that cannot have its lock at once is
//! refused rather than made to wait: a second `learn` into a busy directory is a
//! mistake to report, not a queue.
//!
//! The locks are advisory (`flock`): they bind egc, not other programs, and are let go
//! when the process ends however it ends, so a killed writer leaves no stale lock. On
//! NFS, Linux maps them to byte-range locks that the server keeps for every client.

use std::fs::{File, OpenOptions, TryLockError};
use std::path::Path;

use super::{Error, Experiment};

/// The lock file in an experiment's directory: empty, only ever opened to be locked.
const LOCK_FILE: &str = ".lock";

/// What a writer needs of the directory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// Shards of one experiment, each writing only its own run.
    Shared,
    /// `learn`, `--resume` and `merge`: the whole directory.
    Exclusive,
}

/// A held lock on an experiment's directory; dropping it lets go.
#[derive(Debug)]
pub struct DirLock {
    _file: File,
}

/// A held lock on one run of an experiment; dropping it lets go.
#[derive(Debug)]
pub(crate) struct RunLock {
    _log: File,
}

impl RunLock {
    pub(super) fn take(log: File, dir: &Path, run: usize) -> Result<Self, Error> {
        match log.try_lock() {
            Ok(()) => Ok(RunLock { _log: log }),
            Err(TryLockError::WouldBlock) => Err(Error::RunBusy {
                dir: dir.to_path_buf(),
                run,
            }),
            Err(TryLockError::Error(e)) => Err(Error::file("lock", dir, e)),
        }
    }
}

impl Experiment {
    /// Lock the directory (creating it if need be) for `access`, for as long as the
    /// returned lock is held.
    pub fn lock(&self, access: Access) -> Result<DirLock, Error> {
        DirLock::take(&self.dir, access)
    }
}

impl DirLock {
    /// Lock `dir` (creating it if need be) for `access`: any command that writes a
    /// results directory (`learn`, `merge`, `evolve`) takes it so.
    pub fn take(dir: &Path, access: Access) -> Result<DirLock, Error> {
        std::fs::create_dir_all(dir).map_err(|e| Error::file("create", dir, e))?;
        let path = dir.join(LOCK_FILE);
        // Read and write: NFS's byte-range locks want the one for a shared lock and the
        // other for an exclusive one.
        let file = crate::files::open_owned(
            &path,
            OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false),
        )
        .map_err(|e| Error::file("open", &path, e))?;
        let taken = match access {
            Access::Shared => file.try_lock_shared(),
            Access::Exclusive => file.try_lock(),
        };
        match taken {
            Ok(()) => {
                // Every writer locks first: here it learns that the runs' files it is
                // about to read, cut back and append to are in this directory.
                let runs = super::runs_dir(dir);
                if std::fs::symlink_metadata(&runs).is_ok_and(|m| m.file_type().is_symlink()) {
                    return Err(Error::file(
                        "use",
                        &runs,
                        std::io::Error::other(
                            "is a symbolic link: egc follows none in an experiment's directory",
                        ),
                    ));
                }
                Ok(DirLock { _file: file })
            }
            Err(TryLockError::WouldBlock) => Err(Error::Locked {
                dir: dir.to_path_buf(),
                by: match access {
                    Access::Shared => "a `learn`, `evolve`, `--resume` or `merge`",
                    Access::Exclusive => "another `learn`, `evolve`, `--resume`, `merge` or shard",
                },
            }),
            Err(TryLockError::Error(e)) => Err(Error::file("lock", &path, e)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::tests::experiment;

    #[test]
    fn shards_share_the_directory_and_exclude_a_whole_writer_and_each_other() {
        let tmp = tempfile::tempdir().expect("a temporary directory");
        let exp = experiment(tmp.path());
        let whole = exp.lock(Access::Exclusive).expect("a free directory");
        assert!(matches!(
            exp.lock(Access::Exclusive),
            Err(Error::Locked { .. })
        ));
        assert!(matches!(
            exp.lock(Access::Shared),
            Err(Error::Locked { .. })
        ));
        drop(whole);

        let a = exp.lock(Access::Shared).expect("shards share it");
        let b = exp.lock(Access::Shared).expect("shards share it");
        assert!(matches!(
            exp.lock(Access::Exclusive),
            Err(Error::Locked { .. })
        ));
        let files = |run| crate::experiment::RunFiles::new(&exp.runs_dir(), run);
        let one = files(1).lock(tmp.path(), 1).expect("run 1 is free");
        let _two = files(2).lock(tmp.path(), 2).expect("run 2 is free");
        assert!(matches!(
            files(1).lock(tmp.path(), 1),
            Err(Error::RunBusy { run: 1, .. })
        ));
        drop(one);
        files(1).lock(tmp.path(), 1).expect("run 1 is free again");
        drop((a, b));
        exp.lock(Access::Exclusive)
            .expect("free once the shards end");
    }
}
