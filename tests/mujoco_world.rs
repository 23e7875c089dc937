//! A world that names an MJCF model (`world NAME from "model.xml"`), in both builds: in
//! one without the `mujoco` feature the file is refused with EG170 alone and nothing
//! runs; in one with it, the model's names check, the reset noise is drawn from the
//! seed, and the run ends at the stop rule.

use std::path::PathBuf;
use std::process::Command;

const HOPPER: &str = "examples/mujoco/hopper-v5.egraph";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn egc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_egc"))
        .current_dir(root())
        .args(args)
        .output()
        .expect("egc runs")
}

#[test]
fn without_mujoco_the_file_gets_one_error_that_says_how_to_enable_it() {
    if cfg!(feature = "mujoco") {
        eprintln!("skipped: this egc is built with the `mujoco` feature");
        return;
    }
    let out = egc(&["check", HOPPER]);
    assert_eq!(out.status.code(), Some(1));
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    let found: Vec<&str> = text
        .lines()
        .filter(|l| l.contains("error[") || l.contains("warning["))
        .collect();
    assert_eq!(found.len(), 1, "{text}");
    assert!(found[0].contains("error[EG170]"), "{text}");
    assert!(
        text.contains("scripts/mujoco-setup.sh") && text.contains("--features mujoco"),
        "{text}"
    );
    // Nothing runs: `simulate` stops at the same error.
    let out = egc(&["simulate", HOPPER]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn seed_is_refused_where_the_world_has_no_reset_noise() {
    let out = egc(&["simulate", "examples/hop.learned.egraph", "--seed", "3"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("`--seed`"));
}

/// The trajectory `egc simulate FILE --seed SEED --out` writes, as text.
#[cfg(feature = "mujoco")]
fn trajectory(file: &str, seed: &str) -> String {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let csv = dir.path().join("run.csv");
    let csv_arg = csv.to_str().unwrap();
    let out = egc(&["simulate", file, "--seed", seed, "--out", csv_arg]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read_to_string(&csv).expect("the trajectory")
}

/// The first row of a run's trajectory: each joint's `q` and `dq`, by name.
#[cfg(feature = "mujoco")]
fn initial_state(seed: &str) -> (Vec<String>, Vec<f64>, Vec<String>) {
    let text = trajectory(HOPPER, seed);
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let last: Vec<String> = lines
        .last()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    (header, first, last)
}

#[cfg(feature = "mujoco")]
#[test]
fn the_reset_noise_is_uniform_within_its_width_and_drawn_from_the_seed() {
    let (header, a, _) = initial_state("0");
    let (_, b, _) = initial_state("0");
    let (_, c, _) = initial_state("1");
    assert_eq!(a, b, "the same seed draws the same state");
    // hopper.xml's qpos0 (rootz's `ref` is 1.25) and zero velocities.
    let qpos0 = [
        ("rootx", 0.0),
        ("rootz", 1.25),
        ("rooty", 0.0),
        ("thigh_joint", 0.0),
        ("leg_joint", 0.0),
        ("foot_joint", 0.0),
    ];
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    let mut differs = false;
    for (joint, q0) in qpos0 {
        for (name, at) in [(format!("{joint}.q"), q0), (format!("{joint}.dq"), 0.0)] {
            let i = col(&name);
            let noise = a[i] - at;
            assert!(noise.abs() <= 5e-3 + 1e-12, "{name}: {noise}");
            assert!(noise != 0.0, "{name} has no noise");
            differs |= a[i] != c[i];
        }
    }
    assert!(differs, "another seed draws another state");
}

#[cfg(feature = "mujoco")]
#[test]
fn the_run_stops_once_unhealthy() {
    let (header, _, last) = initial_state("2");
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    let z: f64 = last[col("rootz.q")].parse().unwrap();
    let angle: f64 = last[col("rooty.q")].parse().unwrap();
    // The shipped graph at its initial values falls within the time limit.
    assert!(z <= 0.7 || angle.abs() >= 0.2, "z {z}, angle {angle}");
}

/// `simulate --worlds M --seed S` on a MuJoCo world: M held-out reset-noise draws, each
/// run, and their objectives (Hopper-v5's return) one by one, with their mean.
#[cfg(feature = "mujoco")]
fn held_out_returns(seed: &str) -> Vec<f64> {
    let out = egc(&[
        "simulate", HOPPER, "--worlds", "4", "--seed", seed, "--format", "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    json["outcomes"]
        .as_array()
        .expect("outcomes")
        .iter()
        .map(|o| o["objective"].as_f64().expect("a return"))
        .collect()
}

#[cfg(feature = "mujoco")]
#[test]
fn held_out_worlds_of_a_mujoco_world_are_reset_noise_draws() {
    let a = held_out_returns("5");
    assert_eq!(a.len(), 4);
    assert_eq!(a, held_out_returns("5"), "the same seed, the same worlds");
    // Each world has a reset of its own: the returns differ from world to world and
    // from those of another seed.
    for i in 0..a.len() {
        for j in 0..i {
            assert_ne!(a[i], a[j], "{a:?}");
        }
    }
    let b = held_out_returns("6");
    assert!(a.iter().all(|x| !b.contains(x)), "{a:?} {b:?}");
    // The human summary gives each world's return and their mean.
    let out = egc(&["simulate", HOPPER, "--worlds", "4", "--seed", "5"]);
    let text = String::from_utf8_lossy(&out.stdout);
    let mean = a.iter().sum::<f64>() / 4.0;
    assert!(text.contains(&format!("mean {mean:.1}")), "{text}");
    assert!(text.contains(&format!("{:.1}", a[3])), "{text}");
}

#[cfg(feature = "mujoco")]
#[test]
fn learning_scores_a_candidate_on_several_reset_seeds() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let learn = |worlds: &str, out: &str| {
        let out_dir = dir.path().join(out);
        let run = egc(&[
            "learn",
            HOPPER,
            "--worlds",
            worlds,
            "--runs",
            "1",
            "--evaluations",
            "30",
            "--seed",
            "4",
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out_dir.join("summary.json")).expect("summary.json"),
        )
        .expect("JSON");
        summary
    };
    let one = learn("1", "one");
    let three = learn("3", "three");
    assert_eq!(three["worlds"].as_u64(), Some(3), "{three}");
    // Scored on three resets rather than the file's one, the same candidates (same
    // seed) get other fitnesses.
    let best = |s: &serde_json::Value| s["best_fitness"].as_f64();
    assert!(
        best(&one).is_some() && best(&three).is_some(),
        "{one}\n{three}"
    );
    assert_ne!(best(&one), best(&three), "{one}\n{three}");
}

#[cfg(feature = "mujoco")]
#[test]
fn the_trajectory_has_every_joints_state_and_torque_and_every_ports_torque() {
    // The learned graph: every motor pushes, and past the motors' +-200 Nm at times.
    let text = trajectory("examples/mujoco/hopper-v5.learned.egraph", "1");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    for joint in [
        "rootx",
        "rootz",
        "rooty",
        "thigh_joint",
        "leg_joint",
        "foot_joint",
    ] {
        for column in ["q", "dq", "u"] {
            let name = format!("{joint}.{column}");
            assert!(header.contains(&name.as_str()), "no {name} in {header:?}");
        }
    }
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    // One row per control step after the initial state: the times are dt = 0.008 s apart.
    for (k, row) in rows.iter().enumerate() {
        assert!((row[col("t")] - 0.008 * k as f64).abs() < 1e-9, "row {k}");
    }
    for (port, joint) in [
        ("u_hip", "thigh_joint"),
        ("u_knee", "leg_joint"),
        ("u_ankle", "foot_joint"),
    ] {
        let (p, j) = (col(port), col(&format!("{joint}.u")));
        // A port's torque at a step is what its motor applies over the step after it,
        // clipped to the ctrl range (gear 200 x ctrl in [-1, 1]).
        for k in 1..rows.len() {
            let commanded = rows[k - 1][p];
            let applied = rows[k][j];
            assert!(
                (commanded.clamp(-200.0, 200.0) - applied).abs() < 1e-9,
                "{port} at row {}: {commanded}, {joint}.u at the next {applied}",
                k - 1
            );
        }
        assert!(rows.iter().any(|r| r[p].abs() > 1.0), "{port} never pushed");
    }
    // The clipping was exercised: some port asked for more than its motor gives.
    let over = ["u_hip", "u_knee", "u_ankle"]
        .iter()
        .any(|port| rows.iter().any(|r| r[col(port)].abs() > 200.0));
    assert!(over, "no port went past +-200 Nm");
}

/// The model's geoms are the links' shapes, so that the pictures draw the hopper's
/// capsules: each body's capsule, its radius and length read here from hopper.xml's
/// `size` (radius, half-length), and the foot's lying along x.
#[cfg(feature = "mujoco")]
#[test]
fn the_models_geoms_are_the_links_shapes() {
    use egc::sim::robot::Geometry;
    let xml = std::fs::read_to_string(root().join("examples/mujoco/hopper.xml")).unwrap();
    let robot = egc_mujoco::describe(&root().join("examples/mujoco/hopper.xml"))
        .unwrap()
        .robot;
    for (body, geom) in [
        ("torso", "torso_geom"),
        ("thigh", "thigh_geom"),
        ("leg", "leg_geom"),
        ("foot", "foot_geom"),
    ] {
        let line = xml
            .lines()
            .find(|l| l.contains(&format!("name=\"{geom}\"")))
            .unwrap();
        let size: Vec<f64> = line
            .split("size=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect();
        let link = robot.links.iter().find(|l| l.name == body).unwrap();
        let [shape] = link.shapes.as_slice() else {
            panic!("{body}: {:?}", link.shapes);
        };
        let Geometry::Capsule { radius, length } = shape.geometry else {
            panic!("{body}: {:?}", shape.geometry);
        };
        assert!((radius - size[0]).abs() < 1e-12, "{body}");
        assert!((length - 2.0 * size[1]).abs() < 1e-12, "{body}");
        let axis = shape.pose.rotation.column(2);
        if body == "foot" {
            assert!(axis.x.abs() > 1.0 - 1e-9, "{body}: {axis:?}");
        } else {
            assert!(axis.z.abs() > 1.0 - 1e-9, "{body}: {axis:?}");
        }
    }
}
