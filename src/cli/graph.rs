//! `egc graph FILE`: the graph as Graphviz DOT (or SVG through Graphviz's `dot`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};

use clap::{Args, ValueEnum};

use crate::check::check_source_at;
use crate::diag::HumanStyle;
use crate::fmt::dot::to_dot;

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
    let source = match super::common::read_source(&args.file) {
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
        let style = HumanStyle {
            color: super::common::use_color(),
            width: None,
        };
        eprint!("{}", checked.render_human(&name, &source, style));
        eprintln!("{name}: has errors; no graph");
        return ExitCode::from(EXIT_ERRORS);
    };
    if let Some(out) = &args.out {
        let robots: Vec<PathBuf> = checked
            .imports
            .iter()
            .map(|i| PathBuf::from(&i.name))
            .collect();
        let inputs: Vec<&Path> = std::iter::once(args.file.as_path())
            .chain(robots.iter().map(PathBuf::as_path))
            .collect();
        if let Err(msg) = super::common::check_outputs(&[("--out", out)], &inputs) {
            eprintln!("error: {msg}");
            return ExitCode::from(EXIT_FAILURE);
        }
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
        Some(path) => crate::files::write(path, &bytes).map_err(|e| (path.as_path(), e)),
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

/// DOT -> SVG through `dot -Tsvg`.
pub fn render_svg(dot: &str) -> Result<Vec<u8>, String> {
    let mut child = match Command::new("dot")
        .arg("-Tsvg")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
    {
        Ok(c) => c,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(
                "error: `--format svg` needs Graphviz's `dot`, which is not on PATH\n  \
                 help: install Graphviz (e.g. `apt install graphviz` or `brew install graphviz`), \
                 or write DOT with `--format dot` and render it elsewhere"
                    .into(),
            );
        }
        Err(e) => return Err(format!("error: cannot run `dot`: {e}")),
    };
    if let Some(mut stdin) = child.stdin.take() {
        // `dot` reads all of its input before writing, so writing first cannot block
        // on a full output pipe.
        if let Err(e) = stdin.write_all(dot.as_bytes()) {
            return Err(format!("error: cannot write to `dot`: {e}"));
        }
    }
    let output = child
        .wait_with_output()
        .map_err(|e| format!("error: `dot` failed: {e}"))?;
    if !output.status.success() {
        return Err(format!(
            "error: `dot -Tsvg` failed ({}): {}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim_end()
        ));
    }
    Ok(output.stdout)
}
