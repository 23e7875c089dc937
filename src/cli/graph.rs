//! `egc graph FILE`: the graph as Graphviz DOT (or SVG through Graphviz's `dot`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use egc::check::check_source_at;
use egc::fmt::dot::{render_svg, to_dot};

use super::{EXIT_ERRORS, EXIT_FAILURE};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum GraphFormat {
    /// Graphviz DOT text.
    Dot,
    /// SVG, rendered by Graphviz's `dot -Tsvg` (must be on PATH).
    Svg,
}

#[derive(Debug, Args)]
pub struct GraphArgs {
    /// The `.egraph` file.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = GraphFormat::Dot)]
    pub format: GraphFormat,
    /// Write here instead of standard output.
    #[arg(short = 'o', long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

pub fn run(args: &GraphArgs) -> ExitCode {
    let name = args.file.display().to_string();
    let source = match egc::input::read_source(&args.file) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: cannot read `{name}`: {e}");
            return ExitCode::from(EXIT_FAILURE);
        }
    };
    // Checked as `egc check` checks it: imports are read from the file's directory,
    // and their own diagnostics are shown.
    let checked = check_source_at(&source, Some(&args.file));
    let Some(program) = checked.program.as_ref().filter(|_| !checked.has_errors()) else {
        eprint!(
            "{}",
            checked.render_human(&name, &source, super::common::style())
        );
        eprintln!("{name}: has errors; no graph");
        return ExitCode::from(EXIT_ERRORS);
    };
    let inputs = egc::input::files_read(&args.file, &checked);
    if let Err(msg) = egc::files::check_outputs(&[("--out", args.out.as_deref())], &inputs) {
        eprintln!("error: {msg}");
        return ExitCode::from(EXIT_FAILURE);
    }
    let graph_name = args
        .file
        .file_stem()
        .map_or_else(|| "eventgraph".into(), |s| s.to_string_lossy().into_owned());
    let dot = to_dot(&graph_name, &source, &checked.file, program);
    let bytes = match args.format {
        GraphFormat::Dot => dot.into_bytes(),
        GraphFormat::Svg => match render_svg(&dot) {
            Ok(svg) => svg,
            Err(message) => {
                eprintln!("{message}");
                return ExitCode::from(EXIT_FAILURE);
            }
        },
    };
    let written = match &args.out {
        Some(path) => egc::files::write(path, &bytes).map_err(|e| (path.as_path(), e)),
        None => {
            let mut stdout = std::io::stdout().lock();
            stdout
                .write_all(&bytes)
                .and_then(|()| stdout.flush())
                .map_err(|e| (Path::new("<stdout>"), e))
        }
    };
    match written {
        Ok(()) => ExitCode::SUCCESS,
        Err((path, e)) => {
            eprintln!("error: cannot write `{}`: {e}", path.display());
            ExitCode::from(EXIT_FAILURE)
        }
    }
}
