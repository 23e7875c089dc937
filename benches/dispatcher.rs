//! Cost of one dispatcher step on graphs of 12 and 1,200 C-nodes with the same elements
//! waiting and active (the step should cost about the same).

use criterion::{Criterion, criterion_group, criterion_main};
use egc::exec::Dispatcher;
use egc_exec::testing::{sized_graph, sized_graph_plant};
use std::hint::black_box;

const DT: f64 = 0.001;

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("dispatcher_step");
    for (label, extra) in [("12_nodes", 0usize), ("1200_nodes", 1188)] {
        let graph = sized_graph(extra);
        // Advance to t = 0.35 s: the landing is being predicted every step (eq. A.9),
        // three lead nodes are active and their peaks wait.
        let mut plant = sized_graph_plant();
        let mut d = Dispatcher::new(&graph, &[], &plant);
        let k_stop = 350usize;
        for k in 0..k_stop {
            plant.t = k as f64 * DT;
            d.step(plant.t, &plant);
        }
        plant.t = k_stop as f64 * DT;
        let sizes = d.set_sizes();
        eprintln!("{label}: (waiting, active nodes, active edges) = {sizes:?}");
        // Repeating the instant t = 0.35 s is a steady state: nothing occurs, the
        // prediction does not move, the outputs are recomputed. (Cloning a fresh
        // dispatcher per iteration would measure cold caches instead of the step.)
        group.bench_function(label, |b| {
            b.iter(|| {
                d.step(black_box(plant.t), &plant);
                black_box(d.port_outputs()[0])
            });
        });
        assert_eq!(d.set_sizes(), sizes, "the repeated instant changed nothing");
    }
    group.finish();
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
