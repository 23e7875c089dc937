//! Optimiser overhead per generation (ask + tell, sphere as a free objective) at the
//! thesis' size, 40 parameters: what a learning run spends outside the simulator.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use egc::learn::{Bounds, Optimizer, OptimizerKind, OptimizerState, Settings};
use egc_learn::functions::sphere;
use std::hint::black_box;

fn generation(c: &mut Criterion) {
    let n = 40;
    let bounds = Bounds::new(vec![-5.0; n], vec![5.0; n], vec![0.0; n]).expect("valid bounds");
    let settings = Settings::default();
    for kind in OptimizerKind::ALL {
        // Warm the state past generation 0 so the step measured is a steady one.
        let mut warm = OptimizerState::new(kind, &bounds, &settings).expect("valid setup");
        for _ in 0..20 {
            let batch = warm.ask();
            let f: Vec<f64> = batch.iter().map(|x| sphere(x)).collect();
            warm.tell(&f);
        }
        c.bench_function(&format!("{kind} generation, n = {n}"), |b| {
            b.iter_batched(
                || warm.clone(),
                |mut opt| {
                    let batch = opt.ask();
                    let f: Vec<f64> = batch.iter().map(|x| sphere(x)).collect();
                    opt.tell(black_box(&f));
                    opt
                },
                BatchSize::SmallInput,
            );
        });
    }
}

criterion_group!(benches, generation);
criterion_main!(benches);
