//! What the start node reaches.
//!
//! Constraint 1 (EG001): every node is reachable from the start node, following edges
//! forward; a control node counts as reached when any of its points is, and then all
//! its points are. A node never reached is never placed on the time axis.
//! Constraint 2 (EG002): the end node is reachable from the start node along events and
//! event edges alone.

use egc_diag::problems::graph::{ControlUnreachable, EndUnreachable, EventUnreachable};
use egc_graph::{EventKind, PointOwner};

use egc_diag::Diagnostic;

use super::Analysis;

/// Constraints 1 and 2.
pub(super) fn check_reachability(a: &Analysis, sink: &mut Vec<Diagnostic>) {
    let (d, l) = (a.declared, a.lowered);
    let Some(start) = d.start else { return };
    let (points, edges) = (&l.points, &l.edges);
    let n = points.len();
    let mut excused = l.excused.clone();
    if l.unknown_target {
        // Any node no edge reaches may be the one the broken edge meant.
        let mut reached = vec![false; n];
        for e in edges {
            reached[e.to] = true;
        }
        let orphans = (0..n).filter(|&p| !reached[p] && p != d.events[start].point);
        excused.extend(orphans);
    }
    // Constraint 2: events and EE edges only.
    let mut ee_seen = vec![false; n];
    let mut stack = vec![d.events[start].point];
    ee_seen[d.events[start].point] = true;
    // The to-point of an edge left out for an error counts as reached (it may well
    // be, once the error is fixed): one error, not one more per node behind it.
    for &p in &excused {
        if d.event_of(p).is_some() && !ee_seen[p] {
            ee_seen[p] = true;
            stack.push(p);
        }
    }
    while let Some(p) = stack.pop() {
        for &e in &points[p].outgoing {
            let to = edges[e].to;
            if edges[e].is_ee && !ee_seen[to] {
                ee_seen[to] = true;
                stack.push(to);
            }
        }
    }
    // Constraint 1: every edge, and every point of a reached C-node.
    let mut seen = vec![false; n];
    let mut node_seen = vec![false; d.controls.len()];
    let mut stack = vec![d.events[start].point];
    seen[d.events[start].point] = true;
    for &p in &excused {
        if !seen[p] {
            seen[p] = true;
            stack.push(p);
        }
    }
    while let Some(p) = stack.pop() {
        if let PointOwner::Control { node, .. } = points[p].owner
            && !node_seen[node]
        {
            node_seen[node] = true;
            for &q in &d.controls[node].points {
                if !seen[q] {
                    seen[q] = true;
                    stack.push(q);
                }
            }
        }
        for &e in &points[p].outgoing {
            let to = edges[e].to;
            if !seen[to] {
                seen[to] = true;
                stack.push(to);
            }
        }
    }
    let mut found = Vec::new();
    let start_name = d.events[start].name.clone();
    for (i, ev) in d.events.iter().enumerate() {
        if Some(i) == d.end && !ee_seen[ev.point] {
            found.push(
                EndUnreachable {
                    end: ev.name.clone(),
                    start: start_name.to_string(),
                    span: ev.name_span,
                }
                .into(),
            );
        } else if !seen[ev.point]
            && (ev.kind == EventKind::Event || Some(i) == d.start || Some(i) == d.end)
        {
            found.push(
                EventUnreachable {
                    event: ev.name.clone(),
                    start: start_name.to_string(),
                    span: ev.name_span,
                }
                .into(),
            );
        }
    }
    for (i, c) in d.controls.iter().enumerate() {
        if c.points.is_empty() || node_seen[i] {
            continue;
        }
        let anchored = c.points.iter().any(|&p| points[p].incoming.is_some());
        let help = if anchored {
            "its reference is not reachable either; connect the chain to an event (Constraint 1)"
                .to_string()
        } else {
            format!(
                "give one of its points a reference, e.g. `E1 -> {}.start by 0.05;` (Constraint 1)",
                c.name
            )
        };
        found.push(
            ControlUnreachable {
                control: c.name.clone(),
                start: start_name.to_string(),
                span: c.name_span,
                help,
            }
            .into(),
        );
    }
    sink.extend(found);
}
