//! Reading the `.egraph` file a command is given: every command reads its file here, so
//! that each says the same of a missing file, of one that is not UTF-8 ("invalid UTF-8
//! at byte 12") and of standard input (`-`, named `<stdin>`).

use std::path::{Path, PathBuf};

use crate::check::Checked;
use crate::diag;

/// Whether `path` means standard input (`-`), as `check -` reads it.
pub fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// The name diagnostics and summaries give the file at `path`.
pub fn name(path: &Path) -> String {
    match is_stdin(path) {
        true => "<stdin>".to_string(),
        false => path.display().to_string(),
    }
}

/// The text of the file at `path` (`-`: standard input), or why it cannot be read.
pub fn read(path: &Path) -> Result<String, String> {
    match is_stdin(path) {
        true => read_stdin(),
        false => read_source(path),
    }
}

/// The text of the `.egraph` file at `path`, or why it cannot be read.
pub fn read_source(path: &Path) -> Result<String, String> {
    diag::source_text(std::fs::read(path).map_err(|e| e.to_string())?)
}

/// The text on standard input, read as [`read_source`] reads a file.
pub(crate) fn read_stdin() -> Result<String, String> {
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut std::io::stdin(), &mut bytes).map_err(|e| e.to_string())?;
    diag::source_text(bytes)
}

/// The file at `path` as its copy in the experiment directory `dir` says it (naming its
/// robot files from there), as `learn` and `evolve` store it and compare it on
/// `--resume`; the error names the file.
pub fn read_copy(path: &Path, dir: &Path) -> Result<String, String> {
    let text = read_source(path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    let from = path.parent().unwrap_or(Path::new(""));
    Ok(crate::check::rebase_imports(&text, from, dir))
}

/// The files a command reads to run the file at `path` (`checked` is its check): the
/// file itself unless it came on standard input, and the robot files it imports. No
/// output may replace one of them ([`crate::files::check_outputs`]).
pub fn files_read(path: &Path, checked: &Checked) -> Vec<PathBuf> {
    (!is_stdin(path))
        .then(|| path.to_path_buf())
        .into_iter()
        .chain(checked.imports.iter().map(|i| PathBuf::from(&i.name)))
        .collect()
}
