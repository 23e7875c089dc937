//! `egc fmt` end to end: in place, `--check`, stdin to stdout, files with syntax
//! errors left alone, exit codes.

use assert_cmd::Command;

fn egc() -> Command {
    Command::cargo_bin("egc").expect("the egc binary")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

const MESSY: &str = "start   Es ;end Ee when t>1;   // stop\nEs->Ee;\n";
const CANONICAL: &str = "start Es;\nend Ee when t > 1;  // stop\nEs -> Ee;\n";

#[test]
fn formats_in_place() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("a.egraph");
    std::fs::write(&path, MESSY).expect("write");
    let out = egc().arg("fmt").arg(&path).output().expect("runs");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(std::fs::read_to_string(&path).expect("read"), CANONICAL);
    // Nothing but the file is left in the directory (the temporary file was renamed).
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .expect("list")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("a.egraph")]);
}

#[test]
fn check_writes_nothing_and_names_the_files_that_would_change() {
    let dir = tempfile::tempdir().expect("temp dir");
    let messy = dir.path().join("messy.egraph");
    let clean = dir.path().join("clean.egraph");
    std::fs::write(&messy, MESSY).expect("write");
    std::fs::write(&clean, CANONICAL).expect("write");
    let out = egc()
        .args(["fmt", "--check"])
        .arg(&messy)
        .arg(&clean)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
    let listed = text(&out.stdout);
    assert!(listed.contains("messy.egraph"), "{listed}");
    assert!(!listed.contains("clean.egraph"), "{listed}");
    assert_eq!(std::fs::read_to_string(&messy).expect("read"), MESSY);

    let out = egc()
        .args(["fmt", "--check"])
        .arg(&clean)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stdout));
    assert!(out.stdout.is_empty());
}

#[test]
fn stdin_to_stdout() {
    for args in [vec!["fmt"], vec!["fmt", "-"]] {
        let out = egc().args(&args).write_stdin(MESSY).output().expect("runs");
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        assert_eq!(text(&out.stdout), CANONICAL);
    }
}

#[test]
fn syntax_errors_leave_the_file_alone() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("broken.egraph");
    let broken = "start Es;\nend Ee when ;\nEs ->   Ee;\n";
    std::fs::write(&path, broken).expect("write");
    let out = egc()
        .arg("fmt")
        .arg(&path)
        .env("NO_COLOR", "1")
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("EG100"), "{err}");
    assert!(err.contains("broken.egraph:2:"), "{err}");
    assert!(err.contains("not formatted"), "{err}");
    assert_eq!(std::fs::read_to_string(&path).expect("read"), broken);
}

#[test]
fn unreadable_file_is_exit_2() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = egc()
        .arg("fmt")
        .arg(dir.path().join("missing.egraph"))
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("cannot read"));
}

#[test]
fn examples_pass_fmt_check() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = egc()
        .current_dir(root)
        .args([
            "fmt",
            "--check",
            "examples/thesis/hop.egraph",
            "examples/thesis/hop_loose_hip.egraph",
            "examples/thesis/hop_loose_hip_balance.egraph",
        ])
        .output()
        .expect("runs");
    assert_eq!(
        out.status.code(),
        Some(0),
        "would change: {}",
        text(&out.stdout)
    );
}

#[cfg(unix)]
#[test]
fn a_symbolic_link_stays_a_link() {
    let dir = tempfile::tempdir().expect("temp dir");
    let real = dir.path().join("real.egraph");
    let link = dir.path().join("link.egraph");
    std::fs::write(&real, MESSY).expect("write");
    std::os::unix::fs::symlink(&real, &link).expect("symlink");
    let out = egc().arg("fmt").arg(&link).output().expect("runs");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(
        std::fs::symlink_metadata(&link)
            .expect("stat")
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read_to_string(&real).expect("read"), CANONICAL);
}
