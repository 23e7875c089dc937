//! Hostile input files: robots imported from a FIFO, a device, a directory, a huge or
//! a non-URDF file, robots of hundreds of links and impossible inertias, a path with a
//! line break, a line of 70,000 columns, a flood of diagnostics, a file on standard
//! input. Each is a clear error where it is written (or works), cheap to draw, and
//! nothing panics; the commands that write experiments are `cli_hostile`'s.

#![cfg(unix)]

mod cli_common;

use std::path::{Path, PathBuf};
use std::process::Output;

use cli_common::{
    LEARN, egc, egc_output, peak_memory_kb, simulate_into, stderr, succeeded, within_a_minute,
};

fn mkfifo(path: &Path) {
    let made = std::process::Command::new("mkfifo").arg(path).status();
    assert!(made.unwrap().success(), "mkfifo {}", path.display());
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
    let from_file = egc_output(["simulate", file, "--format", "json"]);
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
    let table = simulate_into(&file, "--out", "t.csv");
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
    mkfifo(&fifo);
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
    mkfifo(&fifo);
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
