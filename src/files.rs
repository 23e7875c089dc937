//! Writing the files egc produces, the one way: a reader of a regular file sees the old
//! contents or the complete new ones, never half; anything else keeps being what it is.
//!
//! - A regular file (or a new one) is written to a temporary file beside it, flushed,
//!   given the old file's permissions (and owner, where the process may set it), then
//!   renamed over it.
//! - A regular file with more than one hard link is rewritten in place: a rename would
//!   cut it off from its other names.
//! - A symbolic link stays a link: what it points to is written as above. A chain of
//!   links is followed to its end, dangling or not, and only that last name is written.
//! - A FIFO, a device or a socket is written *into*, never replaced (`--out /dev/null`
//!   discards the output; `--out >(gzip)` feeds a pipe).
//!
//! That is for a path the user names. The files of an experiment's directory are egc's
//! own, and a directory shared with others may hold what someone else planted there:
//! [`write_owned`], [`open_owned`] and [`dir_owned`] never follow a link there.

use std::fs::{File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Write `bytes` to `path` (see the module comment for what happens to what is there).
pub fn write(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let target = target(path)?;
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

/// The file `path` names: symbolic links followed to what they name, so that the link
/// itself survives.
fn target(path: &Path) -> io::Result<PathBuf> {
    // A FIFO, a device or a socket is written into under the name given: resolving
    // `/dev/stdout` to `/proc/self/fd/1` and on would end at `pipe:[...]`, a name that
    // does not open.
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        return Ok(path.to_path_buf());
    }
    match std::fs::canonicalize(path) {
        Ok(resolved) => Ok(resolved),
        Err(e) if e.kind() == io::ErrorKind::NotFound => dangling_target(path),
        Err(e) => Err(e),
    }
}

/// A file written as it is produced (a long run's trajectory), by the rules of
/// [`write`]: a regular file is written to a temporary file beside it, which replaces
/// it at [`Streamed::finish`] (dropped unfinished, it is removed and the old file
/// stays); a file with other hard links is rewritten in place, a FIFO or a device
/// written into, as it goes.
pub struct Streamed {
    out: io::BufWriter<File>,
    /// For a replaced file: the temporary file, the name it takes, and the old file's
    /// permissions and owner.
    replace: Option<(PathBuf, PathBuf, Option<std::fs::Metadata>)>,
}

/// Start writing `path` as a [`Streamed`] file.
pub fn stream(path: &Path) -> io::Result<Streamed> {
    let target = target(path)?;
    let (file, replace) = match std::fs::metadata(&target) {
        Ok(meta) if meta.is_dir() => {
            return Err(io::Error::new(
                io::ErrorKind::IsADirectory,
                "is a directory",
            ));
        }
        Ok(meta) if !meta.is_file() => (OpenOptions::new().write(true).open(&target)?, None),
        Ok(meta) if hard_links(&meta) > 1 => (
            OpenOptions::new()
                .write(true)
                .truncate(true)
                .open(&target)?,
            None,
        ),
        Ok(meta) => {
            let tmp = temporary(&target)?;
            let f = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
            (f, Some((tmp, target, Some(meta))))
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            let tmp = temporary(&target)?;
            let f = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
            (f, Some((tmp, target, None)))
        }
        Err(e) => return Err(e),
    };
    Ok(Streamed {
        out: io::BufWriter::new(file),
        replace,
    })
}

impl Write for Streamed {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.out.write(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}

impl Streamed {
    /// Everything is written: flush it, and put a replaced file in its place.
    pub fn finish(mut self) -> io::Result<()> {
        self.out.flush()?;
        let Some((tmp, target, meta)) = self.replace.take() else {
            return match self.out.get_ref().metadata() {
                Ok(m) if m.is_file() => self.out.get_ref().sync_all(),
                _ => Ok(()),
            };
        };
        let result = (|| {
            let f = self.out.get_ref();
            f.sync_all()?;
            if let Some(meta) = &meta {
                keep_owner_and_mode(f, meta)?;
            }
            std::fs::rename(&tmp, &target)
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        result
    }
}

impl Drop for Streamed {
    fn drop(&mut self) {
        // Not finished: the old file stays, the temporary one goes.
        if let Some((tmp, _, _)) = &self.replace {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

/// A name for a temporary file beside `path`, unique among this process' writers.
fn temporary(path: &Path) -> io::Result<PathBuf> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let file_name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "not a file name"))?;
    Ok(dir.join(format!(
        ".{}.{}-{}.tmp",
        file_name.to_string_lossy(),
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    )))
}

/// Links followed before a chain counts as a loop (Linux's own limit).
const MAX_LINKS: usize = 40;

/// The file a path names when it does not exist yet: itself, or, for a symbolic link
/// whose target is missing, the end of its chain of links (so every link keeps pointing
/// at the new file, and none of them is replaced by it).
fn dangling_target(path: &Path) -> io::Result<PathBuf> {
    let mut at = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match std::fs::read_link(&at) {
            Ok(link) => {
                at = match at.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                }
            }
            Err(_) => return Ok(at),
        }
    }
    Err(io::Error::other(
        "its symbolic links do not end (more than 40 in a row)",
    ))
}

/// Write `bytes` to `path`, a file egc owns in an experiment's directory: always as a
/// new file renamed over the name, whatever the name is now. A symbolic link (dangling
/// or not), a file with other hard links or a FIFO found under that name is replaced,
/// never written through, so that whoever may write into a shared directory cannot
/// redirect egc's writes into another file. A regular file keeps its permissions.
pub(crate) fn write_owned(path: &Path, bytes: &[u8]) -> io::Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.is_dir() => Err(io::Error::new(
            io::ErrorKind::IsADirectory,
            "is a directory",
        )),
        Ok(meta) if meta.is_file() && hard_links(&meta) == 1 => replace(path, bytes, Some(&meta)),
        Ok(_) => replace(path, bytes, None),
        Err(e) if e.kind() == io::ErrorKind::NotFound => replace(path, bytes, None),
        Err(e) => Err(e),
    }
}

/// Open `path`, a file egc owns in an experiment's directory that is appended to or
/// locked in place (a log, `.lock`), as `options` say: without following a symbolic
/// link and without waiting for a FIFO's reader, and refused unless it is a regular
/// file with no other name (writing into a planted link or hard link would write
/// another file).
pub(crate) fn open_owned(path: &Path, options: &mut OpenOptions) -> io::Result<File> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK);
    }
    #[cfg(not(unix))]
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(not_followed());
    }
    let f = options.open(path).map_err(|e| {
        // O_NOFOLLOW's answer for a link.
        #[cfg(unix)]
        if e.raw_os_error() == Some(libc::ELOOP) {
            return not_followed();
        }
        e
    })?;
    let meta = f.metadata()?;
    if !meta.is_file() {
        return Err(io::Error::other("is not a regular file"));
    }
    if hard_links(&meta) > 1 {
        return Err(io::Error::other(
            "has other hard links: egc writes into no file that has another name",
        ));
    }
    Ok(f)
}

fn not_followed() -> io::Error {
    io::Error::other("is a symbolic link: egc follows none in an experiment's directory")
}

/// Make the directory `path` in an experiment's directory, or check that the one there
/// is a directory and not a symbolic link to one.
pub(crate) fn dir_owned(path: &Path) -> io::Result<()> {
    match std::fs::create_dir(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
            let meta = std::fs::symlink_metadata(path)?;
            if meta.file_type().is_symlink() {
                Err(not_followed())
            } else if !meta.is_dir() {
                Err(io::Error::other("is not a directory"))
            } else {
                Ok(())
            }
        }
        Err(e) => Err(e),
    }
}

/// Whether writing `a` and `b` would write one file: the same existing file (through
/// links or hard links), or the same name once links and `..` are resolved. A FIFO or a
/// device is no one file: writing it twice is writing it twice, and loses nothing.
pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
        use std::os::unix::fs::MetadataExt;
        return x.dev() == y.dev() && x.ino() == y.ino() && (x.is_file() || x.is_dir());
    }
    match (resolved(a), resolved(b)) {
        (Some(x), Some(y)) => x == y,
        _ => false,
    }
}

/// Refuse `outputs` (each with its flag; `None`: not asked for) that would replace one
/// of `inputs` or each other, before anything is written: writing a command's output
/// over its own input loses the input, and two outputs to one file keep only the last.
/// The error names both and says which.
pub fn check_outputs(outputs: &[(&str, Option<&Path>)], inputs: &[PathBuf]) -> Result<(), String> {
    let outputs: Vec<(&str, &Path)> = outputs
        .iter()
        .filter_map(|&(flag, out)| out.map(|out| (flag, out)))
        .collect();
    for (i, (flag, out)) in outputs.iter().enumerate() {
        if let Some(input) = inputs.iter().find(|input| same_file(out, input)) {
            return Err(format!(
                "`{flag} {}` would replace the input `{}`: choose another path",
                out.display(),
                input.display()
            ));
        }
        if let Some((other, _)) = outputs[..i]
            .iter()
            .find(|(_, earlier)| same_file(out, earlier))
        {
            return Err(format!(
                "`{other}` and `{flag}` both write `{}`: one would replace the other; give each its own path",
                out.display()
            ));
        }
    }
    Ok(())
}

/// The absolute name `path` writes: the end of its chain of links, in its directory's
/// canonical path.
fn resolved(path: &Path) -> Option<PathBuf> {
    let end = dangling_target(path).ok()?;
    let name = end.file_name()?;
    let dir = match end.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(std::fs::canonicalize(dir).ok()?.join(name))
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
    let tmp = temporary(path)?;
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

    #[cfg(unix)]
    #[test]
    fn a_chain_of_links_stays_links_to_the_end() {
        use std::os::unix::fs::symlink;
        let d = dir();
        let out = d.path().join("out");
        symlink("l2", &out).unwrap();
        symlink("missing", d.path().join("l2")).unwrap();
        write(&out, b"at the end").unwrap();
        for link in ["out", "l2"] {
            let meta = std::fs::symlink_metadata(d.path().join(link)).unwrap();
            assert!(meta.file_type().is_symlink(), "{link}");
        }
        assert_eq!(
            std::fs::read(d.path().join("missing")).unwrap(),
            b"at the end"
        );
        let looped = d.path().join("loop");
        symlink("loop", &looped).unwrap();
        assert!(write(&looped, b"x").is_err());
    }

    #[cfg(unix)]
    #[test]
    fn an_owned_file_replaces_a_planted_link_and_leaves_its_target_alone() {
        use std::os::unix::fs::symlink;
        let d = dir();
        let victim = d.path().join("victim");
        std::fs::write(&victim, "theirs").unwrap();
        let planted = d.path().join("summary.json");
        symlink(&victim, &planted).unwrap();
        write_owned(&planted, b"ours").unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"theirs");
        assert!(std::fs::symlink_metadata(&planted).unwrap().is_file());
        assert_eq!(std::fs::read(&planted).unwrap(), b"ours");

        let dangling = d.path().join("best.egraph");
        symlink(d.path().join("created"), &dangling).unwrap();
        write_owned(&dangling, b"ours").unwrap();
        assert!(!d.path().join("created").exists());

        let hard = d.path().join("curve.csv");
        std::fs::hard_link(&victim, &hard).unwrap();
        write_owned(&hard, b"ours").unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"theirs");

        // Opened in place (a log): a link, dangling or not, and a hard link are refused.
        let log = d.path().join("log");
        symlink(d.path().join("made"), &log).unwrap();
        let append = || {
            let mut o = OpenOptions::new();
            o.create(true).append(true);
            o
        };
        assert!(open_owned(&log, &mut append()).is_err());
        assert!(!d.path().join("made").exists());
        let linked = d.path().join("linked");
        std::fs::hard_link(&victim, &linked).unwrap();
        assert!(open_owned(&linked, &mut append()).is_err());
        open_owned(&d.path().join("fresh"), &mut append()).unwrap();

        let runs = d.path().join("runs");
        symlink(d.path(), &runs).unwrap();
        assert!(dir_owned(&runs).is_err());
        dir_owned(&d.path().join("real")).unwrap();
        dir_owned(&d.path().join("real")).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn one_file_by_any_name_is_the_same_file() {
        let d = dir();
        let f = d.path().join("f");
        std::fs::write(&f, "x").unwrap();
        let link = d.path().join("link");
        std::os::unix::fs::symlink("f", &link).unwrap();
        assert!(same_file(&f, &link));
        let new = d.path().join("new");
        assert!(same_file(&new, &d.path().join(".").join("new")));
        assert!(!same_file(&new, &f));
        assert!(!same_file(Path::new("/dev/null"), Path::new("/dev/null")));
    }

    #[test]
    fn a_streamed_file_appears_whole_at_its_finish_or_not_at_all() {
        let d = dir();
        let p = d.path().join("t.csv");
        std::fs::write(&p, "old").unwrap();
        let mut s = stream(&p).unwrap();
        s.write_all(b"new, ").unwrap();
        s.write_all(b"longer").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        s.finish().unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new, longer");
        let mut s = stream(&p).unwrap();
        s.write_all(b"abandoned").unwrap();
        drop(s);
        assert_eq!(std::fs::read(&p).unwrap(), b"new, longer");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_directory_is_refused() {
        let d = dir();
        assert!(write(d.path(), b"x").is_err());
    }
}
