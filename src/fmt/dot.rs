//! Graphviz DOT of a checked EventGraph (`egc graph`), in the thesis' two layers
//! (Fig. 3.4), with time running left to right: the event layer (E-nodes and EE
//! edges) as a chain along the top, the control layer below it (one cluster per C-node,
//! its points in a row), the clusters written in time order.
//!
//! The structure (which edges are EE edges, which lead) comes from the compiled graph;
//! names and metrics are printed as written, from the AST, with `learn` ranges moved
//! into tooltips so that labels stay short.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::fmt::Write as _;
use std::io::Write as _;
use std::process::{Command, Stdio};

use crate::graph::{EventGraph, EventKind, PointId, Program};
use crate::syntax::ast::{self, Expr, ExprKind, Item, UnaryOp};

use super::expr_to_string;

/// The DOT text of a checked file: `source` and its AST `file`, lowered to `program`.
/// `name` becomes the graph's name.
pub fn to_dot(name: &str, source: &str, file: &ast::File, program: &Program) -> String {
    let graph = &program.graph;
    let mut by_name: HashMap<(String, String), &ast::EdgeDecl> = HashMap::new();
    let mut controls: HashMap<&str, &ast::ControlDecl> = HashMap::new();
    for item in &file.items {
        match item {
            Item::Edge(e) => {
                by_name.insert((point_name(&e.from), point_name(&e.to)), e);
            }
            Item::Control(c) => {
                controls.insert(c.name.name.as_str(), c);
            }
            _ => {}
        }
    }
    let mut out = String::new();
    let _ = writeln!(out, "digraph {} {{", quote(name));
    out.push_str(
        "    graph [fontname=\"Helvetica\", rankdir=LR, newrank=true, nodesep=0.15, ranksep=0.2];\n",
    );
    out.push_str("    node [fontname=\"Helvetica\", fontsize=11];\n");
    out.push_str("    edge [fontname=\"Helvetica\", fontsize=9];\n");

    // The event layer: the E-nodes as double circles. The two layers are clusters
    // without a frame, so that Graphviz keeps the events together, as a chain along
    // the top, above the control layer.
    out.push_str("\n    // event layer\n    subgraph cluster_events {\n        peripheries=0;\n");
    for event in &graph.events {
        let mut label = event.name.clone();
        if let Some(l) = &event.label {
            label.push('\n');
            label.push_str(l);
        }
        let style = match event.kind {
            EventKind::Start => ", style=filled, fillcolor=\"#e8f0ff\"",
            EventKind::End => ", style=filled, fillcolor=\"#ffe8e8\"",
            EventKind::Event => "",
        };
        let _ = writeln!(
            out,
            "        {} [shape=doublecircle, label={}{style}];",
            quote(&graph.points[event.point].name),
            quote(&label)
        );
    }

    // The control layer: a cluster per C-node, in time order, its points joined by its
    // widths.
    out.push_str(
        "    }\n\n    // control layer\n    subgraph cluster_control {\n        peripheries=0;\n",
    );
    let order = time_order(graph);
    let mut clusters: Vec<usize> = (0..graph.controls.len()).collect();
    clusters.sort_by_key(|&c| {
        graph.controls[c]
            .points
            .iter()
            .map(|&p| order[p])
            .min()
            .unwrap_or(usize::MAX)
    });
    for control in clusters.into_iter().map(|c| &graph.controls[c]) {
        let decl = controls.get(control.name.as_str());
        let port = graph
            .ports
            .get(control.port)
            .map_or(String::new(), |p| p.name.clone());
        let mut label = control.name.clone();
        if let Some(l) = &control.label {
            let _ = write!(label, " \"{l}\"");
        }
        let primitive = decl.map_or("bell", |d| d.primitive.name.as_str());
        let _ = write!(label, "\n{primitive} on {port}");
        // C-node names are identifiers, valid DOT IDs as they are.
        let _ = writeln!(out, "        subgraph cluster_{} {{", control.name);
        let _ = writeln!(out, "            label={};", quote(&label));
        out.push_str("            style=rounded; peripheries=1; color=\"#888888\";\n");
        let kind = control.primitive.kind;
        for (&p, member) in control.points.iter().zip(kind.point_names()) {
            let _ = writeln!(
                out,
                "            {} [shape=circle, width=0.3, margin=0.02, fontsize=8, label={}];",
                quote(&graph.points[p].name),
                quote(member)
            );
        }
        for (i, width) in kind.width_names().iter().enumerate() {
            let (Some(&a), Some(&b)) = (control.points.get(i), control.points.get(i + 1)) else {
                continue;
            };
            let value = decl.and_then(|d| d.args.iter().find(|arg| arg.name.name == *width));
            let metric = Metric::new(source, width, value.map(|arg| &arg.value));
            let _ = writeln!(
                out,
                "            {} -> {} [{}, style=dotted, arrowhead=none, color=\"#888888\", fontcolor=\"#555555\", fontsize=8];",
                quote(&graph.points[a].name),
                quote(&graph.points[b].name),
                metric.width_attrs()
            );
        }
        out.push_str("        }\n");
    }
    out.push_str("    }\n");

    // The edges, labelled with their metrics.
    out.push_str("\n    // edges\n");
    for edge in &graph.edges {
        let from = &graph.points[edge.from].name;
        let to = &graph.points[edge.to].name;
        let decl = by_name.get(&(from.clone(), to.clone()));
        let mut metrics = Vec::new();
        if let Some(d) = decl {
            metrics.extend(d.by.as_ref().map(|by| Metric::new(source, "by", Some(by))));
            metrics.extend(
                d.predict
                    .as_ref()
                    .map(|p| Metric::new(source, "predict", Some(p))),
            );
        }
        let mut attrs = vec![Metric::edge_attrs(&metrics)];
        if edge.is_ee {
            // EE edges: the order of events, kept straight and short.
            attrs.push("color=\"#1f4fbf\"".into());
            attrs.push("fontcolor=\"#1f4fbf\"".into());
            attrs.push("penwidth=2.2".into());
            attrs.push("weight=10".into());
        }
        if metrics.iter().any(|m| m.learnable) {
            // `learn` metrics are tuned by the optimiser: shown in green.
            attrs.push("fontcolor=\"#1a7f37\"".into());
        }
        if edge.is_lead {
            // A lead: the to-point comes before its reference. Laid out from the
            // to-point, so that it is drawn before the reference, with the arrowhead
            // still at the to-point.
            attrs.push("style=dashed".into());
            attrs.push("dir=back".into());
            let _ = writeln!(
                out,
                "    {} -> {} [{}];",
                quote(to),
                quote(from),
                attrs.join(", ")
            );
        } else {
            let _ = writeln!(
                out,
                "    {} -> {} [{}];",
                quote(from),
                quote(to),
                attrs.join(", ")
            );
        }
    }
    out.push_str("}\n");
    out
}

/// Each point's position in an order of time: a topological order of the points along
/// the C-nodes' widths and the edges, a lead taken from its to-point to its reference
/// (the to-point comes first). Points the edges leave unordered keep the order of the
/// compiled graph.
fn time_order(graph: &EventGraph) -> Vec<usize> {
    let n = graph.points.len();
    let mut after: Vec<Vec<PointId>> = vec![Vec::new(); n];
    for control in &graph.controls {
        for pair in control.points.windows(2) {
            after[pair[0]].push(pair[1]);
        }
    }
    for edge in &graph.edges {
        let (first, second) = if edge.is_lead {
            (edge.to, edge.from)
        } else {
            (edge.from, edge.to)
        };
        after[first].push(second);
    }
    let mut before = vec![0usize; n];
    for &q in after.iter().flatten() {
        before[q] += 1;
    }
    let mut ready: BinaryHeap<Reverse<PointId>> =
        (0..n).filter(|&p| before[p] == 0).map(Reverse).collect();
    let mut order = vec![usize::MAX; n];
    let mut next = 0;
    while let Some(Reverse(p)) = ready.pop() {
        order[p] = next;
        next += 1;
        for &q in &after[p] {
            before[q] -= 1;
            if before[q] == 0 {
                ready.push(Reverse(q));
            }
        }
    }
    // A checked graph has no cycles (Constraint 7); should one slip through, its points
    // go last rather than nowhere.
    for slot in order.iter_mut().filter(|o| **o == usize::MAX) {
        *slot = next;
        next += 1;
    }
    order
}

/// One metric of an edge or width, for its label: its expression in full, and
/// shortened with every `learn INIT in [LO, HI]` written `learn INIT`, a numeric INIT
/// of more than six characters to three significant digits (learned files carry all
/// seventeen).
struct Metric {
    name: &'static str,
    short: String,
    full: Option<String>,
    learnable: bool,
}

/// Label lines longer than this many characters are broken at spaces.
const LINE: usize = 24;

impl Metric {
    fn new(source: &str, name: &'static str, expr: Option<&Expr>) -> Metric {
        let Some(expr) = expr else {
            return Metric {
                name,
                short: String::new(),
                full: None,
                learnable: false,
            };
        };
        let full = expr_to_string(source, expr);
        let mut short = full.clone();
        let mut learns = Vec::new();
        collect_learns(expr, &mut learns);
        // Replace each `learn` in turn, searching on from the last replacement.
        let mut at = 0;
        for (learn, init) in learns {
            let written = expr_to_string(source, learn);
            let init_text = expr_to_string(source, init);
            let brief = match literal(init) {
                // Short literals stay as written (`-0.10`).
                Some(v) if init_text.len() > 6 => format!("learn {}", brief_number(v)),
                _ => format!("learn {init_text}"),
            };
            if let Some(i) = short[at..].find(&written) {
                short.replace_range(at + i..at + i + written.len(), &brief);
                at += i + brief.len();
            }
        }
        Metric {
            name,
            short,
            full: Some(full),
            learnable: has_learn(expr),
        }
    }

    /// `label` and `tooltip` of an edge: `by X` and `predict Y`, a line each (long
    /// ones broken), and in the tooltip as written wherever the label shortened them.
    fn edge_attrs(metrics: &[Metric]) -> String {
        let written = |m: &Metric| format!("{} {}", m.name, m.full.as_deref().unwrap_or(""));
        let short: Vec<String> = metrics
            .iter()
            .map(|m| wrap(&format!("{} {}", m.name, m.short)))
            .collect();
        let full: Vec<String> = metrics.iter().map(written).collect();
        let mut attrs = format!("label={}", quote(&short.join("\n")));
        if short != full {
            let _ = write!(attrs, ", tooltip={}", quote(&full.join("\n")));
        }
        attrs
    }

    /// `label` and `tooltip` of a width: the value alone (the points it joins name
    /// it), and `width_b: X` as written in the tooltip.
    fn width_attrs(&self) -> String {
        match &self.full {
            Some(full) => format!(
                "label={}, tooltip={}",
                quote(&wrap(&self.short)),
                quote(&format!("{}: {full}", self.name))
            ),
            None => format!("label={}", quote(self.name)),
        }
    }
}

/// The value of a number literal, negated or in parentheses: `0.1`, `-0.1`, `(-2)`.
fn literal(e: &Expr) -> Option<f64> {
    match &e.kind {
        ExprKind::Number(v) => Some(*v),
        ExprKind::Unary(UnaryOp::Neg, x) => literal(x).map(|v| -v),
        ExprKind::Paren(x) => literal(x),
        _ => None,
    }
}

/// `v` to three significant digits, without trailing zeros: `0.0405`, `-0.1`, `12.3`;
/// numbers of more than three integer digits to a whole number.
fn brief_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    // Digits after the point that leave three significant ones.
    let decimals = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// `s` broken at spaces into lines of at most [`LINE`] characters where it can be.
fn wrap(s: &str) -> String {
    let mut out = String::new();
    let mut line = 0;
    for word in s.split(' ') {
        if line > 0 && line + 1 + word.chars().count() > LINE {
            out.push('\n');
            line = 0;
        } else if line > 0 {
            out.push(' ');
            line += 1;
        }
        out.push_str(word);
        line += word.chars().count();
    }
    out
}

/// The outermost `learn` sub-expressions of `e`, in source order, with their INIT.
fn collect_learns<'e>(e: &'e Expr, out: &mut Vec<(&'e Expr, &'e Expr)>) {
    match &e.kind {
        ExprKind::Learn { init, .. } => out.push((e, init)),
        ExprKind::Number(_) | ExprKind::Bool(_) | ExprKind::Name(_) | ExprKind::Sampled { .. } => {}
        ExprKind::Unary(_, x) | ExprKind::Paren(x) => collect_learns(x, out),
        ExprKind::Binary(_, a, b) => {
            collect_learns(a, out);
            collect_learns(b, out);
        }
        ExprKind::Call(_, args) => args.iter().for_each(|a| collect_learns(a, out)),
    }
}

fn point_name(p: &ast::PointRef) -> String {
    match &p.point {
        Some(m) => format!("{}.{}", p.node.name, m.name),
        None => p.node.name.clone(),
    }
}

fn has_learn(e: &Expr) -> bool {
    match &e.kind {
        ExprKind::Learn { .. } => true,
        ExprKind::Number(_) | ExprKind::Bool(_) | ExprKind::Name(_) | ExprKind::Sampled { .. } => {
            false
        }
        ExprKind::Unary(_, x) | ExprKind::Paren(x) => has_learn(x),
        ExprKind::Binary(_, a, b) => has_learn(a) || has_learn(b),
        ExprKind::Call(_, args) => args.iter().any(has_learn),
    }
}

/// A DOT string literal: `"` and `\` escaped, line breaks as `\n`, and every other
/// control character but a tab shown as its Rust escape (`\u{1b}`), so that neither
/// the DOT nor the SVG made from it (XML forbids them) carries one.
fn quote(s: &str) -> String {
    let mut q = String::with_capacity(s.len() + 2);
    q.push('"');
    for c in s.chars() {
        match c {
            '"' => q.push_str("\\\""),
            '\\' => q.push_str("\\\\"),
            '\n' => q.push_str("\\n"),
            '\r' => {}
            c if c.is_control() && c != '\t' => {
                for e in c.escape_default() {
                    // A backslash is DOT's own escape: write it as `\\`.
                    if e == '\\' {
                        q.push_str("\\\\");
                    } else {
                        q.push(e);
                    }
                }
            }
            c => q.push(c),
        }
    }
    q.push('"');
    q
}

/// DOT -> SVG through Graphviz's `dot -Tsvg` (`egc graph --format svg`, `egc evolve`'s
/// `best.svg`); the error is the message to print, with its help.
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

#[cfg(test)]
mod tests {
    use super::{brief_number, quote, wrap};

    #[test]
    fn brief_numbers_keep_three_significant_digits() {
        assert_eq!(brief_number(0.040469464694954306), "0.0405");
        assert_eq!(brief_number(-0.10), "-0.1");
        assert_eq!(brief_number(0.0), "0");
        assert_eq!(brief_number(12.345), "12.3");
        assert_eq!(brief_number(-59.99), "-60");
        assert_eq!(brief_number(1234.4), "1234");
    }

    #[test]
    fn wrap_breaks_long_labels_at_spaces() {
        assert_eq!(wrap("by learn 0.1"), "by learn 0.1");
        assert_eq!(
            wrap("predict (sqrt(2 * g * clearance + L0.vz^2) + L0.vz) / g"),
            "predict (sqrt(2 * g *\nclearance + L0.vz^2) +\nL0.vz) / g"
        );
        // A word longer than a line stays whole.
        assert_eq!(
            wrap("x 0123456789012345678901234567"),
            "x\n0123456789012345678901234567"
        );
    }

    #[test]
    fn quote_escapes_control_characters() {
        assert_eq!(quote("a\"b\\c\nd"), "\"a\\\"b\\\\c\\nd\"");
        assert_eq!(
            quote("x\u{1b}[31m\u{7}\0"),
            "\"x\\\\u{1b}[31m\\\\u{7}\\\\u{0}\""
        );
        assert_eq!(quote("tab\there"), "\"tab\there\"");
    }
}
