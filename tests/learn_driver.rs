//! The driver: histories bit-identical whatever the thread count, and a run
//! checkpointed after generation k and resumed ends exactly like an uninterrupted one.

use egc::learn::{
    Bounds, Budget, GenerationReport, Learner, OptimizerKind, RunObserver, RunResult, Settings,
    run_learner, run_learners, run_many, run_seed,
};
use egc_learn::functions::{ellipsoid, rastrigin};
use std::sync::Mutex;

fn bounds() -> Bounds {
    Bounds::new(vec![-3.0; 8], vec![4.0; 8], vec![1.5; 8]).expect("valid bounds")
}

/// Every number of a result, as bits (so -0.0 and 0.0 differ and no float tolerance
/// can hide a difference).
fn bits(r: &RunResult) -> Vec<u64> {
    let mut v = vec![
        r.run as u64,
        r.seed,
        r.evaluations as u64,
        r.best_fitness.to_bits(),
    ];
    v.extend(r.best_x.iter().map(|x| x.to_bits()));
    for h in &r.history {
        v.extend([
            h.generation as u64,
            h.evaluations as u64,
            h.population_best.to_bits(),
            h.best.to_bits(),
        ]);
    }
    v
}

fn many(kind: OptimizerKind, threads: usize) -> (Vec<RunResult>, Vec<GenerationReport>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    let reports = Mutex::new(Vec::new());
    let settings = Settings {
        seed: 2026,
        ..Settings::default()
    };
    let results = pool.install(|| {
        run_many(
            kind,
            &bounds(),
            &settings,
            Budget::Generations(60),
            4,
            rastrigin,
            |r| reports.lock().expect("no poisoned lock").push(r.clone()),
        )
        .expect("valid setup")
    });
    let mut reports = reports.into_inner().expect("no poisoned lock");
    reports.sort_by_key(|r| (r.run, r.generation));
    (results, reports)
}

#[test]
fn one_and_two_threads_give_identical_histories() {
    for kind in OptimizerKind::ALL {
        let (one, one_reports) = many(kind, 1);
        let (two, two_reports) = many(kind, 2);
        assert_eq!(one.len(), 4);
        for (a, b) in one.iter().zip(&two) {
            assert_eq!(bits(a), bits(b), "{kind} run {}", a.run);
        }
        // the observer saw every generation of every run, with the same batches
        assert_eq!(one_reports.len(), 4 * 61);
        assert_eq!(one_reports, two_reports);
        // runs are independent: different seeds, different histories
        assert_ne!(bits(&one[0])[4..], bits(&one[1])[4..]);
        for (r, result) in one.iter().enumerate() {
            assert_eq!(result.seed, run_seed(2026, r));
        }
    }
}

#[test]
fn run_seeds_are_distinct_and_stable() {
    let seeds: Vec<u64> = (0..1000).map(|r| run_seed(7, r)).collect();
    let mut sorted = seeds.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(sorted.len(), 1000);
    // SplitMix64's first output for state 0 (Steele et al.'s reference value)
    assert_eq!(run_seed(0, 0), 0xE220_A839_7B1D_CDAF);
}

#[test]
fn checkpoint_and_resume_give_the_same_result() {
    let budget = Budget::Generations(120);
    for kind in OptimizerKind::ALL {
        // CMA-ES restarts twice on the way (every 600 evaluations), once after the
        // checkpoint.
        let settings = Settings {
            seed: 99,
            mutation: 0.05,
            restart_every: Some(600),
            ..Settings::default()
        };
        let mut whole = Learner::new(kind, &bounds(), &settings, 3).expect("valid setup");
        let uninterrupted = run_learner(&mut whole, budget, ellipsoid, ());

        // Run to generation 37, checkpoint through JSON from inside the observer,
        // throw the learner away and resume from the text.
        let mut first = Learner::new(kind, &bounds(), &settings, 3).expect("valid setup");
        let mut checkpoint = None;
        run_learner(
            &mut first,
            Budget::Generations(37),
            ellipsoid,
            |report: &GenerationReport, learner: &Learner| {
                if report.generation == 37 {
                    checkpoint = Some(serde_json::to_string(learner).expect("serialisable"));
                }
            },
        );
        drop(first);
        let text = checkpoint.expect("generation 37 was reported");
        let mut resumed: Learner = serde_json::from_str(&text).expect("deserialisable");
        assert_eq!(resumed.history().len(), 38);
        let result = run_learner(&mut resumed, budget, ellipsoid, ());
        assert_eq!(bits(&result), bits(&uninterrupted), "{kind}");
        // and the resumed state serialises to the same text as the uninterrupted one
        assert_eq!(
            serde_json::to_string(&resumed).expect("serialisable"),
            serde_json::to_string(&whole).expect("serialisable"),
        );
    }
}

#[test]
fn checkpoint_between_ask_and_tell_resumes_the_pending_batch() {
    use egc::learn::Optimizer;
    let settings = Settings::default();
    for kind in OptimizerKind::ALL {
        let mut a = egc::learn::OptimizerState::new(kind, &bounds(), &settings).expect("valid");
        for _ in 0..5 {
            let batch = a.ask();
            let f: Vec<f64> = batch.iter().map(|x| ellipsoid(x)).collect();
            a.tell(&f);
        }
        let batch = a.ask();
        let text = serde_json::to_string(&a).expect("serialisable");
        let mut b: egc::learn::OptimizerState = serde_json::from_str(&text).expect("valid");
        assert_eq!(b.ask(), batch, "{kind}: the pending batch survives");
        let f: Vec<f64> = batch.iter().map(|x| ellipsoid(x)).collect();
        a.tell(&f);
        b.tell(&f);
        assert_eq!(a.ask(), b.ask(), "{kind}");
    }
}

#[test]
fn damaged_checkpoints_are_errors_not_panics() {
    let settings = Settings::default();
    for kind in OptimizerKind::ALL {
        let mut learner = Learner::new(kind, &bounds(), &settings, 0).expect("valid setup");
        run_learner(&mut learner, Budget::Generations(3), ellipsoid, ());
        let text = serde_json::to_string(&learner).expect("serialisable");
        assert!(serde_json::from_str::<Learner>(&text[..text.len() / 2]).is_err());
        // shorten every parameter vector in the state by one entry, wherever it is
        let mut value: serde_json::Value = serde_json::from_str(&text).expect("json");
        fn shorten_bounds(v: &mut serde_json::Value) {
            match v {
                serde_json::Value::Object(map) => {
                    if let Some(serde_json::Value::Array(init)) = map.get_mut("init") {
                        init.pop();
                    }
                    map.values_mut().for_each(shorten_bounds);
                }
                serde_json::Value::Array(items) => items.iter_mut().for_each(shorten_bounds),
                _ => {}
            }
        }
        shorten_bounds(&mut value);
        let err = serde_json::from_value::<Learner>(value).expect_err("inconsistent bounds");
        assert!(
            err.to_string().contains("bounds of different lengths"),
            "{kind}: {err}"
        );
    }
    // a population smaller than the parents it is said to draw
    let mut learner =
        Learner::new(OptimizerKind::MggSpx, &bounds(), &settings, 0).expect("valid setup");
    run_learner(&mut learner, Budget::Generations(2), ellipsoid, ());
    let mut value = serde_json::to_value(&learner).expect("serialisable");
    let population = value["optimizer"]["mgg-spx"]["population"]
        .as_array_mut()
        .expect("a population array");
    population.truncate(5);
    let err = serde_json::from_value::<Learner>(value).expect_err("inconsistent population");
    assert!(
        err.to_string().contains("inconsistent optimiser state"),
        "{err}"
    );
}

/// Stops a run once it has made `after` generations, and counts what it saw.
struct StopAfter<'a> {
    after: usize,
    /// Generations seen, ends seen.
    seen: &'a mut (usize, usize),
}

impl RunObserver for StopAfter<'_> {
    fn proceed(&mut self, learner: &Learner) -> bool {
        learner.history().len() < self.after
    }
    fn generation(&mut self, _report: &GenerationReport, _learner: &Learner) {
        self.seen.0 += 1;
    }
    fn end(&mut self, _learner: &Learner) {
        self.seen.1 += 1;
    }
}

#[test]
fn runs_stopped_by_their_observers_continue_to_the_uninterrupted_result() {
    let settings = Settings {
        seed: 5,
        ..Settings::default()
    };
    let budget = Budget::Generations(30);
    let fresh = |kind| -> Vec<Learner> {
        (0..3)
            .map(|r| Learner::new(kind, &bounds(), &settings, r).expect("valid setup"))
            .collect()
    };
    for kind in OptimizerKind::ALL {
        let mut whole = fresh(kind);
        let uninterrupted = run_learners(&mut whole, budget, rastrigin, vec![(); 3]);

        let mut cut = fresh(kind);
        let mut seen = [(0, 0); 3];
        let observers = seen
            .iter_mut()
            .enumerate()
            .map(|(r, seen)| StopAfter {
                after: 5 + 4 * r,
                seen,
            })
            .collect();
        let partial = run_learners(&mut cut, budget, rastrigin, observers);
        for (r, p) in partial.iter().enumerate() {
            assert_eq!(
                p.history.len(),
                5 + 4 * r,
                "{kind}: run {r} stopped where asked"
            );
            assert_eq!(seen[r], (5 + 4 * r, 1), "{kind}: every generation, one end");
        }
        let resumed = run_learners(&mut cut, budget, rastrigin, vec![(); 3]);
        for (a, b) in resumed.iter().zip(&uninterrupted) {
            assert_eq!(bits(a), bits(b), "{kind} run {}", a.run);
        }
    }
    // a run whose budget is already spent makes no generation, and still ends once
    let mut learner =
        Learner::new(OptimizerKind::MggSpx, &bounds(), &settings, 0).expect("valid setup");
    run_learner(&mut learner, Budget::Generations(3), rastrigin, ());
    let mut seen = (0, 0);
    let watch = StopAfter {
        after: usize::MAX,
        seen: &mut seen,
    };
    run_learner(&mut learner, Budget::Generations(3), rastrigin, watch);
    assert_eq!(seen, (0, 1));
}
