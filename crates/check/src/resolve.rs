//! Name resolution: what a node or point name in an edge or in `maximize at` refers to.
//!
//! The node must be declared (EG101); an event is named alone and a control node by one
//! of its points (EG104), which its primitive must have (EG103).
//!
//! Resolving is a question put to the declarations ([`Declared`]), not a stage of its
//! own: lowering asks it of each statement as it lowers it (and the loop analysis of
//! each `until`), so that a statement's problems come together, in source order.

use egc_diag::problems::names::{ControlNotPoint, EventHasNoPoints, UnknownNode, UnknownPoint};
use egc_graph::{PointId, PointOwner};
use egc_syntax::ast;

use egc_diag::Diagnostic;

use super::NodeRef;
use super::declare::Declared;
use super::suggest::{self, Otherwise};

/// `E1` or `C11.peak` as written.
pub(super) fn ref_text(r: &ast::PointRef) -> String {
    match &r.point {
        Some(p) => format!("{}.{}", r.node.name, p.name),
        None => r.node.name.clone(),
    }
}

/// Names resolve against the declarations alone, so resolving is the same in lowering
/// and in the analyses after it.
impl Declared {
    /// The node a name refers to, or a reported error.
    pub(super) fn node(&self, name: &ast::Ident, sink: &mut Vec<Diagnostic>) -> Option<NodeRef> {
        if let Some(&(n, _)) = self.nodes.get(&name.name) {
            return Some(n);
        }
        let help = suggest::help(
            &name.name,
            self.node_names(),
            Otherwise::Say("declare it with `event`, `start`, `end` or `control`".into()),
        );
        sink.push(
            UnknownNode {
                name: name.name.clone(),
                span: name.span,
                help,
            }
            .into(),
        );
        None
    }

    /// Resolve `E1` or `C11.peak` to a point.
    pub(super) fn point(&self, r: &ast::PointRef, sink: &mut Vec<Diagnostic>) -> Option<PointId> {
        match (self.node(&r.node, sink)?, &r.point) {
            // Declared by a broken statement: its points are unknown, and so is this.
            (NodeRef::Unknown, _) => None,
            (NodeRef::Event(e), None) => Some(self.events[e].point),
            (NodeRef::Event(_), Some(p)) => {
                sink.push(
                    EventHasNoPoints {
                        event: r.node.name.clone(),
                        point: p.name.clone(),
                        span: r.span,
                    }
                    .into(),
                );
                None
            }
            (NodeRef::Control(c), None) => {
                let names = self.controls[c].kind.map_or(&[][..], |k| k.point_names());
                let listed =
                    suggest::code_list(names.iter().map(|n| format!("{}.{n}", r.node.name)));
                sink.push(
                    ControlNotPoint {
                        node: r.node.name.clone(),
                        points: listed,
                        span: r.span,
                    }
                    .into(),
                );
                None
            }
            (NodeRef::Control(c), Some(p)) => {
                // An unknown primitive was reported already; its points are unknown.
                let kind = self.controls[c].kind?;
                let names = kind.point_names();
                if let Some(i) = names.iter().position(|n| *n == p.name) {
                    return Some(self.controls[c].points[i]);
                }
                let help = suggest::help(
                    &p.name,
                    names.iter().copied(),
                    Otherwise::List("a `bell` has the points"),
                );
                sink.push(
                    UnknownPoint {
                        node: r.node.name.clone(),
                        point: p.name.clone(),
                        span: p.span,
                        help,
                    }
                    .into(),
                );
                None
            }
        }
    }

    /// The declared node names, in order (so that "did you mean" picks the same one
    /// on every run).
    fn node_names(&self) -> Vec<&str> {
        let mut names: Vec<&str> = self.nodes.keys().map(String::as_str).collect();
        names.sort_unstable();
        names
    }

    /// A point of the node `r` names, or of the node "did you mean" suggests for it,
    /// nothing reported: what an edge end that did not resolve was meant to reach.
    /// Reachability reaches a control node through any of its points, so the first
    /// one stands for a misspelt point.
    pub(super) fn meant_point(&self, r: &ast::PointRef) -> Option<PointId> {
        let node = match self.nodes.get(&r.node.name) {
            Some(&(node, _)) => node,
            None => {
                let meant = suggest::closest(&r.node.name, self.node_names())?;
                self.nodes[meant].0
            }
        };
        match node {
            NodeRef::Event(e) => Some(self.events[e].point),
            NodeRef::Control(c) => self.controls[c].points.first().copied(),
            NodeRef::Unknown => None,
        }
    }

    pub(super) fn event_of(&self, p: PointId) -> Option<usize> {
        match self.points[p].owner {
            PointOwner::Event(e) => Some(e),
            PointOwner::Control { .. } => None,
        }
    }
}
