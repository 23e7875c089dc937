//! egc's reading of a URDF robot against Pinocchio's, through tests/pinocchio/reference.py.
//!
//! The script needs Python 3 with Pinocchio (`pip install pin`); `EGC_PYTHON` names the
//! interpreter (default `python3`). Without it these tests say that they skipped and
//! pass.
//!
//! What is compared: the links' centres of mass in the world at given joint positions
//! (the robot's origins, axes, centres of mass, merges and mount, against Pinocchio's
//! kinematics), the reference trajectory's columns against the robot's state names,
//! and the motion itself: `egc simulate` runs the robot's EventGraph (bell pulses on
//! every joint) for 1 s, and Pinocchio integrates the same URDF from the same state
//! under the torques egc recorded (its `JOINT.u` columns); every joint angle and every
//! link's centre of mass agree to 1e-6.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use egc::sim::robot::{JointKind, Pose, Robot};
use egc::urdf::{Defaults, read};
use nalgebra::{Rotation3, Unit, Vector3};

/// The defaults `robot NAME from "x.urdf";` reads a URDF file with (the limit spring and
/// damper of the robot block, no armature).
const DEFAULTS: Defaults = Defaults {
    limit_stiffness: 100.0,
    limit_damping: 1.0,
    armature: 0.0,
};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The Python interpreter with Pinocchio, or `None` (having said why) to skip.
fn python() -> Option<String> {
    let python = std::env::var("EGC_PYTHON").unwrap_or_else(|_| "python3".into());
    let found = Command::new(&python)
        .args(["-c", "import pinocchio, numpy"])
        .output();
    match found {
        Ok(out) if out.status.success() => Some(python),
        _ => {
            eprintln!(
                "skipped: `{python}` cannot import pinocchio and numpy (pip install pin), \
                 or set EGC_PYTHON to an interpreter that can"
            );
            None
        }
    }
}

/// A run of reference.py: its columns by name.
struct Reference {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Reference {
    fn column(&self, name: &str) -> Vec<f64> {
        let i = self
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column `{name}` in {:?}", self.header));
        self.rows.iter().map(|r| r[i]).collect()
    }
}

/// The initial state both sides start from.
struct Start {
    root_xyz: [f64; 3],
    root_rpy: [f64; 3],
    q0: Vec<(String, f64)>,
}

/// Runs reference.py on `urdf` for `duration` from `start`, the torques (if any) read
/// from `torques` (columns `JOINT.u`, one row a step).
fn reference(
    python: &str,
    urdf: &Path,
    start: &Start,
    dt: f64,
    duration: f64,
    torques: Option<&Path>,
) -> Reference {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let out = dir.path().join("reference.csv");
    let vector = |v: [f64; 3]| format!("{:?} {:?} {:?}", v[0], v[1], v[2]);
    let mut cmd = Command::new(python);
    cmd.arg(root().join("tests/pinocchio/reference.py"))
        .arg(urdf)
        .args([
            "--dt",
            &format!("{dt:?}"),
            "--duration",
            &format!("{duration:?}"),
        ])
        .args(["--root-xyz", &vector(start.root_xyz)])
        .args(["--root-rpy", &vector(start.root_rpy)])
        .args(["--gravity", "9.8"])
        .args([
            "--limit-stiffness",
            &format!("{:?}", DEFAULTS.limit_stiffness),
        ])
        .args(["--limit-damping", &format!("{:?}", DEFAULTS.limit_damping)])
        .args(["--armature", &format!("{:?}", DEFAULTS.armature)])
        .arg("--out")
        .arg(&out);
    if !start.q0.is_empty() {
        cmd.arg("--q0");
        cmd.args(start.q0.iter().map(|(j, q)| format!("{j}={q:?}")));
    }
    if let Some(torques) = torques {
        cmd.arg("--torques").arg(torques);
    }
    let status = cmd.output().expect("reference.py runs");
    assert!(
        status.status.success(),
        "reference.py failed:\n{}",
        String::from_utf8_lossy(&status.stderr)
    );
    read_csv(&out)
}

/// Writes the torque CSV reference.py reads: `JOINT.u` of every moving joint, one row
/// a step, a smooth pattern that keeps each joint well inside its range.
fn torques(robot: &Robot, dt: f64, steps: usize, path: &Path) {
    let moving: Vec<_> = robot.joints.iter().filter(|j| j.moves()).collect();
    let mut w = csv::Writer::from_path(path).expect("a torque file");
    let mut header = vec!["t".to_string()];
    header.extend(moving.iter().map(|j| format!("{}.u", j.name)));
    w.write_record(&header).expect("written");
    for i in 0..steps {
        let t = i as f64 * dt;
        let mut row = vec![format!("{t:?}")];
        row.extend(moving.iter().enumerate().map(|(k, _)| {
            let u = 0.5 * (1.0 + k as f64 * 0.3).sin() * (6.0 * t + k as f64).sin();
            format!("{u:?}")
        }));
        w.write_record(&row).expect("written");
    }
    w.flush().expect("written");
}

/// `a ∘ b`.
fn compose(a: &Pose, b: &Pose) -> Pose {
    Pose {
        translation: a.translation + a.rotation * b.translation,
        rotation: a.rotation * b.rotation,
    }
}

/// Each link's centre of mass in the world, with the root's frame at `root` and the
/// joints at `q` (by name; absent: 0): forward kinematics straight from the robot's
/// fields.
fn centres_of_mass(robot: &Robot, root: Pose, q: &HashMap<&str, f64>) -> Vec<Vector3<f64>> {
    let mut frames = vec![root];
    for (k, joint) in robot.joints.iter().enumerate() {
        let qj = q.get(joint.name.as_str()).copied().unwrap_or(0.0);
        let motion = match joint.kind {
            JointKind::Revolute | JointKind::Continuous => Pose {
                translation: Vector3::zeros(),
                rotation: *Rotation3::from_axis_angle(&Unit::new_normalize(joint.axis), qj)
                    .matrix(),
            },
            JointKind::Prismatic => Pose {
                translation: joint.axis * qj,
                ..Pose::IDENTITY
            },
            JointKind::Fixed => Pose::IDENTITY,
        };
        let parent = frames[joint.parent];
        frames.push(compose(&compose(&parent, &joint.origin), &motion));
        assert_eq!(frames.len(), k + 2);
    }
    robot
        .links
        .iter()
        .zip(&frames)
        .map(|(link, frame)| frame.translation + frame.rotation * link.com)
        .collect()
}

fn read_robot(file: &str) -> (PathBuf, egc::urdf::Imported) {
    let path = root().join("tests/robots").join(file);
    let text = std::fs::read_to_string(&path).expect("the robot file");
    let imported = read(&text, &DEFAULTS).unwrap_or_else(|e| panic!("{file}: {e:#?}"));
    (path, imported)
}

/// Joint positions that turn every joint, inside its range.
fn bent(robot: &Robot) -> Vec<(String, f64)> {
    robot
        .joints
        .iter()
        .filter(|j| j.moves())
        .enumerate()
        .map(|(k, j)| {
            let q: f64 = if j.kind == JointKind::Prismatic {
                0.03
            } else {
                0.4 * if k % 2 == 0 { 1.0 } else { -0.7 }
            };
            (j.name.clone(), q.clamp(j.range.0, j.range.1))
        })
        .collect()
}

fn kinematics_match(file: &str) {
    let Some(python) = python() else { return };
    let (path, imported) = read_robot(file);
    let robot = &imported.robot;
    let start = Start {
        root_xyz: [0.3, -0.1, 1.2],
        root_rpy: [0.2, -0.3, 0.4],
        q0: bent(robot),
    };
    let root = imported
        .mount
        .unwrap_or_else(|| Pose::from_xyz_rpy(start.root_xyz, start.root_rpy));
    let q: HashMap<&str, f64> = start.q0.iter().map(|(j, q)| (j.as_str(), *q)).collect();
    let ours = centres_of_mass(robot, root, &q);
    let theirs = reference(&python, &path, &start, 0.001, 0.0, None);
    assert_eq!(theirs.rows.len(), 1, "duration 0: the initial row only");
    for (link, com) in robot.links.iter().zip(&ours) {
        for (axis, value) in ["x", "y", "z"].iter().zip(com.iter()) {
            let column = format!("{}.{axis}", link.name);
            let expected = theirs.column(&column)[0];
            assert!(
                (value - expected).abs() < 1e-12,
                "{file}: {column} is {value} here, {expected} in Pinocchio"
            );
        }
    }
    for (joint, q) in &start.q0 {
        assert_eq!(theirs.column(&format!("{joint}.q"))[0], *q);
    }
}

#[test]
fn the_trees_centres_of_mass_match_pinocchios() {
    kinematics_match("tree.urdf");
}

#[test]
fn the_arms_centres_of_mass_match_pinocchios() {
    kinematics_match("arm.urdf");
}

#[test]
fn the_monopods_centres_of_mass_match_pinocchios() {
    kinematics_match("monopod.urdf");
}

/// The reference motion of the tree under the torque pattern: one row a step, a
/// column for each state name the robot has and no other. (The egc side of the
/// comparison joins here once the simulator runs a `Robot`.)
#[test]
fn the_reference_motion_has_a_column_per_state_name_and_a_row_per_step() {
    let Some(python) = python() else { return };
    let (path, imported) = read_robot("tree.urdf");
    let robot = &imported.robot;
    let (dt, steps) = (0.001, 200);
    let dir = tempfile::tempdir().expect("a temporary directory");
    let u = dir.path().join("u.csv");
    torques(robot, dt, steps, &u);
    let start = Start {
        root_xyz: [0.0, 0.0, 1.0],
        root_rpy: [0.0, 0.0, 0.0],
        q0: Vec::new(),
    };
    let run = reference(&python, &path, &start, dt, steps as f64 * dt, Some(&u));
    let mut expected = vec!["t".to_string()];
    expected.extend(
        robot
            .joints
            .iter()
            .filter(|j| j.moves())
            .map(|j| format!("{}.q", j.name)),
    );
    // In the file's link order, which for this tree is also the robot's.
    for link in &robot.links {
        expected.extend(["x", "y", "z"].map(|a| format!("{}.{a}", link.name)));
    }
    assert_eq!(run.header, expected);
    assert_eq!(run.rows.len(), steps + 1);
    let t = run.column("t");
    assert!((t[steps] - steps as f64 * dt).abs() < 1e-12);
    // Falling freely, the torso's centre of mass drops by g t^2 / 2: the joint torques
    // are internal and move the whole robot's centre of mass not at all, but they move
    // the torso's a little, so the check is loose.
    let z = run.column("torso.z");
    let fall = z[0] - z[steps];
    let free = 0.5 * 9.8 * (steps as f64 * dt).powi(2);
    assert!(
        (fall - free).abs() < 0.05 * free,
        "fell {fall}, free fall {free}"
    );
}

/// A CSV file's columns by name.
fn read_csv(path: &Path) -> Reference {
    let mut reader = csv::Reader::from_path(path).expect("a CSV file");
    let header = reader
        .headers()
        .expect("a header")
        .iter()
        .map(String::from)
        .collect();
    let rows = reader
        .records()
        .map(|r| {
            r.expect("a row")
                .iter()
                .map(|v| v.parse().expect("a number"))
                .collect()
        })
        .collect();
    Reference { header, rows }
}

/// `egc simulate` on the robot's EventGraph, then Pinocchio under egc's torques: the
/// largest difference of any joint angle [rad] and any link's centre of mass [m].
fn motion_match(graph: &str, urdf: &str) {
    let Some(python) = python() else { return };
    let (path, imported) = read_robot(urdf);
    let robot = &imported.robot;
    let dir = tempfile::tempdir().expect("a temporary directory");
    let ours_csv = dir.path().join("egc.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_egc"))
        .arg("simulate")
        .arg(root().join("tests/robots").join(graph))
        .arg("--out")
        .arg(&ours_csv)
        .output()
        .expect("egc runs");
    assert!(
        out.status.success(),
        "egc simulate failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ours = read_csv(&ours_csv);
    let t = ours.column("t");
    let dt = t[1] - t[0];
    let steps = t.len() - 1;
    assert!(
        steps as f64 * dt >= 1.0 - 1e-9,
        "the run lasts 1 s, not {}",
        steps as f64 * dt
    );
    // Row i holds the state at t_i and the torque of the step that ended there: the
    // step from t_i to t_i + dt ran with row i + 1's.
    let u = dir.path().join("u.csv");
    {
        let mut w = csv::Writer::from_path(&u).expect("a torque file");
        let joints: Vec<&str> = robot
            .joints
            .iter()
            .filter(|j| j.moves())
            .map(|j| j.name.as_str())
            .collect();
        let mut header = vec!["t".to_string()];
        header.extend(joints.iter().map(|j| format!("{j}.u")));
        w.write_record(&header).expect("written");
        let columns: Vec<Vec<f64>> = joints
            .iter()
            .map(|j| ours.column(&format!("{j}.u")))
            .collect();
        for i in 0..steps {
            let mut row = vec![format!("{:?}", t[i])];
            row.extend(columns.iter().map(|c| format!("{:?}", c[i + 1])));
            w.write_record(&row).expect("written");
        }
        w.flush().expect("written");
    }
    let root_link = &robot.links[0];
    let start = Start {
        // The root's frame origin: its centre of mass less the offset (upright at t = 0).
        root_xyz: match imported.mount {
            Some(m) => m.translation.into(),
            None => {
                let com =
                    ["x", "y", "z"].map(|a| ours.column(&format!("{}.{a}", root_link.name))[0]);
                [
                    com[0] - root_link.com.x,
                    com[1] - root_link.com.y,
                    com[2] - root_link.com.z,
                ]
            }
        },
        root_rpy: [0.0; 3],
        q0: robot
            .joints
            .iter()
            .filter(|j| j.moves())
            .map(|j| (j.name.clone(), ours.column(&format!("{}.q", j.name))[0]))
            .collect(),
    };
    let theirs = reference(&python, &path, &start, dt, steps as f64 * dt, Some(&u));
    assert_eq!(theirs.rows.len(), steps + 1);
    let mut worst = (0.0_f64, String::new());
    for name in theirs.header.iter().filter(|h| *h != "t") {
        let (a, b) = (ours.column(name), theirs.column(name));
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            let d = (x - y).abs();
            if d > worst.0 {
                worst = (
                    d,
                    format!("{name} at t = {:.3} s: egc {x}, Pinocchio {y}", t[i]),
                );
            }
        }
    }
    eprintln!("{graph}: largest difference {:.3e} ({})", worst.0, worst.1);
    assert!(worst.0 < 1e-6, "{graph}: {}", worst.1);
}

#[test]
fn the_floating_trees_motion_matches_pinocchios() {
    motion_match("tree.egraph", "tree.urdf");
}

#[test]
fn the_fixed_arms_motion_matches_pinocchios() {
    motion_match("arm.egraph", "arm.urdf");
}
