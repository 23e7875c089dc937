//! `egc check` end to end: exit codes, the three formats, colour, unreadable files.

use std::path::Path;

use assert_cmd::Command;

fn egc() -> Command {
    let mut c = Command::cargo_bin("egc").expect("the egc binary");
    c.current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ui"));
    c
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn examples_check_clean() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::cargo_bin("egc")
        .expect("binary")
        .current_dir(root)
        .args([
            "check",
            "examples/thesis/hop.egraph",
            "examples/thesis/hop_loose_hip.egraph",
            "examples/thesis/hop_loose_hip_balance.egraph",
        ])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    // A clean file is one line on standard error, and nothing on standard output.
    assert_eq!(
        text(&out.stderr),
        "examples/thesis/hop.egraph: ok\nexamples/thesis/hop_loose_hip.egraph: ok\nexamples/thesis/hop_loose_hip_balance.egraph: ok\n"
    );
    assert!(out.stdout.is_empty());
}

#[test]
fn a_file_with_warnings_is_not_called_ok() {
    let out = egc()
        .args(["check", "EG200/unused_port.egraph"])
        .output()
        .expect("runs");
    assert!(!text(&out.stderr).contains(": ok"), "{}", text(&out.stderr));
}

/// A file of parameters and no objective: `check` warns (EG207), `learn` and `evolve`
/// exit 1, as for any wrong file, and write nothing.
#[test]
fn learning_without_an_objective_is_a_wrong_file() {
    let tmp = tempfile::tempdir().unwrap();
    let out = egc()
        .args(["check", "EG207/nothing_to_maximize.egraph"])
        .output()
        .expect("runs");
    assert!(text(&out.stderr).contains("EG207"), "{}", text(&out.stderr));
    for command in ["learn", "evolve"] {
        let dir = tmp.path().join(command);
        let out = egc()
            .args([command, "EG207/nothing_to_maximize.egraph", "-o"])
            .arg(&dir)
            .output()
            .expect("runs");
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{command}: {err}");
        assert!(err.contains("no `maximize`"), "{command}: {err}");
        assert!(!dir.exists(), "{command} wrote {}", dir.display());
    }
}

#[test]
fn errors_exit_1_with_a_graphical_report() {
    let out = egc()
        .args(["check", "EG006/two_references.egraph"])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("EG006"), "{err}");
    assert!(
        err.contains("first edge into it") && err.contains("second edge into it"),
        "{err}"
    );
    assert!(
        err.contains("EG006/two_references.egraph: 1 error"),
        "{err}"
    );
    // stderr is not a terminal here: no colour.
    assert!(!err.contains('\u{1b}'), "{err}");
}

#[test]
fn warnings_alone_exit_0() {
    let out = egc()
        .args(["check", "EG200/unused_port.egraph"])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(0));
    let err = text(&out.stderr);
    assert!(err.contains("EG200") && err.contains("1 warning"), "{err}");
}

#[test]
fn one_bad_file_among_good_ones_exits_1() {
    let out = egc()
        .args([
            "check",
            "ok/minimal.egraph",
            "EG101/unknown_node.egraph",
            "EG200/unused_port.egraph",
        ])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn short_format_is_one_line_per_diagnostic() {
    let out = egc()
        .args([
            "check",
            "--format",
            "short",
            "EG101/unknown_node.egraph",
            "EG200/unused_port.egraph",
        ])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
    insta::assert_snapshot!(text(&out.stdout), @r"
    EG101/unknown_node.egraph:22:1: error[EG101]: unknown node `E3`
    EG101/unknown_node.egraph:23:1: error[EG101]: unknown node `e1`
    EG200/unused_port.egraph:8:6: warning[EG200]: the port `u2` is not written by any control node
    ");
    assert!(out.stderr.is_empty());
}

#[test]
fn json_format_covers_every_file() {
    let files = [
        "EG006/two_references.egraph",
        "ok/minimal.egraph",
        "EG120/duplicate_key.egraph",
    ];
    let out = egc()
        .args(["check", "--format", "json"])
        .args(files)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON document");
    assert_eq!(v["version"], 1);
    let listed = v["files"].as_array().expect("files");
    assert_eq!(listed.len(), files.len());
    for (f, name) in listed.iter().zip(files) {
        assert_eq!(f["file"], name);
        let source = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("tests/ui")
                .join(name),
        )
        .expect("fixture");
        for d in f["diagnostics"].as_array().expect("diagnostics") {
            assert!(d["code"].as_str().is_some_and(|c| c.starts_with("EG")));
            assert!(["error", "warning"].contains(&d["severity"].as_str().unwrap_or("")));
            assert!(d["message"].is_string());
            let labels = d["labels"].as_array().expect("labels");
            assert!(!labels.is_empty());
            for l in labels {
                // line/column recomputed from the offset, independently of the checker.
                let offset = l["offset"].as_u64().expect("offset") as usize;
                let length = l["length"].as_u64().expect("length") as usize;
                assert!(offset + length <= source.len());
                let before = &source[..offset];
                let line = before.matches('\n').count() + 1;
                let column = before.rsplit('\n').next().unwrap_or("").chars().count() + 1;
                assert_eq!(l["line"].as_u64(), Some(line as u64));
                assert_eq!(l["column"].as_u64(), Some(column as u64));
            }
        }
    }
    assert_eq!(listed[1]["diagnostics"].as_array().map(Vec::len), Some(0));
    assert_eq!(listed[2]["diagnostics"].as_array().map(Vec::len), Some(2));
}

#[test]
fn unreadable_file_exits_2() {
    let dir = tempfile::tempdir().expect("tempdir");
    let missing = dir.path().join("missing.egraph");
    let out = egc().args(["check"]).arg(&missing).output().expect("runs");
    assert_eq!(out.status.code(), Some(2));
    // Filter the temporary path and the OS error number out of the message.
    let mut err = text(&out.stderr).replace(&missing.display().to_string(), "[TMP]/missing.egraph");
    if let Some(i) = err.find(" (os error") {
        err.truncate(i);
    }
    insta::assert_snapshot!(err.trim_end(), @"error: cannot read `[TMP]/missing.egraph`: No such file or directory");
}

#[test]
fn bad_arguments_exit_2() {
    let out = egc()
        .args(["check", "--format", "xml", "ok/minimal.egraph"])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("xml"));
    let out = egc().args(["check"]).output().expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let out = egc().args(["frobnicate"]).output().expect("runs");
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn help_exits_0_and_names_the_formats() {
    let out = egc().args(["check", "--help"]).output().expect("runs");
    assert_eq!(out.status.code(), Some(0));
    let help = text(&out.stdout);
    assert!(
        help.contains("human") && help.contains("short") && help.contains("json"),
        "{help}"
    );
}

#[test]
fn no_color_env_is_honoured() {
    let out = egc()
        .env("NO_COLOR", "1")
        .args(["check", "EG006/two_references.egraph"])
        .output()
        .expect("runs");
    assert!(!text(&out.stderr).contains('\u{1b}'));
}

#[test]
fn a_dash_reads_standard_input() {
    let source = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ui/EG006/two_references.egraph"),
    )
    .expect("fixture");
    let out = egc()
        .args(["check", "--format", "short", "-"])
        .write_stdin(source)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
    let from_file = egc()
        .args(["check", "--format", "short", "EG006/two_references.egraph"])
        .output()
        .expect("runs");
    let want = text(&from_file.stdout).replace("EG006/two_references.egraph", "<stdin>");
    assert_eq!(text(&out.stdout), want);
}

/// An unreadable file is listed in the JSON with its error, beside the files that
/// were read; the other fields keep their shape.
#[test]
fn json_lists_an_unreadable_file_with_its_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    let latin1 = dir.path().join("latin1.egraph");
    std::fs::write(&latin1, b"start Es;\n// caf\xe9\n").expect("write");
    let out = egc()
        .args(["check", "--format", "json", "EG006/two_references.egraph"])
        .arg(&latin1)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let files = json["files"].as_array().expect("files");
    assert_eq!(files.len(), 2);
    assert!(files[0].get("error").is_none(), "{json}");
    assert_eq!(files[0]["diagnostics"].as_array().map(Vec::len), Some(1));
    assert_eq!(files[1]["file"], latin1.display().to_string());
    assert_eq!(files[1]["diagnostics"], serde_json::json!([]));
    // The invalid byte is the 17th: `start Es;\n// caf` is 16 bytes.
    assert_eq!(
        files[1]["error"],
        "invalid UTF-8 at byte 16: the file must be UTF-8 text"
    );
    assert!(text(&out.stderr).contains("invalid UTF-8 at byte 16"));
}
