//! `egc evolve` end to end: the best graph is a clean, changed file that re-simulates
//! to the reported value; the thread count changes nothing; a structure the checker
//! refuses is counted and never evaluated; an interrupted evolution resumes to the
//! same result; bad flags are refused with clear errors.

mod cli_common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use cli_common::{
    egc, imported_robot_from_elsewhere, interrupted, read, resume, short_hop, simulated_objective,
};

fn evolve(file: &Path, out: &Path, extra: &[&str]) -> Output {
    egc()
        .arg("evolve")
        .arg(file)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .args(extra)
        .output()
        .unwrap()
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&read(&dir.join("summary.json"))).unwrap()
}

/// The lineage file's rows as maps from column to field.
fn lineage(dir: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(dir.join("lineage.csv")).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            header
                .iter()
                .cloned()
                .zip(rec.iter().map(String::from))
                .collect()
        })
        .collect()
}

/// The files an evolution's result is made of (the summary without its wall time).
fn results(dir: &Path) -> Vec<(String, String)> {
    let mut files: Vec<(String, String)> = [
        "best.egraph",
        "best.dot",
        "lineage.csv",
        "curve.csv",
        "curve.svg",
    ]
    .iter()
    .map(|f| (f.to_string(), read(&dir.join(f))))
    .collect();
    let mut s = summary(dir);
    s["wall_time_s"] = 0.into();
    s["jobs"] = 0.into();
    files.push(("summary.json".into(), s.to_string()));
    for run in 0..2 {
        let log = dir.join("runs").join(format!("run-{run:02}.evals.csv"));
        if log.exists() {
            files.push((log.display().to_string(), read(&log)));
        }
    }
    files
}

#[test]
fn the_best_graph_is_clean_changed_reproduces_its_value_and_threads_change_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let args = ["--runs", "2", "--evaluations", "100", "--structures", "3"];
    let args = [&args[..], &["--seed", "5"]].concat();
    for (dir, jobs) in [(&a, "1"), (&b, "2")] {
        let o = evolve(&file, dir, &[&args[..], &["-j", jobs]].concat());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for ((name, x), (_, y)) in results(&a).iter().zip(results(&b)) {
        assert_eq!(*x, y, "{name} differs between -j 1 and -j 2");
    }

    let s = summary(&a);
    let best = s["best_fitness"].as_f64().expect("a best value");
    let best_graph = a.join("best.egraph");
    egc().arg("check").arg(&best_graph).assert_success();
    egc()
        .args(["fmt", "--check"])
        .arg(&best_graph)
        .assert_success();
    assert_eq!(simulated_objective([&best_graph]), best);

    // It is a mutated structure, and says which mutation made what it added.
    let (run, id) = (
        s["evolve"]["best_structure"][0].as_u64().unwrap(),
        s["evolve"]["best_structure"][1].as_u64().unwrap(),
    );
    assert!(id > 0, "the best graph is the given one");
    let rows = lineage(&a);
    let row = rows
        .iter()
        .find(|r| r["run"] == run.to_string() && r["structure"] == id.to_string())
        .expect("the best structure's row");
    assert_eq!(row["best_fitness"].parse::<f64>().unwrap(), best);
    let text = read(&best_graph);
    assert!(text.contains("// evolve: structure"), "{text}");
    assert_ne!(
        (
            row["nodes"].as_str(),
            row["edges"].as_str(),
            text.contains("re-anchored")
        ),
        ("12", "15", false),
        "the same structure as the given graph"
    );
    // The budget: every run spent at most its 100 evaluations, over its structures.
    for r in s["runs"].as_array().unwrap() {
        let spent: usize = rows
            .iter()
            .filter(|l| l["run"].parse::<u64>().ok() == r["run"].as_u64())
            .map(|l| l["evaluations"].parse::<usize>().unwrap())
            .sum();
        assert_eq!(r["evaluations"].as_u64().unwrap() as usize, spent);
        assert!(spent <= 100 && spent > 50, "{spent}");
    }
}

/// The loose-hip flagship with a short time limit: its apex `Ea` is predicted (0 s
/// after the take-off at the start), so a lead hung on it places a point before the
/// take-off, which the checker refuses (EG007); the apex is not reached in the short
/// time, so a candidate is worth the objective at the time limit.
fn short_loose_hip(dir: &Path) -> PathBuf {
    let src = std::fs::read_to_string("docs/results/flagship/hop_loose_hip.egraph").unwrap();
    assert!(src.contains("duration = 2.0;"));
    let path = dir.join("loose_hip_short.egraph");
    std::fs::write(&path, src.replace("duration = 2.0;", "duration = 0.9;")).unwrap();
    path
}

#[test]
fn a_structure_the_checker_refuses_is_counted_and_never_evaluated() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_loose_hip(tmp.path());
    let out = tmp.path().join("o");
    // Many structures on a tiny budget: most mutated ones get no evaluation, so the
    // run draws many mutations cheaply.
    let o = evolve(
        &file,
        &out,
        &[
            "--runs",
            "1",
            "--evaluations",
            "60",
            "--structures",
            "12",
            "--missed-objective",
            "end",
            "--seed",
            "1",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = lineage(&out);
    let rejected: Vec<_> = rows.iter().filter(|r| r["status"] == "rejected").collect();
    assert!(!rejected.is_empty(), "no rejected structure: {rows:?}");
    let s = summary(&out);
    assert_eq!(
        s["evolve"]["rejected"].as_u64().unwrap() as usize,
        rejected.len()
    );
    assert_eq!(s["evolve"]["tried"].as_u64().unwrap() as usize, rows.len());
    // Every rejected one says why (a checker error), and no evaluation is logged for it.
    let log = read(&out.join("runs").join("run-00.evals.csv"));
    for r in &rejected {
        assert!(r["rejection"].starts_with("EG"), "{r:?}");
        assert_eq!(r["evaluations"], "0");
        assert_eq!(r["best_fitness"], "");
        assert!(
            !log.lines()
                .any(|l| l.split(',').next() == Some(r["structure"].as_str())),
            "structure {} was evaluated",
            r["structure"]
        );
    }
    // The tuned ones are the 1 + 12 asked for.
    assert_eq!(rows.iter().filter(|r| r["status"] == "tuned").count(), 13);
}

#[test]
fn an_interrupted_evolution_resumes_to_the_same_result() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let args = [
        "--runs",
        "1",
        "--evaluations",
        "90",
        "--structures",
        "3",
        "-j",
        "2",
    ];
    let whole = tmp.path().join("whole");
    let o = evolve(&file, &whole, &args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let cut = tmp.path().join("cut");
    let mut command = egc();
    command.arg("evolve").arg(&file).arg("--out").arg(&cut);
    command.arg("--quiet").args(args);
    assert_eq!(interrupted(command, &cut).code(), Some(130));
    assert!(summary(&cut)["interrupted"].as_bool().unwrap());

    let o = resume("evolve", &cut);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for ((name, x), (_, y)) in results(&whole).iter().zip(results(&cut)) {
        assert_eq!(*x, y, "{name} differs after resuming");
    }
}

#[test]
fn bad_flags_are_refused_with_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let out = tmp.path().join("o");
    let mut shown = String::new();
    for args in [
        &["--structures", "0"][..],
        &["--child-sigma0", "1.5"],
        &["--evaluations", "1"],
        &["--runs", "0"],
        &["-j", "0"],
        &["--optimizer", "annealing"],
    ] {
        let o = evolve(&file, &out, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err =
            String::from_utf8_lossy(&o.stderr).replace(&*tmp.path().to_string_lossy(), "[TMP]");
        shown.push_str(&format!("$ egc evolve FILE {}\n{err}\n", args.join(" ")));
    }
    assert!(!out.exists(), "a refused command wrote its directory");
    // `--resume` with a setting of its own, and of a directory that holds nothing.
    let o = egc()
        .args(["evolve", "--resume"])
        .arg(&out)
        .args(["--evaluations", "10"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr).replace(&*tmp.path().to_string_lossy(), "[TMP]");
    shown.push_str(&format!(
        "$ egc evolve --resume DIR --evaluations 10\n{err}\n"
    ));
    let o = egc()
        .args(["evolve", "--resume"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr).replace(&*tmp.path().to_string_lossy(), "[TMP]");
    shown.push_str(&format!("$ egc evolve --resume DIR\n{err}"));
    insta::assert_snapshot!(shown);
}

trait AssertSuccess {
    fn assert_success(&mut self);
}

impl AssertSuccess for Command {
    fn assert_success(&mut self) {
        let o = self.output().unwrap();
        assert!(
            o.status.success(),
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

/// A robot imported from a URDF file beside the `.egraph` file: evolving it from another
/// directory finds the robot for every structure (a mutated one is evaluated), its copies
/// find it from the experiment's directory, and `--resume` with the file is accepted.
#[test]
fn a_urdf_robot_evolves_from_anywhere_and_resumes_with_its_file() {
    let temp = tempfile::tempdir().unwrap();
    let budget = ["--evaluations", "120", "--runs", "1"];
    let out = imported_robot_from_elsewhere("evolve", &budget, temp.path());
    let lineage = lineage(&out);
    assert!(
        lineage
            .iter()
            .any(|row| row["status"] != "rejected" && !row["parent"].is_empty()),
        "no mutated structure was evaluated: {lineage:?}"
    );
}

/// Every run's best motion is told in the summary, as `egc learn` tells it, and the
/// closing lines count the clean hops; every summary field holds a number, a single
/// run's standard deviation included.
#[test]
fn each_runs_best_motion_is_in_the_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let dir = tmp.path().join("e");
    let args = ["--runs", "1", "--evaluations", "60", "--structures", "2"];
    let o = evolve(&file, &dir, &args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("clean hops: "), "{err}");
    let s = summary(&dir);
    let runs = s["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 1);
    assert!(runs[0]["motion"]["clean_hop"].is_boolean(), "{}", runs[0]);
    assert!(s["final_best"]["std_dev"].is_number(), "{s}");
}
