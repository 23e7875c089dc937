//! The sign of every metric, proved by interval arithmetic over the `learn` bounds and
//! the known ranges of the state ([`super::interval`]).
//!
//! Constraint 3 (EG003): an event edge's metric is positive. Events cannot be controlled,
//! so between two events there is only delay. A lead hanging from an event needs that
//! event predicted (its incoming edge has `by` or `predict`), or it cannot be scheduled
//! before the event happens; this too is EG003.
//! Constraint 4 (EG004): a negative metric (a lead) reads neither the state nor a running
//! aggregate: a lead's to-point comes before its reference, so its metric must be known
//! when execution starts.
//! Constraint 8 (EG008): every metric's sign is known when execution starts, so whether
//! an edge leads or delays is fixed: a `learn` range on one side of zero, a state
//! expression provably >= 0.

use egc_diag::problems::metrics::{
    EventEdgeNotPositive, LeadOnUnpredicted, LeadReadsState, SignNotFixed,
};
use egc_graph::PointOwner;

use egc_diag::Diagnostic;

use super::interval;
use super::{Analysis, fmt_num};

/// What the signs of the metrics say of each edge, by edge index: the timing analysis
/// and the program read it, and it is known only once every metric is lowered.
pub(crate) struct Signs {
    /// The edge is a lead: its metric is negative.
    pub lead: Vec<bool>,
    /// Its metric failed to lower or its sign is wrong: timing below it is not analysed.
    pub broken: Vec<bool>,
}

/// Constraints 3, 4 and 8: the leads, and the edges whose timing is not analysed
/// because their sign is wrong.
pub(super) fn check_signs(a: &Analysis, sink: &mut Vec<Diagnostic>) -> Signs {
    let (edges, points) = (&a.lowered.edges, &a.lowered.points);
    let mut signs = Signs {
        lead: vec![false; edges.len()],
        broken: edges.iter().map(|e| e.broken).collect(),
    };
    let mut found = Vec::new();
    for (i, e) in edges.iter().enumerate() {
        let Some(m0) = &e.m0 else { continue };
        let span = e.by_span.unwrap_or(e.span);
        let r = interval::range(m0, &a.bounds);
        if e.is_ee {
            if r.lo <= 0.0 {
                signs.broken[i] = true;
                found.push(
                    EventEdgeNotPositive {
                        edge: e.name.clone(),
                        never: r.hi <= 0.0,
                        low: fmt_num(r.lo),
                        span,
                        edge_span: e.span,
                    }
                    .into(),
                );
            }
            continue;
        }
        if r.lo >= 0.0 {
            continue; // a delay
        }
        if r.hi <= 0.0 {
            signs.lead[i] = true;
            if !m0.is_state_free() {
                signs.broken[i] = true;
                found.push(
                    LeadReadsState {
                        edge: e.name.clone(),
                        span,
                    }
                    .into(),
                );
            }
            continue;
        }
        signs.broken[i] = true;
        found.push(
            SignNotFixed {
                edge: e.name.clone(),
                state_free: m0.is_state_free(),
                lo: fmt_num(r.lo),
                hi: fmt_num(r.hi),
                span,
            }
            .into(),
        );
    }
    // Constraint 3, second part: a lead needs a prediction of its reference event.
    // An event whose incoming edge had an error may well be predicted once it is
    // fixed: that error is enough.
    let mut excused = vec![false; points.len()];
    for &p in &a.lowered.excused {
        excused[p] = true;
    }
    for (e, _) in edges.iter().zip(&signs.lead).filter(|(_, lead)| **lead) {
        if excused[e.from] {
            continue;
        }
        let PointOwner::Event(ev) = points[e.from].owner else {
            continue;
        };
        let incoming = points[e.from].incoming.map(|i| &edges[i]);
        // A `by` or `predict` that failed to lower was reported; it still predicts.
        let predicted = incoming.is_some_and(|i| i.by_span.is_some() || i.predict_written);
        if !predicted {
            found.push(
                LeadOnUnpredicted {
                    point: points[e.to].name.clone(),
                    event: a.declared.events[ev].name.clone(),
                    span: e.span,
                    incoming: incoming.map(|i| (i.name.clone(), i.span)),
                }
                .into(),
            );
        }
    }
    sink.extend(found);
    signs
}
