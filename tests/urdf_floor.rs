//! A URDF robot on `ground = floor` comes to rest on it: the monopod of
//! `tests/robots/monopod.urdf`, dropped from 0.36 m with no torques, falls, topples and
//! lies still after 4 s, its sphere foot on the floor without sinking into it.

mod cli_common;

use std::process::Command;

use cli_common::succeeded;

#[test]
fn a_dropped_urdf_robot_comes_to_rest_on_the_floor() {
    let out = Command::new(env!("CARGO_BIN_EXE_egc"))
        .args(["simulate", "tests/robots/drop.egraph", "--format", "json"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("egc runs");
    succeeded(&out);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert!((json["final_time"].as_f64().unwrap() - 4.0).abs() < 1e-9);
    let f = &json["final_state"];
    let get = |name: &str| {
        f[name]
            .as_f64()
            .unwrap_or_else(|| panic!("no `{name}` in the final state"))
    };
    for link in ["body", "thigh", "shank"] {
        let v = ["vx", "vy", "vz"]
            .map(|q| get(&format!("{link}.{q}")))
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
        assert!(v < 0.02, "{link} still moves at {v} m/s after 4 s");
    }
    // The foot is the shank's sphere, r = 0.04 m, at (0, 0, -0.4) in the shank's frame;
    // the shank's centre of mass is at (0, 0, -0.2).
    let foot_z = get("shank.z") + get("shank.R33") * -0.2;
    let radius = 0.04;
    assert!(
        (foot_z - radius).abs() < 0.01,
        "the foot's centre rests {foot_z} m above the floor, its radius is {radius} m"
    );
    // Every point of the robot is above the floor, give or take the contact's give.
    assert!(get("height") > -0.001, "height {}", get("height"));
}
