//! What a mutation needs to know of a graph, read from the AST of its source: its
//! ports, its events (and whether each one's time is predicted), its control nodes with
//! the `learn` ranges of their arguments, and its edges as written.

use crate::syntax::{self, ast};
use ast::{ExprKind, Item, Span, UnaryOp};

/// A number as written in a `learn INIT in [LO, HI]`, or a fixed one (`lo == hi`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub lo: f64,
    pub hi: f64,
    pub init: f64,
}

impl Range {
    /// The smallest range holding every one of `ranges`, its INIT their mean, clamped.
    pub(crate) fn union(ranges: &[Range]) -> Option<Range> {
        let first = ranges.first()?;
        let lo = ranges.iter().fold(first.lo, |a, r| a.min(r.lo));
        let hi = ranges.iter().fold(first.hi, |a, r| a.max(r.hi));
        let mean = ranges.iter().map(|r| r.init).sum::<f64>() / ranges.len() as f64;
        Some(Range {
            lo,
            hi,
            init: mean.clamp(lo, hi),
        })
    }

    /// `learn INIT in [LO, HI]`, numbers in their shortest round-trip form.
    pub(crate) fn learn_text(&self) -> String {
        format!("learn {} in [{}, {}]", self.init, self.lo, self.hi)
    }
}

/// A mutation tells events apart as the compiled graph does.
pub use crate::graph::EventKind;

#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    pub name: String,
    pub kind: EventKind,
    /// Whether its incoming event edge says when it comes (`by` or `predict`): only
    /// then may a lead edge hang on it (EG003).
    pub predicted: bool,
}

/// A `bell` control node: the ranges of its widths and peak.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub name: String,
    pub port: String,
    pub width_b: Option<Range>,
    pub width_f: Option<Range>,
    pub peak: Option<Range>,
    pub span: Span,
}

/// An edge as written: `FROM -> TO [by ...]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Edge {
    pub from: String,
    pub to: String,
    /// The control node of the to-point; `None` for an event edge.
    pub to_node: Option<String>,
    pub by: Option<Range>,
    pub from_span: Span,
    pub span: Span,
}

impl Edge {
    /// A lead: its metric is negative (the to-point comes before the reference).
    pub fn is_lead(&self) -> bool {
        self.by.is_some_and(|r| r.hi < 0.0)
    }
}

/// The facts of one graph's source.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Facts {
    pub ports: Vec<String>,
    pub events: Vec<Event>,
    pub nodes: Vec<Node>,
    pub edges: Vec<Edge>,
    /// The end of the last control node or edge: where added ones go.
    pub graph_end: usize,
}

/// The value of a constant expression (a number, negated or in parentheses).
fn constant(e: &ast::Expr) -> Option<f64> {
    match &e.kind {
        ExprKind::Number(v) => Some(*v),
        ExprKind::Unary(UnaryOp::Neg, x) => constant(x).map(|v| -v),
        ExprKind::Paren(x) => constant(x),
        _ => None,
    }
}

fn range(e: &ast::Expr) -> Option<Range> {
    match &e.kind {
        ExprKind::Learn { init, lo, hi } => Some(Range {
            lo: constant(lo)?,
            hi: constant(hi)?,
            init: constant(init)?,
        }),
        _ => constant(e).map(|v| Range {
            lo: v,
            hi: v,
            init: v,
        }),
    }
}

fn point_text(p: &ast::PointRef) -> String {
    match &p.point {
        Some(pt) => format!("{}.{}", p.node.name, pt.name),
        None => p.node.name.clone(),
    }
}

impl Facts {
    /// Read the facts of `source`; `None` when it does not parse.
    pub fn of(source: &str) -> Option<Facts> {
        let file = syntax::parse(source);
        if !file.errors.is_empty() {
            return None;
        }
        let mut f = Facts::default();
        for item in &file.items {
            match item {
                Item::Port(p) => f.ports.push(p.name.name.clone()),
                Item::Start(s) => f.events.push(Event {
                    name: s.name.name.clone(),
                    kind: EventKind::Start,
                    predicted: false,
                }),
                Item::Event(e) | Item::End(e) => f.events.push(Event {
                    name: e.name.name.clone(),
                    kind: match item {
                        Item::End(_) => EventKind::End,
                        _ => EventKind::Event,
                    },
                    predicted: false,
                }),
                Item::Control(c) if c.primitive.name == "bell" => {
                    let arg = |name: &str| {
                        c.args
                            .iter()
                            .find(|a| a.name.name == name)
                            .and_then(|a| range(&a.value))
                    };
                    f.nodes.push(Node {
                        name: c.name.name.clone(),
                        port: c.port.name.clone(),
                        width_b: arg("width_b"),
                        width_f: arg("width_f"),
                        peak: arg("peak"),
                        span: c.span,
                    });
                    f.graph_end = f.graph_end.max(c.span.end);
                }
                Item::Edge(e) => {
                    f.edges.push(Edge {
                        from: point_text(&e.from),
                        to: point_text(&e.to),
                        to_node: e.to.point.as_ref().map(|_| e.to.node.name.clone()),
                        by: e.by.as_ref().and_then(range),
                        from_span: e.from.span,
                        span: e.span,
                    });
                    let predicted = e.by.is_some() || e.predict.is_some();
                    if e.to.point.is_none() && predicted {
                        for ev in f.events.iter_mut().filter(|v| v.name == e.to.node.name) {
                            ev.predicted = true;
                        }
                    }
                    f.graph_end = f.graph_end.max(e.span.end);
                }
                _ => {}
            }
        }
        Some(f)
    }

    /// The references a new edge may start from: every event but the end, and every
    /// point of every control node.
    pub fn references(&self) -> Vec<String> {
        let events = self
            .events
            .iter()
            .filter(|e| e.kind != EventKind::End)
            .map(|e| e.name.clone());
        let points = self
            .nodes
            .iter()
            .flat_map(|n| ["start", "peak", "end"].map(|p| format!("{}.{p}", n.name)));
        events.chain(points).collect()
    }

    /// The events a lead edge may hang on: predicted ones (EG003).
    pub(crate) fn lead_references(&self) -> Vec<String> {
        self.events
            .iter()
            .filter(|e| e.kind == EventKind::Event && e.predicted)
            .map(|e| e.name.clone())
            .collect()
    }

    /// Whether some edge starts at a point of node `name`.
    pub(crate) fn is_referenced(&self, name: &str) -> bool {
        self.edges
            .iter()
            .any(|e| e.from.split('.').next() == Some(name) && e.from.contains('.'))
    }

    /// Size of the graph: (control nodes, edges).
    pub fn size(&self) -> (usize, usize) {
        (self.nodes.len(), self.edges.len())
    }

    /// The innovation keys of the graph's genes: one per control node (its name) and
    /// one per edge (`FROM->TO`), so that re-anchoring an edge makes a new gene.
    pub fn genes(&self) -> Vec<String> {
        let nodes = self.nodes.iter().map(|n| format!("node {}", n.name));
        let edges = self
            .edges
            .iter()
            .map(|e| format!("edge {}->{}", e.from, e.to));
        nodes.chain(edges).collect()
    }
}
