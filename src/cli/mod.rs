//! The `egc` command line: one file per subcommand.

mod check;
mod common;
mod compare;
mod evolve;
mod fmt;
mod graph;
mod learn;
mod lsp;
mod merge;
mod runs;
mod simulate;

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
    /// Run a file once in the built-in world and report its events and objective.
    ///
    /// Every `learn` value takes its initial value, or the value given in `--params`.
    /// Exit status: 0 on a completed run, 1 if the file has errors or the simulation
    /// diverged, 2 when a file cannot be read or written or the arguments are wrong.
    Simulate(simulate::SimulateArgs),
    /// Learn a file's `learn` values: MGG + SPX (thesis 5.2), CMA-ES or random search.
    ///
    /// Writes the learning curves, the best parameters (for `simulate --params`), the
    /// best graph as an `.egraph` file and a summary into the output directory.
    /// Ctrl-C stops after the current generation; `--resume DIR` continues.
    /// Exit status: 0 when done, 1 if the file has errors, 2 on usage or I/O errors,
    /// 130 when interrupted.
    Learn(learn::LearnArgs),
    /// Learn a file's structure: mutated graphs, each tuned by the learner (EANT2, NEAT).
    ///
    /// Grows from the given graph: adds control nodes tied to events or points,
    /// removes nodes, re-anchors edges; every candidate passes the checker before it
    /// is simulated. Writes the best graph, its picture, the lineage of every structure
    /// tried, a chart and a summary into the output directory. Ctrl-C stops after the
    /// current generation; `--resume DIR` continues.
    /// Exit status: 0 when done, 1 if the file has errors, 2 on usage or I/O errors,
    /// 130 when interrupted.
    Evolve(evolve::EvolveArgs),
    /// Write the results of an experiment learned as shards (`learn --run-index`), or of
    /// an evolution grown as shards (`evolve --run-index`).
    ///
    /// Exit status: 0 when written, 1 when runs are missing (listed, with the job array
    /// that learns or grows just those) or the file has errors, 2 on I/O errors or when
    /// another egc writes the directory.
    Merge(merge::MergeArgs),
    /// Compare learning experiments: final results, rank-sum tests, mean curves.
    Compare(compare::CompareArgs),
    /// Rewrite files in the canonical layout (in place; `-` or no file: stdin to stdout).
    ///
    /// Exit status: 0 when done (with `--check`: when every file is already in the
    /// canonical layout), 1 when a file has syntax errors (it is left alone) or, with
    /// `--check`, would change, 2 when a file cannot be read or written.
    Fmt(fmt::FmtArgs),
    /// Print the graph as Graphviz DOT: the event layer, and one cluster per control
    /// node holding its points (thesis Fig. 3.4).
    ///
    /// Exit status: 0 when written, 1 when the file has errors, 2 when a file cannot
    /// be read or written, or `--format svg` finds no Graphviz `dot`.
    Graph(graph::GraphArgs),
    /// Run the language server on stdin/stdout, for editors.
    ///
    /// It offers: diagnostics (the checker's, as you type), hover, go to definition,
    /// find references, rename, completion, a document outline (symbols) and
    /// formatting (`egc fmt`'s layout, CRLF kept). Texts are synchronised whole. A
    /// message body beyond 64 MiB is refused and skipped; a frame or body that is not
    /// JSON-RPC gets an error and the server goes on.
    /// Exit status: 0 after `shutdown` and `exit`, 1 on `exit` (or the end of the
    /// input) without `shutdown`, 2 when the answers cannot be written.
    Lsp(lsp::LspArgs),
}

/// Exit codes: the file is wrong (1) vs. the tool failed (2).
pub const EXIT_ERRORS: u8 = 1;
pub const EXIT_FAILURE: u8 = 2;

pub fn main() -> ExitCode {
    quiet_on_closed_stdout();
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
        Command::Simulate(args) => simulate::run(&args),
        Command::Learn(args) => learn::run(&args),
        Command::Evolve(args) => evolve::run(&args),
        Command::Merge(args) => merge::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Fmt(args) => fmt::run(&args),
        Command::Graph(args) => graph::run(&args),
        Command::Lsp(args) => lsp::run(&args),
    }
}

/// `print!` panics when standard output fails. A reader that closes the pipe early
/// (`egc simulate ... | head`) is normal on Unix: end quietly, as other tools do. Any
/// other failure to write it (a full disk) is the tool failing: say so, exit 2. Every
/// command prints through `print!`, so this one hook covers them all.
///
/// `eprint!` panics alike when standard error fails (`egc check F 2>&1 | head -1`):
/// a closed pipe ends the command quietly too; any other failure exits 2, unsaid, as
/// there is nowhere left to say it.
fn quiet_on_closed_stdout() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if let Some(reason) = message.strip_prefix("failed printing to stdout: ") {
            if reason.contains("Broken pipe") || reason.contains("os error 32") {
                std::process::exit(0);
            }
            eprintln!("error: cannot write to standard output: {reason}");
            std::process::exit(EXIT_FAILURE.into());
        }
        if let Some(reason) = message.strip_prefix("failed printing to stderr: ") {
            if reason.contains("Broken pipe") || reason.contains("os error 32") {
                std::process::exit(0);
            }
            std::process::exit(EXIT_FAILURE.into());
        }
        default(info)
    }));
}
