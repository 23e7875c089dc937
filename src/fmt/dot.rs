//! Graphviz DOT of a checked EventGraph (`egc graph`), in the thesis' two layers
//! (Fig. 3.4): the event layer (E-nodes and EE edges) on one rank, the control layer
//! below it (one cluster per C-node, holding its points).
//!
//! The structure (which edges are EE edges, which lead) comes from the compiled graph;
//! names and metrics are printed as written, from the AST.

use std::collections::HashMap;
use std::fmt::Write as _;

use crate::graph::{EventKind, Program};
use crate::syntax::ast::{self, Expr, ExprKind, Item};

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
    out.push_str("    graph [fontname=\"Helvetica\", newrank=true, nodesep=0.4, ranksep=0.6];\n");
    out.push_str("    node [fontname=\"Helvetica\", fontsize=11];\n");
    out.push_str("    edge [fontname=\"Helvetica\", fontsize=9];\n");

    // The event layer: every E-node on one rank, as a double circle.
    out.push_str("\n    // event layer\n    {\n        rank=same;\n");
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
    out.push_str("    }\n");

    // The control layer: a cluster per C-node, its points joined by its widths.
    out.push_str("\n    // control layer\n");
    for control in &graph.controls {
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
        let _ = writeln!(out, "    subgraph cluster_{} {{", control.name);
        let _ = writeln!(out, "        label={};", quote(&label));
        out.push_str("        style=rounded; color=\"#888888\";\n");
        let kind = control.primitive.kind;
        for (&p, member) in control.points.iter().zip(kind.point_names()) {
            let _ = writeln!(
                out,
                "        {} [shape=circle, width=0.3, fixedsize=false, label={}];",
                quote(&graph.points[p].name),
                quote(member)
            );
        }
        for (i, width) in kind.width_names().iter().enumerate() {
            let (Some(&a), Some(&b)) = (control.points.get(i), control.points.get(i + 1)) else {
                continue;
            };
            let value = decl
                .and_then(|d| d.args.iter().find(|arg| arg.name.name == *width))
                .map(|arg| format!("{width}: {}", expr_to_string(source, &arg.value)))
                .unwrap_or_else(|| (*width).to_string());
            let _ = writeln!(
                out,
                "        {} -> {} [label={}, style=dotted, arrowhead=none, color=\"#888888\", fontcolor=\"#555555\"];",
                quote(&graph.points[a].name),
                quote(&graph.points[b].name),
                quote(&value)
            );
        }
        out.push_str("    }\n");
    }

    // The edges, labelled with their metrics as written.
    out.push_str("\n    // edges\n");
    for edge in &graph.edges {
        let from = &graph.points[edge.from].name;
        let to = &graph.points[edge.to].name;
        let decl = by_name.get(&(from.clone(), to.clone()));
        let mut label = String::new();
        let mut learnable = false;
        if let Some(d) = decl {
            if let Some(by) = &d.by {
                label.push_str(&format!("by {}", expr_to_string(source, by)));
                learnable |= has_learn(by);
            }
            if let Some(predict) = &d.predict {
                if !label.is_empty() {
                    label.push('\n');
                }
                label.push_str(&format!("predict {}", expr_to_string(source, predict)));
                learnable |= has_learn(predict);
            }
        }
        let mut attrs = vec![format!("label={}", quote(&label))];
        if edge.is_ee {
            // EE edges: the order of events.
            attrs.push("color=\"#1f4fbf\"".into());
            attrs.push("fontcolor=\"#1f4fbf\"".into());
            attrs.push("penwidth=2.2".into());
        }
        if edge.is_lead {
            // A lead: the to-point comes before its reference.
            attrs.push("style=dashed".into());
        }
        if learnable {
            // `learn` metrics are tuned by the optimiser: shown in green.
            attrs.push("fontcolor=\"#1a7f37\"".into());
        }
        let _ = writeln!(
            out,
            "    {} -> {} [{}];",
            quote(from),
            quote(to),
            attrs.join(", ")
        );
    }
    out.push_str("}\n");
    out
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
        ExprKind::Number(_) | ExprKind::Bool(_) | ExprKind::Name(_) => false,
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

#[cfg(test)]
mod tests {
    use super::quote;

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
