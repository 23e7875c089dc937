//! egc on Hopper-v5 against Gymnasium's own `Hopper-v5`: the per-step ctrl of an `egc
//! simulate` run of `examples/mujoco/hopper-v5.egraph` (whose objective is the return
//! less the healthy reward, the one it learns) and of `hopper-v5.learned.egraph` (the
//! whole return), replayed in the env from the same initial state (`set_state`) by
//! tests/mujoco/replay.py, gives the same objective to 1e-6 relative, over the same
//! number of steps.
//!
//! It needs an egc built with the `mujoco` feature and a Python with `gymnasium` and the
//! `mujoco` wheel that egc links (`scripts/mujoco-setup.sh` makes one and names it in
//! `EGC_MUJOCO_PYTHON`). Elsewhere it says that it skipped, and passes.

mod cli_common;

use std::path::PathBuf;
use std::process::Command;

use cli_common::succeeded;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The interpreter with Gymnasium and MuJoCo 3.17.0, or `None` (having said why).
fn python() -> Option<String> {
    let python = std::env::var("EGC_MUJOCO_PYTHON")
        .or_else(|_| std::env::var("EGC_PYTHON"))
        .unwrap_or_else(|_| "python3".into());
    let found = Command::new(&python)
        .args([
            "-c",
            "import gymnasium, mujoco; assert mujoco.__version__ == '3.17.0', mujoco.__version__",
        ])
        .output();
    match found {
        Ok(out) if out.status.success() => Some(python),
        _ => {
            eprintln!(
                "skipped: `{python}` cannot import gymnasium and mujoco 3.17.0 \
                 (scripts/mujoco-setup.sh installs them and names the interpreter in \
                 EGC_MUJOCO_PYTHON)"
            );
            None
        }
    }
}

/// One egc run and its replay: egc's objective and step count, and Gymnasium's sum of the
/// same rewards (`key` of replay.py's output), its step count and whether it terminated.
fn replay(
    python: &str,
    file: &str,
    key: &str,
    extra: &[&str],
) -> ((f64, usize), (f64, usize, bool)) {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let csv = dir.path().join("run.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_egc"))
        .arg("simulate")
        .arg(root().join(file))
        .args(["--format", "json", "--out"])
        .arg(&csv)
        .args(extra)
        .output()
        .expect("egc runs");
    succeeded(&out);
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let ours = summary["objective"].as_f64().expect("an objective");
    let rows = std::fs::read_to_string(&csv)
        .expect("the trajectory")
        .lines()
        .count();
    // The header, the initial state, then one row per control step.
    let steps = rows - 2;
    let out = Command::new(python)
        .arg(root().join("tests/mujoco/replay.py"))
        .arg(&csv)
        .output()
        .expect("python runs");
    succeeded(&out);
    let theirs: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let ret: f64 = theirs[key]
        .as_str()
        .and_then(|s| s.parse().ok())
        .expect("a return");
    let n = theirs["steps"].as_u64().expect("steps") as usize;
    let terminated = theirs["terminated"].as_bool().expect("terminated");
    ((ours, steps), (ret, n, terminated))
}

#[test]
fn the_return_is_gymnasiums_to_1e_6() {
    if !cfg!(feature = "mujoco") {
        eprintln!("skipped: egc is built without the `mujoco` feature (README, \"MuJoCo\")");
        return;
    }
    let Some(python) = python() else {
        return;
    };
    let files = [
        ("examples/mujoco/hopper-v5.egraph", "return_without_healthy"),
        ("examples/mujoco/hopper-v5.learned.egraph", "return"),
    ];
    for (file, key) in files {
        for seed in ["0", "1", "2"] {
            let ((ours, steps), (theirs, n, terminated)) =
                replay(&python, file, key, &["--seed", seed]);
            eprintln!(
                "{file} seed {seed}: egc {ours} over {steps} steps, Gymnasium {theirs} over {n}"
            );
            assert_eq!(
                steps, n,
                "{file} seed {seed}: the runs end at different steps"
            );
            // egc stops at the first unhealthy state, as the env terminates there; a run
            // that did not stop lasted the 1,000 steps of Gymnasium's time limit.
            assert!(terminated || steps == 1000, "{file} seed {seed}");
            let rel = (ours - theirs).abs() / theirs.abs().max(1.0);
            assert!(
                rel <= 1e-6,
                "{file} seed {seed}: egc's return {ours}, Gymnasium's {theirs} ({rel:.1e} relative)"
            );
        }
    }
}
