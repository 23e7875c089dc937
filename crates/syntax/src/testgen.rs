//! A generator of valid `.egraph` files of any size, for benchmarks and tests (the
//! `testing` feature; that they check clean is a test of `egc-check`, which can run them).

use std::fmt::Write;

/// A valid graph with `n_controls` C-nodes: a chain of events, ten C-nodes on each,
/// every parameter learnable.
pub fn graph(n_controls: usize) -> String {
    let n_events = n_controls / 10 + 1;
    let mut s = String::with_capacity(200 * n_controls + 1000);
    // Every event comes at least 0.2 s after the previous one; the chain must fit.
    let duration = 1.0 + 0.2 * n_events as f64 + 1.0;
    let _ = writeln!(
        s,
        "// generated: {n_controls} control nodes\nworld hopper {{\n    dt = 0.001;\n    duration = {duration};\n}}\n"
    );
    // Only the ports some node writes (an unused port is a warning).
    for j in 1..=n_controls.min(3) {
        let _ = writeln!(s, "port u{j} -> J{j};");
    }
    let _ = writeln!(s, "\nstart Es;");
    for e in 1..=n_events {
        let cond = if e % 2 == 1 {
            "contact(L3)"
        } else {
            "!contact()"
        };
        let _ = writeln!(s, "event E{e} when {cond};");
    }
    let _ = writeln!(s, "end Ee \"apex\" when L0.vz <= 0;\n");
    let _ = writeln!(s, "Es -> E1 by 0.3;");
    for e in 2..=n_events {
        let _ = writeln!(s, "E{} -> E{e} by learn 0.25 in [0.2, 0.4];", e - 1);
    }
    let _ = writeln!(s, "E{n_events} -> Ee;\n");
    for c in 0..n_controls {
        let port = c % 3 + 1;
        let ev = c / 10 + 1;
        let _ = writeln!(
            s,
            "control C{c} on u{port} = bell(width_b: learn 0.05 in [0.01, 0.08], width_f: learn 0.05 in [0.01, 0.08], peak: learn 0 in [-60, 60]);"
        );
        if c % 10 == 0 {
            let _ = writeln!(s, "E{ev} -> C{c}.start by learn 0.02 in [0, 0.1];");
        } else if c % 10 == 5 {
            // A lead: the peak before the event, within the previous event's delay.
            let _ = writeln!(s, "E{ev} -> C{c}.peak by learn -0.05 in [-0.1, -0.01];");
        } else {
            let _ = writeln!(
                s,
                "C{}.end -> C{c}.start by learn 0.01 in [0, 0.05];",
                c - 1
            );
        }
    }
    let _ = writeln!(s, "\nmaximize at Ee: 2.5 * height + 2 * (1 + L0.R33)^2;");
    s
}
