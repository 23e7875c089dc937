//! The cost of a dispatcher step depends on the waiting/active elements, not on the
//! size of the graph: the same script on graphs of 12 and 1,200 C-nodes does the same
//! work at every step.

use egc::exec::Dispatcher;
use egc::exec::testing::{GraphBuilder, ScriptedPlant, drive};
use egc::graph::{EventGraph, Expr};
use egc::sim::Signal;

/// 12 C-nodes on Es/E1/E2 (thesis Fig. 5.2 layout: lead, brace, push, balance), plus
/// `extra` nodes hanging from an event behind two unpredicted events that never occur.
fn graph(extra: usize) -> EventGraph {
    let mut b = GraphBuilder::new();
    let ports: Vec<_> = (1..=3).map(|j| b.port(&format!("u{j}"), j)).collect();
    let e1 = b.event("E1", Expr::Contact(Some(3)));
    let e2 = b.event("E2", Expr::Not(Box::new(Expr::Contact(None))));
    let e3 = b.event("E3", Expr::Contact(Some(0)));
    let e4 = b.event("E4", Expr::Contact(Some(1)));
    let ee = b.end("Ee", Expr::Contact(Some(2)));
    b.ee(
        b.start(),
        e1,
        Some(Expr::Const(0.1)),
        Some(Expr::Signal(Signal::Clearance)),
    );
    b.ee(e1, e2, Some(Expr::Const(0.2)), None);
    b.ee(e2, e3, None, None);
    b.ee(e3, e4, None, None);
    b.ee(e4, ee, None, None);
    let c = |x: f64| Expr::Const(x);
    for (j, &u) in ports.iter().enumerate() {
        let lead = b.bell(&format!("C{}1", j + 1), u, c(0.1), c(0.1), c(5.0));
        b.edge(b.ev(e1), b.cp(lead, 1), -0.1);
        let brace = b.bell(&format!("C{}2", j + 1), u, c(0.05), c(0.05), c(3.0));
        b.edge(b.ev(e1), b.cp(brace, 0), 0.01);
        let push = b.bell(&format!("C{}3", j + 1), u, c(0.05), c(0.1), c(-2.0));
        b.edge(b.cp(brace, 2), b.cp(push, 0), 0.02);
        let balance = b.bell(&format!("C{}4", j + 1), u, c(0.1), c(0.1), c(1.0));
        b.edge(b.ev(e2), b.cp(balance, 0), 0.05);
    }
    for i in 0..extra {
        let u = ports[i % 3];
        let x = b.bell(&format!("X{i}"), u, c(0.1), c(0.1), c(1.0));
        b.edge(b.ev(e4), b.cp(x, 0), 0.01 * (i % 50) as f64);
    }
    b.build()
}

fn plant() -> ScriptedPlant {
    ScriptedPlant::new()
        .contact_between(3, 0.52, 0.8)
        .signal(Signal::Clearance, |t| (0.4 - t).max(0.01))
}

fn work_per_step(g: &EventGraph) -> (Vec<usize>, Vec<(usize, f64)>) {
    let mut plant = plant();
    let mut d = Dispatcher::new(g, &[], &plant);
    let mut work = Vec::new();
    drive(&mut d, &mut plant, 0.001, 1.5, |d| {
        work.push(d.last_step_work())
    });
    let points = d.occurred_points().to_vec();
    (work, points)
}

#[test]
fn step_work_is_independent_of_graph_size() {
    let small = graph(0);
    let large = graph(1188);
    assert_eq!(small.controls.len(), 12);
    assert_eq!(large.controls.len(), 1200);
    let (w_small, p_small) = work_per_step(&small);
    let (w_large, p_large) = work_per_step(&large);
    // Same schedule (the extra nodes never come into play)...
    assert_eq!(p_small, p_large);
    assert_eq!(p_small.len(), 36, "all 12 nodes ran");
    // ...and the same work at every one of the 1,501 steps.
    assert_eq!(w_small.len(), 1501);
    assert_eq!(w_small, w_large);
    // The work is bounded by the sets, far below the graph's size.
    let max = w_small.iter().copied().max().unwrap_or(0);
    assert!(max > 0 && max < 200, "max work per step {max}");
}
