//! How the dispatcher reports what only execution shows (EX001, EX002, EX007, and
//! EG003 again), and what stands in for a value that is not a number.

use crate::problems::{NanMetric, PredictionNotPositive};
use crate::report::{RuntimeDiagnostic, edge_name};
use egc_diag::problem::RunProblem;
use egc_graph::{EdgeId, EventGraph, State};

use super::Dispatcher;

impl Dispatcher<'_> {
    pub(super) fn report<P: RunProblem>(&mut self, subject: String, problem: P) {
        self.diagnostics
            .push(RuntimeDiagnostic::new(self.now, subject, problem));
    }

    /// A metric value that is not a number is replaced by the edge's est-metric (0 if
    /// that is not usable either), and reported.
    /// m0 of edge `e` evaluated on `state` as its from-point occurs (eq. A.1), checked
    /// (EX001) and kept as `r0[e]`.
    pub(super) fn start_metric<S: State + ?Sized>(&mut self, e: EdgeId, state: &S) -> f64 {
        let g = self.graph;
        let r0 = self.value(&g.edges[e].m0, state);
        let r0 = self.checked_metric(e, r0);
        self.r0[e] = r0;
        r0
    }

    pub(super) fn checked_metric(&mut self, e: EdgeId, v: f64) -> f64 {
        let est = self.est_metric[e].unwrap_or(0.0);
        self.finite_or(v, est, |g| edge_name(g, e), || NanMetric { value: v, est })
    }

    /// `v` if it is a number; else `fallback`, reported as `problem` for the point,
    /// edge or argument `subject` names.
    pub(super) fn finite_or<P: RunProblem>(
        &mut self,
        v: f64,
        fallback: f64,
        subject: impl FnOnce(&EventGraph) -> String,
        problem: impl FnOnce() -> P,
    ) -> f64 {
        if v.is_finite() {
            return v;
        }
        let subject = subject(self.graph);
        self.report(subject, problem());
        fallback
    }

    /// Constraint 3 at run time, once per edge and execution: the prediction is ignored.
    pub(super) fn report_bad_prediction(&mut self, e: EdgeId, metric: f64) {
        if self.prediction_reported[e] {
            return;
        }
        self.prediction_reported[e] = true;
        let name = edge_name(self.graph, e);
        self.report(name, PredictionNotPositive { metric });
    }

    /// After an ignored prediction at the reference's occurrence: the est-metric if it
    /// is positive, else no estimate (dependants wait for the event).
    pub(super) fn fallback_prediction(&self, e: EdgeId, t1: f64) -> Option<f64> {
        self.est_metric[e]
            .filter(|m| m.is_finite() && *m > 0.0)
            .map(|m| t1 + m)
    }
}
