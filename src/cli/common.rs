//! What several subcommands share: loading a checked program, writing files safely.

use std::io::{IsTerminal, Write};
use std::path::Path;

use crate::check::{Checked, check_source};
use crate::diag::{self, HumanStyle};
use crate::graph::Program;

/// Colour only for a terminal, and never when `NO_COLOR` is set (to anything but "").
pub fn use_color() -> bool {
    let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
    !no_color && std::io::stderr().is_terminal()
}

/// Read and check a file. Diagnostics go to stderr; `Err(code)` is the exit code to
/// return: 2 when the file cannot be read, 1 when it has errors.
pub fn load_program(path: &Path) -> Result<(Program, Checked, String), u8> {
    let name = path.display().to_string();
    let source = match std::fs::read_to_string(path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: cannot read `{name}`: {e}");
            return Err(super::EXIT_FAILURE);
        }
    };
    let mut checked = check_source(&source);
    let style = HumanStyle {
        color: use_color(),
        width: None,
    };
    if !checked.diagnostics.is_empty() {
        eprint!(
            "{}",
            diag::render_human(&checked.diagnostics, &name, &source, style)
        );
    }
    match checked.program.take() {
        Some(program) => Ok((program, checked, source)),
        None => {
            eprintln!("error: `{name}` has errors; nothing was run");
            Err(super::EXIT_ERRORS)
        }
    }
}

/// Write a file so that it is either the old one or the complete new one: write a
/// temporary file beside it, then rename it into place.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let file_name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        file_name.to_string_lossy(),
        std::process::id()
    ));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}
