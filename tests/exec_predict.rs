//! Event prediction (eq. A.9) against its special cases and a direct numeric solve of
//! eq. A.4-A.5, and the update condition of eq. 4.5.

use egc::exec::{passes_update_condition, predict_event_time};

/// Solve rest = r0 / (t2 - t1) * (t2 - t) + r, t2 = t + rest (eq. A.4-A.5) for t2 > t by
/// bisection on (t2 - t)(t2 - t1) - r0 (t2 - t) - r (t2 - t1) = 0.
fn solve(t: f64, t1: f64, r0: f64, r: f64) -> f64 {
    let g = |t2: f64| (t2 - t) * (t2 - t1) - r0 * (t2 - t) - r * (t2 - t1);
    // g(t) = -r (t - t1) <= 0 for r >= 0, t >= t1; g grows as t2^2.
    let (mut lo, mut hi) = (t, t + r0 + r + 10.0);
    assert!(g(lo) <= 0.0 && g(hi) > 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn eq_a9_matches_a_direct_solve() {
    let mut cases = 0;
    for &t1 in &[0.0, 0.1, 1.3] {
        for &r0 in &[0.05, 0.3, 0.7] {
            for &r in &[0.01, 0.2, 0.5] {
                for &dt in &[0.0, 0.05, 0.2, 0.6] {
                    let t = t1 + dt;
                    let got = predict_event_time(t, t1, Some(r0), Some(r));
                    let want = solve(t, t1, r0, r);
                    assert!(
                        (got - want).abs() < 1e-9,
                        "t={t} t1={t1} r0={r0} r={r}: {got} vs {want}"
                    );
                    // t2 = t + rest, rest > 0: the event is still ahead.
                    assert!(got > t);
                    cases += 1;
                }
            }
        }
    }
    assert_eq!(cases, 108);
}

#[test]
fn eq_a9_special_cases() {
    // At the reference's occurrence, t2 = t1 + r0 + r (eq. A.8 with the + sign).
    for &(t1, r0, r) in &[(0.0, 0.3, 0.2), (0.7, 0.05, 1.1), (2.0, 1.0, 0.0001)] {
        let got = predict_event_time(t1, t1, Some(r0), Some(r));
        assert!((got - (t1 + r0 + r)).abs() < 1e-12);
    }
    // m absent: t2 = t1 + r0 whatever the instant.
    for &t in &[0.2, 0.5, 0.9] {
        assert_eq!(predict_event_time(t, 0.2, Some(0.4), None), 0.2 + 0.4);
    }
    // m0 = 0 (absent or zero): t2 = t + r; the general formula agrees in the limit.
    for &(t, t1, r) in &[(0.5, 0.2, 0.3), (1.0, 0.0, 0.01)] {
        assert_eq!(predict_event_time(t, t1, None, Some(r)), t + r);
        assert_eq!(predict_event_time(t, t1, Some(0.0), Some(r)), t + r);
        let near = predict_event_time(t, t1, Some(1e-12), Some(r));
        assert!((near - (t + r)).abs() < 1e-9);
    }
    // r -> 0 with m present: the general formula tends to t1 + r0 (while t < t1 + r0).
    let near = predict_event_time(0.3, 0.1, Some(0.5), Some(1e-12));
    assert!((near - 0.6).abs() < 1e-9);
}

#[test]
fn update_condition_of_eq_4_5() {
    // Boundary: |a - b| < 0.025 |a + b|.
    assert!(!passes_update_condition(1.0, 1.05)); // 0.05 < 0.05125
    assert!(passes_update_condition(1.0, 1.06)); // 0.06 >= 0.0515
    assert!(!passes_update_condition(2.0, 1.96));
    assert!(passes_update_condition(2.0, 1.89));
    assert!(!passes_update_condition(1.0, 1.0));
}
