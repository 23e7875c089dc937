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

use super::interval;
use super::{Checker, fmt_num};

impl Checker {
    /// Constraints 3, 4 and 8; marks the leads, and the edges whose timing is not
    /// analysed because their sign is wrong.
    pub(super) fn check_signs(&mut self) {
        let bounds = self.param_ranges();
        let mut found = Vec::new();
        for e in &mut self.edges {
            let Some(m0) = &e.m0 else { continue };
            let span = e.by_span.unwrap_or(e.span);
            let r = interval::range(m0, &bounds);
            if e.is_ee {
                if r.lo <= 0.0 {
                    e.broken = true;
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
                e.is_lead = true;
                if !m0.is_state_free() {
                    e.broken = true;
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
            e.broken = true;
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
        let mut excused = vec![false; self.points.len()];
        for &p in &self.excused {
            excused[p] = true;
        }
        for e in &self.edges {
            if !e.is_lead || excused[e.from] {
                continue;
            }
            let PointOwner::Event(ev) = self.points[e.from].owner else {
                continue;
            };
            let incoming = self.points[e.from].incoming.map(|i| &self.edges[i]);
            // A `by` or `predict` that failed to lower was reported; it still predicts.
            let predicted = incoming.is_some_and(|i| i.by_span.is_some() || i.predict_written);
            if !predicted {
                found.push(
                    LeadOnUnpredicted {
                        point: self.points[e.to].name.clone(),
                        event: self.events[ev].name.clone(),
                        span: e.span,
                        incoming: incoming.map(|i| (i.name.clone(), i.span)),
                    }
                    .into(),
                );
            }
        }
        self.diagnostics.extend(found);
    }
}
