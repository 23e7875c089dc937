//! Careless and hostile use of the commands that write experiments and outputs: egc
//! writes only what it owns (a directory that is not an experiment, a planted link, an
//! output that is an input are refused or left alone), every damaged state it finds is
//! a clear error with exit 2, outputs are streamed rather than held, and nothing
//! panics. Hostile input files are `cli_hostile_input`'s.

#![cfg(unix)]

mod cli_common;

use std::path::{Path, PathBuf};
use std::process::Output;

use cli_common::{
    LEARN, egc, heavier, monopod, peak_memory_kb, read, resume, resume_command, short_hop, stderr,
    succeeded, within_a_minute,
};

/// The cheapest `evolve`: one run, a few evaluations for one mutated structure.
const EVOLVE: [&str; 6] = ["--runs", "1", "--evaluations", "40", "--structures", "1"];

fn run(command: &str, file: &Path, out: &Path, extra: &[&str]) -> Output {
    egc()
        .arg(command)
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "--jobs", "1"])
        .args(extra)
        .output()
        .unwrap()
}

fn learn(file: &Path, out: &Path) -> Output {
    run("learn", file, out, &LEARN)
}

fn evolve(file: &Path, out: &Path) -> Output {
    run("evolve", file, out, &EVOLVE)
}

/// The short hop in `dir`, learned into `dir/learned` and evolved into `dir/evolved`.
fn learned_and_evolved(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let file = short_hop(dir);
    let (learned, evolved) = (dir.join("learned"), dir.join("evolved"));
    succeeded(&learn(&file, &learned));
    succeeded(&evolve(&file, &evolved));
    (file, learned, evolved)
}

/// Exit 2, one error that names `path` and says `says`, and no panic.
fn refused(o: &Output, path: &Path, says: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(says), "{err}");
    assert!(err.contains(&path.display().to_string()), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// Every name under `dir` with its bytes (links as links), to see that nothing changed.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Option<Vec<u8>>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            let meta = std::fs::symlink_metadata(&path).unwrap();
            if meta.is_dir() {
                stack.push(path.clone());
                out.push((path, None));
            } else if meta.file_type().is_symlink() {
                let to = std::fs::read_link(&path).unwrap();
                out.push((path, Some(to.into_os_string().into_encoded_bytes())));
            } else {
                let bytes = std::fs::read(&path).unwrap();
                out.push((path, Some(bytes)));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn learn_and_evolve_write_nothing_into_a_directory_that_is_not_an_experiment() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let mine = tmp.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    for name in ["summary.json", "best.egraph", "input.egraph", "lineage.csv"] {
        std::fs::write(mine.join(name), format!("my own {name}")).unwrap();
    }
    let before = snapshot(&mine);
    refused(
        &learn(&file, &mine),
        &mine,
        "is not empty and holds no experiment",
    );
    refused(
        &evolve(&file, &mine),
        &mine,
        "is not empty and holds no experiment",
    );
    let shard = run(
        "learn",
        &file,
        &mine,
        &[&LEARN[..], &["--run-index", "0"]].concat(),
    );
    refused(&shard, &mine, "is not empty and holds no experiment");
    // Not even a lock file was left there.
    assert_eq!(snapshot(&mine), before);

    // An empty directory is fine.
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    succeeded(&learn(&file, &empty));
}

#[test]
fn a_fresh_learn_refuses_a_directory_with_old_runs_but_no_settings() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let out = tmp.path().join("old");
    succeeded(&learn(&file, &out));
    std::fs::remove_file(out.join("settings.json")).unwrap();
    let before = snapshot(&out);
    refused(&learn(&file, &out), &out, "holds no experiment");
    assert_eq!(snapshot(&out), before);
}

#[test]
fn an_experiment_of_the_other_kind_is_named_as_such() {
    let tmp = tempfile::tempdir().unwrap();
    let (file, learned, evolved) = learned_and_evolved(tmp.path());
    refused(
        &resume("learn", &evolved),
        &evolved,
        "holds an evolution (`egc evolve`)",
    );
    // `merge` tells the two kinds apart, and merges either.
    let merge = egc().arg("merge").arg(&evolved).output().unwrap();
    succeeded(&merge);
    assert!(
        stderr(&merge).contains("merged 1 runs"),
        "{}",
        stderr(&merge)
    );
    refused(
        &resume("evolve", &learned),
        &learned,
        "holds a learning experiment (`egc learn`)",
    );
    refused(
        &evolve(&file, &learned),
        &learned,
        "holds a learning experiment",
    );
    refused(&learn(&file, &evolved), &evolved, "holds an evolution");
    let shard = run(
        "learn",
        &file,
        &evolved,
        &[&LEARN[..], &["--run-index", "0"]].concat(),
    );
    refused(&shard, &evolved, "holds an evolution");
}

#[test]
fn a_resume_or_a_merge_with_another_robot_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let (file, urdf) = monopod(tmp.path());
    let budget = ["--runs", "2", "--evaluations", "30"];
    let whole = tmp.path().join("whole");
    let shards = tmp.path().join("shards");
    let evolved = tmp.path().join("evolved");
    succeeded(&run("learn", &file, &whole, &budget));
    let shard = |i: &str| {
        run(
            "learn",
            &file,
            &shards,
            &[&budget[..], &["--run-index", i]].concat(),
        )
    };
    succeeded(&shard("0"));
    let evolve_budget = ["--runs", "1", "--evaluations", "60", "--structures", "1"];
    succeeded(&run("evolve", &file, &evolved, &evolve_budget));

    heavier(&urdf);
    refused(
        &resume("learn", &whole),
        &whole,
        "monopod.urdf` is not the one run 1/2 was learned with",
    );
    refused(
        &resume("evolve", &evolved),
        &evolved,
        "monopod.urdf` is not the one run 1/1 was learned with",
    );
    succeeded(&shard("1"));
    let merge = egc().arg("merge").arg(&shards).output().unwrap();
    refused(
        &merge,
        &shards,
        "monopod.urdf` is not the one run 1/2 was learned with",
    );
}

#[test]
fn evolve_resume_refuses_an_edited_input() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let out = tmp.path().join("evolved");
    succeeded(&evolve(&file, &out));
    let input = out.join("input.egraph");
    let edited = read(&input).replace("duration = 0.9;", "duration = 0.8;");
    std::fs::write(&input, edited).unwrap();
    let o = resume("evolve", &out);
    refused(&o, &out, "`input.egraph` is not the file run 1/1 grew from");
}

/// `path`'s JSON, edited by `edit`.
fn edit_json(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let mut value: serde_json::Value = serde_json::from_str(&read(path)).unwrap();
    edit(&mut value);
    std::fs::write(path, serde_json::to_string(&value).unwrap()).unwrap();
}

#[test]
fn a_checkpoint_that_vouches_for_more_log_than_there_is_is_damage_not_padding() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, learned, evolved) = learned_and_evolved(tmp.path());
    let cases = [
        ("learn", learned.as_path(), "evals_bytes"),
        ("evolve", evolved.as_path(), "log_len"),
    ];
    for (command, dir, field) in cases {
        let runs = dir.join("runs");
        let log = runs.join("run-00.evals.csv");
        let len = std::fs::metadata(&log).unwrap().len();
        edit_json(&runs.join("run-00.json"), |v| {
            v[field] = serde_json::json!(len + 100_000);
        });
        let o = resume(command, dir);
        refused(&o, &log, "its run's checkpoint vouches for");
        assert_eq!(std::fs::metadata(&log).unwrap().len(), len, "{command}");
    }
}

#[test]
fn a_damaged_evolve_checkpoint_is_an_error_not_a_panic_or_a_loop() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let out = tmp.path().join("evolved");
    succeeded(&evolve(&file, &out));
    let checkpoint = out.join("runs/run-00.json");
    let good = read(&checkpoint);
    let last = |v: &serde_json::Value| v["structures"].as_array().unwrap().len() - 1;
    type Edit = fn(&mut serde_json::Value, usize);
    let edits: [(&str, Edit, &str); 3] = [
        (
            "no structures",
            |v, _| v["structures"] = serde_json::json!([]),
            "holds no structure",
        ),
        (
            "a missing parent",
            |v, n| v["structures"][n]["parent"] = serde_json::json!(99),
            "parent is 99",
        ),
        (
            "its own parent",
            |v, n| v["structures"][n]["parent"] = serde_json::json!(n),
            "not one of the structures before it",
        ),
    ];
    for (what, edit, says) in edits {
        std::fs::write(&checkpoint, &good).unwrap();
        edit_json(&checkpoint, |v| {
            let n = last(v);
            assert!(n >= 1, "the evolution tried a mutated structure");
            edit(v, n.max(1));
        });
        let o = within_a_minute(resume_command("evolve", &out));
        refused(&o, &checkpoint, says);
        assert!(stderr(&o).contains("is damaged"), "{what}: {}", stderr(&o));
    }
}

#[test]
fn links_planted_in_an_experiment_directory_are_never_written_through() {
    use std::os::unix::fs::symlink;
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let out = tmp.path().join("shared");
    succeeded(&learn(&file, &out));
    let victim = tmp.path().join("victim.txt");
    std::fs::write(&victim, "theirs").unwrap();
    let created = tmp.path().join("created.txt");
    // Whole files are written anew: the links are replaced, their targets left alone.
    for (name, to) in [("summary.json", &victim), ("curve.svg", &created)] {
        std::fs::remove_file(out.join(name)).unwrap();
        symlink(to, out.join(name)).unwrap();
    }
    succeeded(&resume("learn", &out));
    assert_eq!(read(&victim), "theirs");
    assert!(!created.exists());
    for name in ["summary.json", "curve.svg"] {
        let meta = std::fs::symlink_metadata(out.join(name)).unwrap();
        assert!(meta.is_file(), "{name}");
    }
    // A file written in place (a log, the lock) that is a link is refused.
    let log = out.join("runs/run-00.evals.csv");
    std::fs::copy(&log, &victim).unwrap();
    let theirs = read(&victim);
    std::fs::remove_file(&log).unwrap();
    symlink(&victim, &log).unwrap();
    refused(&resume("learn", &out), &log, "is a symbolic link");
    assert_eq!(read(&victim), theirs);
    std::fs::remove_file(&log).unwrap();
    std::fs::write(&log, &theirs).unwrap();
    std::fs::remove_file(out.join(".lock")).unwrap();
    symlink(&created, out.join(".lock")).unwrap();
    refused(
        &resume("learn", &out),
        &out.join(".lock"),
        "is a symbolic link",
    );
    assert!(!created.exists());
    // So is a `runs/` that is a link to another directory.
    std::fs::remove_file(out.join(".lock")).unwrap();
    let elsewhere = tmp.path().join("elsewhere");
    std::fs::rename(out.join("runs"), &elsewhere).unwrap();
    symlink(&elsewhere, out.join("runs")).unwrap();
    let before = snapshot(&elsewhere);
    refused(
        &resume("learn", &out),
        &out.join("runs"),
        "is a symbolic link",
    );
    assert_eq!(snapshot(&elsewhere), before);
    let fresh = tmp.path().join("fresh");
    std::fs::create_dir(&fresh).unwrap();
    symlink(&elsewhere, fresh.join("runs")).unwrap();
    refused(&learn(&file, &fresh), &fresh, "is not empty");
    assert_eq!(snapshot(&elsewhere), before);
}

#[test]
fn an_output_never_replaces_an_input_or_another_output() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("hop.egraph");
    std::fs::copy("examples/hop.learned.egraph", &file).unwrap();
    let source = read(&file);
    let link = tmp.path().join("link.csv");
    std::os::unix::fs::symlink(&file, &link).unwrap();
    let simulate = |args: &[&std::ffi::OsStr]| {
        egc()
            .arg("simulate")
            .arg(&file)
            .args(args)
            .output()
            .unwrap()
    };
    let os = |s: &'static str| std::ffi::OsStr::new(s);
    for out in [file.as_os_str(), link.as_os_str()] {
        let o = simulate(&[os("--out"), out]);
        refused(&o, &file, "would replace the input");
        let o = egc()
            .arg("graph")
            .arg(&file)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap();
        refused(&o, &file, "would replace the input");
    }
    assert_eq!(read(&file), source);
    let page = tmp.path().join("p");
    let o = simulate(&[
        os("--svg"),
        page.as_os_str(),
        os("--html"),
        page.as_os_str(),
    ]);
    refused(&o, &page, "`--svg` and `--html` both write");
    assert!(!page.exists());
    // A FIFO or a device takes any number of outputs.
    let o = simulate(&[os("--svg"), os("/dev/null"), os("--html"), os("/dev/null")]);
    succeeded(&o);

    let out = tmp.path().join("learned");
    succeeded(&learn(&short_hop(tmp.path()), &out));
    let summary = out.join("summary.json");
    let before = read(&summary);
    let o = egc()
        .arg("compare")
        .arg(&out)
        .arg("--svg")
        .arg(&summary)
        .output()
        .unwrap();
    refused(&o, &summary, "would replace the input");
    assert_eq!(read(&summary), before);
}

fn merge(dir: &Path) -> Output {
    egc().arg("merge").arg(dir).output().unwrap()
}

#[test]
fn hand_edited_shard_times_and_summaries_are_damage() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let out = tmp.path().join("shards");
    let budget = ["--runs", "2", "--generations", "1"];
    for i in ["0", "1"] {
        succeeded(&run(
            "learn",
            &file,
            &out,
            &[&budget[..], &["--run-index", i]].concat(),
        ));
    }
    let record = out.join("runs/run-00.shard.json");
    let good = read(&record);
    let edits = [
        (r#"{"wall_time_s": -5.0, "jobs": 1}"#, "not a time"),
        (
            r#"{"wall_time_s": 1.0, "jobs": 18446744073709551615}"#,
            "not 1 to 1024 threads",
        ),
        (
            r#"{"wall_time_s": 1.0, "jobs": 0}"#,
            "not 1 to 1024 threads",
        ),
        (r#"{"wall_time_s": null, "jobs": 1}"#, "invalid type: null"),
        (r#"{"wall_time_s": 1e308, "jobs": 1}"#, ""),
    ];
    let other = out.join("runs/run-01.shard.json");
    let other_good = read(&other);
    for (text, says) in edits {
        std::fs::write(&record, text).unwrap();
        // Two times that are each a number, but not their sum.
        if text.contains("1e308") {
            std::fs::write(&other, text).unwrap();
        }
        let o = merge(&out);
        let damaged = if text.contains("1e308") {
            &other
        } else {
            &record
        };
        refused(&o, damaged, says);
        assert!(stderr(&o).contains("is damaged"), "{}", stderr(&o));
        assert!(!out.join("summary.json").exists(), "{text}");
    }
    std::fs::write(&record, &good).unwrap();
    std::fs::write(&other, &other_good).unwrap();
    succeeded(&merge(&out));
    let summary = out.join("summary.json");
    let merged = read(&summary);
    edit_json(&summary, |v| v["wall_time_s"] = serde_json::Value::Null);
    refused(&merge(&out), &summary, "is damaged");
    std::fs::write(&summary, &merged).unwrap();
    edit_json(&summary, |v| v["jobs"] = serde_json::json!(u64::MAX));
    refused(&merge(&out), &summary, "`jobs` is 18446744073709551615");
}

#[test]
fn a_single_runs_summary_has_a_spread_that_compare_and_merge_read() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let whole = tmp.path().join("whole");
    succeeded(&learn(&file, &whole));
    let summary: serde_json::Value =
        serde_json::from_str(&read(&whole.join("summary.json"))).unwrap();
    assert_eq!(summary["final_best"]["std_dev"], serde_json::json!(0.0));
    succeeded(&egc().arg("compare").arg(&whole).output().unwrap());

    let shards = tmp.path().join("shards");
    succeeded(&run(
        "learn",
        &file,
        &shards,
        &[&LEARN[..], &["--run-index", "0"]].concat(),
    ));
    succeeded(&merge(&shards));
    let figures = |dir: &Path| {
        let s: serde_json::Value = serde_json::from_str(&read(&dir.join("summary.json"))).unwrap();
        (s["wall_time_s"].clone(), s["jobs"].clone())
    };
    let first = figures(&shards);
    assert!(first.0.as_f64().unwrap() > 0.0 && first.1 == serde_json::json!(1));
    succeeded(&merge(&shards));
    assert_eq!(figures(&shards), first);
}

#[test]
fn a_closed_pipe_on_standard_error_ends_a_command_quietly() {
    // `egc check F 2>&1 | head -1` once `head` has its line: every later write to
    // standard error finds the pipe closed (a pipe closed before egc starts, so that
    // its first write does).
    for args in [
        &["check", "tests/ui/EG200/unused_port.egraph"][..],
        &["check", "tests/ui/EG203/unsupported_parts.egraph"][..],
        &["simulate", "tests/ui/EG200/unused_port.egraph"][..],
    ] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let o = egc()
            .args(args)
            .stdout(std::process::Stdio::null())
            .stderr(writer)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{args:?}");
    }
}

#[test]
fn a_long_simulation_is_streamed_not_held() {
    let tmp = tempfile::tempdir().unwrap();
    // The trajectory (some 160 MB) goes through a FIFO and is counted as it comes, so
    // the test holds no copy of it on disk either.
    let csv = tmp.path().join("t.csv");
    if !std::process::Command::new("mkfifo")
        .arg(&csv)
        .status()
        .is_ok_and(|s| s.success())
    {
        eprintln!("skipped: mkfifo is not available");
        return;
    }
    let counter = {
        let csv = csv.clone();
        std::thread::spawn(move || {
            std::io::BufRead::lines(std::io::BufReader::new(std::fs::File::open(csv).unwrap()))
                .count()
        })
    };
    let svg = tmp.path().join("m.svg");
    // 300 s of the hopper: 300,001 steps, some 300 MB if every step were kept.
    let file = tmp.path().join("long.egraph");
    std::fs::write(
        &file,
        "world hopper { duration = 300; }\nstart Es;\nend Ee when t > 1000;\nEs -> Ee;\n",
    )
    .unwrap();
    let mut c = egc();
    c.arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(&csv)
        .arg("--svg")
        .arg(&svg);
    let Some(peak) = peak_memory_kb(c) else {
        eprintln!("skipped: no /proc");
        return;
    };
    // Should egc have ended without opening the FIFO, the counter still waits for a
    // writer: this one (opened without waiting, gone at once) lets it end at 0 rows.
    drop(
        std::os::unix::fs::OpenOptionsExt::custom_flags(
            std::fs::OpenOptions::new().write(true),
            libc::O_NONBLOCK,
        )
        .open(&csv),
    );
    assert!(peak < 150_000, "{peak} kB");
    assert_eq!(counter.join().unwrap(), 1 + 300_001);
    assert!(read(&svg).starts_with("<svg"));
}

/// A budget below one generation would make runs that evaluate nothing and end with a
/// best objective of NaN: refused, for every optimiser, before anything is written.
#[test]
fn a_budget_below_one_generation_is_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    for (optimizer, evaluations) in [("cmaes", "5"), ("mgg-spx", "0"), ("random", "3")] {
        let out = tmp.path().join(format!("tiny-{optimizer}"));
        let o = run(
            "learn",
            &file,
            &out,
            &[
                "--optimizer",
                optimizer,
                "--evaluations",
                evaluations,
                "--runs",
                "1",
            ],
        );
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{optimizer}: {err}");
        assert!(err.contains("less than the first generation"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "{optimizer}: {} was written", out.display());
    }
}

#[test]
fn a_run_file_whose_learner_names_another_run_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let out = tmp.path().join("learned");
    succeeded(&run(
        "learn",
        &file,
        &out,
        &["--runs", "2", "--generations", "1"],
    ));
    let checkpoint = out.join("runs/run-00.json");
    for edited in [1_u64, u64::MAX] {
        edit_json(&checkpoint, |v| {
            v["learner"]["run"] = serde_json::json!(edited)
        });
        let o = resume("learn", &out);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains("`runs/run-00.json`, run 1/2's file, is stamped as run 1/2 but its learner's state (`learner.run`) is run"),
            "{err}"
        );
        assert!(!err.contains("holds run 1/2"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn learns_replay_of_its_best_motion_is_held_in_bounded_memory() {
    let tmp = tempfile::tempdir().unwrap();
    // Evaluations stop at the objective's event, early; the best candidate's replay runs
    // on to the time limit (the end never comes): 300,001 steps, some 400 MB if every
    // step were kept.
    let file = tmp.path().join("long.egraph");
    std::fs::write(
        &file,
        "world hopper { duration = 300; }\nport u -> J2;\nstart Es;\nevent E1 when t > 0.01;\n\
         end Ee when t > 1000;\nEs -> E1;\nE1 -> Ee;\n\
         control C on u = bell(width_b: 0.01, width_f: 0.01, peak: learn 0 in [-1, 1]);\n\
         Es -> C.peak by 0.005;\nmaximize at E1: com.z;\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    let mut c = egc();
    c.arg("learn").arg(&file).arg("--out").arg(&out).args([
        "--quiet",
        "--jobs",
        "1",
        "--runs",
        "1",
        "--generations",
        "1",
    ]);
    let Some(peak) = peak_memory_kb(c) else {
        eprintln!("skipped: no /proc");
        return;
    };
    assert!(out.join("best-motion.svg").exists());
    assert!(peak < 200_000, "{peak} kB");
}
