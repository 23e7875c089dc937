//! The problems only a run shows (the EX codes, and constraints 3 and 7 found again at
//! run time), each declared once with its code and its sentence ([`run_problems!`]).
//! The dispatcher and the episode build them by name; [`RuntimeDiagnostic::new`]
//! stamps one with the instant and the point or edge it concerns.
//!
//! [`RuntimeDiagnostic::new`]: crate::report::RuntimeDiagnostic::new

use egc_diag::run_problems;
use egc_sim::compact;

run_problems! {
    /// Constraint 3 at run time: the prediction is ignored.
    struct PredictionNotPositive { metric: f64 } = warning(EE_METRIC_NOT_POSITIVE)
        message("the event prediction is not positive ({metric:.6} s after the reference); \
                 it is ignored");

    /// Constraint 7 at run time: `point`, mapped at `when`, comes before `previous`, the
    /// previous event of the event it hangs from, which occurred at `at` (`None`: not
    /// yet).
    struct BeforePrevious { point: String, when: Option<f64>, previous: String, at: Option<f64> }
        = warning(BEFORE_PREVIOUS_EVENT)
        message("{}", match at {
            Some(at) => format!(
                "`{point}` is mapped at {}, before its root's previous event `{previous}` \
                 ({at:.6} s); it occurs at once",
                when.map_or("an unknown time".to_string(), |t| format!("{t:.6} s"))
            ),
            None => format!(
                "`{point}` occurs before its root's previous event `{previous}` has occurred"
            ),
        });

    /// A metric that is not a number, replaced by the est-metric.
    struct NanMetric { value: f64, est: f64 } = warning(NAN_METRIC)
        message("the metric is {value}; its est-metric {est} is used");

    /// An est-metric that is not a number at the start.
    struct NanEstMetric { value: f64 } = warning(NAN_METRIC)
        message("the est-metric is {}; the edge gives no estimate", compact(*value));

    /// A lead's fixed metric that is not a number.
    struct NanLeadMetric { value: f64 } = warning(NAN_METRIC)
        message("the lead metric is {}; 0 is used", compact(*value));

    /// A prediction that is not a number as its edge is called.
    struct NanPrediction { value: f64 } = warning(NAN_METRIC)
        message("the prediction (m) is {}; the est-metric is used", compact(*value));

    /// A prediction that is not a number while its event is awaited.
    struct NanPredictionKept { value: f64 } = warning(NAN_METRIC)
        message("the prediction (m) is {}; the previous prediction is kept", compact(*value));

    /// A width that is not a number as its node starts.
    struct NanWidth { value: f64, estimate: f64 } = warning(NAN_WIDTH)
        message("the width is {}; its estimate {} is used", compact(*value), compact(*estimate));

    /// A width estimate that is not a number at the start.
    struct NanWidthEstimate { value: f64 } = warning(NAN_WIDTH)
        message("the estimated width is {}; 0 is used", compact(*value));

    /// Re-timing that does not settle.
    struct TimingCycle {} = warning(TIMING_CYCLE)
        message("the times of the points depend on each other in a cycle; re-timing stopped");

    /// A parameter vector of the wrong length.
    struct ParamCount { params: usize, given: usize } = warning(PARAM_COUNT)
        message("the graph has {} but {} given; missing ones take their initial values",
                egc_diag::count(*params, "parameter"),
                match given {
                    1 => "1 value was".to_string(),
                    n => format!("{n} values were"),
                });

    /// A control node no edge places.
    struct UnanchoredNode {} = warning(UNANCHORED_NODE)
        message("no point of this node has an incoming edge; it can never be placed on the \
                 time axis");

    /// A joint far past its range.
    struct LimitOverrun { joint: String, past: f64, lo: f64, hi: f64, stiffness: f64 }
        = warning(LIMIT_OVERRUN)
        message("`{joint}.q` is {past:.2} rad past its range [{lo:.3}, {hi:.3}]: its limit \
                 (stiffness {stiffness} Nm/rad) does not hold against the torques");

    /// A primitive's value that is not a number.
    struct NanValue { value: f64 } = error(NAN_VALUE)
        message("the value is {}; the node outputs nothing", compact(*value));

    /// An objective that is not a number.
    struct NanObjective { value: f64 } = error(NAN_OBJECTIVE)
        message("the objective is {}: the run has no score", compact(*value));
}

#[cfg(test)]
mod tests {
    use super::KINDS;
    use egc_diag::{Severity, codes};

    /// Every run-time code has a kind, and a kind's severity is its code's: an error
    /// where the run's result cannot be trusted ([`codes::RUN_ERRORS`]).
    #[test]
    fn every_run_time_code_has_a_kind_of_its_severity() {
        for code in codes::ALL.iter().filter(|c| c.stage == codes::Stage::Run) {
            assert!(KINDS.iter().any(|k| k.code == code.code), "{}", code.code);
        }
        for kind in KINDS {
            let error = codes::RUN_ERRORS.contains(&kind.code);
            let expected = if error {
                Severity::Error
            } else {
                Severity::Warning
            };
            assert_eq!(kind.severity, expected, "{}", kind.name);
        }
    }
}
