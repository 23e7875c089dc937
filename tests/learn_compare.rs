//! The comparison docs/optimizers.md reports ("Measured"): the four optimisers on 40-dimensional test
//! functions at the thesis' budget (3,220 evaluations, 15 runs, INIT at the centre of
//! the box), and the claims it makes, asserted with a rank-sum test (p < 0.01). `cargo test --release --test learn_compare --
//! --nocapture` prints the table.

use egc::learn::stats::{mann_whitney_u, summary};
use egc::learn::{Bounds, Budget, OptimizerKind, RunResult, Settings, run_many};
use egc_learn::functions::{ellipsoid, rastrigin, rosenbrock, sphere};

const RUNS: usize = 15;
const BUDGET: Budget = Budget::Evaluations(3_220);

type Objective = fn(&[f64]) -> f64;

fn finals(kind: OptimizerKind, bounds: &Bounds, settings: &Settings, f: Objective) -> Vec<f64> {
    run_many(kind, bounds, settings, BUDGET, RUNS, f, |_| {})
        .expect("valid setup")
        .iter()
        .map(|r: &RunResult| -r.best_fitness)
        .collect()
}

#[test]
fn optimisers_on_40_dimensional_test_functions() {
    let problems: [(&str, Objective, f64, f64, f64); 4] = [
        ("sphere", sphere, -5.0, 5.0, 0.0),
        ("ellipsoid", ellipsoid, -5.0, 5.0, 0.0),
        ("rosenbrock", rosenbrock, -2.048, 2.048, 0.0),
        ("rastrigin", rastrigin, -5.12, 5.12, 0.0),
    ];
    let settings = Settings {
        seed: 2006,
        ..Settings::default()
    };
    let wide = Settings {
        expansion: Some(41f64.sqrt()),
        ..settings.clone()
    };
    println!("40-D, 3,220 evaluations, {RUNS} runs: median [q1, q3] of the final minimum");
    for (name, f, lo, hi, init) in problems {
        let bounds = Bounds::new(vec![lo; 40], vec![hi; 40], vec![init; 40]).expect("valid");
        let mgg = finals(OptimizerKind::MggSpx, &bounds, &settings, f);
        let mgg_wide = finals(OptimizerKind::MggSpx, &bounds, &wide, f);
        let cma = finals(OptimizerKind::CmaEs, &bounds, &settings, f);
        let sep = finals(OptimizerKind::SepCmaEs, &bounds, &settings, f);
        let random = finals(OptimizerKind::Random, &bounds, &settings, f);
        for (label, v) in [
            ("mgg-spx", &mgg),
            ("mgg-spx eps=sqrt(n+1)", &mgg_wide),
            ("cma-es", &cma),
            ("sep-cma-es", &sep),
            ("random", &random),
        ] {
            let s = summary(v);
            println!(
                "{name:>10} {label:>22}: {:.3e} [{:.3e}, {:.3e}]",
                s.median, s.q1, s.q3
            );
        }
        // Minimisation values: "x beats y" = x's values are lower, U of x small.
        let beats = |x: &[f64], y: &[f64]| {
            let t = mann_whitney_u(x, y).expect("non-empty samples");
            t.p_value < 0.01 && summary(x).median < summary(y).median
        };
        assert!(beats(&sep, &mgg), "{name}: sep-CMA-ES beats MGG+SPX");
        assert!(beats(&mgg, &random), "{name}: MGG+SPX beats random search");
        assert!(
            beats(&mgg, &mgg_wide),
            "{name}: eps = sqrt(m+1) beats sqrt(n+1)"
        );
    }
}
