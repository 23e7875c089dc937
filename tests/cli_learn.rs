//! `egc learn` end to end: determinism across thread counts, interruption and resume,
//! and the files it writes (best graph, parameters) reproducing the learned objective.

mod cli_common;

use std::path::Path;

use assert_cmd::assert::OutputAssertExt;
use cli_common::{
    egc, imported_robot_from_elsewhere, interrupt, read, resume, short_hop, simulated_objective,
    started_logging,
};

fn learning(file: &Path, out: &Path, extra: &[&str]) -> std::process::Command {
    let mut c = egc();
    c.arg("learn").arg(file).arg("--out").arg(out);
    c.args(["--quiet", "--seed", "7"]).args(extra);
    c
}

fn learn(file: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    learning(file, out, extra).output().unwrap()
}

/// `a` and `b` hold the same learned graph, curve, evaluations and parameters.
fn same_outputs(a: &Path, b: &Path, when: &str) {
    for f in [
        "best.egraph",
        "curve.csv",
        "evaluations.csv",
        "best.params.json",
    ] {
        assert_eq!(read(&a.join(f)), read(&b.join(f)), "{f} differs {when}");
    }
}

#[test]
fn thread_count_does_not_change_the_result() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let args = ["--runs", "3", "--generations", "4"];
    assert!(
        learn(&file, &a, &[&args[..], &["--jobs", "1"]].concat())
            .status
            .success()
    );
    assert!(
        learn(&file, &b, &[&args[..], &["--jobs", "2"]].concat())
            .status
            .success()
    );
    same_outputs(&a, &b, "between --jobs 1 and 2");
    // 3 runs x (generation 0 + 4) = 15 curve rows, 3 x (20 + 4 x 8) = 156 evaluations.
    assert_eq!(read(&a.join("curve.csv")).lines().count(), 1 + 15);
    assert_eq!(read(&a.join("evaluations.csv")).lines().count(), 1 + 156);
}

#[test]
fn best_graph_and_parameters_reproduce_the_best_objective() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let out = tmp.path().join("o");
    assert!(
        learn(&file, &out, &["--runs", "2", "--generations", "3"])
            .status
            .success()
    );
    let summary: serde_json::Value =
        serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    let best = summary["best_fitness"].as_f64().expect("a best fitness");
    // The written graph checks clean and, run as it is, reaches the same objective.
    egc()
        .arg("check")
        .arg(out.join("best.egraph"))
        .assert()
        .success();
    // It is written in the canonical layout.
    egc()
        .args(["fmt", "--check"])
        .arg(out.join("best.egraph"))
        .assert()
        .success();
    let from_graph = simulated_objective([out.join("best.egraph")]);
    let params = out.join("best.params.json");
    let from_params =
        simulated_objective([file.as_os_str(), "--params".as_ref(), params.as_os_str()]);
    assert_eq!(from_graph, best);
    assert_eq!(from_params, best);
}

#[test]
fn an_interrupted_experiment_resumes_to_the_same_result() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let args = ["--runs", "2", "--generations", "60", "--jobs", "2"];
    let whole = tmp.path().join("whole");
    assert!(learn(&file, &whole, &args).status.success());

    let cut = tmp.path().join("cut");
    let status = cli_common::interrupted(learning(&file, &cut, &args), &cut);
    assert_eq!(
        status.code(),
        Some(130),
        "an interrupted run exits with 130"
    );
    let partial = read(&cut.join("curve.csv")).lines().count();
    assert!(
        partial < 1 + 2 * 61,
        "the run was cut short ({partial} rows)"
    );

    let o = resume("learn", &cut);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    same_outputs(&whole, &cut, "after resuming");
}

#[test]
fn a_file_without_objective_or_with_errors_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let src = read(Path::new("examples/thesis/hop.egraph"));
    let start = src.find("maximize").unwrap();
    let end = start + src[start..].find(';').unwrap() + 1;
    let no_obj = tmp.path().join("no_obj.egraph");
    std::fs::write(&no_obj, format!("{}{}", &src[..start], &src[end..])).unwrap();
    let o = learn(
        &no_obj,
        &tmp.path().join("x"),
        &["--runs", "1", "--generations", "1"],
    );
    // A wrong file: exit 1 (README, "Exit codes"), as `egc check` warns (EG207).
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no `maximize`"));

    let bad = tmp.path().join("bad.egraph");
    std::fs::write(&bad, src.replace("port u1 -> J1;", "port u1 -> J9;")).unwrap();
    let o = learn(&bad, &tmp.path().join("y"), &[]);
    assert_eq!(o.status.code(), Some(1));

    let o = learn(&no_obj, &tmp.path().join("z"), &["--optimizer", "cmaez"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn an_existing_experiment_is_not_overwritten() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let out = tmp.path().join("o");
    assert!(
        learn(&file, &out, &["--runs", "1", "--generations", "1"])
            .status
            .success()
    );
    let o = learn(&file, &out, &["--runs", "1", "--generations", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
}

/// Start `egc learn` with `args` and wait until it has logged an evaluation into `out`
/// (by then it holds its locks, and its Ctrl-C handler is in place).
fn start_learning(file: &Path, out: &Path, args: &[&str], log: &str) -> std::process::Child {
    let command = learning(file, out, &[&["--jobs", "1"], args].concat());
    started_logging(command, &out.join("runs").join(log))
}

fn stopped(child: std::process::Child) {
    assert_eq!(interrupt(child).code(), Some(130));
}

fn refused(o: &std::process::Output, says: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(says), "{err}");
}

#[test]
fn a_directory_being_written_refuses_a_second_writer_but_shards_share_it() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let long = ["--runs", "2", "--generations", "400"];
    let busy = tmp.path().join("busy");
    let first = start_learning(&file, &busy, &long, "run-00.evals.csv");
    let merge = |dir: &Path| egc().arg("merge").arg(dir).output().unwrap();
    let locked = "is locked by another `learn`, `evolve`, `--resume`, `merge` or shard writing it";
    refused(&learn(&file, &busy, &long), locked);
    refused(&merge(&busy), locked);
    let shard = |run: &'static str| [&long[..], &["--run-index", run]].concat();
    refused(
        &learn(&file, &busy, &shard("1")),
        "is locked by a `learn`, `evolve`, `--resume` or `merge` writing it",
    );
    stopped(first);

    // Shards of two runs learn at once; a second shard of one run, or a merge, is
    // refused meanwhile.
    let shared = tmp.path().join("shared");
    let zero = start_learning(&file, &shared, &shard("0"), "run-00.evals.csv");
    let one = start_learning(&file, &shared, &shard("1"), "run-01.evals.csv");
    refused(
        &learn(&file, &shared, &shard("0")),
        "is being learned by another shard",
    );
    refused(&merge(&shared), locked);
    stopped(zero);
    stopped(one);
}

#[test]
fn resuming_refuses_a_directory_whose_input_or_settings_changed() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let out = tmp.path().join("o");
    assert!(
        learn(&file, &out, &["--runs", "2", "--generations", "2"])
            .status
            .success()
    );
    let input = out.join("input.egraph");
    let original = read(&input);
    // A graph with more parameters in place of the one learned.
    let more = read(Path::new("examples/thesis/hop_loose_hip_balance.egraph"));
    std::fs::write(&input, &more).unwrap();
    let o = resume("learn", &out);
    refused(
        &o,
        "`input.egraph` is not the file run 1/2 was learned from",
    );
    refused(&o, "`input.egraph` has 60 parameters, run 1/2's state 48");
    std::fs::write(&input, &original).unwrap();

    let settings = out.join("settings.json");
    let plan = read(&settings);
    std::fs::write(&settings, plan.replace("\"runs\": 2", "\"runs\": 3")).unwrap();
    refused(
        &resume("learn", &out),
        "`settings.json` is not what run 1/3 was learned with: `runs` is 3 in `settings.json`, 2 in the run",
    );
    std::fs::write(&settings, plan).unwrap();
    let o = resume("learn", &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn counts_that_overflow_or_make_no_sense_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let file = short_hop(dir.path());
    for flags in [
        &["--runs", "18446744073709551615"][..],
        &["--jobs", "100000"][..],
        &["--generations", "18446744073709551615"][..],
        &["--evaluations", "99999999999"][..],
        &["--runs", "0"][..],
        &["--jobs", "0"][..],
    ] {
        let out = dir.path().join("refused");
        let o = learn(&file, &out, flags);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {stderr}");
        assert!(stderr.contains(flags[0]), "{flags:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{flags:?}: {stderr}");
        assert!(!out.exists(), "{flags:?} wrote {}", out.display());
    }
}

#[test]
fn learning_where_every_candidate_fails_exits_1_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("no_score.egraph");
    std::fs::write(
        &file,
        "world hopper { duration = 0.3; }
port u1 -> J1;
start Es;
end Ee when t > 0.2;
Es -> Ee;
control C on u1 = bell(width_b: 0.05, width_f: 0.05, peak: learn 1 in [0, 2]);
Es -> C.start by 0.01;
maximize at Ee: sqrt(L0.z - 100);
learn { runs = 2; evaluations = 20; optimizer = random; }
",
    )
    .unwrap();
    let o = learn(&file, &dir.path().join("out"), &[]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("every candidate failed"), "{stderr}");
    assert!(stderr.contains("EX008"), "{stderr}");
}

/// A robot imported from a URDF file beside the `.egraph` file: learning it from another
/// directory writes copies that find the robot from the experiment's directory, and
/// resuming with the file given again is accepted.
#[test]
fn a_urdf_robot_learns_from_anywhere_and_resumes_with_its_file() {
    let temp = tempfile::tempdir().unwrap();
    imported_robot_from_elsewhere(
        "learn",
        &["--evaluations", "60", "--runs", "1"],
        temp.path(),
    );
}

/// What `learn` prints besides the live display and the runs' own diagnostics fits 80
/// columns, even with MGG's long description (the header spread over lines; the file and
/// directory names are short).
#[test]
fn what_learn_prints_fits_80_columns() {
    let dir = tempfile::tempdir().unwrap();
    let file = short_hop(dir.path());
    let o = egc()
        .current_dir(dir.path())
        .arg("learn")
        .arg(&file)
        .args(["--out", "x", "--generations", "1", "--runs", "2"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("with mgg-spx"), "{stderr}");
    for line in stderr
        .lines()
        .filter(|l| !l.contains("warning[") && !l.contains("error["))
    {
        // The file's name, given as an absolute path, is the one long part.
        let line = line.replace(&file.display().to_string(), "hop_short.egraph");
        assert!(line.chars().count() <= 80, "{} columns: {line}", line.len());
    }
}

/// A fixed arm: no clean-hop verdict is told (its motions are no hops), and a budget of
/// evaluations that is not whole generations says what it is rounded down to.
#[test]
fn a_fixed_arm_gets_no_hop_verdict_and_the_budget_rounding_is_said() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("arm.egraph");
    std::fs::write(
        &file,
        "robot arm {\n    base = fixed;\n    link post (mass: 1, shape: box(0.1, 0.1, 0.1));\n    \
         joint shoulder: post -> upper (origin: [0, 0, -0.05], range: [-1.5, 1.5]);\n    \
         link upper (mass: 0.5, shape: capsule(0.03, 0.3) at [0, 0, -0.2]);\n}\n\
         world arm { duration = 0.5; }\nport u -> shoulder;\nstart Es;\nend Ee when t > 0.4;\nEs -> Ee;\n\
         control C1 on u = bell(width_b: 0.1, width_f: 0.1, peak: learn 1 in [-5, 5]);\n\
         Es -> C1.peak by 0.2;\nmaximize at Ee: upper.z;\n",
    )
    .unwrap();
    let o = egc()
        .arg("learn")
        .arg(&file)
        .arg("-o")
        .arg(tmp.path().join("out"))
        .args(["--quiet", "--runs", "1", "--evaluations", "50"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("note: 50 evaluations round down to 44: whole generations, 20 then 8 each"),
        "{err}"
    );
    assert!(!err.contains("clean hop"), "{err}");
}
