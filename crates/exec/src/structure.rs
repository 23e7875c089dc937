//! What the dispatcher reads of a graph's structure once, before a run: the parameter
//! vector it evaluates with, the Starting Points (thesis 4.3), the nodes it can never
//! place, and for every control point the previous event of the event it hangs from
//! (Constraint 7 at run time).

use egc_graph::{ControlId, EventGraph, EventId, Expr, PointId, PointOwner, Primitive};

use super::RuntimeDiagnostic;
use crate::problems::ParamCount;

/// The parameter vector for `params` (`graph.params` order): a missing entry takes its
/// initial value, and a vector of the wrong length is reported (EX004).
pub(super) fn parameter_vector(
    g: &EventGraph,
    params: &[f64],
) -> (Vec<f64>, Option<RuntimeDiagnostic>) {
    let mut full: Vec<f64> = g.params.iter().map(|p| p.init).collect();
    for (slot, &v) in full.iter_mut().zip(params) {
        *slot = v;
    }
    let wrong_length = (params.len() != g.params.len()).then(|| {
        let problem = ParamCount {
            params: g.params.len(),
            given: params.len(),
        };
        RuntimeDiagnostic::new(0.0, String::new(), problem)
    });
    // Expressions index the parameter vector; one that does not fit (a malformed
    // graph) must not panic, so pad it.
    let max_param = max_param(g);
    if full.len() < max_param {
        full.resize(max_param, 0.0);
    }
    (full, wrong_length)
}

/// Per control node, `fill` for each of its primitive's widths or values (`len`).
pub(super) fn per_node<T: Clone>(
    g: &EventGraph,
    len: impl Fn(&Primitive) -> usize,
    fill: T,
) -> Vec<Vec<T>> {
    g.controls
        .iter()
        .map(|c| vec![fill.clone(); len(&c.primitive)])
        .collect()
}

/// Per point: whether it is a Starting Point, the first point of a node that waits as
/// soon as its node is opened (neither for its reference nor for a lead's to-point).
pub(super) fn starting_points(g: &EventGraph) -> Vec<bool> {
    let mut starting = vec![false; g.points.len()];
    for node in &g.controls {
        let Some(&first) = node.points.first() else {
            continue;
        };
        let waits_for_reference = g.points[first]
            .incoming
            .is_some_and(|e| !g.edges[e].is_lead);
        let waits_for_lead_target = g.points[first]
            .outgoing
            .iter()
            .any(|&e| g.edges[e].is_lead && g.event_of(g.edges[e].to).is_none());
        starting[first] = !waits_for_reference && !waits_for_lead_target;
    }
    starting
}

/// The control nodes no point of which has an incoming edge: they can never be placed
/// on the time axis (EX005).
pub(super) fn unanchored_nodes(g: &EventGraph) -> impl Iterator<Item = ControlId> + '_ {
    g.controls
        .iter()
        .enumerate()
        .filter(|(_, node)| node.points.iter().all(|&p| g.points[p].incoming.is_none()))
        .map(|(c, _)| c)
}

/// Per point: the point of the previous event of the event a control point hangs from;
/// `None` for events, points rooted at the start node and unrooted ones.
pub(super) fn root_previous(g: &EventGraph) -> Vec<Option<PointId>> {
    root_events(g)
        .into_iter()
        .map(|root| root.and_then(|e| g.incoming_ee(e)).map(|e| g.edges[e].from))
        .collect()
}

/// The event a control point hangs from: up its incoming edge, or through its node's
/// first point that has one. `depth` guards against cyclic graphs.
fn root_event(
    g: &EventGraph,
    p: PointId,
    memo: &mut Vec<Option<Option<EventId>>>,
    depth: usize,
) -> Option<EventId> {
    if let Some(e) = g.event_of(p) {
        return Some(e);
    }
    if let Some(known) = memo[p] {
        return known;
    }
    if depth > 2 * g.points.len() {
        return None;
    }
    // Provisional answer while this point is being resolved (breaks cycles).
    memo[p] = Some(None);
    let root = match g.points[p].incoming {
        Some(e) => root_event(g, g.edges[e].from, memo, depth + 1),
        None => match g.points[p].owner {
            PointOwner::Control { node, .. } => g.controls[node]
                .points
                .iter()
                .find(|&&q| g.points[q].incoming.is_some())
                .and_then(|&q| root_event(g, q, memo, depth + 1)),
            PointOwner::Event(e) => Some(e),
        },
    };
    memo[p] = Some(root);
    root
}

/// Per edge: the loop whose `repeat` edge it is.
pub(super) fn loop_of_edge(g: &EventGraph) -> Vec<Option<usize>> {
    let mut out = vec![None; g.edges.len()];
    for (l, lp) in g.loops.iter().enumerate() {
        if let Some(slot) = out.get_mut(lp.back_edge) {
            *slot = Some(l);
        }
    }
    out
}

/// Per event: the loop it is the head of.
pub(super) fn loop_of_head(g: &EventGraph) -> Vec<Option<usize>> {
    let mut out = vec![None; g.events.len()];
    for (l, lp) in g.loops.iter().enumerate() {
        if let Some(slot) = out.get_mut(lp.head) {
            *slot = Some(l);
        }
    }
    out
}

/// Per event: the loop whose lap it belongs to (the head, and every event its event
/// edges lead to, not along `repeat` edges).
pub(super) fn lap_of_event(g: &EventGraph) -> Vec<Option<usize>> {
    let mut out = vec![None; g.events.len()];
    for (l, lp) in g.loops.iter().enumerate() {
        let mut stack = vec![lp.head];
        while let Some(ev) = stack.pop() {
            if ev >= out.len() || out[ev] == Some(l) {
                continue;
            }
            out[ev] = Some(l);
            for &e in &g.points[g.events[ev].point].outgoing {
                let edge = &g.edges[e];
                if edge.is_ee
                    && !edge.is_back
                    && let Some(next) = g.event_of(edge.to)
                {
                    stack.push(next);
                }
            }
        }
    }
    out
}

/// Per C-node: the loop whose lap its root event belongs to.
pub(super) fn loop_of_node(g: &EventGraph) -> Vec<Option<usize>> {
    if g.loops.is_empty() {
        return vec![None; g.controls.len()];
    }
    let laps = lap_of_event(g);
    let roots = root_events(g);
    g.controls
        .iter()
        .map(|c| {
            c.points
                .iter()
                .find_map(|&p| roots[p])
                .and_then(|ev| laps[ev])
        })
        .collect()
}

/// Per point: the event a control point hangs from (`None` for events and unrooted
/// points).
pub(super) fn root_events(g: &EventGraph) -> Vec<Option<EventId>> {
    let mut memo: Vec<Option<Option<EventId>>> = vec![None; g.points.len()];
    (0..g.points.len())
        .map(|p| {
            if g.event_of(p).is_some() {
                return None;
            }
            root_event(g, p, &mut memo, 0)
        })
        .collect()
}

/// One more than the largest parameter index any expression of the graph reads.
fn max_param(g: &EventGraph) -> usize {
    fn walk(x: &Expr, max: &mut usize) {
        match x {
            Expr::Param(i) => *max = (*max).max(i + 1),
            Expr::Const(_) | Expr::Signal(_) | Expr::Contact(_) => {}
            Expr::Neg(a) | Expr::Not(a) => walk(a, max),
            Expr::Bin(_, a, b) => {
                walk(a, max);
                walk(b, max);
            }
            Expr::Call(_, args) => args.iter().for_each(|a| walk(a, max)),
            Expr::Aggregate { arg, .. } => walk(arg, max),
            Expr::Sampled { index, .. } | Expr::Count { index, .. } => *max = (*max).max(index + 1),
        }
    }
    // The objective may not hold `learn`, but the dispatcher evaluates it too.
    let mut max = 0;
    for x in g.exprs() {
        walk(x, &mut max);
    }
    max
}
