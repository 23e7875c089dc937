//! Writing the files egc produces, the one way: a reader of a regular file sees the old
//! contents or the complete new ones, never half; anything else keeps being what it is.
//!
//! - A regular file (or a new one) is written to a temporary file beside it, flushed,
//!   given the old file's permissions (and owner, where the process may set it), then
//!   renamed over it.
//! - A regular file with more than one hard link is rewritten in place: a rename would
//!   cut it off from its other names.
//! - A symbolic link stays a link: what it points to is written as above.
//! - A FIFO, a device or a socket is written *into*, never replaced (`--out /dev/null`
//!   discards the output; `--out >(gzip)` feeds a pipe).

use std::fs::{File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Write `bytes` to `path` (see the module comment for what happens to what is there).
pub fn write(path: &Path, bytes: &[u8]) -> io::Result<()> {
    // Follow symbolic links to what they name, so that the link itself survives.
    let target = match std::fs::canonicalize(path) {
        Ok(resolved) => resolved,
        Err(e) if e.kind() == io::ErrorKind::NotFound => dangling_target(path)?,
        Err(e) => return Err(e),
    };
    match std::fs::metadata(&target) {
        Ok(meta) if !meta.is_file() && !meta.is_dir() => write_into(&target, bytes),
        Ok(meta) if meta.is_dir() => Err(io::Error::new(
            io::ErrorKind::IsADirectory,
            "is a directory",
        )),
        Ok(meta) if hard_links(&meta) > 1 => write_in_place(&target, bytes),
        Ok(meta) => replace(&target, bytes, Some(&meta)),
        Err(e) if e.kind() == io::ErrorKind::NotFound => replace(&target, bytes, None),
        Err(e) => Err(e),
    }
}

/// The file a path names when it does not exist yet: itself, or, for a symbolic link
/// whose target is missing, that target (so the link keeps pointing at the new file).
fn dangling_target(path: &Path) -> io::Result<PathBuf> {
    match std::fs::read_link(path) {
        Ok(link) => Ok(match path.parent() {
            Some(dir) if link.is_relative() => dir.join(link),
            _ => link,
        }),
        Err(_) => Ok(path.to_path_buf()),
    }
}

#[cfg(unix)]
fn hard_links(meta: &std::fs::Metadata) -> u64 {
    std::os::unix::fs::MetadataExt::nlink(meta)
}

#[cfg(not(unix))]
fn hard_links(_: &std::fs::Metadata) -> u64 {
    1
}

/// Into a FIFO or device: open it for writing as it is (no create, no truncate).
fn write_into(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut f = OpenOptions::new().write(true).open(path)?;
    f.write_all(bytes)?;
    f.flush()
}

fn write_in_place(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut f = OpenOptions::new().write(true).truncate(true).open(path)?;
    f.write_all(bytes)?;
    f.sync_all()
}

/// Temporary files of one process get distinct names even when threads write at once.
static COUNTER: AtomicU64 = AtomicU64::new(0);

fn replace(path: &Path, bytes: &[u8], old: Option<&std::fs::Metadata>) -> io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let file_name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "not a file name"))?;
    let tmp = dir.join(format!(
        ".{}.{}-{}.tmp",
        file_name.to_string_lossy(),
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let result = (|| {
        let mut f = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        if let Some(meta) = old {
            keep_owner_and_mode(&f, meta)?;
        }
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Give the new file the old one's permissions, and its owner where allowed (only root
/// may give a file away; for anyone else the owner is already theirs).
fn keep_owner_and_mode(f: &File, meta: &std::fs::Metadata) -> io::Result<()> {
    f.set_permissions(meta.permissions())?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let _ = std::os::unix::fs::fchown(f, Some(meta.uid()), Some(meta.gid()));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> tempfile::TempDir {
        tempfile::tempdir().unwrap()
    }

    #[test]
    fn a_new_file_and_a_replaced_one_hold_exactly_the_bytes() {
        let d = dir();
        let p = d.path().join("a.txt");
        write(&p, b"one").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"one");
        write(&p, b"two, longer").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two, longer");
        // No temporary file is left beside it.
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn permissions_hard_links_and_symbolic_links_survive() {
        use std::os::unix::fs::{MetadataExt, PermissionsExt};
        let d = dir();
        let p = d.path().join("f");
        std::fs::write(&p, "old").unwrap();
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o751)).unwrap();
        write(&p, b"new").unwrap();
        assert_eq!(std::fs::metadata(&p).unwrap().mode() & 0o777, 0o751);

        let other = d.path().join("g");
        std::fs::hard_link(&p, &other).unwrap();
        write(&p, b"both").unwrap();
        assert_eq!(std::fs::read(&other).unwrap(), b"both");
        assert_eq!(std::fs::metadata(&p).unwrap().nlink(), 2);

        let link = d.path().join("link");
        std::os::unix::fs::symlink("f", &link).unwrap();
        write(&link, b"through").unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(&p).unwrap(), b"through");

        let dangling = d.path().join("dangling");
        std::os::unix::fs::symlink("missing", &dangling).unwrap();
        write(&dangling, b"made").unwrap();
        assert!(
            std::fs::symlink_metadata(&dangling)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(d.path().join("missing")).unwrap(), b"made");
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_written_into_not_replaced() {
        let d = dir();
        let p = d.path().join("fifo");
        let made = std::process::Command::new("mkfifo").arg(&p).status();
        if !made.is_ok_and(|s| s.success()) {
            eprintln!("skipped: mkfifo is not available");
            return;
        }
        let reader = {
            let p = p.clone();
            std::thread::spawn(move || std::fs::read(p).unwrap())
        };
        write(&p, b"through the pipe").unwrap();
        assert_eq!(reader.join().unwrap(), b"through the pipe");
        assert!(!std::fs::metadata(&p).unwrap().is_file());
    }

    #[test]
    fn a_directory_is_refused() {
        let d = dir();
        assert!(write(d.path(), b"x").is_err());
    }
}
