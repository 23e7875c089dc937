//! What a running graph reports: the problems only execution can show (EX001..EX006,
//! see `diag::codes`) and the constraints the dispatcher checks again (EG003, EG007).
//! The run always goes on.

use egc_diag::codes;
use egc_graph::{ControlId, EdgeId, EventGraph, PointId};

use super::dispatcher::INSTANT_TOLERANCE;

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

/// Constraint 7 at run time (EG007): the message if the control point `p`, mapped at
/// `scheduled`, comes before `prev`, the previous event of the event it hangs from, which
/// occurred at `prev_at` (`None`: it has not occurred yet).
pub(super) fn before_previous_event(
    g: &EventGraph,
    p: PointId,
    prev: PointId,
    scheduled: Option<f64>,
    prev_at: Option<f64>,
) -> Option<String> {
    let violated = match (scheduled, prev_at) {
        (Some(ts), Some(tb)) => ts < tb - INSTANT_TOLERANCE,
        // The previous event has not even occurred.
        (_, None) => true,
        (None, Some(_)) => false,
    };
    if !violated {
        return None;
    }
    let when = scheduled.map_or("an unknown time".to_string(), |t| format!("{t:.6} s"));
    Some(match prev_at {
        Some(tb) => format!(
            "`{}` is mapped at {when}, before its root's previous event `{}` \
             ({tb:.6} s); it occurs at once",
            g.points[p].name, g.points[prev].name
        ),
        None => format!(
            "`{}` occurs before its root's previous event `{}` has occurred",
            g.points[p].name, g.points[prev].name
        ),
    })
}
