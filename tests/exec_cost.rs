//! The cost of a dispatcher step depends on the waiting/active elements, not on the
//! size of the graph: the same script on graphs of 12 and 1,200 C-nodes does the same
//! work at every step.

use egc::exec::Dispatcher;
use egc::graph::EventGraph;
use egc_exec::testing::{ScriptedPlant, drive, sized_graph as graph, sized_graph_plant};

fn plant() -> ScriptedPlant {
    sized_graph_plant()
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
