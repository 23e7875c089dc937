//! Links and joints: each element and attribute the reader takes in, and the robot
//! fields it gives.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Matrix3, Vector3};

use egc_sim::robot::{Base, Geometry, JointKind, Pose};

use super::{LIMIT, close, close_v, joint, link, ok, robot, warnings};

#[test]
fn a_lone_link_is_a_floating_robot_with_its_mass_com_and_inertia() {
    let text = r#"<robot name="bot"><link name="body"><inertial>
        <origin xyz="0.1 -0.2 0.3"/>
        <mass value="2.5"/>
        <inertia ixx="2" ixy="0.1" ixz="-0.2" iyy="2.5" iyz="0.3" izz="3"/>
    </inertial></link></robot>"#;
    let imported = ok(text);
    let robot = &imported.robot;
    assert_eq!(robot.name, "bot");
    assert_eq!(robot.base, Base::Floating);
    assert_eq!(imported.mount, None);
    assert!(robot.joints.is_empty());
    assert!(imported.warnings.is_empty(), "{:#?}", imported.warnings);
    let body = &robot.links[0];
    assert_eq!(body.name, "body");
    assert_eq!(body.mass, 2.5);
    assert_eq!(body.com, Vector3::new(0.1, -0.2, 0.3));
    let expected = Matrix3::new(2.0, 0.1, -0.2, 0.1, 2.5, 0.3, -0.2, 0.3, 3.0);
    assert_eq!(body.inertia, expected);
    assert!(body.shapes.is_empty());
}

#[test]
fn the_inertial_rpy_turns_the_tensor_into_the_link_axes() {
    // A quarter turn about z takes the tensor's x axis to the link's y axis: the moments
    // about x and y swap and the x-y product changes sign.
    let text = robot(&[format!(
        r#"<link name="body"><inertial>
        <origin xyz="0 0 0" rpy="0 0 {FRAC_PI_2}"/>
        <mass value="1"/>
        <inertia ixx="1" ixy="0.1" ixz="0" iyy="2" iyz="0" izz="3"/>
        </inertial></link>"#
    )]);
    let inertia = ok(&text).robot.links[0].inertia;
    let expected = Matrix3::new(2.0, -0.1, 0.0, -0.1, 1.0, 0.0, 0.0, 0.0, 3.0);
    assert!(close(&inertia, &expected), "{inertia}");
}

#[test]
fn collision_shapes_keep_their_geometry_and_origin() {
    let text = robot(&[link(
        "body",
        r#"<collision><origin xyz="0 0 -0.5"/><geometry><sphere radius="0.1"/></geometry></collision>
           <collision><origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/><geometry><box size="0.1 0.2 0.3"/></geometry></collision>
           <collision><geometry><cylinder radius="0.05" length="0.4"/></geometry></collision>
           <collision><geometry><capsule radius="0.02" length="0.3"/></geometry></collision>
           <visual><geometry><sphere radius="9"/></geometry></visual>"#,
    )]);
    let imported = ok(&text);
    let shapes = &imported.robot.links[0].shapes;
    assert_eq!(shapes.len(), 4, "visual elements make no shapes");
    assert_eq!(shapes[0].geometry, Geometry::Sphere { radius: 0.1 });
    assert_eq!(shapes[0].pose, Pose::at(0.0, 0.0, -0.5));
    assert_eq!(
        shapes[1].geometry,
        Geometry::Box {
            size: Vector3::new(0.1, 0.2, 0.3)
        }
    );
    assert!(close_v(
        &shapes[1].pose.translation,
        &Vector3::new(1.0, 0.0, 0.0)
    ));
    assert!(close_v(
        &(shapes[1].pose.rotation * Vector3::x()),
        &Vector3::y()
    ));
    assert_eq!(
        shapes[2].geometry,
        Geometry::Cylinder {
            radius: 0.05,
            length: 0.4
        }
    );
    assert_eq!(shapes[2].pose, Pose::IDENTITY);
    assert_eq!(
        shapes[3].geometry,
        Geometry::Capsule {
            radius: 0.02,
            length: 0.3
        }
    );
    assert!(imported.warnings.is_empty(), "{:#?}", imported.warnings);
}

// ---- joints ----

#[test]
fn a_revolute_joint_takes_its_origin_axis_range_and_damping() {
    let text = robot(&[
        link("a", ""),
        link("b", ""),
        joint(
            "hinge",
            "revolute",
            "a",
            "b",
            &format!(
                r#"<origin xyz="1 2 3" rpy="{FRAC_PI_2} {FRAC_PI_2} 0"/>
                   <axis xyz="1 2 3"/>{LIMIT}<dynamics damping="0.7"/>"#
            ),
        ),
    ]);
    let robot = ok(&text).robot;
    assert_eq!(robot.links.len(), 2);
    let j = &robot.joints[0];
    assert_eq!(j.name, "hinge");
    assert_eq!(j.kind, JointKind::Revolute);
    assert_eq!(j.parent, 0);
    assert_eq!(j.origin.translation, Vector3::new(1.0, 2.0, 3.0));
    // Fixed axes: roll about x takes y to z, then pitch about y takes z to x.
    assert!(close_v(&(j.origin.rotation * Vector3::y()), &Vector3::x()));
    assert!(close_v(&(j.origin.rotation * Vector3::x()), &-Vector3::z()));
    let n = 14.0_f64.sqrt();
    assert!(close_v(&j.axis, &Vector3::new(1.0 / n, 2.0 / n, 3.0 / n)));
    assert_eq!(j.range, (-1.0, 2.0));
    assert_eq!(j.friction, 0.7);
    assert_eq!(
        (j.stiffness, j.damping, j.armature),
        (500.0, 5.0, 0.01),
        "from the defaults"
    );
    assert_eq!(j.q0, None);
    assert_eq!(j.initial_position(), 0.0);
}

#[test]
fn continuous_prismatic_and_fixed_joints() {
    let text = robot(&[
        link("a", ""),
        link("b", ""),
        link("c", ""),
        link("d", ""),
        joint("spin", "continuous", "a", "b", r#"<axis xyz="0 0 1"/>"#),
        joint(
            "slide",
            "prismatic",
            "b",
            "c",
            r#"<axis xyz="0 2 0"/><limit lower="0.1" upper="0.3" effort="1" velocity="1"/>"#,
        ),
        joint("weld", "fixed", "c", "d", r#"<origin xyz="0 0 1"/>"#),
    ]);
    let robot = ok(&text).robot;
    let [spin, slide, weld] = &robot.joints[..] else {
        panic!("{:#?}", robot.joints)
    };
    assert_eq!(spin.kind, JointKind::Continuous);
    assert_eq!(spin.range, (f64::NEG_INFINITY, f64::INFINITY));
    assert_eq!(spin.axis, Vector3::z());
    assert_eq!(spin.friction, 0.0, "no <dynamics>: no friction");
    assert_eq!(slide.kind, JointKind::Prismatic);
    assert_eq!(slide.range, (0.1, 0.3));
    assert_eq!(slide.axis, Vector3::y());
    assert_eq!(slide.initial_position(), 0.1);
    assert_eq!(weld.kind, JointKind::Fixed);
    assert_eq!(weld.origin, Pose::at(0.0, 0.0, 1.0));
    assert_eq!(weld.axis, Vector3::x(), "URDF's default axis");
}

#[test]
fn links_come_in_topological_order_whatever_the_file_order() {
    // Written leaf first: the robot starts at the root and lists each branch depth first,
    // in the order the joints are written.
    let text = robot(&[
        link("tip", ""),
        link("mid", ""),
        link("side", ""),
        link("root", ""),
        joint("j_tip", "continuous", "mid", "tip", ""),
        joint("j_mid", "continuous", "root", "mid", ""),
        joint("j_side", "continuous", "root", "side", ""),
    ]);
    let robot = ok(&text).robot;
    let links: Vec<_> = robot.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(links, ["root", "mid", "tip", "side"]);
    let joints: Vec<_> = robot
        .joints
        .iter()
        .map(|j| (j.name.as_str(), j.parent))
        .collect();
    assert_eq!(joints, [("j_mid", 0), ("j_tip", 1), ("j_side", 0)]);
    assert_eq!(robot.validate(), Ok(()));
}

#[test]
fn a_world_link_bolts_the_robot_down_at_its_joint_origin() {
    let text = robot(&[
        "<link name=\"world\"/>\n".to_string(),
        link("pedestal", ""),
        link("arm", ""),
        joint(
            "mount",
            "fixed",
            "world",
            "pedestal",
            r#"<origin xyz="0 0 0.5" rpy="0 0 1"/>"#,
        ),
        joint("shoulder", "continuous", "pedestal", "arm", ""),
    ]);
    let imported = ok(&text);
    let robot = &imported.robot;
    assert_eq!(robot.base, Base::Fixed);
    assert_eq!(
        imported.mount,
        Some(Pose::from_xyz_rpy([0.0, 0.0, 0.5], [0.0, 0.0, 1.0]))
    );
    let links: Vec<_> = robot.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(links, ["pedestal", "arm"]);
    assert_eq!(robot.joints.len(), 1);
    assert_eq!(robot.joints[0].name, "shoulder");
    assert!(imported.warnings.is_empty(), "{:#?}", imported.warnings);
}

#[test]
fn a_massless_link_welded_to_its_parent_is_merged_into_it() {
    // `flange` has no inertial: its sphere and the joint below it move to `arm`, placed
    // through the fixed joint's origin.
    let text = robot(&[
        link("arm", ""),
        r#"<link name="flange"><collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.2"/></geometry></collision></link>"#
            .to_string(),
        link("hand", ""),
        joint(
            "weld",
            "fixed",
            "arm",
            "flange",
            &format!(r#"<origin xyz="1 0 0" rpy="0 0 {FRAC_PI_2}"/>"#),
        ),
        joint(
            "wrist",
            "continuous",
            "flange",
            "hand",
            r#"<origin xyz="0.5 0 0"/>"#,
        ),
    ]);
    let imported = ok(&text);
    let robot = &imported.robot;
    let links: Vec<_> = robot.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(links, ["arm", "hand"]);
    let sphere = &robot.links[0].shapes[0];
    assert_eq!(sphere.geometry, Geometry::Sphere { radius: 0.2 });
    assert!(close_v(
        &sphere.pose.translation,
        &Vector3::new(1.0, 0.0, 0.1)
    ));
    let wrist = &robot.joints[0];
    assert_eq!((wrist.name.as_str(), wrist.parent), ("wrist", 0));
    // 0.5 along flange's x, which is arm's y.
    assert!(close_v(
        &wrist.origin.translation,
        &Vector3::new(1.0, 0.5, 0.0)
    ));
    assert!(close_v(
        &(wrist.origin.rotation * Vector3::x()),
        &Vector3::y()
    ));
    let merged = warnings(&text, &imported, "merged");
    assert_eq!(
        merged,
        [(
            "link `flange` has no `<inertial>`: merged into `arm` through fixed joint `weld`"
                .to_string(),
            "flange"
        )]
    );
}
