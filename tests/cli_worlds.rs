//! Worlds that vary: `simulate --worlds` on held-out worlds and `learn --worlds`, each
//! held against a second computation of the same thing.

mod cli_common;

use std::path::Path;

use cli_common::{egc, egc_output, read};

/// A short task whose world block carries `spreads`.
fn task(dir: &Path, spreads: &str) -> std::path::PathBuf {
    let source = format!(
        "world hopper {{ duration = 1.0; {spreads} }}\n\
         port u2 -> J2;\n\
         start Es;\n\
         end E1 \"landing\" when contact(L3);\n\
         Es -> E1;\n\
         control C2 on u2 = bell(width_b: 0.05, width_f: 0.05, peak: learn 10 in [-60, 60]);\n\
         Es -> C2.start by learn 0.1 in [0, 0.3];\n\
         maximize at E1: com.z - 0.1 * abs(L0.R13);\n\
         learn {{ optimizer = cmaes; evaluations = 60; runs = 2; }}\n"
    );
    let path = dir.join("task.egraph");
    std::fs::write(&path, source).unwrap();
    path
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = egc().args(args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn held_out_worlds_of_no_spread_are_the_files_own_world() {
    let tmp = tempfile::tempdir().unwrap();
    let file = task(
        tmp.path(),
        "drop_height = 2.5 +/- 0; trampoline.stiffness +/- 0%;",
    );
    let f = file.to_str().unwrap();
    let own = json(&["simulate", f, "--format", "json"]);
    let held = json(&["simulate", f, "--worlds", "3", "--format", "json"]);
    let objective = own["objective"].as_f64().expect("an objective");
    for o in held["outcomes"].as_array().unwrap() {
        assert_eq!(o["objective"].as_f64(), Some(objective), "{o}");
    }
}

#[test]
fn held_out_outcomes_do_not_depend_on_threads_and_count_their_successes() {
    let tmp = tempfile::tempdir().unwrap();
    let file = task(tmp.path(), "drop_height = 2.5 +/- 0.1; L0.mass +/- 10%;");
    let f = file.to_str().unwrap();
    let one = json(&[
        "simulate", f, "--worlds", "8", "--seed", "5", "-j", "1", "--format", "json",
    ]);
    let two = json(&[
        "simulate", f, "--worlds", "8", "--seed", "5", "-j", "2", "--format", "json",
    ]);
    assert_eq!(one, two);
    let outcomes = one["outcomes"].as_array().unwrap();
    assert_eq!(outcomes.len(), 8);
    let objectives: Vec<f64> = outcomes
        .iter()
        .map(|o| o["objective"].as_f64().unwrap())
        .collect();
    // The worlds differ, so their objectives do.
    assert!(
        objectives.windows(2).any(|w| w[0] != w[1]),
        "{objectives:?}"
    );
    let succeeded = outcomes.iter().filter(|o| o["succeeded"] == true).count();
    assert_eq!(one["succeeded"].as_u64(), Some(succeeded as u64));
    let other_seed = json(&[
        "simulate", f, "--worlds", "8", "--seed", "6", "--format", "json",
    ]);
    assert_ne!(one["outcomes"], other_seed["outcomes"]);
}

#[test]
fn held_out_worlds_need_spreads() {
    let tmp = tempfile::tempdir().unwrap();
    let file = task(tmp.path(), "");
    let o = egc_output(["simulate", file.to_str().unwrap(), "--worlds", "3"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("declares no spreads"), "{err}");
    let out = tmp.path().join("out");
    let o = egc()
        .args([
            "learn",
            file.to_str().unwrap(),
            "--quiet",
            "--worlds",
            "3",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("declares none"), "{err}");
    assert!(!out.exists(), "nothing is written for a refused plan");
}

/// `best_fitness` of each run in an experiment's summary.
fn bests(dir: &Path) -> Vec<f64> {
    let v: serde_json::Value = serde_json::from_str(&read(&dir.join("summary.json"))).unwrap();
    v["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["best_fitness"].as_f64().unwrap())
        .collect()
}

fn learn(file: &Path, out: &Path, extra: &[&str]) {
    let o = egc()
        .arg("learn")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "-j", "2"])
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn learning_on_worlds_scores_the_mean_or_the_worst_of_them() {
    let tmp = tempfile::tempdir().unwrap();
    // Worlds of no spread are the file's own: their mean and their worst are its score.
    let same = task(tmp.path(), "drop_height = 2.5 +/- 0;");
    let (a, b, c) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("c"),
    );
    learn(&same, &a, &[]);
    learn(&same, &b, &["--worlds", "3"]);
    assert_eq!(bests(&a), bests(&b));
    let settings = read(&b.join("settings.json"));
    assert!(settings.contains("\"worlds\": 3"), "{settings}");
    // The file's own world only: `settings.json` as it was before worlds could vary.
    assert!(!read(&a.join("settings.json")).contains("worlds"));
    std::fs::write(
        &same,
        read(&same).replace("runs = 2;", "runs = 2; score = worst;"),
    )
    .unwrap();
    learn(&same, &c, &["--worlds", "3"]);
    assert_eq!(bests(&a), bests(&c));

    // Worlds that differ: the best candidate's fitness is the mean of its objectives on
    // the drawn worlds, or the worst of them.
    let varied = task(tmp.path(), "drop_height = 2.5 +/- 0.15;");
    let (m, w) = (tmp.path().join("m"), tmp.path().join("w"));
    learn(&varied, &m, &["--worlds", "4"]);
    std::fs::write(
        &varied,
        read(&varied).replace("runs = 2;", "runs = 2; score = worst;"),
    )
    .unwrap();
    learn(&varied, &w, &["--worlds", "4"]);
    assert_ne!(bests(&m), bests(&a));
    assert_ne!(bests(&m), bests(&w));
}
