//! `egc fmt [FILE...]`: rewrite files in the canonical layout, or check that they are.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;

use crate::diag::{self, Diagnostic, HumanStyle};
use crate::fmt::format_source;
use crate::syntax::ast::SyntaxError;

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
        let outcome = if path == Path::new("-") {
            run_stdin(args.check)
        } else {
            run_file(path, args.check)
        };
        match outcome {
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

fn run_stdin(check: bool) -> Outcome {
    let source = match super::common::read_stdin() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: cannot read standard input: {e}");
            return Outcome::Failed;
        }
    };
    let formatted = match format_source(&source) {
        Ok(f) => f,
        Err(errors) => {
            report_syntax_errors(&errors, "<stdin>", &source);
            return Outcome::Invalid;
        }
    };
    if check {
        if formatted == source {
            return Outcome::Unchanged;
        }
        println!("<stdin>");
        return Outcome::Changed;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out
        .write_all(formatted.as_bytes())
        .and_then(|()| out.flush())
    {
        eprintln!("error: cannot write standard output: {e}");
        return Outcome::Failed;
    }
    if formatted == source {
        Outcome::Unchanged
    } else {
        Outcome::Changed
    }
}

fn run_file(path: &Path, check: bool) -> Outcome {
    let name = path.display().to_string();
    let source = match super::common::read_source(path) {
        Ok(s) => s,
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
    if formatted == source {
        return Outcome::Unchanged;
    }
    if check {
        println!("{name}");
        return Outcome::Changed;
    }
    match crate::files::write(path, formatted.as_bytes()) {
        Ok(()) => Outcome::Changed,
        Err(e) => {
            eprintln!("error: cannot write `{name}`: {e}");
            Outcome::Failed
        }
    }
}

/// Syntax errors as the checker reports them (miette's graphical report on stderr),
/// from the parse alone.
fn report_syntax_errors(errors: &[SyntaxError], name: &str, source: &str) {
    let mut diagnostics: Vec<Diagnostic> = errors.iter().map(SyntaxError::to_diagnostic).collect();
    diag::sort(&mut diagnostics);
    let style = HumanStyle {
        color: super::common::use_color(),
        width: None,
    };
    eprint!("{}", diag::render_human(&diagnostics, name, source, style));
    let n = diagnostics.len();
    eprintln!(
        "{name}: {n} syntax error{}; not formatted",
        if n == 1 { "" } else { "s" }
    );
}
