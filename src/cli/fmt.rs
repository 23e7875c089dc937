//! `egc fmt [FILE...]`: rewrite files in the canonical layout, or check that they are.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;

use egc::diag::{self, Diagnostic};
use egc::fmt::format_source;
use egc::input;
use egc::syntax::ast::SyntaxError;

use super::{EXIT_ERRORS, EXIT_FAILURE};

#[derive(Debug, Args)]
pub struct FmtArgs {
    /// The `.egraph` files to format in place; `-` or none: stdin to stdout.
    #[arg(value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Write nothing; list the files that are not in the canonical layout and exit 1
    /// if there is one.
    #[arg(long)]
    pub check: bool,
}

/// What became of one input.
enum Outcome {
    Unchanged,
    /// Rewritten, or (with `--check`) would be.
    Changed,
    /// Syntax errors: left alone.
    Invalid,
    /// Could not be read or written.
    Failed,
}

pub fn run(args: &FmtArgs) -> ExitCode {
    let stdin = PathBuf::from("-");
    let files: Vec<&Path> = if args.files.is_empty() {
        vec![stdin.as_path()]
    } else {
        args.files.iter().map(PathBuf::as_path).collect()
    };
    let (mut changed, mut invalid, mut failed) = (false, false, false);
    for path in files {
        match run_one(path, args.check) {
            Outcome::Unchanged => {}
            Outcome::Changed => changed = true,
            Outcome::Invalid => invalid = true,
            Outcome::Failed => failed = true,
        }
    }
    if failed {
        ExitCode::from(EXIT_FAILURE)
    } else if invalid || (args.check && changed) {
        ExitCode::from(EXIT_ERRORS)
    } else {
        ExitCode::SUCCESS
    }
}

/// Format one input (`-`: standard input, written to standard output whether or not it
/// changes; a file is rewritten only when it changes).
fn run_one(path: &Path, check: bool) -> Outcome {
    let stdin = input::is_stdin(path);
    let name = input::name(path);
    let source = match input::read(path) {
        Ok(s) => s,
        Err(e) if stdin => {
            eprintln!("error: cannot read standard input: {e}");
            return Outcome::Failed;
        }
        Err(e) => {
            eprintln!("error: cannot read `{name}`: {e}");
            return Outcome::Failed;
        }
    };
    let formatted = match format_source(&source) {
        Ok(f) => f,
        Err(errors) => {
            report_syntax_errors(&errors, &name, &source);
            return Outcome::Invalid;
        }
    };
    let outcome = match formatted == source {
        true => Outcome::Unchanged,
        false => Outcome::Changed,
    };
    if check {
        if matches!(outcome, Outcome::Changed) {
            println!("{name}");
        }
        return outcome;
    }
    let written = match stdin {
        true => {
            let mut out = std::io::stdout().lock();
            out.write_all(formatted.as_bytes())
                .and_then(|()| out.flush())
                .map_err(|e| format!("cannot write standard output: {e}"))
        }
        false if matches!(outcome, Outcome::Unchanged) => Ok(()),
        false => egc::files::write(path, formatted.as_bytes())
            .map_err(|e| format!("cannot write `{name}`: {e}")),
    };
    match written {
        Ok(()) => outcome,
        Err(e) => {
            eprintln!("error: {e}");
            Outcome::Failed
        }
    }
}

/// Syntax errors as the checker reports them (miette's graphical report on stderr),
/// from the parse alone.
fn report_syntax_errors(errors: &[SyntaxError], name: &str, source: &str) {
    let mut diagnostics: Vec<Diagnostic> = errors.iter().map(SyntaxError::to_diagnostic).collect();
    diag::sort(&mut diagnostics);
    let style = super::common::style();
    eprint!("{}", diag::render_human(&diagnostics, name, source, style));
    let n = diag::count(diagnostics.len(), "syntax error");
    eprintln!("{name}: {n}; not formatted");
}
