//! Helpers shared by the tests of the commands that learn (`learn`, `evolve`,
//! `compare`): the binary, a cheap example, reading what they wrote.

#![allow(dead_code)] // Each test file uses its own part.

use std::path::{Path, PathBuf};
use std::process::Command;

use assert_cmd::cargo::CommandCargoExt;

pub fn egc() -> Command {
    Command::cargo_bin("egc").expect("the binary is built")
}

/// The hop example with a short time limit, so each evaluation is cheap.
pub fn short_hop(dir: &Path) -> PathBuf {
    let src = std::fs::read_to_string("examples/thesis/hop.egraph").unwrap();
    assert!(src.contains("duration = 4.0;"));
    let path = dir.join("hop_short.egraph");
    std::fs::write(&path, src.replace("duration = 4.0;", "duration = 0.9;")).unwrap();
    path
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
