//! What the commands do to the files and streams they are given: a FIFO or a device is
//! written into, a symbolic link stays a link, `fmt` keeps a file's permissions and hard
//! links, a closed pipe ends a command quietly, a full disk is exit 2, and a file that
//! is not UTF-8 is refused alike by every command.

#![cfg(unix)]

use std::io::Read;
use std::os::unix::fs::{FileTypeExt, MetadataExt, PermissionsExt};
use std::process::{Command, Stdio};

use assert_cmd::cargo::CommandCargoExt;

fn egc() -> Command {
    Command::cargo_bin("egc").expect("the binary is built")
}

fn mkfifo(path: &std::path::Path) -> bool {
    Command::new("mkfifo")
        .arg(path)
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn simulate_writes_into_a_fifo_and_through_a_link() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("trajectory.csv");
    if !mkfifo(&fifo) {
        eprintln!("skipped: mkfifo is not available");
        return;
    }
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let target = dir.path().join("motion.svg");
    let link = dir.path().join("link.svg");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let out = egc()
        .args(["simulate", "examples/hop.learned.egraph", "--out"])
        .arg(&fifo)
        .arg("--svg")
        .arg(&link)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = reader.join().unwrap();
    assert!(csv.starts_with("t,L0.x,"), "{}", &csv[..csv.len().min(80)]);
    // Still a FIFO, still a link, and the link's target holds the picture.
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(&target)
            .unwrap()
            .starts_with("<svg")
    );
}

/// `--out /dev/stdout` is a link to `/proc/self/fd/1`, which for a pipe links on to a
/// name that does not open (`pipe:[...]`): the pipe is written into under the name given.
#[test]
fn simulate_writes_into_dev_stdout_when_it_is_a_pipe() {
    if !std::path::Path::new("/dev/stdout").exists() {
        eprintln!("skipped: no /dev/stdout");
        return;
    }
    let out = egc()
        .args([
            "simulate",
            "examples/hop.learned.egraph",
            "--duration",
            "0.01",
            "--out",
            "/dev/stdout",
        ])
        .stdout(Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    // The header, then one row per step of 1 ms: t = 0, ..., 0.010.
    // (The summary shares the stream: a row is a line whose first field is a number.)
    let header = stdout.lines().filter(|l| l.starts_with("t,L0.x,")).count();
    let rows = stdout
        .lines()
        .filter(|l| l.split(',').count() > 2 && l.split(',').all(|f| f.parse::<f64>().is_ok()))
        .count();
    assert_eq!((header, rows), (1, 11), "{stdout}");
}

#[test]
fn fmt_keeps_permissions_and_hard_links() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("messy.egraph");
    let other = dir.path().join("same.egraph");
    std::fs::write(&file, "start   Es;\nend Ee when t>1;\nEs->Ee;\n").unwrap();
    std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o640)).unwrap();
    std::fs::hard_link(&file, &other).unwrap();
    let out = egc().arg("fmt").arg(&file).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let formatted = std::fs::read_to_string(&file).unwrap();
    assert!(formatted.contains("start Es;"), "{formatted}");
    // The other name sees the new text: it is the same file.
    assert_eq!(std::fs::read_to_string(&other).unwrap(), formatted);
    let meta = std::fs::metadata(&file).unwrap();
    assert_eq!(meta.nlink(), 2);
    assert_eq!(meta.mode() & 0o777, 0o640);
}

#[test]
fn a_closed_pipe_ends_a_command_quietly() {
    for args in [
        &[
            "simulate",
            "examples/hop.learned.egraph",
            "--format",
            "json",
        ][..],
        &["simulate", "examples/hop.learned.egraph"][..],
        &["graph", "examples/hop.egraph"][..],
    ] {
        let mut child = egc()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Read one byte, then close the pipe, as `| head -c 1` does.
        let mut stdout = child.stdout.take().unwrap();
        let mut byte = [0u8; 1];
        stdout.read_exact(&mut byte).unwrap();
        drop(stdout);
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
    }
}

#[test]
fn a_full_disk_is_exit_2_with_a_message() {
    let full = std::path::Path::new("/dev/full");
    if !full.exists() {
        eprintln!("skipped: no /dev/full");
        return;
    }
    let out = egc()
        .args(["simulate", "examples/hop.learned.egraph"])
        .stdout(std::fs::File::create(full).unwrap())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("cannot write to standard output"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");

    let out = egc()
        .args([
            "simulate",
            "examples/hop.learned.egraph",
            "--out",
            "/dev/full",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("cannot write `/dev/full`"), "{stderr}");
    // The device is still a device.
    assert!(!std::fs::metadata(full).unwrap().is_file());
}

/// Every command that reads an `.egraph` file reads it the one way: a file that is not
/// UTF-8 is refused, exit 2, with the position of its first invalid byte.
#[test]
fn every_command_names_the_first_byte_that_is_not_utf8() {
    let dir = tempfile::tempdir().unwrap();
    let latin1 = dir.path().join("latin1.egraph");
    // `start Es;\n// caf` is 16 bytes: the invalid one is at byte 16.
    let bytes = b"start Es;\n// caf\xe9\n";
    std::fs::write(&latin1, bytes).unwrap();
    let want = format!(
        "error: cannot read `{}`: invalid UTF-8 at byte 16",
        latin1.display()
    );
    for args in [
        &["check"][..],
        &["graph"][..],
        &["graph", "--format", "svg"][..],
        &["simulate"][..],
        &["fmt"][..],
        &["fmt", "--check"][..],
        &["learn", "--out", "never-written"][..],
        &["evolve", "--out", "never-written"][..],
    ] {
        let out = egc()
            .current_dir(dir.path())
            .args(args)
            .arg(&latin1)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(&want), "{args:?}: {stderr}");
    }
    // Standard input, where a command reads it.
    for args in [&["check", "-"][..], &["fmt"][..]] {
        let mut child = egc()
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::io::Write::write_all(&mut child.stdin.take().unwrap(), bytes).unwrap();
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains("invalid UTF-8 at byte 16"),
            "{args:?}: {stderr}"
        );
    }
    assert!(!dir.path().join("never-written").exists());
}
