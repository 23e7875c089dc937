//! Behaviour of the optimisers on test functions: SPX's moments, MGG's invariants,
//! convergence of MGG, CMA-ES and sep-CMA-ES, bounds, and MGG against random search.

use egc::learn::stats::{mann_whitney_u, median};
use egc::learn::{
    Bounds, Budget, MutationMode, Optimizer, OptimizerKind, OptimizerState, Settings,
    make_optimizer, run,
};
use egc_learn::functions::{rastrigin, rosenbrock, sphere};
use egc_learn::spx::{default_expansion, spx_child};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn cube(n: usize, lo: f64, hi: f64, init: f64) -> Bounds {
    Bounds::new(vec![lo; n], vec![hi; n], vec![init; n]).expect("valid bounds")
}

fn seeded(seed: u64) -> Settings {
    Settings {
        seed,
        ..Settings::default()
    }
}

/// Mean and population covariance (divisor m) of a set of vectors.
fn moments(points: &[Vec<f64>]) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = points[0].len();
    let m = points.len() as f64;
    let mut mean = vec![0.0; n];
    for p in points {
        for i in 0..n {
            mean[i] += p[i] / m;
        }
    }
    let mut cov = vec![vec![0.0; n]; n];
    for p in points {
        for i in 0..n {
            for j in 0..n {
                cov[i][j] += (p[i] - mean[i]) * (p[j] - mean[j]) / m;
            }
        }
    }
    (mean, cov)
}

// SPX with ε = √(m+1) samples uniformly from the expanded simplex, whose mean is the
// parents' centroid and whose covariance is the parents' covariance (divisor m).
// 200,000 children: the standard error of a mean is about sd / 450 and of a
// covariance entry about 0.0032 × the largest variance, so tolerances of 0.01 sd and
// 0.02 × the largest variance are 4-6 standard errors.
#[test]
fn spx_children_have_the_parents_mean_and_covariance() {
    let parents: Vec<Vec<f64>> = vec![
        vec![0.0, 1.0, -2.0],
        vec![3.0, 0.5, 1.0],
        vec![-1.0, 2.0, 0.0],
        vec![1.5, -1.0, 2.5],
        vec![0.5, 0.0, -0.5],
    ];
    let refs: Vec<&[f64]> = parents.iter().map(Vec::as_slice).collect();
    let (g, p_cov) = moments(&parents);
    let max_var = (0..3).map(|i| p_cov[i][i]).fold(0.0, f64::max);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let eps = default_expansion(parents.len());
    assert_eq!(eps, 6f64.sqrt());
    let children: Vec<Vec<f64>> = (0..200_000)
        .map(|_| spx_child(&refs, eps, &mut rng))
        .collect();
    let (c_mean, c_cov) = moments(&children);
    for i in 0..3 {
        let sd = p_cov[i][i].sqrt();
        assert!(
            (c_mean[i] - g[i]).abs() < 0.01 * sd,
            "mean {i}: {} vs {}",
            c_mean[i],
            g[i]
        );
        for j in 0..3 {
            assert!(
                (c_cov[i][j] - p_cov[i][j]).abs() < 0.02 * max_var,
                "cov {i}{j}: {} vs {}",
                c_cov[i][j],
                p_cov[i][j]
            );
        }
    }
    // Without expansion the children are squeezed to 1/(m+1) of the parents'
    // covariance: the moments above really depend on ε.
    let squeezed: Vec<Vec<f64>> = (0..20_000)
        .map(|_| spx_child(&refs, 1.0, &mut rng))
        .collect();
    let (_, s_cov) = moments(&squeezed);
    for i in 0..3 {
        let ratio = s_cov[i][i] / p_cov[i][i];
        assert!((ratio - 1.0 / 6.0).abs() < 0.02, "ratio {ratio}");
    }
}

#[test]
fn every_candidate_stays_inside_the_bounds() {
    // The objective pulls towards a corner outside the initial spread, and narrow
    // bounds make SPX's expanded simplex and CMA-ES' samples cross them often.
    let bounds = Bounds::new(
        vec![-1.0, 0.0, 2.0, -0.5, 5.0],
        vec![1.0, 0.1, 2.0, 0.5, 9.0],
        vec![0.9, 0.05, 2.0, 0.0, 8.9],
    )
    .expect("valid bounds");
    let pull = |x: &[f64]| x.iter().sum::<f64>();
    for kind in OptimizerKind::ALL {
        for mode in [MutationMode::Individual, MutationMode::Gene] {
            let settings = Settings {
                mutation: 0.3,
                mutation_mode: mode,
                ..seeded(3)
            };
            let mut opt = make_optimizer(kind, &bounds, &settings).expect("valid setup");
            for _ in 0..150 {
                let batch = opt.ask();
                for x in &batch {
                    assert!(bounds.contains(x), "{kind}: {x:?} outside the bounds");
                }
                let f: Vec<f64> = batch.iter().map(|x| pull(x)).collect();
                opt.tell(&f);
            }
            if kind != OptimizerKind::Random {
                // the pull reaches the upper bounds: the bounds were really tested
                let (best, _) = opt.best().expect("evaluated");
                assert!(best[0] > 0.99 && best[4] > 8.99, "{kind}: {best:?}");
            }
        }
    }
}

#[test]
fn mgg_keeps_its_population_size_and_never_loses_the_best() {
    let bounds = cube(6, -5.12, 5.12, 2.0);
    for mode in [MutationMode::Individual, MutationMode::Gene] {
        let settings = Settings {
            mutation_mode: mode,
            mutation: 0.05,
            ..seeded(11)
        };
        let mut opt =
            OptimizerState::new(OptimizerKind::MggSpx, &bounds, &settings).expect("valid setup");
        let mut seen_best = f64::NEG_INFINITY;
        let mut previous_population_best = f64::NEG_INFINITY;
        for generation in 0..300 {
            let batch = opt.ask();
            assert_eq!(batch.len(), if generation == 0 { 20 } else { 8 });
            let f: Vec<f64> = batch.iter().map(|x| rastrigin(x)).collect();
            seen_best = f.iter().copied().fold(seen_best, f64::max);
            opt.tell(&f);
            let OptimizerState::MggSpx(mgg) = &opt else {
                panic!("an MGG state");
            };
            assert_eq!(mgg.population().len(), 20);
            assert_eq!(mgg.fitness().len(), 20);
            // the population holds the best individual ever evaluated
            assert_eq!(opt.population_best(), seen_best);
            assert_eq!(opt.best().map(|(_, f)| f), Some(seen_best));
            assert!(opt.population_best() >= previous_population_best);
            previous_population_best = opt.population_best();
            // and each stored fitness is that of its individual
            for (x, &fx) in mgg.population().iter().zip(mgg.fitness()) {
                assert_eq!(rastrigin(x), fx);
            }
        }
        assert_eq!(opt.evaluations(), 20 + 299 * 8);
    }
}

// With the thesis' sizes (20 individuals, 8 children) MGG stalls on a 10-dimensional
// sphere between 1e-1 and 1e1 (docs/optimizers.md): the population's affine hull
// collapses before it reaches the optimum. Five times the population and 20 children
// per generation converge; the optimum also lies outside the initial spread
// (INIT 3 ± 2.5), so SPX's expansion has to carry the population there.
#[test]
fn mgg_solves_the_10d_sphere_within_20000_evaluations() {
    let bounds = cube(10, -5.0, 5.0, 3.0);
    for seed in [1, 2, 3] {
        let settings = Settings {
            population: 100,
            children: 20,
            ..seeded(seed)
        };
        let result = run(
            OptimizerKind::MggSpx,
            &bounds,
            &settings,
            Budget::Evaluations(20_000),
            sphere,
            |_| {},
        )
        .expect("valid setup");
        assert!(result.evaluations <= 20_000);
        assert!(
            -result.best_fitness < 1e-3,
            "seed {seed}: sphere {}",
            -result.best_fitness
        );
    }
}

#[test]
fn mgg_beats_random_search_on_rosenbrock() {
    // The thesis' budget: 400 generations = 3,220 evaluations; 11 runs each.
    let bounds = cube(10, -2.048, 2.048, 0.0);
    let finals = |kind| -> Vec<f64> {
        (0..11)
            .map(|seed| {
                run(
                    kind,
                    &bounds,
                    &seeded(seed),
                    Budget::Generations(400),
                    rosenbrock,
                    |_| {},
                )
                .expect("valid setup")
                .best_fitness
            })
            .collect()
    };
    let mgg = finals(OptimizerKind::MggSpx);
    let random = finals(OptimizerKind::Random);
    assert!(
        median(&mgg) > median(&random),
        "medians {} {}",
        median(&mgg),
        median(&random)
    );
    let test = mann_whitney_u(&mgg, &random).expect("non-empty samples");
    assert!(test.p_value < 0.01, "{test:?}");
}

fn cma_reaches(kind: OptimizerKind, budget: usize) {
    let bounds = cube(10, -5.0, 5.0, 2.0);
    for seed in 0..5 {
        let mut first_hit = None;
        let result = run(
            kind,
            &bounds,
            &seeded(seed),
            Budget::Evaluations(budget),
            sphere,
            |r| {
                for x in &r.candidates {
                    assert!(bounds.contains(x));
                }
                if first_hit.is_none() && -r.best < 1e-8 {
                    first_hit = Some(r.evaluations);
                }
            },
        )
        .expect("valid setup");
        assert!(
            first_hit.is_some(),
            "{kind} seed {seed}: sphere {} after {} evaluations",
            -result.best_fitness,
            result.evaluations
        );
    }
}

#[test]
fn cma_es_solves_the_10d_sphere_within_3000_evaluations() {
    cma_reaches(OptimizerKind::CmaEs, 3_000);
}

#[test]
fn sep_cma_es_solves_the_10d_sphere_within_3000_evaluations() {
    cma_reaches(OptimizerKind::SepCmaEs, 3_000);
}

#[test]
fn cma_es_finds_an_optimum_on_the_bound() {
    // maximise Σ x on [0, 1]^5 (optimum at the corner): mirroring lets the mean sit
    // on the bound
    let bounds = cube(5, 0.0, 1.0, 0.5);
    for kind in [OptimizerKind::CmaEs, OptimizerKind::SepCmaEs] {
        let r = run(
            kind,
            &bounds,
            &seeded(4),
            Budget::Evaluations(2_000),
            |x: &[f64]| x.iter().sum::<f64>(),
            |_| {},
        )
        .expect("valid setup");
        assert!(r.best_fitness > 5.0 - 1e-6, "{kind}: {}", r.best_fitness);
    }
}

#[test]
fn failed_evaluations_rank_below_every_real_one() {
    // Half the box fails (NaN or -inf): the optimisers still find the best real value.
    let bounds = cube(4, -3.0, 3.0, 1.0);
    let objective = |x: &[f64]| {
        if x[0] < 0.2 {
            if x[1] < 0.0 {
                f64::NAN
            } else {
                f64::NEG_INFINITY
            }
        } else {
            sphere(&[x[0] - 0.2, x[1], x[2], x[3]])
        }
    };
    for kind in [
        OptimizerKind::MggSpx,
        OptimizerKind::CmaEs,
        OptimizerKind::SepCmaEs,
    ] {
        let r = run(
            kind,
            &bounds,
            &seeded(5),
            Budget::Evaluations(6_000),
            objective,
            |_| {},
        )
        .expect("valid setup");
        assert!(
            r.best_fitness.is_finite() && r.best_fitness > -1e-2,
            "{kind}: {r:?}"
        );
        assert!(r.best_x[0] >= 0.2);
    }
}

#[test]
fn budgets_are_counted_as_specified() {
    let bounds = cube(40, -1.0, 1.0, 0.0);
    let r = run(
        OptimizerKind::MggSpx,
        &bounds,
        &seeded(0),
        Budget::Generations(400),
        sphere,
        |_| {},
    )
    .expect("valid setup");
    assert_eq!(r.evaluations, 3_220);
    assert_eq!(r.history.len(), 401);
    assert_eq!(r.history[0].evaluations, 20);
    assert_eq!(r.history[400].generation, 400);
    // CMA-ES with λ = 4 + ⌊3 ln 40⌋ = 15 never overshoots an evaluation budget
    let r = run(
        OptimizerKind::CmaEs,
        &bounds,
        &seeded(0),
        Budget::Evaluations(3_220),
        sphere,
        |_| {},
    )
    .expect("valid setup");
    assert_eq!(r.evaluations, 3_220 / 15 * 15);
}

#[test]
fn bad_setups_are_errors_not_panics() {
    assert!(Bounds::new(vec![], vec![], vec![]).is_err());
    assert!(Bounds::new(vec![0.0], vec![1.0, 2.0], vec![0.5]).is_err());
    assert!(Bounds::new(vec![1.0], vec![0.0], vec![0.5]).is_err());
    assert!(Bounds::new(vec![0.0], vec![1.0], vec![2.0]).is_err());
    assert!(Bounds::new(vec![0.0], vec![f64::INFINITY], vec![0.0]).is_err());
    let fixed = Bounds::new(vec![1.0, 2.0], vec![1.0, 2.0], vec![1.0, 2.0]).expect("valid");
    assert!(make_optimizer(OptimizerKind::CmaEs, &fixed, &Settings::default()).is_err());
    // MGG copes with fixed parameters
    let mut mgg =
        make_optimizer(OptimizerKind::MggSpx, &fixed, &Settings::default()).expect("valid");
    assert!(mgg.ask().iter().all(|x| x == &vec![1.0, 2.0]));
    let bounds = cube(3, 0.0, 1.0, 0.5);
    for bad in [
        Settings {
            parents: 1,
            ..Settings::default()
        },
        Settings {
            population: 5,
            ..Settings::default()
        },
        Settings {
            mutation: 1.5,
            ..Settings::default()
        },
        Settings {
            init_spread: 0.0,
            ..Settings::default()
        },
    ] {
        assert!(make_optimizer(OptimizerKind::MggSpx, &bounds, &bad).is_err());
    }
    let bad_lambda = Settings {
        lambda: Some(1),
        ..Settings::default()
    };
    assert!(make_optimizer(OptimizerKind::SepCmaEs, &bounds, &bad_lambda).is_err());
    // wrong-length tells count missing entries as failures instead of panicking
    let mut opt =
        make_optimizer(OptimizerKind::CmaEs, &bounds, &Settings::default()).expect("valid setup");
    let n = opt.ask().len();
    opt.tell(&[1.0]);
    assert_eq!(opt.evaluations(), n);
    opt.tell(&[1.0, 2.0]); // no pending batch: ignored
    assert_eq!(opt.evaluations(), n);
}

#[test]
fn optimizer_names_parse() {
    for kind in OptimizerKind::ALL {
        assert_eq!(kind.name().parse::<OptimizerKind>(), Ok(kind));
    }
    assert_eq!("CMAES".parse::<OptimizerKind>(), Ok(OptimizerKind::CmaEs));
    let err = "mgg-sp".parse::<OptimizerKind>().expect_err("unknown name");
    assert_eq!(
        err.to_string(),
        "unknown optimiser `mgg-sp` (did you mean `mgg-spx`?)"
    );
    assert_eq!("gene".parse::<MutationMode>(), Ok(MutationMode::Gene));
    assert!("genes!".parse::<MutationMode>().is_err());
}

#[test]
fn a_restart_starts_the_distribution_again_and_keeps_the_best() {
    let bounds = cube(6, -5.0, 5.0, 2.0);
    let settings = Settings {
        restart_every: Some(300),
        ..seeded(3)
    };
    let mut cma = make_optimizer(OptimizerKind::CmaEs, &bounds, &settings).expect("valid");
    let lambda = cma.batch_size();
    let first = cma.ask();
    let mut best_before = f64::NEG_INFINITY;
    while cma.evaluations() + lambda <= 300 {
        let batch = cma.ask();
        let f: Vec<f64> = batch.iter().map(|x| sphere(x)).collect();
        cma.tell(&f);
        best_before = best_before.max(cma.best().expect("told").1);
    }
    // The search has contracted towards the optimum at 0, away from INIT = 2.
    let OptimizerState::Cma(c) = cma.state() else {
        panic!("a CMA-ES state")
    };
    assert!(
        c.sigma() < 0.1 && c.mean().iter().all(|m| m.abs() < 1.0),
        "{c:?}"
    );
    // The batch that crosses 300 evaluations ends the search.
    let batch = cma.ask();
    let f: Vec<f64> = batch.iter().map(|x| sphere(x)).collect();
    cma.tell(&f);
    let OptimizerState::Cma(c) = cma.state() else {
        panic!("a CMA-ES state")
    };
    assert_eq!(c.sigma(), 0.25);
    assert!(
        c.mean().iter().all(|&m| (m - 2.0).abs() < 1e-12),
        "{:?}",
        c.mean()
    );
    assert!(cma.best().expect("kept").1 >= best_before);
    // The next search samples around INIT again, with a fresh random draw.
    let next = cma.ask();
    assert_ne!(next, first);
    let spread = next.iter().map(|x| (x[0] - 2.0).abs()).fold(0.0, f64::max);
    assert!(spread > 0.5, "{spread}");
}

#[test]
fn restarts_find_the_global_optimum_more_often_on_rastrigin() {
    // A multimodal test: of 12 seeds, runs of 4 searches x 1,500 reach a better median
    // than single searches of 6,000 evaluations.
    let bounds = cube(5, -5.12, 5.12, 3.0);
    let finals = |restart_every: Option<usize>| -> Vec<f64> {
        (0..12)
            .map(|seed| {
                let settings = Settings {
                    restart_every,
                    ..seeded(seed)
                };
                run(
                    OptimizerKind::CmaEs,
                    &bounds,
                    &settings,
                    Budget::Evaluations(6_000),
                    rastrigin,
                    |_| {},
                )
                .expect("valid setup")
                .best_fitness
            })
            .collect()
    };
    let single = finals(None);
    let restarted = finals(Some(1_500));
    assert!(
        median(&restarted) > median(&single),
        "restarts {restarted:?} against one search {single:?}"
    );
}
