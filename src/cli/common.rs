//! What several subcommands share: loading a checked program, colour, exit codes.

use std::io::IsTerminal;
use std::path::Path;
use std::process::ExitCode;

use egc::check::{Checked, check_source_at};
use egc::diag::HumanStyle;
use egc::graph::Program;
use egc::input;

use super::{EXIT_ERRORS, EXIT_FAILURE};

/// Colour only for a terminal, and never when `NO_COLOR` is set (to anything but "").
pub fn use_color() -> bool {
    let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
    !no_color && std::io::stderr().is_terminal()
}

/// How diagnostics are drawn on standard error.
pub fn style() -> HumanStyle {
    HumanStyle {
        color: use_color(),
        width: None,
    }
}

/// Exit 2, saying why: the tool failed (usage, I/O).
pub fn fail(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(EXIT_FAILURE)
}

/// Exit 1, saying why: the file is wrong.
pub fn wrong_file(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(EXIT_ERRORS)
}

/// Exit 1 saying `why` when every candidate of a search failed; else 0.
pub fn failed(why: Option<String>) -> ExitCode {
    why.map_or(ExitCode::SUCCESS, wrong_file)
}

/// Read and check a file (`-`: standard input, as `check -` reads it, its imports
/// named from the current directory). Diagnostics go to stderr; `Err(code)` is the exit
/// code to return: 2 when the file cannot be read, 1 when it has errors.
pub fn load_program(path: &Path) -> Result<(Program, Checked, String), u8> {
    let name = input::name(path);
    let source = match input::read(path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: cannot read `{name}`: {e}");
            return Err(EXIT_FAILURE);
        }
    };
    let mut checked = check_source_at(&source, (!input::is_stdin(path)).then_some(path));
    eprint!("{}", checked.render_human(&name, &source, style()));
    match checked.program.take() {
        Some(program) => Ok((program, checked, source)),
        None => {
            eprintln!("error: `{name}` has errors; nothing was run");
            Err(EXIT_ERRORS)
        }
    }
}
