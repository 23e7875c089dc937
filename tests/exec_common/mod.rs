//! What the dispatcher's schedule tests share: the instant a time falls on, and the bell
//! written out independently of the one the dispatcher evaluates.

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
