//! Helpers shared by the tests of the commands that learn (`learn`, `evolve`,
//! `compare`): the binary, a cheap example and budget, reading what they wrote, and a
//! command's outcome (its standard error, success, a bound on its time, its peak memory).

#![allow(dead_code)] // Each test file uses its own part.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use assert_cmd::cargo::CommandCargoExt;

pub fn egc() -> Command {
    Command::cargo_bin("egc").expect("the binary is built")
}

/// What `egc ARGS` did.
pub fn egc_output<S: AsRef<std::ffi::OsStr>>(args: impl IntoIterator<Item = S>) -> Output {
    egc().args(args).output().unwrap()
}

/// `egc COMMAND --quiet --resume DIR`, not yet run.
pub fn resume_command(command: &str, dir: &Path) -> Command {
    let mut c = egc();
    c.args([command, "--quiet", "--resume"]).arg(dir);
    c
}

/// What `egc COMMAND --quiet --resume DIR` did.
pub fn resume(command: &str, dir: &Path) -> Output {
    resume_command(command, dir).output().unwrap()
}

/// The objective `egc simulate ARGS --format json` reports (it must succeed).
pub fn simulated_objective<S: AsRef<std::ffi::OsStr>>(args: impl IntoIterator<Item = S>) -> f64 {
    let o = egc()
        .arg("simulate")
        .args(args)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    v["objective"].as_f64().expect("an objective")
}

/// What `egc simulate FILE FLAG PATH` writes to PATH (`name` in a temporary directory);
/// the command must succeed.
pub fn simulate_into(file: impl AsRef<std::ffi::OsStr>, flag: &str, name: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    let o = egc()
        .arg("simulate")
        .arg(file.as_ref())
        .arg(flag)
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{:?}: {}",
        file.as_ref(),
        String::from_utf8_lossy(&o.stderr)
    );
    read(&path)
}

/// The trajectory `egc simulate FILE --out` writes: each row's values by column name.
pub fn trajectory(
    file: impl AsRef<std::ffi::OsStr>,
) -> Vec<std::collections::HashMap<String, f64>> {
    let text = simulate_into(file, "--out", "t.csv");
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    reader
        .records()
        .map(|rec| {
            let rec = rec.unwrap();
            header
                .iter()
                .cloned()
                .zip(rec.iter().map(|v| v.parse::<f64>().unwrap()))
                .collect()
        })
        .collect()
}

/// The hop example with a short time limit, so each evaluation is cheap.
pub fn short_hop(dir: &Path) -> PathBuf {
    let src = std::fs::read_to_string("examples/thesis/hop.egraph").unwrap();
    assert!(src.contains("duration = 4.0;"));
    let path = dir.join("hop_short.egraph");
    std::fs::write(&path, src.replace("duration = 4.0;", "duration = 0.9;")).unwrap();
    path
}

/// The monopod example and its URDF, copied into `dir` (so the test may edit the robot).
pub fn monopod(dir: &Path) -> (PathBuf, PathBuf) {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/robots");
    let file = dir.join("monopod.egraph");
    let urdf = dir.join("monopod.urdf");
    std::fs::copy(examples.join("monopod.egraph"), &file).unwrap();
    std::fs::copy(examples.join("monopod.urdf"), &urdf).unwrap();
    (file, urdf)
}

/// The body of the monopod ten times as heavy.
pub fn heavier(urdf: &Path) {
    let text = read(urdf);
    assert!(text.contains(r#"<mass value="5.0"/>"#));
    std::fs::write(
        urdf,
        text.replace(r#"<mass value="5.0"/>"#, r#"<mass value="50.0"/>"#),
    )
    .unwrap();
}

pub fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `egc COMMAND` on the monopod example (a robot imported from a URDF file beside it),
/// run from another directory with `budget`, then checked: the experiment's copies
/// (`input.egraph`, `best.egraph`) find the robot from the experiment's directory, and
/// `--resume` with the file given again is accepted. Returns that directory (in `temp`).
pub fn imported_robot_from_elsewhere(command: &str, budget: &[&str], temp: &Path) -> PathBuf {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/robots/monopod.egraph");
    let file = file.to_str().unwrap();
    let run = |args: &[&str]| {
        let o = egc()
            .current_dir(temp)
            .arg(command)
            .args(args)
            .arg("--quiet")
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    run(&[&[file, "--out", "exp"][..], budget].concat());
    let dir = temp.join("exp");
    for copy in ["input.egraph", "best.egraph"] {
        let c = egc().arg("check").arg(dir.join(copy)).output().unwrap();
        assert!(
            c.status.success(),
            "{copy}: {}",
            String::from_utf8_lossy(&c.stderr)
        );
    }
    run(&["--resume", "exp", file]);
    dir
}

/// The cheapest `learn` there is: one run of the short hop, one generation.
pub const LEARN: [&str; 4] = ["--runs", "1", "--generations", "1"];

/// `command`'s output; a command that has not ended after a minute is killed, and the
/// test fails (rather than hanging).
pub fn within_a_minute(mut command: std::process::Command) -> Output {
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

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn succeeded(o: &Output) {
    assert!(o.status.success(), "{}", stderr(o));
}

/// The most resident memory `command` had, in kB, read from /proc while it runs (its
/// output discarded); `None` where there is no /proc.
pub fn peak_memory_kb(mut command: std::process::Command) -> Option<u64> {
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

/// Wait until `log` (a run's `run-NN.evals.csv`) holds an evaluation: by then the
/// command holds its locks and its Ctrl-C handler is in place.
pub fn wait_for_evaluations(log: &Path) {
    let t0 = std::time::Instant::now();
    while std::fs::metadata(log).map_or(true, |m| m.len() == 0) {
        assert!(
            t0.elapsed() < std::time::Duration::from_secs(60),
            "no evaluation logged"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// `command` (a `learn` or `evolve`) started, its standard error dropped, once it has
/// logged an evaluation into `log` (by then it holds its locks and its Ctrl-C handler
/// is in place).
pub fn started_logging(mut command: Command, log: &Path) -> std::process::Child {
    let child = command.stderr(std::process::Stdio::null()).spawn().unwrap();
    wait_for_evaluations(log);
    child
}

/// `command` (writing to `dir`) interrupted with Ctrl-C once its first run has logged an
/// evaluation; its exit status.
pub fn interrupted(command: Command, dir: &Path) -> std::process::ExitStatus {
    let log = dir.join("runs").join("run-00.evals.csv");
    interrupt(started_logging(command, &log))
}

/// Ctrl-C for `child`, as a terminal sends it; its exit status.
pub fn interrupt(mut child: std::process::Child) -> std::process::ExitStatus {
    // SAFETY: sending a signal to our own child process.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    child.wait().unwrap()
}
