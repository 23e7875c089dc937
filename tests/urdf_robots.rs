//! The robots shipped in tests/robots/ read as intended: their links in topological
//! order, their bases, merges and warnings.

use egc::sim::robot::{Base, Geometry, JointKind, Pose};
use egc::urdf::{Defaults, Imported, read};

const DEFAULTS: Defaults = Defaults {
    limit_stiffness: 100.0,
    limit_damping: 1.0,
    armature: 0.01,
};

fn robot(file: &str) -> (String, Imported) {
    let path = format!("{}/tests/robots/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let imported = read(&text, &DEFAULTS).unwrap_or_else(|e| panic!("{path}: {e:#?}"));
    assert_eq!(imported.robot.validate(), Ok(()));
    (text, imported)
}

fn names<T>(items: &[T], name: impl Fn(&T) -> &str) -> Vec<&str> {
    items.iter().map(name).collect()
}

#[test]
fn the_tree_floats_with_three_branches_depth_first() {
    let (text, imported) = robot("tree.urdf");
    let r = &imported.robot;
    assert_eq!(r.base, Base::Floating);
    assert_eq!(imported.mount, None);
    assert_eq!(
        names(&r.links, |l| &l.name),
        [
            "torso", "thigh_l", "shank_l", "thigh_r", "shank_r", "neck", "head", "visor"
        ]
    );
    let joints: Vec<_> = r
        .joints
        .iter()
        .map(|j| (j.name.as_str(), j.kind, j.parent))
        .collect();
    assert_eq!(
        joints,
        [
            ("hip_l", JointKind::Revolute, 0),
            ("knee_l", JointKind::Revolute, 1),
            ("hip_r", JointKind::Revolute, 0),
            ("knee_r", JointKind::Continuous, 3),
            ("neck_turn", JointKind::Revolute, 0),
            ("head_lift", JointKind::Prismatic, 5),
            ("visor_mount", JointKind::Fixed, 6),
        ]
    );
    assert!((r.total_mass() - 9.5).abs() < 1e-12, "{}", r.total_mass());
    // The massless imu is merged into the torso: its sphere is the torso's second shape.
    let torso = &r.links[0];
    assert_eq!(torso.shapes.len(), 2);
    assert_eq!(torso.shapes[1].geometry, Geometry::Sphere { radius: 0.02 });
    assert!(
        (torso.shapes[1].pose.translation - nalgebra::Vector3::new(0.0, 0.05, 0.2)).norm() < 1e-12
    );
    let warnings: Vec<_> = imported
        .warnings
        .iter()
        .map(|w| (w.message.as_str(), &text[w.primary.span.range()]))
        .collect();
    assert_eq!(
        warnings,
        [(
            "link `imu` has no `<inertial>`: merged into `torso` through fixed joint `imu_mount`",
            "imu"
        ),]
    );
}

#[test]
fn the_arm_is_bolted_to_the_world_at_its_mount() {
    let (_, imported) = robot("arm.urdf");
    let r = &imported.robot;
    assert_eq!(r.base, Base::Fixed);
    assert_eq!(
        imported.mount,
        Some(Pose::from_xyz_rpy([0.1, -0.2, 0.5], [0.05, -0.1, 0.7]))
    );
    assert_eq!(
        names(&r.links, |l| &l.name),
        [
            "pedestal",
            "turret",
            "upper_arm",
            "forearm",
            "wrist",
            "hand",
            "gripper"
        ]
    );
    let moving: Vec<_> = r
        .joints
        .iter()
        .filter(|j| j.moves())
        .map(|j| j.name.as_str())
        .collect();
    assert_eq!(
        moving,
        [
            "shoulder_yaw",
            "shoulder_pitch",
            "elbow",
            "wrist_skew",
            "wrist_roll"
        ]
    );
    for (k, j) in r.joints.iter().enumerate() {
        assert_eq!(j.parent, k, "a chain: joint {k} hangs from link {k}");
    }
}

#[test]
fn the_monopod_is_a_planar_leg_with_a_sphere_foot() {
    let (_, imported) = robot("monopod.urdf");
    let r = &imported.robot;
    assert_eq!(r.base, Base::Floating);
    assert_eq!(names(&r.links, |l| &l.name), ["body", "thigh", "shank"]);
    assert_eq!(names(&r.joints, |j| &j.name), ["hip", "knee"]);
    for j in &r.joints {
        assert_eq!(j.axis, nalgebra::Vector3::y());
    }
    let foot = r.links[2].shapes.last().map(|s| (s.geometry, s.pose));
    assert_eq!(
        foot,
        Some((Geometry::Sphere { radius: 0.04 }, Pose::at(0.0, 0.0, -0.4)))
    );
}
