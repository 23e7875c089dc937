//! Where an edge may go: the structural constraints on each edge, checked as it is
//! lowered (an edge that breaks one is left out of the graph).
//!
//! Constraint 5 (EG005): an event's incoming edge comes from an event. Events cannot be
//! controlled: only their previous event may reference them.
//! Constraint 6 (EG006): a point is the to-point of at most one edge, so its time has
//! one reference.
//!
//! Besides: `predict` only on an edge between two events (EG124), no edge from a point
//! to itself (EG131) and none into the start node (EG136).

use egc_diag::Diagnostic;
use egc_diag::problems::graph::{
    EdgeIntoEvent, EdgeIntoStart, PredictNotEventEdge, SelfEdge, TwoIncomingEdges,
};
use egc_graph::{EventKind, PointId};
use egc_syntax::ast;

use super::lower::Lowering;
use super::resolve::ref_text;

impl Lowering<'_> {
    /// Whether the edge `e` (`name`, between the resolved points `from` and `to`) may
    /// join the graph; if not, the reason is reported.
    pub(super) fn edge_fits(
        &mut self,
        e: &ast::EdgeDecl,
        name: &str,
        from: PointId,
        to: PointId,
        is_ee: bool,
    ) -> bool {
        if let Some(p) = &e.predict
            && !is_ee
        {
            self.sink.push(
                PredictNotEventEdge {
                    edge: name.to_string(),
                    span: p.span,
                }
                .into(),
            );
        }
        let is_back = e.repeat.is_some();
        if from == to && !is_back {
            self.sink.push(
                SelfEdge {
                    edge: name.to_string(),
                    span: e.span,
                }
                .into(),
            );
            return false;
        }
        // Written backwards: reversed, the edge would go from a point already placed
        // into `from`, whose node nothing leads into yet (a control node's points are
        // placed through one of them). The end node too: an edge out of it with none
        // into it is the edge that should have reached it.
        let node = e.from.node.name.as_str();
        // A set lookup, not a scan of the targets: this runs for every edge.
        let reversed = !is_back
            && !self.edge_targets.contains(node)
            && self
                .declared
                .event_of(from)
                .is_none_or(|ev| self.declared.events[ev].kind != EventKind::Start)
            && !self.out.event_reaches(to, from);
        let reverse_help = |why: &str| {
            let by = if e.by.is_some() {
                " (with its `by`)"
            } else {
                ""
            };
            format!(
                "reverse this edge? `{} -> {}`{by}: {why}, and nothing leads into `{}`",
                ref_text(&e.to),
                ref_text(&e.from),
                ref_text(&e.from)
            )
        };
        // The help for a refused edge: how to reverse it, if it looks written backwards.
        let help = |why: &str, otherwise: &str| {
            if reversed {
                reverse_help(why)
            } else {
                otherwise.to_string()
            }
        };
        if let Some(ev) = self.declared.event_of(to) {
            let event = &self.declared.events[ev];
            if event.kind == EventKind::Start {
                let problem = EdgeIntoStart {
                    start: event.name.clone(),
                    edge: name.to_string(),
                    span: e.span,
                    help: help(
                        "the start node has no reference",
                        "the start node occurs when execution starts; it has no reference",
                    ),
                };
                return self.refuse(problem.into(), reversed, from);
            }
            if self.declared.event_of(from).is_none() {
                // Constraint 5.
                let help = help(
                    "an event is placed only by its previous event (Constraint 5)",
                    "events cannot be controlled: connect an event only from its previous event (Constraint 5)",
                );
                let from_text = ref_text(&e.from);
                let problem = EdgeIntoEvent {
                    event: event.name.clone(),
                    from: from_text,
                    span: e.span,
                    help,
                };
                return self.refuse(problem.into(), reversed, from);
            }
        }
        if let Some(first) = self.out.points[to].incoming.filter(|_| !is_back) {
            // Constraint 6.
            let first_span = self.out.edges[first].span;
            let help = if is_ee && self.out.event_reaches(to, from) {
                format!(
                    "this edge leads back to an earlier event, closing a loop: to repeat the lap, write `repeat {name_arrow} ...` (one way into a lap's first event, and one back)",
                    name_arrow = name.replace("->", " -> ")
                )
            } else {
                help(
                    "a point's time has one reference (Constraint 6)",
                    "a point's time has one reference (Constraint 6); remove one edge or chain them",
                )
            };
            let problem = TwoIncomingEdges {
                point: ref_text(&e.to),
                span: e.span,
                first: first_span,
                help,
            };
            return self.refuse(problem.into(), reversed, from);
        }
        true
    }

    /// Reports why an edge cannot join the graph, and returns `false`. An edge that looks
    /// written backwards would have reached `from`: that point counts as reached, so that
    /// it is not reported unreachable as well.
    fn refuse(&mut self, problem: Diagnostic, reversed: bool, from: PointId) -> bool {
        self.sink.push(problem);
        if reversed {
            self.out.excused.push(from);
        }
        false
    }
}
