//! Which directories egc writes an experiment into: one that does not exist yet, one
//! that is empty, or one that holds an experiment of the same kind (which `--resume`,
//! a shard or `merge` then checks against its stamps). A directory that holds anything
//! else is the user's, or another experiment's: egc writes nothing into it, not even
//! its `.lock`, and says what it found there.

use std::path::Path;

use super::Error;

/// The kind of experiment a directory holds, told by its `settings.json`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `egc learn` (and its shards, `egc merge`).
    Learn,
    /// `egc evolve` (and its shards, `egc merge`).
    Evolve,
}

impl Kind {
    /// The kind in words, with the command that makes it.
    pub fn what(self) -> &'static str {
        match self {
            Kind::Learn => "a learning experiment (`egc learn`)",
            Kind::Evolve => "an evolution (`egc evolve`)",
        }
    }

    pub fn command(self) -> &'static str {
        match self {
            Kind::Learn => "egc learn",
            Kind::Evolve => "egc evolve",
        }
    }

    /// The kind of experiment `dir` holds, by its `settings.json`; `None` for neither,
    /// or a directory without one that can be read.
    pub fn of_dir(dir: &Path) -> Option<Kind> {
        let text = std::fs::read_to_string(dir.join("settings.json")).ok()?;
        Kind::of_settings(&text)
    }

    /// The kind whose settings `text` holds, by their fields; `None` for neither (or
    /// for text that is not JSON).
    pub(crate) fn of_settings(text: &str) -> Option<Kind> {
        let value: serde_json::Value = serde_json::from_str(text).ok()?;
        let fields = value.as_object()?;
        if fields.contains_key("learn") && fields.contains_key("structures") {
            Some(Kind::Evolve)
        } else if fields.contains_key("optimizer") && fields.contains_key("budget") {
            Some(Kind::Learn)
        } else {
            None
        }
    }
}

/// What the first moments of an experiment leave in its directory before its
/// `settings.json` is there: the lock, and the temporary files its input and settings
/// are written to (by [`crate::files`] or a shard).
fn leftover(name: &str) -> bool {
    name == ".lock"
        || ([".input.egraph.", ".settings.json."]
            .iter()
            .any(|p| name.starts_with(p))
            && (name.ends_with(".tmp") || name.ends_with(".new")))
}

/// Check that an experiment of `kind` may be written into `dir`: as a new experiment
/// (`shard` false: `dir` is new or empty), or as a shard of one (`shard` true: `dir` may
/// also hold an experiment, whose input and settings the shard then compares with its
/// own, or the input of one being laid out). Refused, changing nothing: a directory
/// that holds anything else, or an experiment of the other kind (a new one, also of
/// the same kind).
pub fn check_out(dir: &Path, kind: Kind, shard: bool) -> Result<(), Error> {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(Error::file("read", dir, e)),
    };
    let settings = dir.join("settings.json");
    if std::fs::symlink_metadata(&settings).is_ok() {
        let held = std::fs::read_to_string(&settings)
            .ok()
            .and_then(|t| Kind::of_settings(&t));
        return match held {
            Some(held) if held != kind => Err(Error::OtherKind {
                dir: dir.to_path_buf(),
                held,
                wanted: kind,
            }),
            _ if shard => Ok(()),
            _ => Err(Error::Exists {
                dir: dir.to_path_buf(),
            }),
        };
    }
    // A shard's input appears before its settings (and `runs/` after both): a
    // directory that holds just that is being laid out by another shard, whose input
    // this one then compares with its own.
    let mut foreign: Vec<String> = entries
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| !(leftover(name) || (shard && name == "input.egraph")))
        .collect();
    foreign.sort();
    match foreign.first() {
        None => Ok(()),
        Some(name) => Err(Error::NotEmpty {
            dir: dir.to_path_buf(),
            found: match foreign.len() {
                1 => format!("`{name}`"),
                n => format!("`{name}` and {} more", n - 1),
            },
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_tell_their_kind_by_their_fields() {
        assert_eq!(
            Kind::of_settings(r#"{"version":1,"learn":{},"structures":3}"#),
            Some(Kind::Evolve)
        );
        assert_eq!(
            Kind::of_settings(r#"{"optimizer":"cmaes","budget":{}}"#),
            Some(Kind::Learn)
        );
        assert_eq!(Kind::of_settings("[1]"), None);
        assert_eq!(Kind::of_settings("not json"), None);
    }

    #[test]
    fn only_an_experiments_own_leftovers_count_as_empty() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        check_out(&dir, Kind::Learn, false).expect("a new directory");
        std::fs::create_dir(&dir).unwrap();
        for name in [
            ".lock",
            ".input.egraph.123-0.tmp",
            ".settings.json.00ff.new",
        ] {
            std::fs::write(dir.join(name), "").unwrap();
        }
        check_out(&dir, Kind::Learn, false).expect("an empty directory");
        std::fs::write(dir.join("notes.txt"), "mine").unwrap();
        let e = check_out(&dir, Kind::Learn, true).unwrap_err().to_string();
        assert!(e.contains("`notes.txt`"), "{e}");
        std::fs::create_dir(dir.join("runs")).unwrap();
        let e = check_out(&dir, Kind::Evolve, false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`notes.txt` and 1 more"), "{e}");
    }
}
