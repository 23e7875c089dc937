//! `egc check FILE...`: report every problem of every file.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use egc::check::check_source_at;
use egc::diag::{self, Severity};
use egc::input;

use super::{EXIT_ERRORS, EXIT_FAILURE};

/// How to print diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Graphical reports with the source, on stderr.
    Human,
    /// One `file:line:column: severity[code]: message` line each, on stdout.
    Short,
    /// One JSON object covering every file, on stdout.
    Json,
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The `.egraph` files to check; `-` reads standard input.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    pub format: Format,
}

pub fn run(args: &CheckArgs) -> ExitCode {
    let style = super::common::style();
    let mut any_error = false;
    let mut io_failed = false;
    let mut json_files = Vec::new();
    let mut stdout = std::io::stdout().lock();
    for path in &args.files {
        let name = input::name(path);
        let source = match input::read(path) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: cannot read `{name}`: {e}");
                if args.format == Format::Json {
                    json_files.push(diag::json_unreadable(&name, e));
                }
                io_failed = true;
                continue;
            }
        };
        let checked = check_source_at(&source, (!input::is_stdin(path)).then_some(path.as_path()));
        let mut loops: Vec<serde_json::Value> = checked
            .loops
            .iter()
            .filter_map(|l| serde_json::to_value(l).ok())
            .collect();
        let clean = checked
            .reports(&name, &source)
            .all(|(_, _, d)| d.is_empty());
        if clean && args.format == Format::Human {
            // One line, on standard error with the reports, so that a check that found
            // nothing says so (and standard output stays free).
            eprintln!("{name}: ok");
        }
        for (file, text, diagnostics) in checked.reports(&name, &source) {
            any_error |= diagnostics.iter().any(|d| d.severity == Severity::Error);
            match args.format {
                Format::Human => {
                    eprint!("{}", diag::render_human(diagnostics, file, text, style));
                    if let Some(tally) = diag::tally(diagnostics) {
                        eprintln!("{file}: {tally}");
                    }
                }
                Format::Short => {
                    let _ = write!(stdout, "{}", diag::render_short(diagnostics, file, text));
                }
                Format::Json => {
                    let mut entry = diag::json_file(diagnostics, file, text);
                    // The loops are the file's own (the first report), not its imports'.
                    entry.loops = std::mem::take(&mut loops);
                    json_files.push(entry);
                }
            }
        }
        // The process ends soon: freeing a large file's syntax tree and program node by
        // node would cost a tenth of the check's time, and the operating system takes the
        // memory back at exit anyway.
        std::mem::forget(checked);
    }
    if args.format == Format::Json {
        let _ = writeln!(stdout, "{}", diag::render_json(json_files, false));
    }
    if io_failed {
        ExitCode::from(EXIT_FAILURE)
    } else if any_error {
        ExitCode::from(EXIT_ERRORS)
    } else {
        ExitCode::SUCCESS
    }
}
