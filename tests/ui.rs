//! UI tests: for every fixture under `tests/ui/`, the source followed by the rendered
//! diagnostics (no colour, 100 columns), and the JSON of `egc check --format json`.

use std::collections::BTreeSet;
use std::path::Path;

use egc::check::check_source_at;
use egc::diag::{self, HumanStyle, codes};

fn fixture_name(path: &Path) -> String {
    let dir = path
        .parent()
        .and_then(Path::file_name)
        .and_then(|s| s.to_str())
        .unwrap_or("");
    let file = path.file_name().and_then(|s| s.to_str()).unwrap_or("");
    format!("{dir}/{file}")
}

#[test]
fn ui() {
    insta::glob!("ui/**/*.egraph", |path| {
        let source = std::fs::read_to_string(path).expect("fixture is readable");
        let name = fixture_name(path);
        // A MuJoCo world is checked against its model in an egc built with MuJoCo
        // (EG171's fixtures), and refused as a whole in one without (EG170's): each
        // build checks the fixtures of its own kind.
        let skip = if cfg!(feature = "mujoco") {
            "EG170/"
        } else {
            "EG171/"
        };
        if name.starts_with(skip) {
            eprintln!(
                "skipped: {name} is for an egc built {} the `mujoco` feature",
                if cfg!(feature = "mujoco") {
                    "without"
                } else {
                    "with"
                }
            );
            return;
        }
        let checked = check_source_at(&source, Some(path));
        // Imported files (a robot's URDF) are named as the fixture is, from `tests/ui/`;
        // one outside it (the examples' MuJoCo model) from the repository's root, so
        // that no snapshot holds the path of one checkout.
        let root = path
            .parent()
            .and_then(Path::parent)
            .expect("fixtures sit in a directory");
        let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
        let shown = |file: &str| {
            let file = Path::new(file);
            file.strip_prefix(root)
                .or_else(|_| file.strip_prefix(repo))
                .map_or(file.display().to_string(), |p| p.display().to_string())
        };
        let style = HumanStyle {
            color: false,
            width: Some(100),
        };
        let reports: Vec<_> = checked
            .reports(&name, &source)
            .map(|(file, text, diagnostics)| (shown(file), text, diagnostics))
            .collect();
        let human: String = reports
            .iter()
            .map(|(file, text, d)| diag::render_human(d, file, text, style))
            .collect();
        insta::assert_snapshot!("human", format!("{source}\n==== egc check {name}\n{human}"));
        let mut files: Vec<_> = reports
            .iter()
            .map(|(file, text, d)| diag::json_file(d, file, text))
            .collect();
        // As `egc check --format json` gives them: the file's loops on its own entry.
        if let Some(first) = files.first_mut() {
            first.loops = checked
                .loops
                .iter()
                .map(|l| serde_json::to_value(l).expect("a loop's bound serialises"))
                .collect();
        }
        let json = diag::render_json(files, true);
        insta::assert_snapshot!("json", json);
        // The directory names the code the fixture is about; `ok` files are clean.
        let dir = name.split('/').next().unwrap_or("");
        let found: BTreeSet<&str> = reports
            .iter()
            .flat_map(|(_, _, d)| d.iter().map(|d| d.code))
            .collect();
        if dir == "ok" {
            assert!(found.is_empty(), "{name}: {found:?}");
        } else {
            assert!(found.contains(dir), "{name} reports {found:?}, not {dir}");
        }
        // A program exists exactly when there is no error.
        assert_eq!(checked.program.is_some(), !checked.has_errors(), "{name}");
    });
}

/// Every code the checker finds has a fixture directory with a file that reports it
/// (the `ui` test checks the "reports it" part). The codes found while a graph runs have
/// their cases in `tests/exec_codes.rs`.
#[test]
fn every_code_has_a_fixture() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ui");
    let missing: Vec<&str> = codes::ALL
        .iter()
        .filter(|c| c.stage == codes::Stage::Check)
        .map(|c| c.code)
        .filter(|c| {
            std::fs::read_dir(root.join(c)).map_or(true, |mut d| {
                !d.any(|e| e.is_ok_and(|e| e.path().extension().is_some_and(|x| x == "egraph")))
            })
        })
        .collect();
    assert!(missing.is_empty(), "codes without a fixture: {missing:?}");
}

/// Every code, of the checker and of a running graph, is explained in
/// `docs/diagnostics.md` under a heading with its code and title, in code order.
#[test]
fn every_code_is_documented() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/diagnostics.md");
    let doc = std::fs::read_to_string(path).expect("docs/diagnostics.md is readable");
    let headings: Vec<&str> = doc
        .lines()
        .filter_map(|l| l.strip_prefix("### "))
        .filter(|h| h.starts_with("EG") || h.starts_with("EX"))
        .collect();
    let want: Vec<String> = codes::ALL
        .iter()
        .map(|c| format!("{}: {}", c.code, c.title))
        .collect();
    assert_eq!(headings, want);
}

/// The shipped examples check without any diagnostic, and lower to a program.
#[test]
fn examples_are_clean() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut n = 0;
    let entries = std::fs::read_dir(&root)
        .expect("examples directory")
        .chain(std::fs::read_dir(root.join("thesis")).expect("examples/thesis directory"))
        .chain(std::fs::read_dir(root.join("mujoco")).expect("examples/mujoco directory"));
    for entry in entries {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|x| x != "egraph") {
            continue;
        }
        // A MuJoCo world checks only in a build with MuJoCo (EG170 elsewhere, which
        // tests/mujoco_world.rs checks); the built-in version of the hopper always does.
        let source = std::fs::read_to_string(&path).expect("readable");
        if !cfg!(feature = "mujoco") && source.contains(" from \"hopper.xml\"") {
            continue;
        }
        n += 1;
        let checked = check_source_at(&source, Some(&path));
        let name = path.display().to_string();
        let report = diag::render_short(&checked.diagnostics, &name, &source);
        assert!(checked.diagnostics.is_empty(), "{report}");
        let program = checked.program.expect("a program");
        assert_eq!(program.graph.params.len(), checked.param_spans.len());
        // Each parameter's INIT span holds its initial value as written.
        for (p, s) in program.graph.params.iter().zip(&checked.param_spans) {
            let text = &source[s.init.start..s.init.end];
            let v: f64 = text.trim().parse().expect("a plain number");
            assert_eq!(v, p.init, "{}", p.name);
            assert!(source[s.learn.start..s.learn.end].starts_with("learn"));
        }
    }
    assert!(n >= 3, "expected the three shipped examples, found {n}");
}
