//! `egc check FILE...`: report every problem of every file.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use crate::check::check_source_at;
use crate::diag::{self, HumanStyle, Severity};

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
    let style = HumanStyle {
        color: super::common::use_color(),
        width: None,
    };
    let mut any_error = false;
    let mut io_failed = false;
    let mut json_files = Vec::new();
    let mut stdout = std::io::stdout().lock();
    for path in &args.files {
        let stdin = path.as_os_str() == "-";
        let name = if stdin {
            "<stdin>".to_string()
        } else {
            path.display().to_string()
        };
        let read = if stdin {
            super::common::read_stdin()
        } else {
            super::common::read_source(path)
        };
        let source = match read {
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
        let checked = check_source_at(&source, (!stdin).then_some(path.as_path()));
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
            let errors = diagnostics
                .iter()
                .filter(|d| d.severity == Severity::Error)
                .count();
            let warnings = diagnostics.len() - errors;
            any_error |= errors > 0;
            match args.format {
                Format::Human => {
                    eprint!("{}", diag::render_human(diagnostics, file, text, style));
                    if errors + warnings > 0 {
                        eprintln!("{file}: {}", summary(errors, warnings));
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

fn summary(errors: usize, warnings: usize) -> String {
    let plural = |n: usize, w: &str| format!("{n} {w}{}", if n == 1 { "" } else { "s" });
    match (errors, warnings) {
        (0, w) => plural(w, "warning"),
        (e, 0) => plural(e, "error"),
        (e, w) => format!("{}, {}", plural(e, "error"), plural(w, "warning")),
    }
}
