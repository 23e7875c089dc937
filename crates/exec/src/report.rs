//! What a running graph reports: the problems only execution can show (EX001..EX006,
//! see `diag::codes`) and the constraints the dispatcher checks again (EG003, EG007).
//! The run always goes on.

use egc_diag::codes;
use egc_diag::problem::RunProblem;
use egc_graph::{ControlId, EdgeId, EventGraph, PointId};

use super::dispatcher::INSTANT_TOLERANCE;
use super::problems::BeforePrevious;

/// A problem found while executing a graph. The run always goes on.
#[derive(Clone, Debug, PartialEq)]
pub struct RuntimeDiagnostic {
    /// `EG003`, `EG007` (the constraints checked at run time) or `EX0nn`.
    pub code: &'static str,
    /// The instant at which it was found [s].
    pub time: f64,
    pub message: String,
    /// The name of the point or edge concerned (`C11.start`, `Es -> E1`).
    pub subject: String,
}

impl RuntimeDiagnostic {
    /// `problem`, found at `time`, about the point or edge `subject` names.
    pub fn new<P: RunProblem>(time: f64, subject: String, problem: P) -> RuntimeDiagnostic {
        RuntimeDiagnostic {
            code: P::CODE,
            time,
            message: problem.message(),
            subject,
        }
    }

    /// Whether the run's result cannot be trusted ([`codes::RUN_ERRORS`]).
    pub fn is_error(&self) -> bool {
        codes::RUN_ERRORS.contains(&self.code)
    }
}

/// An edge as diagnostics name it: `Es -> E1`.
pub(super) fn edge_name(g: &EventGraph, e: EdgeId) -> String {
    let edge = &g.edges[e];
    format!("{} -> {}", g.points[edge.from].name, g.points[edge.to].name)
}

/// A primitive's width as diagnostics name it: `C11.width_b`.
pub(super) fn width_name(g: &EventGraph, c: ControlId, j: usize) -> String {
    let node = &g.controls[c];
    let arg = node
        .primitive
        .kind
        .width_names()
        .get(j)
        .copied()
        .unwrap_or("width");
    format!("{}.{arg}", node.name)
}

/// Constraint 7 at run time (EG007): the problem if the control point `p`, mapped at
/// `scheduled`, comes before `prev`, the previous event of the event it hangs from, which
/// occurred at `prev_at` (`None`: it has not occurred yet).
pub(super) fn before_previous_event(
    g: &EventGraph,
    p: PointId,
    prev: PointId,
    scheduled: Option<f64>,
    prev_at: Option<f64>,
) -> Option<BeforePrevious> {
    let violated = match (scheduled, prev_at) {
        (Some(ts), Some(tb)) => ts < tb - INSTANT_TOLERANCE,
        // The previous event has not even occurred.
        (_, None) => true,
        (None, Some(_)) => false,
    };
    if !violated {
        return None;
    }
    Some(BeforePrevious {
        point: g.points[p].name.clone(),
        when: scheduled,
        previous: g.points[prev].name.clone(),
        at: prev_at,
    })
}
