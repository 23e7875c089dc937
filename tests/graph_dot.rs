//! `egc graph`: DOT snapshots of the examples, their structure counted from the AST
//! independently of the DOT writer, SVG through Graphviz when it is installed, and
//! the command line's exit codes.

mod cli_common;

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use cli_common::succeeded;
use egc::syntax::ast::{ExprKind, Item, UnaryOp};

fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("examples/")
        .chain(std::fs::read_dir(dir.join("thesis")).expect("examples/thesis/"))
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some("egraph"))
        .collect();
    v.sort();
    assert!(v.len() >= 3);
    v
}

fn dot_of(path: &Path) -> String {
    let out = Command::cargo_bin("egc")
        .expect("binary")
        .arg("graph")
        .arg(path)
        .output()
        .expect("runs");
    succeeded(&out);
    String::from_utf8(out.stdout).expect("utf-8")
}

#[test]
fn dot_snapshots() {
    for path in examples() {
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        let in_thesis = path.parent().is_some_and(|d| d.ends_with("thesis"));
        let name = if in_thesis {
            format!("thesis_{stem}")
        } else {
            stem.to_string()
        };
        insta::assert_snapshot!(format!("dot_{name}"), dot_of(&path));
    }
}

#[test]
fn dot_structure_matches_the_source() {
    for path in examples() {
        let source = std::fs::read_to_string(&path).expect("read");
        let file = egc::syntax::parse(&source);
        let dot = dot_of(&path);
        let controls: Vec<&str> = file
            .items
            .iter()
            .filter_map(|i| match i {
                Item::Control(c) => Some(c.name.name.as_str()),
                _ => None,
            })
            .collect();
        let events = file
            .items
            .iter()
            .filter(|i| matches!(i, Item::Start(_) | Item::Event(_) | Item::End(_)))
            .count();
        let edges: Vec<_> = file
            .items
            .iter()
            .filter_map(|i| match i {
                Item::Edge(e) => Some(e),
                _ => None,
            })
            .collect();
        // A lead, read off the source: `by -x` or `by learn INIT in [LO, HI]` with HI < 0.
        let leads = edges
            .iter()
            .filter(|e| match e.by.as_ref().map(|b| &b.kind) {
                Some(ExprKind::Unary(UnaryOp::Neg, _)) => true,
                Some(ExprKind::Learn { hi, .. }) => {
                    matches!(hi.kind, ExprKind::Unary(UnaryOp::Neg, _))
                }
                _ => false,
            })
            .count();
        let ee = edges
            .iter()
            .filter(|e| e.from.point.is_none() && e.to.point.is_none())
            .count();
        for c in &controls {
            assert!(dot.contains(&format!("subgraph cluster_{c} {{")), "{c}");
            for p in ["start", "peak", "end"] {
                assert!(
                    dot.contains(&format!("\"{c}.{p}\" [shape=circle")),
                    "{c}.{p}"
                );
            }
        }
        // A cluster per C-node, and one around each layer.
        assert_eq!(dot.matches("subgraph cluster_").count(), controls.len() + 2);
        assert!(
            dot.contains("subgraph cluster_events {") && dot.contains("subgraph cluster_control {")
        );
        assert_eq!(dot.matches("shape=doublecircle").count(), events);
        // Edges between nodes, plus two width edges inside every bell cluster.
        assert_eq!(
            dot.matches(" -> ").count(),
            edges.len() + 2 * controls.len()
        );
        assert_eq!(
            dot.matches("style=dashed").count(),
            leads,
            "{}",
            path.display()
        );
        assert_eq!(
            dot.matches("penwidth=2.2").count(),
            ee,
            "{}",
            path.display()
        );
        assert!(leads > 0 && ee > 0);
        // Every edge's `by` metric appears as written in its label or, where the label
        // shortens it, in its tooltip.
        for e in &edges {
            if let Some(by) = &e.by {
                let written = &source[by.span.start..by.span.end];
                assert!(dot.contains(&format!("by {written}")), "{written}");
            }
        }
    }
}

/// The line of `dot` that writes the edge `a -> b`, if any.
fn edge_line<'d>(dot: &'d str, a: &str, b: &str) -> Option<&'d str> {
    let head = format!("\"{a}\" -> \"{b}\" [");
    dot.lines().find(|l| l.trim_start().starts_with(&head))
}

/// For the hop, the DOT's layout follows time: every lead edge is written from its
/// to-point to its reference with `dir=back` (so that the to-point, which comes
/// first, is laid out first and the arrowhead still points at it), every other edge
/// forwards; and the C-node clusters come in the order of their earliest point's time
/// as the dispatcher estimates it when the execution starts.
#[test]
fn hop_dot_follows_time() {
    use egc::exec::Dispatcher;
    use egc::sim::Simulator;

    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/hop.egraph");
    let source = std::fs::read_to_string(&path).expect("read");
    let checked = egc::check::check_source(&source);
    let program = checked.program.as_ref().expect("checks");
    let graph = &program.graph;
    let dot = dot_of(&path);

    let mut leads = 0;
    for edge in &graph.edges {
        let from = &graph.points[edge.from].name;
        let to = &graph.points[edge.to].name;
        if edge.is_lead {
            leads += 1;
            let line =
                edge_line(&dot, to, from).unwrap_or_else(|| panic!("{from} -> {to} reversed"));
            assert!(
                line.contains("dir=back") && line.contains("style=dashed"),
                "{line}"
            );
            assert!(edge_line(&dot, from, to).is_none(), "{from} -> {to}");
        } else {
            let line = edge_line(&dot, from, to).unwrap_or_else(|| panic!("{from} -> {to}"));
            assert!(!line.contains("dir=back"), "{line}");
        }
    }
    assert_eq!(leads, 3);
    assert_eq!(dot.matches("dir=back").count(), leads);

    let sim = Simulator::new(&program.world).expect("world");
    let dispatcher = Dispatcher::new(graph, &graph.initial_params(), sim.observation());
    // The earliest estimated time of a C-node's points; a C-node placed from the
    // take-off, which nothing predicts, has none yet and counts as last.
    let earliest = |name: &str| -> f64 {
        let control = graph
            .controls
            .iter()
            .find(|c| c.name == name)
            .expect("C-node");
        control
            .points
            .iter()
            .filter_map(|&p| dispatcher.point_time(p))
            .fold(f64::INFINITY, f64::min)
    };
    let written: Vec<&str> = dot
        .lines()
        .filter_map(|l| l.trim_start().strip_prefix("subgraph cluster_C"))
        .map(|l| l.trim_end_matches(" {"))
        .collect();
    assert_eq!(written.len(), graph.controls.len());
    let times: Vec<(String, f64)> = written
        .iter()
        .map(|n| (format!("C{n}"), earliest(&format!("C{n}"))))
        .collect();
    for pair in times.windows(2) {
        assert!(pair[0].1 <= pair[1].1, "{times:?}");
    }
    assert_eq!(
        times.iter().filter(|t| t.1.is_finite()).count(),
        9,
        "{times:?}"
    );
    // The bends lead the landing: their clusters come first, and before it.
    assert_eq!(&written[..3], ["11", "21", "31"]);
    let landing = graph
        .events
        .iter()
        .find(|e| e.name == "E1")
        .expect("E1")
        .point;
    assert!(times[2].1 < dispatcher.point_time(landing).expect("estimated"));
}

/// Clusters follow time, not the order of declaration: a C-node declared first but
/// placed after the landing is written after one that leads the landing.
#[test]
fn clusters_follow_time_not_declaration() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("order.egraph");
    std::fs::write(
        &path,
        "port u1 -> J1;\nstart Es;\nevent E1 when contact(L3);\nend Ee when t > 1.5;\n\
         Es -> E1 predict 0.4;\nE1 -> Ee;\n\
         control After on u1 = bell(width_b: 0.05, width_f: 0.05, peak: 1);\n\
         control Before on u1 = bell(width_b: 0.05, width_f: 0.05, peak: 1);\n\
         E1 -> After.start by 0.1;\nE1 -> Before.peak by -0.1;\n",
    )
    .expect("write");
    let dot = dot_of(&path);
    let before = dot.find("subgraph cluster_Before {").expect("Before");
    let after = dot.find("subgraph cluster_After {").expect("After");
    assert!(before < after, "{dot}");
    assert!(edge_line(&dot, "Before.peak", "E1").is_some_and(|l| l.contains("dir=back")));
}

fn dot_available() -> bool {
    std::process::Command::new("dot")
        .arg("-V")
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn graphviz_renders_every_example() {
    if !dot_available() {
        eprintln!("skipped: Graphviz `dot` is not on PATH (install graphviz to run this test)");
        return;
    }
    for path in examples() {
        let dir = tempfile::tempdir().expect("temp dir");
        let svg = dir.path().join("g.svg");
        let out = Command::cargo_bin("egc")
            .expect("binary")
            .args(["graph", "--format", "svg", "--out"])
            .arg(&svg)
            .arg(&path)
            .output()
            .expect("runs");
        succeeded(&out);
        let text = std::fs::read_to_string(&svg).expect("svg written");
        assert!(text.contains("<svg"), "{}", path.display());
        // Every node made it into the drawing.
        assert!(text.contains("C11.start") && text.contains("<title>Ee</title>"));
    }
}

#[test]
fn svg_without_graphviz_says_so() {
    let path = &examples()[0];
    let out = Command::cargo_bin("egc")
        .expect("binary")
        .args(["graph", "--format", "svg"])
        .arg(path)
        .env("PATH", "")
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("not on PATH") && err.contains("install Graphviz"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
}

#[test]
fn files_with_errors_get_no_graph() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("bad.egraph");
    std::fs::write(
        &path,
        "start Es;\nend Ee when t > 1;\nEs -> Ee;\nEs -> Ex;\n",
    )
    .expect("write");
    let out = Command::cargo_bin("egc")
        .expect("binary")
        .arg("graph")
        .arg(&path)
        .env("NO_COLOR", "1")
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("EG101"), "{err}");
}

#[test]
fn out_writes_the_dot_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_path = dir.path().join("g.dot");
    let path = &examples()[0];
    let out = Command::cargo_bin("egc")
        .expect("binary")
        .args(["graph", "--out"])
        .arg(&out_path)
        .arg(path)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(0));
    assert!(out.stdout.is_empty());
    assert_eq!(
        std::fs::read_to_string(&out_path).expect("written"),
        dot_of(path)
    );
}

/// A robot is imported from beside the file, wherever `egc graph` runs (as `egc check`
/// reads it).
#[test]
fn imports_are_read_from_the_files_directory() {
    let elsewhere = tempfile::tempdir().expect("temp dir");
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/robots/monopod.egraph");
    let out = Command::cargo_bin("egc")
        .expect("binary")
        .arg("graph")
        .arg(&file)
        .current_dir(elsewhere.path())
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        String::from_utf8_lossy(&out.stdout).starts_with("digraph \"monopod\""),
        "{err}"
    );
}
