//! Event-time prediction from an EE edge's metric (thesis appendix A, eq. A.1-A.9).

/// The predicted time t2 of an EE edge's to-event (eq. A.9 and its special cases).
///
/// `t1` is the time the reference event occurred, `r0` = m0 evaluated then (eq. A.1),
/// `t` the prediction instant and `r` = m evaluated at `t` (eq. A.2): the remaining time
/// from `t` to the event. `None` is an absent part of the metric.
pub fn predict_event_time(t: f64, t1: f64, r0: Option<f64>, r: Option<f64>) -> f64 {
    match (r0, r) {
        // m absent: the constant delay alone, t2 = t1 + r0.
        (r0, None) => t1 + r0.unwrap_or(0.0),
        // m0 = 0: the remaining time alone, t2 = t + r.
        (None, Some(r)) => t + r,
        (Some(r0), Some(r)) => {
            if r0 == 0.0 {
                return t + r;
            }
            // eq. A.6-A.7 with the + root (eq. A.9): the root that equals t1 + r0 + r
            // when the prediction is made at t = t1 (eq. A.8).
            let d = (t - t1 - r0 + r).powi(2) + 4.0 * r0 * r;
            0.5 * ((t + t1 + r0 + r) + d.sqrt())
        }
    }
}

/// The update condition of eq. 4.5 (ε = 5%): true when the change from `t_old` to
/// `t_new` is large enough to be propagated, i.e. when
/// |t_old - t_new| < (ε/2)|t_old + t_new| does NOT hold.
pub fn passes_update_condition(t_old: f64, t_new: f64) -> bool {
    // Written as `>=` would accept NaN differently; keep eq. 4.5's `<` and negate it.
    let within = (t_old - t_new).abs() < 0.5 * EPSILON * (t_old + t_new).abs();
    !within
}

/// ε of eq. 4.5.
pub(crate) const EPSILON: f64 = 0.05;
