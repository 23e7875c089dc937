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
