//! Rewriting a source file with new values for its `learn` parameters.

/// The source with each parameter's INIT replaced by a new value (for `best.egraph`).
/// `spans[i]` is parameter i's INIT span; values print in Rust's shortest round-trip form.
pub fn with_values(source: &str, spans: &[crate::syntax::ast::Span], values: &[f64]) -> String {
    let mut order: Vec<usize> = (0..spans.len().min(values.len())).collect();
    order.sort_by_key(|&i| spans[i].start);
    let mut out = String::with_capacity(source.len() + 16 * order.len());
    let mut at = 0;
    for i in order {
        let s = spans[i];
        out.push_str(&source[at..s.start]);
        let v = if values[i] == 0.0 { 0.0 } else { values[i] };
        out.push_str(&format!("{v}"));
        at = s.end;
    }
    out.push_str(&source[at..]);
    out
}
