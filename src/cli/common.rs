//! What several subcommands share: reading a source file, loading a checked program, colour.

use std::io::IsTerminal;
use std::path::Path;

use crate::check::{Checked, check_source_at};
use crate::diag::{self, HumanStyle};
use crate::files;
use crate::graph::Program;

/// Colour only for a terminal, and never when `NO_COLOR` is set (to anything but "").
pub fn use_color() -> bool {
    let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
    !no_color && std::io::stderr().is_terminal()
}

/// The text of the `.egraph` file at `path`, or why it cannot be read: every command
/// reads its file here, so that each says the same of a missing file or of one that is
/// not UTF-8 ("invalid UTF-8 at byte 12").
pub fn read_source(path: &Path) -> Result<String, String> {
    diag::source_text(std::fs::read(path).map_err(|e| e.to_string())?)
}

/// The file at `path` as its copy in the experiment directory `dir` says it (naming its
/// robot files from there), as `learn` and `evolve` store it and compare it on
/// `--resume`; the error names the file.
pub fn read_copy(path: &Path, dir: &Path) -> Result<String, String> {
    let text = read_source(path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    let from = path.parent().unwrap_or(Path::new(""));
    Ok(crate::check::rebase_imports(&text, from, dir))
}

/// Refuse `outputs` (each with its flag) that would replace one of `inputs` or each
/// other, before anything is written: writing a command's output over its own input
/// loses the input, and two outputs to one file keep only the last. The error names
/// both and says which.
pub fn check_outputs(outputs: &[(&str, &Path)], inputs: &[&Path]) -> Result<(), String> {
    for (i, (flag, out)) in outputs.iter().enumerate() {
        if let Some(input) = inputs.iter().find(|input| files::same_file(out, input)) {
            return Err(format!(
                "`{flag} {}` would replace the input `{}`: choose another path",
                out.display(),
                input.display()
            ));
        }
        if let Some((other, _)) = outputs[..i]
            .iter()
            .find(|(_, earlier)| files::same_file(out, earlier))
        {
            return Err(format!(
                "`{other}` and `{flag}` both write `{}`: one would replace the other; give each its own path",
                out.display()
            ));
        }
    }
    Ok(())
}

/// The text on standard input, read as [`read_source`] reads a file.
pub fn read_stdin() -> Result<String, String> {
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut std::io::stdin(), &mut bytes).map_err(|e| e.to_string())?;
    diag::source_text(bytes)
}

/// Read and check a file (`-`: standard input, as `check -` reads it, its imports
/// named from the current directory). Diagnostics go to stderr; `Err(code)` is the exit
/// code to return: 2 when the file cannot be read, 1 when it has errors.
pub fn load_program(path: &Path) -> Result<(Program, Checked, String), u8> {
    let stdin = path.as_os_str() == "-";
    let name = match stdin {
        true => "<stdin>".to_string(),
        false => path.display().to_string(),
    };
    let read = if stdin {
        read_stdin()
    } else {
        read_source(path)
    };
    let source = match read {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: cannot read `{name}`: {e}");
            return Err(super::EXIT_FAILURE);
        }
    };
    let mut checked = check_source_at(&source, (!stdin).then_some(path));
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

/// `text` as lines of at most `width` columns, each indented by two spaces, broken after
/// commas (a longer piece stays whole): for the headers `learn` and `evolve` print.
pub fn indented(text: &str, width: usize) -> String {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::from(" ");
    for piece in text.split_inclusive(", ") {
        if line.len() > 1 && line.len() + piece.trim_end().len() + 1 > width {
            lines.push(line.trim_end().to_string());
            line = String::from(" ");
        }
        line.push(' ');
        line.push_str(piece.trim_end());
    }
    lines.push(line);
    lines.join("\n")
}

#[cfg(test)]
mod tests {
    use super::indented;

    #[test]
    fn indented_lines_fit_and_keep_every_word() {
        let text =
            "with mgg-spx (population 20, 8 children, 11 parents, mutation 0.01 per individual)";
        let out = indented(text, 60);
        assert!(
            out.lines().all(|l| l.len() <= 60 && l.starts_with("  ")),
            "{out}"
        );
        assert_eq!(
            out.split_whitespace().collect::<Vec<_>>(),
            text.split_whitespace().collect::<Vec<_>>()
        );
        assert_eq!(indented("with cma-es", 80), "  with cma-es");
    }
}
