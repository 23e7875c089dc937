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

use egc_diag::{Diagnostic, codes};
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
                    let msg = if r.hi <= 0.0 {
                        format!(
                            "the metric of the event edge `{}` is never positive",
                            e.name
                        )
                    } else {
                        format!(
                            "the metric of the event edge `{}` can be zero or negative",
                            e.name
                        )
                    };
                    found.push(
                        Diagnostic::error(codes::EE_METRIC_NOT_POSITIVE, msg, span, format!("can be as low as {}", fmt_num(r.lo)))
                            .with_secondary(e.span, "an edge between two events")
                            .with_help("events cannot be controlled, so between two events there is only delay (Constraint 3): make the metric positive"),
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
                        Diagnostic::error(
                            codes::LEAD_READS_STATE,
                            format!("the negative metric of `{}` reads the state", e.name),
                            span,
                            "a lead that depends on the state",
                        )
                        .with_help("a lead's to-point comes before its reference, so its metric is fixed when execution starts (Constraint 4): use constants and `learn` only"),
                    );
                }
                continue;
            }
            e.broken = true;
            let (msg, help) = if m0.is_state_free() {
                (
                    format!("the metric of `{}` can be negative or positive", e.name),
                    "whether an edge leads or delays is fixed when execution starts (Constraint 8): keep its `learn` range on one side of zero",
                )
            } else {
                (
                    format!("the sign of the metric of `{}` cannot be proved", e.name),
                    "whether an edge leads or delays is fixed when execution starts (Constraint 8): make the metric provably >= 0, e.g. with `abs(..)` or `max(0, ..)`",
                )
            };
            found.push(
                Diagnostic::error(
                    codes::SIGN_NOT_FIXED,
                    msg,
                    span,
                    format!("ranges over [{}, {}]", fmt_num(r.lo), fmt_num(r.hi)),
                )
                .with_help(help),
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
                let mut d = Diagnostic::error(
                    codes::EE_METRIC_NOT_POSITIVE,
                    format!(
                        "`{}` leads the event `{}`, which is not predicted",
                        self.points[e.to].name, self.events[ev].name
                    ),
                    e.span,
                    "a lead from this event",
                );
                d = match incoming {
                    Some(i) => d
                        .with_secondary(i.span, "this edge has neither `by` nor `predict`")
                        .with_help(format!(
                            "give `{}` a prediction so the lead can be scheduled before it happens",
                            i.name
                        )),
                    None => d.with_help(
                        "nothing can happen before the start node; make the metric a delay",
                    ),
                };
                found.push(d);
            }
        }
        self.diagnostics.extend(found);
    }
}
