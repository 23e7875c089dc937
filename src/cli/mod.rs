//! The `egc` command line: one file per subcommand.

mod check;
mod lsp;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Compiler and interpreter for EventGraph (`.egraph`) robot control files.
#[derive(Debug, Parser)]
#[command(name = "egc", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Check files: syntax, names, types and the eight constraints of an EventGraph.
    ///
    /// Exit status: 0 when no file has an error (warnings may be printed), 1 when one
    /// has, 2 when a file cannot be read or the arguments are wrong.
    Check(check::CheckArgs),
    /// Run the language server on stdin/stdout (diagnostics, hover, go to definition,
    /// completion), for editors.
    Lsp(lsp::LspArgs),
}

/// Exit codes: the file is wrong (1) vs. the tool failed (2).
pub const EXIT_ERRORS: u8 = 1;
pub const EXIT_FAILURE: u8 = 2;

pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // `--help` and `--version` are not failures; usage errors are exit 2.
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(EXIT_FAILURE)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match cli.command {
        Command::Check(args) => check::run(&args),
        Command::Lsp(args) => lsp::run(&args),
    }
}
