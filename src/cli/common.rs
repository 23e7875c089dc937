//! What several subcommands share: loading a checked program, writing files safely.

use std::io::IsTerminal;
use std::path::Path;

use crate::check::{Checked, check_source_at};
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
    let source = match std::fs::read(path)
        .map_err(|e| e.to_string())
        .and_then(diag::source_text)
    {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: cannot read `{name}`: {e}");
            return Err(super::EXIT_FAILURE);
        }
    };
    let mut checked = check_source_at(&source, Some(path));
    let style = HumanStyle {
        color: use_color(),
        width: None,
    };
    eprint!("{}", checked.render_human(&name, &source, style));
    match checked.program.take() {
        Some(program) => Ok((program, checked, source)),
        None => {
            eprintln!("error: `{name}` has errors; nothing was run");
            Err(super::EXIT_ERRORS)
        }
    }
}
