//! What the dispatcher's schedule tests share: the instant a time falls on, and the bell
//! written out independently of the one the dispatcher evaluates; and a file whose run
//! turns a joint far past its range.

#![allow(dead_code)] // Each test file uses its own part.

/// The first instant k*dt >= t (1e-9 s tolerance), found by counting instants.
pub fn instant(t: f64, dt: f64) -> f64 {
    let mut k = 0u64;
    while (k as f64) * dt < t - 1e-9 {
        k += 1;
    }
    k as f64 * dt
}

/// The bell of eq. 5.5, written out independently of `PrimitiveKind::output`.
pub fn bell(t: f64, t1: f64, t2: f64, t3: f64, peak: f64) -> f64 {
    let s = if t < t2 { t2 - t1 } else { t3 - t2 };
    peak * (-(t - t2).powi(2) / (2.0 * s * s)).exp()
}

/// 60 Nm on the hopper's knee for 0.4 s, far beyond what its limit spring holds: the
/// file that shows EX006, and the run the episode's limit report is tested on.
pub const KNEE_PULSE: &str =
    "// 60 Nm on the knee for 0.4 s: its limit spring (0.02 Nm/rad) does not hold.
world hopper { duration = 1.0; }
port u2 -> J2;
start Es;
end Ee when t > 0.9;
Es -> Ee;
control C on u2 = bell(width_b: 0.2, width_f: 0.2, peak: 60);
Es -> C.start by 0.05;
";
