//! The dispatcher: executes a compiled EventGraph at every sampling instant and turns it
//! into port outputs (thesis chapter 4, appendices A and C).
//!
//! What the run-time checks do (the run always goes on, nothing panics; the codes are
//! those of [`egc_diag::codes`]):
//! - `EG007` (Constraint 7): a control point mapped before the previous event of the
//!   event it hangs from is reported when it occurs; it occurs at once all the same.
//! - `EG003` (Constraint 3): a non-positive (or not-a-number) event prediction is
//!   reported once per edge and execution and ignored: at the reference's occurrence the
//!   event falls back to its est-metric (no estimate if that is not positive either);
//!   a per-step re-prediction keeps the previous prediction.
//! - `EX001`: a metric that evaluates to NaN or an infinity is replaced by the edge's
//!   est-metric (0 if that is not usable).
//! - `EX002`: a width that evaluates to NaN or an infinity is replaced by its estimate.
//! - `EX003`: re-timing that does not settle (a cycle of dependencies) is stopped.
//! - `EX004`: a parameter vector of the wrong length; missing values take their
//!   initial values.
//! - `EX005`: a control node with no point that can be placed is never placed.
//! - `EX006` (from [`episode::run_episode`], not the dispatcher): a joint more than a quarter
//!   turn past its range, once per joint and run: its limit spring does not hold.
//!
//! Order inside one instant ([`Dispatcher::step`]): the running aggregates (`ever`,
//! `always`, `max_ever`, `min_ever`) take in the state, inner ones first; monitored
//! events whose condition holds occur; the active EE edges re-predict (Edge.CalcRest);
//! waiting control points with t <= now occur, earliest first; the active C-nodes write
//! their outputs. The re-predictions come before the control points so that a point
//! they move into the past occurs at this instant. The aggregates come first so that
//! every expression of the instant, and the objective read at it
//! ([`Dispatcher::evaluate`]), sees the run up to and including this instant; at t = 0
//! each aggregate is its argument's value.
//!
//! Several executions of one graph share their est-metrics through [`Estimates`]:
//! `Dispatcher::with_estimates(graph, params, state, estimates)`, then
//! `dispatcher.into_estimates()` after the run; [`Dispatcher::new`] starts fresh.
//!
//! Reading of eq. 4.5: the ε-hysteresis is applied once, to the re-predicted event's
//! time (Edge.CalcRest); when the change is accepted it propagates to the dependants
//! exactly.

mod dispatcher;
pub mod episode;
mod estimates;
mod index_set;
mod placement;
mod predict;
pub mod problems;
mod report;
mod structure;
/// A graph builder and a scripted plant for the dispatcher's tests and benchmarks: only
/// with the `testing` feature, so that the library does not carry them.
#[cfg(feature = "testing")]
pub mod testing;

pub use dispatcher::Dispatcher;
pub use estimates::Estimates;
pub use predict::{passes_update_condition, predict_event_time};
pub use report::RuntimeDiagnostic;
