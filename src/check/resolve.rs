//! Name resolution: what a node or point name in an edge or in `maximize at` refers to.
//!
//! The node must be declared (EG101); an event is named alone and a control node by one
//! of its points (EG104), which its primitive must have (EG103).

use crate::diag::{Diagnostic, codes};
use crate::graph::{PointId, PointOwner};
use crate::syntax::ast;

use super::suggest::{self, Otherwise};
use super::{Checker, NodeRef};

/// `E1` or `C11.peak` as written.
pub(super) fn ref_text(r: &ast::PointRef) -> String {
    match &r.point {
        Some(p) => format!("{}.{}", r.node.name, p.name),
        None => r.node.name.clone(),
    }
}

impl Checker {
    /// The node a name refers to, or a reported error.
    pub(super) fn node(&mut self, name: &ast::Ident) -> Option<NodeRef> {
        if let Some(&(n, _)) = self.nodes.get(&name.name) {
            return Some(n);
        }
        let help = suggest::help(
            &name.name,
            self.nodes.keys().map(String::as_str),
            Otherwise::Say("declare it with `event`, `start`, `end` or `control`".into()),
        );
        self.push(
            Diagnostic::error(
                codes::UNKNOWN_NODE,
                format!("unknown node `{}`", name.name),
                name.span,
                "not declared",
            )
            .with_help(help),
        );
        None
    }

    /// Resolve `E1` or `C11.peak` to a point.
    pub(super) fn point(&mut self, r: &ast::PointRef) -> Option<PointId> {
        match (self.node(&r.node)?, &r.point) {
            // Declared by a broken statement: its points are unknown, and so is this.
            (NodeRef::Unknown, _) => None,
            (NodeRef::Event(e), None) => Some(self.events[e].point),
            (NodeRef::Event(_), Some(p)) => {
                self.push(
                    Diagnostic::error(
                        codes::POINT_FORM,
                        format!("the event `{}` has no point `{}`", r.node.name, p.name),
                        r.span,
                        "an event is a single point",
                    )
                    .with_help(format!("write just `{}`", r.node.name)),
                );
                None
            }
            (NodeRef::Control(c), None) => {
                let names = self.controls[c].kind.map_or(&[][..], |k| k.point_names());
                let listed =
                    suggest::code_list(names.iter().map(|n| format!("{}.{n}", r.node.name)));
                self.push(
                    Diagnostic::error(
                        codes::POINT_FORM,
                        format!("the control node `{}` is not a point", r.node.name),
                        r.span,
                        "name one of its points",
                    )
                    .with_help(format!("write one of {listed}")),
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
                self.push(
                    Diagnostic::error(
                        codes::UNKNOWN_POINT,
                        format!(
                            "the control node `{}` has no point `{}`",
                            r.node.name, p.name
                        ),
                        p.span,
                        "no such point",
                    )
                    .with_help(help),
                );
                None
            }
        }
    }

    /// The point `r` names, if it names one; nothing is reported.
    pub(super) fn quiet_point(&self, r: &ast::PointRef) -> Option<PointId> {
        match (self.nodes.get(&r.node.name)?.0, &r.point) {
            (NodeRef::Event(e), None) => Some(self.events[e].point),
            (NodeRef::Control(c), Some(p)) => {
                let names = self.controls[c].kind?.point_names();
                let i = names.iter().position(|n| *n == p.name)?;
                Some(self.controls[c].points[i])
            }
            _ => None,
        }
    }

    pub(super) fn event_of(&self, p: PointId) -> Option<usize> {
        match self.points[p].owner {
            PointOwner::Event(e) => Some(e),
            PointOwner::Control { .. } => None,
        }
    }
}
