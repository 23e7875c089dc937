//! Careless and hostile input on the commands that write experiments and outputs: egc
//! writes only what it owns (a directory that is not an experiment, a planted link, an
//! output that is an input are refused or left alone), every damaged state it finds is
//! a clear error with exit 2, and nothing panics.

#![cfg(unix)]

mod cli_common;

use std::path::{Path, PathBuf};
use std::process::Output;

use cli_common::{egc, read, short_hop};

/// The cheapest `learn` there is: one run of the short hop, one generation.
const LEARN: [&str; 4] = ["--runs", "1", "--generations", "1"];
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

/// `command`'s output; a command that has not ended after a minute is killed, and the
/// test fails (rather than hanging).
fn within_a_minute(mut command: std::process::Command) -> Output {
    use std::process::Stdio;
    let mut child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > std::time::Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("{command:?} did not end within a minute");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn succeeded(o: &Output) {
    assert!(o.status.success(), "{}", stderr(o));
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
    let file = short_hop(tmp.path());
    let learned = tmp.path().join("learned");
    let evolved = tmp.path().join("evolved");
    succeeded(&learn(&file, &learned));
    succeeded(&evolve(&file, &evolved));
    let resume = |command: &str, dir: &Path| {
        egc()
            .args([command, "--quiet", "--resume"])
            .arg(dir)
            .output()
            .unwrap()
    };
    refused(
        &resume("learn", &evolved),
        &evolved,
        "holds an evolution (`egc evolve`)",
    );
    let merge = egc().arg("merge").arg(&evolved).output().unwrap();
    refused(&merge, &evolved, "`egc evolve --resume");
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

/// The monopod example and its URDF, copied into `dir` (so the test may edit the robot).
fn monopod(dir: &Path) -> (PathBuf, PathBuf) {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/robots");
    let file = dir.join("monopod.egraph");
    let urdf = dir.join("monopod.urdf");
    std::fs::copy(examples.join("monopod.egraph"), &file).unwrap();
    std::fs::copy(examples.join("monopod.urdf"), &urdf).unwrap();
    (file, urdf)
}

/// The body of the monopod ten times as heavy.
fn heavier(urdf: &Path) {
    let text = read(urdf);
    assert!(text.contains(r#"<mass value="5.0"/>"#));
    std::fs::write(
        urdf,
        text.replace(r#"<mass value="5.0"/>"#, r#"<mass value="50.0"/>"#),
    )
    .unwrap();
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
    let resume = |command: &str, dir: &Path| {
        egc()
            .args([command, "--quiet", "--resume"])
            .arg(dir)
            .output()
            .unwrap()
    };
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
    let o = egc()
        .args(["evolve", "--quiet", "--resume"])
        .arg(&out)
        .output()
        .unwrap();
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
    let file = short_hop(tmp.path());
    let learned = tmp.path().join("learned");
    let evolved = tmp.path().join("evolved");
    succeeded(&learn(&file, &learned));
    succeeded(&evolve(&file, &evolved));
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
        let o = egc()
            .args([command, "--quiet", "--resume"])
            .arg(dir)
            .output()
            .unwrap();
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
        let mut resume = egc();
        resume.args(["evolve", "--quiet", "--resume"]).arg(&out);
        let o = within_a_minute(resume);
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
    let resume = || {
        egc()
            .args(["learn", "--quiet", "--resume"])
            .arg(&out)
            .output()
            .unwrap()
    };
    let victim = tmp.path().join("victim.txt");
    std::fs::write(&victim, "theirs").unwrap();
    let created = tmp.path().join("created.txt");
    // Whole files are written anew: the links are replaced, their targets left alone.
    for (name, to) in [("summary.json", &victim), ("curve.svg", &created)] {
        std::fs::remove_file(out.join(name)).unwrap();
        symlink(to, out.join(name)).unwrap();
    }
    succeeded(&resume());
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
    refused(&resume(), &log, "is a symbolic link");
    assert_eq!(read(&victim), theirs);
    std::fs::remove_file(&log).unwrap();
    std::fs::write(&log, &theirs).unwrap();
    std::fs::remove_file(out.join(".lock")).unwrap();
    symlink(&created, out.join(".lock")).unwrap();
    refused(&resume(), &out.join(".lock"), "is a symbolic link");
    assert!(!created.exists());
    // So is a `runs/` that is a link to another directory.
    std::fs::remove_file(out.join(".lock")).unwrap();
    let elsewhere = tmp.path().join("elsewhere");
    std::fs::rename(out.join("runs"), &elsewhere).unwrap();
    symlink(&elsewhere, out.join("runs")).unwrap();
    let before = snapshot(&elsewhere);
    refused(&resume(), &out.join("runs"), "is a symbolic link");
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
fn a_diagnostic_far_along_a_long_line_is_drawn_cut_around_its_span() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("long.egraph");
    // An error past column 70,000, behind a label of two-byte characters (the cut must
    // fall between characters).
    let label = "é".repeat(40_000);
    let line = format!(
        "start Es; end Ee \"{label}\" when t > 1; Es -> Ee;{}port u -> ;",
        " ".repeat(30_000)
    );
    std::fs::write(&file, format!("{line}\n")).unwrap();
    let column = line.find("port u").unwrap() + "port u -> ".len() + 1;
    for command in ["check", "simulate", "graph", "fmt", "learn"] {
        let mut c = egc();
        c.arg(command).arg(&file);
        if command == "learn" {
            c.arg("--out").arg(tmp.path().join("out"));
        }
        let o = c.output().unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{command}: {err}");
        assert!(!err.contains("panicked"), "{command}: {err}");
        assert!(
            err.contains(&format!("long.egraph:1:{column}]")),
            "{command}: {err}"
        );
        assert!(err.contains("…"), "{command}: {err}");
        // The snippet is the span's neighbourhood, not the line.
        assert!(err.len() < 4000, "{command}: {} bytes", err.len());
    }
}

#[test]
fn simulate_reads_standard_input_as_check_does() {
    let file = "examples/hop.learned.egraph";
    let from_file = egc()
        .args(["simulate", file, "--format", "json"])
        .output()
        .unwrap();
    succeeded(&from_file);
    let from_stdin = egc()
        .args(["simulate", "-", "--format", "json"])
        .stdin(std::fs::File::open(file).unwrap())
        .output()
        .unwrap();
    succeeded(&from_stdin);
    assert_eq!(from_stdin.stdout, from_file.stdout);
    let human = egc()
        .args(["simulate", "-"])
        .stdin(std::fs::File::open(file).unwrap())
        .output()
        .unwrap();
    succeeded(&human);
    assert!(String::from_utf8_lossy(&human.stdout).starts_with("<stdin>: simulated"));
}

/// The most resident memory `command` had, in kB, read from /proc while it runs (its
/// output discarded); `None` where there is no /proc.
fn peak_memory_kb(mut command: std::process::Command) -> Option<u64> {
    use std::process::Stdio;
    if !Path::new("/proc/self/status").exists() {
        return None;
    }
    let mut child = command
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let status = format!("/proc/{}/status", child.id());
    let mut peak = 0;
    while child.try_wait().unwrap().is_none() {
        let hwm = std::fs::read_to_string(&status).ok().and_then(|s| {
            let line = s.lines().find(|l| l.starts_with("VmHWM:"))?.to_string();
            line.split_whitespace().nth(1)?.parse::<u64>().ok()
        });
        peak = peak.max(hwm.unwrap_or(0));
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    Some(peak)
}

#[test]
fn a_long_simulation_is_streamed_not_held() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("t.csv");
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
    assert!(peak < 150_000, "{peak} kB");
    let rows = std::io::BufRead::lines(std::io::BufReader::new(std::fs::File::open(&csv).unwrap()))
        .count();
    assert_eq!(rows, 1 + 300_001);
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

/// A URDF chain of `n` links `l0`..: each a 1 kg sphere hanging 0.1 m below the one
/// before on a continuous joint `jK` about y; on one line if `one_line`.
fn urdf_chain(n: usize, one_line: bool) -> String {
    let inertial = "<inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" \
                    iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial>";
    let mut parts = vec!["<robot name=\"chain\">".to_string()];
    for k in 0..n {
        parts.push(format!(
            "<link name=\"l{k}\">{inertial}<collision><geometry><sphere radius=\"0.05\"/>\
             </geometry></collision></link>"
        ));
        if k > 0 {
            parts.push(format!(
                "<joint name=\"j{k}\" type=\"continuous\"><parent link=\"l{}\"/><child \
                 link=\"l{k}\"/><origin xyz=\"0 0 -0.1\"/><axis xyz=\"0 1 0\"/></joint>",
                k - 1
            ));
        }
    }
    parts.push("</robot>".to_string());
    parts.join(if one_line { "" } else { "\n" }) + "\n"
}

/// A short run of robot `r` from `urdf` (beside the file), driving joint `joint` and
/// scoring by `score`.
fn robot_run(dir: &Path, urdf: &str, joint: &str, score: &str) -> PathBuf {
    let file = dir.join("robot.egraph");
    std::fs::write(
        &file,
        format!(
            "robot r from \"{urdf}\";\nworld r {{ duration = 0.02; ground = none; }}\n\
             port u -> {joint};\nstart Es;\nend Ee when t > 0.01;\nEs -> Ee;\n\
             control C on u = bell(width_b: 0.01, width_f: 0.01, peak: 1);\n\
             Es -> C.peak by 0.005;\nmaximize at Ee: {score};\n"
        ),
    )
    .unwrap();
    file
}

#[test]
fn a_robot_of_more_than_256_links_has_every_part_named() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("chain.urdf"), urdf_chain(300, false)).unwrap();
    // The 300th link and the 299th joint: past any 8-bit index.
    let file = robot_run(
        tmp.path(),
        "chain.urdf",
        "j299",
        "l299.z + if(contact(l280), 1, 0)",
    );
    let check = egc().arg("check").arg(&file).output().unwrap();
    succeeded(&check);
    let csv = tmp.path().join("t.csv");
    let o = egc()
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(&csv)
        .output()
        .unwrap();
    succeeded(&o);
    let table = read(&csv);
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    for column in ["j299.q", "j299.u", "l299.z", "contact(l299)"] {
        assert!(header.contains(&column), "no {column}");
    }
    // The torque on j299 is the port's: the pulse reaches the 299th joint.
    let u = header.iter().position(|c| *c == "j299.u").unwrap();
    let pushed = table.lines().skip(1).any(|row| {
        let value: f64 = row.split(',').nth(u).unwrap().parse().unwrap();
        value > 0.5
    });
    assert!(pushed, "j299 was never driven");
}

/// `egc COMMAND FILE` (with `learn`'s cheapest budget), killed after a minute.
fn command_on(command: &str, file: &Path, out: &Path) -> Output {
    let mut c = egc();
    c.arg(command).arg(file);
    if command == "learn" {
        c.arg("--out").arg(out).args(LEARN).arg("--quiet");
    }
    within_a_minute(c)
}

#[test]
fn a_robot_is_imported_from_a_regular_file_of_bounded_size_only() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let fifo = dir.join("fifo.urdf");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    // Past the size a robot file may have, and never read: a sparse file of 17 MiB.
    let huge = dir.join("huge.urdf");
    std::fs::File::create(&huge)
        .unwrap()
        .set_len(17 << 20)
        .unwrap();
    let cases = [
        ("fifo.urdf", "not a regular file"),
        ("/dev/zero", "not a regular file"),
        (".", "is a directory"),
        (
            "huge.urdf",
            "more than the 16777216 bytes (16 MiB) a robot file may have",
        ),
    ];
    for (path, says) in cases {
        let file = robot_run(dir, path, "j1", "t");
        for command in ["check", "simulate", "graph", "learn"] {
            let o = command_on(command, &file, &dir.join("out"));
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(1), "{command} {path}: {err}");
            // (`learn` checks its experiment's copy, which names the robot from there.)
            let named = path.trim_start_matches(['.', '/']);
            assert!(
                err.contains("cannot read robot `r` from `") && err.contains(named),
                "{command} {path}: {err}"
            );
            assert!(err.contains(says), "{command} {path}: {err}");
            // On the statement, where the path is written.
            assert!(
                err.contains("robot.egraph:1:14]"),
                "{command} {path}: {err}"
            );
        }
    }
}

#[test]
fn the_language_server_answers_with_a_document_that_imports_a_fifo_or_a_device() {
    use std::io::{BufRead, Read, Write};
    let tmp = tempfile::tempdir().unwrap();
    let fifo = tmp.path().join("fifo.urdf");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let mut child = egc()
        .arg("lsp")
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let send = |stdin: &mut std::process::ChildStdin, body: serde_json::Value| {
        let text = body.to_string();
        write!(stdin, "Content-Length: {}\r\n\r\n{text}", text.len()).unwrap();
        stdin.flush().unwrap();
    };
    send(
        &mut stdin,
        serde_json::json!({"jsonrpc": "2.0", "id": 1, "method": "initialize",
                           "params": {"capabilities": {}}}),
    );
    send(
        &mut stdin,
        serde_json::json!({"jsonrpc": "2.0", "method": "initialized", "params": {}}),
    );
    for (n, path) in [fifo.to_str().unwrap(), "/dev/zero"].iter().enumerate() {
        send(
            &mut stdin,
            serde_json::json!({"jsonrpc": "2.0", "method": "textDocument/didOpen",
                "params": {"textDocument": {"uri": format!("file:///tmp/doc{n}.egraph"),
                    "languageId": "eventgraph", "version": 1,
                    "text": format!("robot r from \"{path}\";\n")}}}),
        );
    }
    // A request is answered about the texts as they are: both are analysed first.
    send(
        &mut stdin,
        serde_json::json!({"jsonrpc": "2.0", "id": 2, "method": "textDocument/documentSymbol",
            "params": {"textDocument": {"uri": "file:///tmp/doc1.egraph"}}}),
    );
    // Read messages until that answer, on a thread the test gives a minute.
    let stdout = child.stdout.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut reader = std::io::BufReader::new(stdout);
        let mut published = Vec::new();
        loop {
            let mut length = 0;
            loop {
                let mut line = String::new();
                if reader.read_line(&mut line).unwrap() == 0 {
                    return;
                }
                let line = line.trim_end();
                if line.is_empty() {
                    break;
                }
                if let Some(n) = line.strip_prefix("Content-Length: ") {
                    length = n.parse().unwrap();
                }
            }
            let mut body = vec![0; length];
            reader.read_exact(&mut body).unwrap();
            let message: serde_json::Value = serde_json::from_slice(&body).unwrap();
            if message["method"] == "textDocument/publishDiagnostics" {
                published.push(message["params"].to_string());
            }
            if message["id"] == 2 {
                tx.send(published).unwrap();
                return;
            }
        }
    });
    let published = rx.recv_timeout(std::time::Duration::from_secs(60));
    let _ = child.kill();
    let _ = child.wait();
    let published = published.expect("the server did not answer within a minute");
    assert_eq!(published.len(), 2, "{published:?}");
    for p in &published {
        assert!(p.contains("not a regular file"), "{p}");
    }
}

#[test]
fn an_import_shows_nothing_of_a_file_that_is_not_urdf() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let secrets = [
        (
            "passwd",
            "root:x:0:0:SECRET-ROOT:/root:/bin/bash\nuser:SECRET-HASH:1000\n",
        ),
        (
            "key.xml",
            "<?xml version=\"1.0\"?>\n<config password=\"SECRET-XML\"/>\n",
        ),
        ("broken.xml", "<!-- a comment -->\n<config>SECRET-BROKEN<\n"),
        ("binary", "\u{1}\u{2}SECRET-BINARY\u{3}"),
    ];
    for (name, text) in secrets {
        std::fs::write(dir.join(name), text).unwrap();
        let file = robot_run(dir, name, "j1", "t");
        for format in ["human", "short", "json"] {
            let o = egc()
                .arg("check")
                .arg(&file)
                .args(["--format", format])
                .output()
                .unwrap();
            let all = format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
            assert_eq!(o.status.code(), Some(1), "{name}: {all}");
            assert!(!all.contains("SECRET"), "{name} {format}: {all}");
            assert!(
                all.contains("it is not a URDF file"),
                "{name} {format}: {all}"
            );
        }
    }
    // A file meant as a URDF still has its mistakes shown where they are.
    std::fs::write(
        dir.join("typo.urdf"),
        "<robot name=\"r\">\n  <link name=\"a\">\n</robot>\n",
    )
    .unwrap();
    let file = robot_run(dir, "typo.urdf", "j1", "t");
    let o = egc().arg("check").arg(&file).output().unwrap();
    let err = stderr(&o);
    assert!(err.contains("malformed XML"), "{err}");
    assert!(err.contains("<link name=\"a\">"), "{err}");
}

#[test]
fn diagnostics_are_capped_in_number_and_cheap_to_draw() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // 10,000 unknown elements on the one line of a 40 KB URDF: 10,000 warnings.
    let robot = format!(
        "<robot name=\"r\"><link name=\"l0\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" \
         ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link><link \
         name=\"l1\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" \
         iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link><joint name=\"j1\" \
         type=\"continuous\"><parent link=\"l0\"/><child link=\"l1\"/></joint>{}</robot>",
        "<x/>".repeat(10_000)
    );
    std::fs::write(dir.join("many.urdf"), robot).unwrap();
    let warned = robot_run(dir, "many.urdf", "j1", "t");
    // 10,000 syntax errors on one line.
    let broken = dir.join("broken.egraph");
    std::fs::write(&broken, format!("start Es; {}\n", "@; ".repeat(10_000))).unwrap();
    for (file, more) in [
        (&warned, "9,900 more warnings are not shown"),
        (&broken, "more errors are not shown"),
    ] {
        for format in ["human", "short", "json"] {
            let mut c = egc();
            c.arg("check").arg(file).args(["--format", format]);
            let o = c.output().unwrap();
            let all = format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
            assert!(all.len() < 200_000, "{format}: {} bytes", all.len());
            match format {
                "json" => {
                    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
                    let entry = v["files"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .find(|f| f["diagnostics"].as_array().unwrap().len() == 100)
                        .unwrap_or_else(|| panic!("{v}"));
                    let not_shown = &entry["not_shown"];
                    let count = |k: &str| not_shown[k].as_u64().unwrap_or(0);
                    assert!(count("errors") + count("warnings") >= 9_900, "{not_shown}");
                }
                _ => assert!(all.contains(more), "{format}: {all}"),
            }
            let mut c = egc();
            c.arg("check").arg(file).args(["--format", format]);
            if let Some(peak) = peak_memory_kb(c) {
                assert!(peak < 200_000, "{format}: {peak} kB");
            }
        }
    }
}

/// A robot block of two links whose first is `link` and whose joint is `joint`, run in
/// its own world.
fn robot_block(link: &str, joint: &str) -> String {
    format!(
        "robot r {{\n    base = fixed;\n    {link}\n    joint j1: a -> b ({joint});\n    \
         link b (mass: 1, shape: sphere(0.1));\n}}\nworld r {{ duration = 0.02; }}\n\
         port u -> j1;\nstart Es;\nend Ee when t > 0.01;\nEs -> Ee;\n\
         control C on u = bell(width_b: 0.01, width_f: 0.01, peak: 1);\n\
         Es -> C.peak by 0.005;\nmaximize at Ee: t;\n"
    )
}

/// `egc check` of `text` as `name` in `dir`: exit code 1, stderr containing every one of
/// `says` and none of `not`.
fn check_refuses(dir: &Path, name: &str, text: &str, says: &[&str], not: &[&str]) {
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    let o = egc().arg("check").arg(&file).output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{name}: {err}");
    for s in says {
        assert!(err.contains(s), "{name}: no {s:?} in {err}");
    }
    for s in not {
        assert!(!err.contains(s), "{name}: {s:?} in {err}");
    }
}

#[test]
fn impossible_or_overflowing_inertias_are_refused_where_they_are_written() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let axis = "axis: [0, 1, 0]";
    let cases = [
        (
            "link a (mass: 1, inertia: [0.1, 0.1, 0.3]);",
            "izz (0.3) is more than ixx + iyy (0.2)",
        ),
        (
            "link a (mass: 1, inertia: [0.1, 0.1, 0.1, 0.2, 0, 0]);",
            "not positive definite",
        ),
        (
            "link a (mass: 1, inertia: [1, 1, 2.05, 0.05, 0, 0]);",
            "its largest principal moment",
        ),
        (
            "link a (mass: 1, inertia: [1e300, 1e300, 1e300]);",
            "it is too large: 1e300 is more than 1e50 kg m^2",
        ),
        (
            "link a (mass: 1e300, shape: sphere(0.1));",
            "`mass` must be at most 1e50 kg",
        ),
        (
            "link a (mass: 1, shape: box(1e200, 1e200, 1e200));",
            "the inertia of this shape as a solid of 1 kg is impossible: it is not finite",
        ),
    ];
    for (k, (link, says)) in cases.iter().enumerate() {
        check_refuses(
            dir,
            &format!("block{k}.egraph"),
            &robot_block(link, axis),
            &[says, &format!("block{k}.egraph:3:")],
            &["neither a shape nor an inertia", "cannot be zero"],
        );
    }
    // A long axis is a direction, not an overflow.
    let file = dir.join("axis.egraph");
    let text = robot_block(
        "link a (mass: 1, shape: sphere(0.1));",
        "axis: [1e308, 1e308, 0]",
    );
    std::fs::write(&file, text).unwrap();
    succeeded(&egc().arg("check").arg(&file).output().unwrap());

    // The same of a URDF file, on its `<inertia>`; and turned by `rpy`, where a large
    // tensor overflows.
    let urdf = |inertia: &str, rpy: &str| {
        format!(
            "<robot name=\"r\">\n<link name=\"l0\">\n<inertial><origin rpy=\"{rpy}\"/><mass \
             value=\"1\"/>\n<inertia {inertia}/></inertial>\n</link>\n<link name=\"l1\">\
             <inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" \
             iyz=\"0\" izz=\"1\"/></inertial></link>\n<joint name=\"j1\" type=\"continuous\">\
             <parent link=\"l0\"/><child link=\"l1\"/><axis xyz=\"1e308 1e308 0\"/></joint>\n\
             </robot>\n"
        )
    };
    let cases = [
        (
            "ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.3\"",
            "0 0 0",
            "izz (0.3) is more than ixx + iyy (0.2)",
        ),
        (
            "ixx=\"1e40\" ixy=\"1e40\" ixz=\"0\" iyy=\"1e308\" iyz=\"0\" izz=\"1e308\"",
            "0.3 0.2 0.1",
            "it is too large",
        ),
    ];
    for (k, (inertia, rpy, says)) in cases.iter().enumerate() {
        std::fs::write(dir.join(format!("r{k}.urdf")), urdf(inertia, rpy)).unwrap();
        let text =
            std::fs::read_to_string(robot_run(dir, &format!("r{k}.urdf"), "j1", "t")).unwrap();
        check_refuses(
            dir,
            &format!("urdf{k}.egraph"),
            &text,
            &[says, &format!("r{k}.urdf:4:2]")],
            &["axis is zero"],
        );
    }
}

#[test]
fn a_robot_path_with_a_line_break_is_refused_at_check_time() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join("a\nb.urdf"), urdf_chain(2, false)).unwrap();
    let text = std::fs::read_to_string(robot_run(dir, "a\\nb.urdf", "j1", "t")).unwrap();
    check_refuses(
        dir,
        "newline.egraph",
        &text,
        &[
            "cannot read robot `r` from `a\\nb.urdf`: the path holds a line break",
            "newline.egraph:1:14]",
        ],
        &[],
    );
}

#[test]
fn messages_say_what_is_wrong() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // A robot block of 501 links is long, but no statement of it is.
    let mut block = String::from("robot r {\n    link l0 (mass: 1, shape: sphere(0.1));\n");
    for k in 1..=500 {
        block.push_str(&format!(
            "    joint j{k}: l{} -> l{k} (origin: [0, 0, -0.1], type: continuous);\n    \
             link l{k} (mass: 1, shape: sphere(0.1) at [0, 0, -0.05]);\n",
            k - 1
        ));
    }
    block.push_str("}\nworld r { duration = 0.02; ground = none; }\nport u -> j500;\n");
    block.push_str("start Es;\nend Ee when t > 0.01;\nEs -> Ee;\n");
    block.push_str("control C on u = bell(width_b: 0.01, width_f: 0.01, peak: 1);\n");
    block.push_str("Es -> C.peak by 0.005;\nmaximize at Ee: l500.z;\n");
    let file = dir.join("long.egraph");
    std::fs::write(&file, &block).unwrap();
    succeeded(&egc().arg("check").arg(&file).output().unwrap());

    // Numbers compactly, not with 300 digits.
    check_refuses(
        dir,
        "huge.egraph",
        "world hopper { dt = -1e300; }\nstart Es;\nend Ee when t > 1;\nEs -> Ee;\n",
        &["not -1e300"],
        &["0000000000"],
    );

    // `--format short` keeps the reason a robot cannot be read; an absolute path is
    // not said to be relative.
    let missing = dir.join("missing.urdf");
    let file = robot_run(dir, missing.to_str().unwrap(), "j1", "t");
    let o = egc()
        .arg("check")
        .arg(&file)
        .args(["--format", "short"])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("No such file or directory"), "{out}");
    let o = egc().arg("check").arg(&file).output().unwrap();
    assert!(!stderr(&o).contains("relative"), "{}", stderr(&o));
    let file = robot_run(dir, "missing.urdf", "j1", "t");
    let o = egc().arg("check").arg(&file).output().unwrap();
    assert!(
        stderr(&o).contains("relative to the directory"),
        "{}",
        stderr(&o)
    );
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
        let o = egc()
            .args(["learn", "--quiet", "--resume"])
            .arg(&out)
            .output()
            .unwrap();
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
