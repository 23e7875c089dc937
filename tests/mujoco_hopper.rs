//! The MuJoCo model of the hopper that egc is timed against (benches/mujoco/hopper.xml)
//! is the same robot as egc's built-in `hopper`: benches/mujoco/compare.py drives both
//! with the same torques from the same state and requires every joint angle, L0's
//! centre and the centre of mass to agree to 1e-8 over 1 s.
//!
//! The script needs Python 3 with MuJoCo (`pip install mujoco`); `EGC_PYTHON` names the
//! interpreter (default `python3`). Without it this test says that it skipped and passes.

use std::path::PathBuf;
use std::process::Command;

#[test]
fn the_timed_mujoco_model_moves_as_egc_does() {
    let python = std::env::var("EGC_PYTHON").unwrap_or_else(|_| "python3".into());
    let found = Command::new(&python)
        .args(["-c", "import mujoco, numpy"])
        .output();
    if !matches!(found, Ok(ref out) if out.status.success()) {
        eprintln!(
            "skipped: `{python}` cannot import mujoco and numpy (pip install mujoco), \
             or set EGC_PYTHON to an interpreter that can"
        );
        return;
    }
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/mujoco/compare.py");
    let out = Command::new(&python)
        .arg(&script)
        .args(["check", "--egc", env!("CARGO_BIN_EXE_egc")])
        .output()
        .expect("compare.py runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "compare.py check failed:\n{stdout}{stderr}"
    );
    // The pulses moved the robot: a check of a robot standing still would prove nothing.
    let moved: f64 = stdout
        .split("the knee moved ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no knee motion in:\n{stdout}"));
    assert!(moved > 0.5, "the knee moved only {moved} rad:\n{stdout}");
    assert!(stdout.contains("agree to 1e-8"), "{stdout}");
}
