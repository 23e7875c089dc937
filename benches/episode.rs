//! One `simulate` of the shipped example, split into its two halves: the dispatcher
//! (events, predictions, port outputs) and the dynamics (RK4 steps), each replayed
//! alone on the same inputs, so their shares of an episode can be read side by side.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use egc::exec::Dispatcher;
use egc::exec::episode::{EpisodeOptions, run_episode};
use egc::graph::Program;
use egc::sim::Simulator;

fn program(path: &str) -> Program {
    let source = std::fs::read_to_string(path).expect("the example exists");
    egc::check::check_source(&source)
        .program
        .expect("the example checks clean")
}

fn episode(c: &mut Criterion) {
    let p = program("examples/thesis/hop.egraph");
    let params = p.graph.initial_params();
    let full = EpisodeOptions {
        record: true,
        stop_at_objective: false,
    };
    let recorded = run_episode(&p, &params, full).expect("the example runs");
    let steps = recorded.trajectory.len();
    eprintln!(
        "hop.egraph: {steps} steps, {:.3} s simulated",
        recorded.final_time
    );

    let mut g = c.benchmark_group("episode");
    g.bench_function("simulate hop.egraph", |b| {
        b.iter(|| {
            let opts = EpisodeOptions {
                record: false,
                stop_at_objective: false,
            };
            black_box(run_episode(&p, &params, opts).expect("runs"))
        })
    });
    // The dynamics alone: the same torques, step by step.
    let torques: Vec<[f64; 3]> = recorded
        .trajectory
        .iter()
        .map(|s| {
            let mut u = [0.0; 3];
            for (port, v) in p.graph.ports.iter().zip(&s.ports) {
                u[port.joint as usize - 1] += v;
            }
            u
        })
        .collect();
    g.bench_function("dynamics only", |b| {
        b.iter(|| {
            let mut sim = Simulator::new(&p.world).expect("valid world");
            for u in &torques[..steps - 1] {
                sim.step(u).expect("no divergence");
            }
            black_box(sim.time())
        })
    });
    // The dispatcher alone: the same observations, instant by instant.
    g.bench_function("dispatcher only", |b| {
        b.iter(|| {
            let first = &recorded.trajectory[0].obs;
            let mut d = Dispatcher::new(&p.graph, &params, first);
            for s in &recorded.trajectory {
                d.step(s.obs.t, &s.obs);
            }
            black_box(d.port_outputs()[0])
        })
    });
    g.finish();
}

criterion_group!(benches, episode);
criterion_main!(benches);
