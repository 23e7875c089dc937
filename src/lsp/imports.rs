//! The robot files the language server reads for its documents, kept: the server
//! analyses a document at every edit, and reading a large URDF again each time is what
//! made typing slow. A kept text serves while the file's size and modification time are
//! the ones it was read at; a file changed on disk is read again.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::SystemTime;

use crate::check::{Disk, Files};

/// Files kept at most: the imports of the documents being edited, a handful. Each is at
/// most `MAX_ROBOT_FILE` (16 MiB), so the store stays bounded.
const KEPT: usize = 8;

/// The texts read, the most recently used last.
#[derive(Default)]
pub(crate) struct KeptFiles {
    texts: Mutex<Vec<(PathBuf, Stamp, String)>>,
}

/// What a kept text must still match: the file's size and modification time.
type Stamp = (u64, SystemTime);

fn stamp(path: &Path) -> Option<Stamp> {
    let meta = std::fs::metadata(path).ok().filter(|m| m.is_file())?;
    Some((meta.len(), meta.modified().ok()?))
}

impl Files for KeptFiles {
    fn read(&self, path: &Path) -> Result<String, String> {
        let now = stamp(path);
        // A poisoned lock only means another analysis panicked mid-update: the store
        // is a cache, and starts again empty.
        let mut texts = self.texts.lock().unwrap_or_else(|e| {
            let mut t = e.into_inner();
            t.clear();
            t
        });
        if let Some(i) = texts.iter().position(|(p, _, _)| p == path) {
            let kept = texts.remove(i);
            if now == Some(kept.1) {
                let text = kept.2.clone();
                texts.push(kept);
                return Ok(text);
            }
        }
        // Read under the lock: the server analyses one document at a time.
        let text = Disk.read(path)?;
        if let Some(now) = now {
            if texts.len() == KEPT {
                texts.remove(0);
            }
            texts.push((path.to_path_buf(), now, text.clone()));
        }
        Ok(text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_kept_text_serves_until_the_file_changes_and_the_store_stays_bounded() {
        let dir = tempfile::tempdir().unwrap();
        let kept = KeptFiles::default();
        let a = dir.path().join("a.urdf");
        std::fs::write(&a, "one").unwrap();
        assert_eq!(kept.read(&a).unwrap(), "one");
        // Removed from disk: the kept text no longer serves (no stamp to match).
        std::fs::remove_file(&a).unwrap();
        assert!(kept.read(&a).is_err());
        // Written again with another size: read again.
        std::fs::write(&a, "three").unwrap();
        assert_eq!(kept.read(&a).unwrap(), "three");
        for i in 0..2 * KEPT {
            let p = dir.path().join(format!("{i}.urdf"));
            std::fs::write(&p, format!("{i}")).unwrap();
            assert_eq!(kept.read(&p).unwrap(), format!("{i}"));
        }
        assert_eq!(kept.texts.lock().unwrap().len(), KEPT);
        // What the disk refuses, the store refuses: a directory is no robot file.
        assert!(kept.read(dir.path()).is_err());
    }
}
