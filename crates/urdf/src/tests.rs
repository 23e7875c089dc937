//! One test for each element the reader takes in, and for each warning and error: a
//! small URDF, and the robot fields or the diagnostic it must give.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Matrix3, Vector3};

use super::{Defaults, Imported, UrdfDiagnostic, read};
use egc_sim::robot::{Base, Geometry, JointKind, Pose};

const DEFAULTS: Defaults = Defaults {
    limit_stiffness: 500.0,
    limit_damping: 5.0,
    armature: 0.01,
};

/// A `<link>` with a unit mass and inertia and whatever `body` adds.
fn link(name: &str, body: &str) -> String {
    format!(
        r#"<link name="{name}">
  <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  {body}
</link>
"#
    )
}

/// A joint of `kind` from `parent` to `child` with whatever `body` adds.
fn joint(name: &str, kind: &str, parent: &str, child: &str, body: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}">
  <parent link="{parent}"/><child link="{child}"/>
  {body}
</joint>
"#
    )
}

const LIMIT: &str = r#"<limit lower="-1" upper="2" effort="10" velocity="3"/>"#;

fn robot(parts: &[String]) -> String {
    format!("<robot name=\"bot\">\n{}</robot>\n", parts.concat())
}

fn ok(text: &str) -> Imported {
    match read(text, &DEFAULTS) {
        Ok(imported) => imported,
        Err(errors) => panic!("{text}\ngave errors: {errors:#?}"),
    }
}

/// The errors of a file that must not read.
fn errors(text: &str) -> Vec<UrdfDiagnostic> {
    match read(text, &DEFAULTS) {
        Ok(imported) => panic!("{text}\nread as {:#?}", imported.robot),
        Err(errors) => errors,
    }
}

/// The one error of a file, and the text its span covers.
fn error(text: &str) -> (UrdfDiagnostic, &str) {
    let errors = errors(text);
    assert_eq!(errors.len(), 1, "{errors:#?}");
    let e = errors.into_iter().next().unwrap_or_else(|| unreachable!());
    let at = &text[e.span.clone()];
    (e, at)
}

/// The warnings whose message contains `part`, with the text their spans cover.
fn warnings<'t>(text: &'t str, imported: &Imported, part: &str) -> Vec<(String, &'t str)> {
    imported
        .warnings
        .iter()
        .filter(|w| w.message.contains(part))
        .map(|w| (w.message.clone(), &text[w.span.clone()]))
        .collect()
}

fn close(a: &Matrix3<f64>, b: &Matrix3<f64>) -> bool {
    (a - b).amax() < 1e-12
}

fn close_v(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    (a - b).amax() < 1e-12
}

// ---- links ----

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

// ---- warnings ----

#[test]
fn mesh_collision_geometry_is_named_in_a_warning() {
    let text = robot(&[link(
        "body",
        r#"<collision><geometry><mesh filename="body.stl"/></geometry></collision>"#,
    )]);
    let imported = ok(&text);
    assert!(imported.robot.links[0].shapes.is_empty());
    assert_eq!(
        warnings(&text, &imported, "mesh"),
        [(
            "link `body`: mesh collision geometry is ignored".to_string(),
            "mesh"
        )]
    );
}

#[test]
fn transmission_gazebo_and_unknown_elements_are_named_in_warnings() {
    let text = robot(&[
        link("body", "<sensor/>"),
        "<transmission name=\"t\"/>\n<gazebo/>\n<ros2_control/>\n".to_string(),
    ]);
    let imported = ok(&text);
    let messages: Vec<_> = imported
        .warnings
        .iter()
        .map(|w| (w.message.as_str(), &text[w.span.clone()]))
        .collect();
    assert_eq!(
        messages,
        [
            ("unknown element `<sensor>` is ignored", "sensor"),
            ("`<transmission>` is ignored", "transmission"),
            ("`<gazebo>` extensions are ignored", "gazebo"),
            (
                "unknown element `<ros2_control>` is ignored",
                "ros2_control"
            ),
        ]
    );
}

#[test]
fn mimic_safety_calibration_and_coulomb_friction_are_named_in_warnings() {
    let text = robot(&[
        link("a", ""),
        link("b", ""),
        joint(
            "j",
            "revolute",
            "a",
            "b",
            r#"<limit lower="-1" upper="1" velocity="1"/>
               <mimic joint="other" multiplier="2"/>
               <safety_controller k_velocity="1" soft_lower_limit="-0.5"/>
               <calibration rising="0.1"/>
               <dynamics damping="0.1" friction="0.3"/>"#,
        ),
    ]);
    let imported = ok(&text);
    let messages: Vec<_> = imported
        .warnings
        .iter()
        .map(|w| (w.message.as_str(), &text[w.span.clone()]))
        .collect();
    assert_eq!(
        messages,
        [
            ("joint `j`: `<mimic>` is ignored", "mimic"),
            (
                "joint `j`: `<safety_controller>` is ignored",
                "safety_controller"
            ),
            ("joint `j`: `<calibration>` is ignored", "calibration"),
            ("joint `j`: Coulomb friction is ignored", "0.3"),
        ]
    );
    assert_eq!(imported.robot.joints[0].friction, 0.1);
}

/// `effort` and `velocity` are required of a URDF `<limit>`: a valid file warns of
/// nothing for them.
#[test]
fn effort_and_velocity_limits_warn_of_nothing() {
    let text = robot(&[
        link("a", ""),
        link("b", ""),
        link("c", ""),
        link("d", ""),
        joint("j1", "revolute", "a", "b", LIMIT),
        joint("j2", "revolute", "b", "c", LIMIT),
        joint("j3", "revolute", "c", "d", LIMIT),
    ]);
    let imported = ok(&text);
    assert!(imported.warnings.is_empty(), "{:#?}", imported.warnings);
    assert_eq!(imported.robot.joints[0].range, (-1.0, 2.0));
}

// ---- errors ----

#[test]
fn malformed_xml_points_at_where_the_parser_stopped() {
    let text = "<robot name=\"bot\">\n  <link name=\"a\">\n  </lnk>\n</robot>";
    let (e, _) = error(text);
    assert!(e.message.starts_with("malformed XML"), "{}", e.message);
    let line = text[..e.span.start].matches('\n').count() + 1;
    assert_eq!(line, 3, "{e:#?}");
}

#[test]
fn a_file_that_is_not_a_robot_is_an_error() {
    let (e, at) = error("<model name=\"m\"/>");
    assert_eq!(e.message, "a URDF file holds a `<robot>`, not a `<model>`");
    assert_eq!(at, "model");
}

#[test]
fn a_malformed_number_is_an_error_at_its_attribute() {
    let text = robot(&[link(
        "body",
        r#"<collision><origin xyz="1 2 x"/><geometry><sphere radius="0"/></geometry></collision>"#,
    )]);
    let errors = errors(&text);
    let found: Vec<_> = errors
        .iter()
        .map(|e| (e.message.as_str(), &text[e.span.clone()]))
        .collect();
    assert_eq!(
        found,
        [
            ("`xyz` must be 3 numbers separated by spaces", "1 2 x"),
            ("`radius` must be > 0", "0"),
        ]
    );
}

#[test]
fn missing_parts_are_errors_at_their_element() {
    let text = r#"<robot name="bot">
<link name="a"><inertial><inertia ixx="1" ixy="0" ixz="0" iyy="1" izz="1"/></inertial>
<collision><geometry></geometry></collision></link>
<joint name="j" type="fixed"><parent link="a"/></joint>
</robot>"#;
    let errors = errors(text);
    let found: Vec<_> = errors
        .iter()
        .map(|e| (e.message.as_str(), &text[e.span.clone()]))
        .collect();
    assert_eq!(
        found,
        [
            ("`<inertial>` needs a `<mass>`", "inertial"),
            ("`<inertia>` needs a `iyz` attribute", "inertia"),
            ("`<geometry>` is empty", "geometry"),
            ("`<joint>` needs a `<child>`", "joint"),
        ]
    );
}

#[test]
fn floating_planar_and_unknown_joint_types_are_errors() {
    for (kind, message) in [
        ("floating", "joints of type `floating` are not supported"),
        ("planar", "joints of type `planar` are not supported"),
        ("ball", "unknown joint type `ball`"),
    ] {
        let text = robot(&[link("a", ""), link("b", ""), joint("j", kind, "a", "b", "")]);
        let (e, at) = error(&text);
        assert_eq!(e.message, message);
        assert_eq!(at, kind);
        assert!(e.help.is_some());
    }
}

#[test]
fn a_massless_link_on_a_moving_joint_is_an_error() {
    let text = robot(&[
        link("a", ""),
        "<link name=\"b\"/>".to_string(),
        joint("j", "continuous", "a", "b", ""),
    ]);
    let (e, at) = error(&text);
    assert_eq!(
        e.message,
        "link `b` has no `<inertial>`, and joint `j` moves it"
    );
    assert_eq!(at, "b");
}

/// A fixed-base arm's root is commonly massless (KDL requires it; Pinocchio loads it):
/// the robot is bolted to the world at it, and a warning says so.
#[test]
fn a_massless_root_is_a_fixed_base() {
    let text = robot(&[
        "<link name=\"frame\"/>".to_string(),
        link("b", ""),
        joint("j", "revolute", "frame", "b", LIMIT),
    ]);
    let imported = ok(&text);
    assert_eq!(imported.robot.base, Base::Fixed);
    assert_eq!(imported.robot.links[0].name, "frame");
    assert_eq!(imported.robot.links[0].mass, crate::MOUNT_MASS);
    assert_eq!(imported.robot.joints.len(), 1);
    assert_eq!(
        warnings(&text, &imported, "root"),
        [(
            "the root link `frame` has no `<inertial>`: the robot is bolted to the world at it"
                .to_string(),
            "frame"
        )]
    );
}

#[test]
fn a_lone_massless_root_is_an_error() {
    let text = robot(&["<link name=\"frame\"/>".to_string()]);
    let (e, at) = error(&text);
    assert_eq!(e.message, "the root link `frame` has no `<inertial>`");
    assert_eq!(at, "frame");
}

#[test]
fn the_joint_from_world_must_be_one_and_fixed() {
    let moving = robot(&[
        "<link name=\"world\"/>".to_string(),
        link("b", ""),
        joint("j", "continuous", "world", "b", ""),
    ]);
    let (e, at) = error(&moving);
    assert_eq!(e.message, "joint `j` from `world` must be fixed");
    assert_eq!(at, "continuous");
    let two = robot(&[
        "<link name=\"world\"/>".to_string(),
        link("b", ""),
        link("c", ""),
        joint("j", "fixed", "world", "b", ""),
        joint("k", "fixed", "world", "c", ""),
    ]);
    let (e, at) = error(&two);
    assert_eq!(e.message, "`world` must have exactly one joint, not 2");
    assert_eq!(at, "world");
}

#[test]
fn several_roots_are_an_error_naming_them() {
    let text = robot(&[link("a", ""), link("b", ""), link("c", "")]);
    let (e, at) = error(&text);
    assert_eq!(e.message, "several root links: `a`, `b`, `c`");
    assert_eq!(at, "b");
}

#[test]
fn a_cycle_is_an_error_naming_its_links() {
    let every_link = robot(&[
        link("a", ""),
        link("b", ""),
        joint("ab", "fixed", "a", "b", ""),
        joint("ba", "fixed", "b", "a", ""),
    ]);
    let (e, _) = error(&every_link);
    assert_eq!(
        e.message,
        "no root link: the joints form a cycle through `b`, `a`"
    );
    let beside_a_root = robot(&[
        link("root", ""),
        link("a", ""),
        link("b", ""),
        link("c", ""),
        joint("ra", "fixed", "root", "a", ""),
        joint("bc", "fixed", "b", "c", ""),
        joint("cb", "fixed", "c", "b", ""),
    ]);
    let (e, at) = error(&beside_a_root);
    assert_eq!(
        e.message,
        "the joints form a cycle through `c`, `b`, apart from the root `root`"
    );
    assert_eq!(at, "b");
}

#[test]
fn a_link_with_two_parents_is_an_error() {
    let text = robot(&[
        link("a", ""),
        link("b", ""),
        link("c", ""),
        joint("ac", "fixed", "a", "c", ""),
        joint("bc", "fixed", "b", "c", ""),
    ]);
    let (e, _) = error(&text);
    assert_eq!(
        e.message,
        "link `c` is the child of two joints, `ac` and `bc`"
    );
}

#[test]
fn joints_must_name_links_that_exist_and_differ() {
    let text = robot(&[
        link("a", ""),
        link("b", ""),
        joint("j", "fixed", "a", "nowhere", ""),
        joint("k", "fixed", "b", "b", ""),
    ]);
    let errors = errors(&text);
    let found: Vec<_> = errors
        .iter()
        .map(|e| (e.message.as_str(), &text[e.span.clone()]))
        .collect();
    assert_eq!(
        found,
        [
            ("joint `j`: no link called `nowhere`", "nowhere"),
            ("joint `k` joins link `b` to itself", "b"),
        ]
    );
}

#[test]
fn a_name_given_twice_is_an_error() {
    let text = robot(&[
        link("a", ""),
        link("a", ""),
        link("b", ""),
        joint("b", "fixed", "a", "b", ""),
    ]);
    let errors = errors(&text);
    let found: Vec<_> = errors.iter().map(|e| e.message.as_str()).collect();
    assert_eq!(
        found,
        [
            "link `a` is defined twice",
            "`b` names both a link and a joint"
        ]
    );
    // Each points at the second name and relates the first.
    let places: Vec<_> = errors
        .iter()
        .map(|e| {
            let related = &e.related[0];
            (e.span.start, related.0.start, related.1.as_str())
        })
        .collect();
    let name_at = |n: usize, name: &str| {
        let pattern = format!("name=\"{name}\"");
        text.match_indices(&pattern).nth(n).map(|(i, _)| i + 6)
    };
    assert_eq!(
        places,
        [
            (
                name_at(1, "a").unwrap_or(0),
                name_at(0, "a").unwrap_or(0),
                "first here"
            ),
            (
                name_at(1, "b").unwrap_or(0),
                name_at(0, "b").unwrap_or(0),
                "this link"
            ),
        ]
    );
    let joints = robot(&[
        link("a", ""),
        link("b", ""),
        link("c", ""),
        joint("j", "fixed", "a", "b", ""),
        joint("j", "fixed", "a", "c", ""),
    ]);
    let (e, _) = error(&joints);
    assert_eq!(e.message, "joint `j` is defined twice");
}

#[test]
fn names_that_are_not_eventgraph_names_are_errors_with_a_suggestion() {
    for (name, suggestion) in [
        ("base-link", "base_link"),
        ("2nd", "_2nd"),
        ("end", "end_"),
        ("true", "true_"),
        ("link.1", "link_1"),
    ] {
        let text = robot(&[link(name, "")]);
        let (e, at) = error(&text);
        assert_eq!(
            e.message,
            format!("link `{name}` is not a name in EventGraph")
        );
        assert_eq!(at, name);
        let help = e.help.unwrap_or_default();
        assert!(help.contains(&format!("`{suggestion}`")), "{help}");
        assert!(super::names::is_name(suggestion), "{suggestion}");
    }
    let joint = robot(&[
        link("a", ""),
        link("b", ""),
        joint("in", "fixed", "a", "b", ""),
    ]);
    let (e, at) = error(&joint);
    assert_eq!(e.message, "joint `in` is not a name in EventGraph");
    assert_eq!(at, "in");
    // The robot's own name is the `robot NAME from` statement's business.
    let spaced = format!("<robot name=\"my robot\">{}</robot>", link("a", ""));
    assert_eq!(ok(&spaced).robot.name, "my robot");
}

#[test]
fn names_that_own_whole_body_state_names_are_errors() {
    let text = robot(&[
        link("com", ""),
        link("b", ""),
        joint("floor", "fixed", "com", "b", ""),
    ]);
    let errors = errors(&text);
    let found: Vec<_> = errors
        .iter()
        .map(|e| {
            (
                e.message.as_str(),
                &text[e.span.clone()],
                e.help.clone().unwrap_or_default(),
            )
        })
        .collect();
    assert_eq!(found.len(), 2, "{found:#?}");
    assert_eq!(found[0].0, "`com` cannot name a link or a joint");
    assert_eq!(found[0].1, "com");
    assert!(found[0].2.contains("`com_link`"), "{}", found[0].2);
    assert_eq!(found[1].0, "`floor` cannot name a link or a joint");
    assert_eq!(found[1].1, "floor");
    assert!(found[1].2.contains("`floor_joint`"), "{}", found[1].2);
}

#[test]
fn a_zero_axis_an_empty_range_and_a_missing_limit_are_errors() {
    let text = robot(&[
        link("a", ""),
        link("b", ""),
        link("c", ""),
        link("d", ""),
        joint("zero", "continuous", "a", "b", r#"<axis xyz="0 0 0"/>"#),
        joint(
            "empty",
            "revolute",
            "b",
            "c",
            r#"<limit lower="1" upper="-1" velocity="1"/>"#,
        ),
        joint("unlimited", "prismatic", "c", "d", ""),
    ]);
    let errors = errors(&text);
    let found: Vec<_> = errors
        .iter()
        .map(|e| (e.message.as_str(), &text[e.span.clone()]))
        .collect();
    assert_eq!(
        found,
        [
            ("joint `zero`: the axis is zero", "0 0 0"),
            (
                "joint `empty`: the lower limit 1 is above the upper -1",
                "limit"
            ),
            (
                "joint `unlimited`: a prismatic joint needs a `<limit>`",
                "prismatic"
            ),
        ]
    );
}

#[test]
fn a_mass_that_is_not_positive_and_an_inertia_that_is_not_definite_are_errors() {
    let text = r#"<robot name="bot"><link name="a"><inertial>
        <mass value="0"/>
        <inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial></link></robot>"#;
    let errors = errors(text);
    let found: Vec<_> = errors
        .iter()
        .map(|e| (e.message.as_str(), &text[e.span.clone()]))
        .collect();
    assert_eq!(
        found,
        [
            ("link `a`: the mass must be > 0", "0"),
            (
                "link `a`: the inertia is impossible: it is not positive definite: its \
                 principal moments are -1, 1 and 3",
                "inertia"
            ),
        ]
    );
}

#[test]
fn no_input_panics() {
    // Every prefix of a small robot: each must give a robot or errors, never a panic.
    let text = robot(&[
        link(
            "a",
            r#"<collision><geometry><sphere radius="0.1"/></geometry></collision>"#,
        ),
        link("b", ""),
        joint("j", "revolute", "a", "b", LIMIT),
    ]);
    for end in (0..=text.len()).filter(|&i| text.is_char_boundary(i)) {
        let _ = read(&text[..end], &DEFAULTS);
    }
    for garbage in [
        "",
        " ",
        "<",
        "<robot",
        "<robot/>",
        "<?xml version=\"1.0\"?>",
    ] {
        assert!(read(garbage, &DEFAULTS).is_err(), "{garbage:?}");
    }
    let n = 100_000;
    let deep = format!("<robot>{}{}</robot>", "<x>".repeat(n), "</x>".repeat(n));
    assert!(read(&deep, &DEFAULTS).is_err());
}

#[test]
fn errors_below_a_link_that_cannot_be_read_are_reported_too() {
    // The root's mass is bad; the massless link welded to it and the joint below that
    // are still checked.
    let text = r#"<robot name="bot">
<link name="a"><inertial><mass value="-1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
<link name="flange"/>
<link name="c"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
<joint name="weld" type="fixed"><parent link="a"/><child link="flange"/></joint>
<joint name="spin" type="continuous"><parent link="flange"/><child link="c"/><axis xyz="0 0 0"/></joint>
</robot>"#;
    let errors = errors(text);
    let found: Vec<_> = errors
        .iter()
        .map(|e| (e.message.as_str(), &text[e.span.clone()]))
        .collect();
    assert_eq!(
        found,
        [
            ("link `a`: the mass must be > 0", "-1"),
            ("joint `spin`: the axis is zero", "0 0 0"),
        ]
    );
}

#[test]
fn quat_xyzw_is_read_from_urdf_1_1_and_named_in_a_warning_before() {
    // A quarter turn about z: (x, y, z, w) = (0, 0, sin 45°, cos 45°).
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let parts = [
        link("a", ""),
        link("b", ""),
        joint(
            "j",
            "fixed",
            "a",
            "b",
            &format!(r#"<origin xyz="0 0 0" quat_xyzw="0 0 {h} {h}"/>"#),
        ),
    ];
    let new = robot(&parts).replace(
        "<robot name=\"bot\">",
        "<robot name=\"bot\" version=\"1.1\">",
    );
    let turned = ok(&new);
    let rotation = turned.robot.joints[0].origin.rotation;
    assert!(
        close_v(&(rotation * Vector3::x()), &Vector3::y()),
        "{rotation}"
    );
    assert!(turned.warnings.is_empty(), "{:#?}", turned.warnings);
    let old = robot(&parts);
    let ignored = ok(&old);
    assert_eq!(ignored.robot.joints[0].origin.rotation, Matrix3::identity());
    assert_eq!(
        warnings(&old, &ignored, "quat_xyzw"),
        [(
            "`quat_xyzw` is ignored before URDF 1.1".to_string(),
            &format!("0 0 {h} {h}")[..]
        )]
    );
}

#[test]
fn elements_nested_too_deep_are_an_error() {
    let depth = 100;
    let text = format!(
        "<robot name=\"bot\">{}{}{}</robot>",
        link("a", ""),
        "<x>".repeat(depth),
        "</x>".repeat(depth)
    );
    let (e, at) = error(&text);
    assert_eq!(e.message, "elements are nested more than 64 deep");
    assert_eq!(at, "x");
}

#[test]
fn urdf_1_2_limits_without_bounds_are_unbounded() {
    // From URDF 1.2 an omitted bound means no bound (and `velocity` may be left out).
    let text = robot(&[
        link("a", ""),
        link("b", ""),
        joint(
            "j",
            "revolute",
            "a",
            "b",
            r#"<limit upper="1" effort="1"/>"#,
        ),
    ])
    .replace(
        "<robot name=\"bot\">",
        "<robot name=\"bot\" version=\"1.2\">",
    );
    let robot = ok(&text).robot;
    assert_eq!(robot.joints[0].range, (f64::NEG_INFINITY, 1.0));
}

/// A chain of `n` links, each on a continuous joint below the one before.
fn chain(n: usize) -> String {
    let mut parts = vec![link("l0", "")];
    for k in 1..n {
        parts.push(link(&format!("l{k}"), ""));
        parts.push(joint(
            &format!("j{k}"),
            "continuous",
            &format!("l{}", k - 1),
            &format!("l{k}"),
            r#"<origin xyz="0 0 -0.1"/>"#,
        ));
    }
    robot(&parts)
}

/// The least time, over three reads, that reading `text` takes.
fn read_time(text: &str) -> std::time::Duration {
    (0..3)
        .map(|_| {
            let t0 = std::time::Instant::now();
            let imported = ok(text);
            let t = t0.elapsed();
            assert!(imported.robot.links.len() > 1);
            t
        })
        .min()
        .unwrap()
}

#[test]
fn reading_is_linear_in_the_robots_size() {
    // Eight times the links take some nine times as long (a search of the joints for
    // each joint made it twenty). The least of three reads, and a wide margin, for a
    // busy machine.
    let (small, large) = (chain(4_000), chain(32_000));
    let ratio = read_time(&large).as_secs_f64() / read_time(&small).as_secs_f64();
    assert!(ratio < 14.0, "8x the links took {ratio:.1}x as long");
}

#[test]
fn a_file_is_shown_only_when_it_declares_a_robot() {
    for robot in [
        "<robot name=\"r\">",
        "\u{feff}<?xml version=\"1.0\"?>\n<!-- a robot -->\n<robot>",
        "<!DOCTYPE robot [<!ENTITY a \"<b>\">]>\n<robot name=\"r\"",
        "<urdf:robot xmlns:urdf=\"u\">",
        "<robot/>",
    ] {
        assert!(super::declares_robot(robot), "{robot:?}");
    }
    for other in [
        "root:x:0:0:root:/root:/bin/bash",
        "<config password=\"p\"/>",
        "<robots>",
        "<!-- <robot> -->",
        "<?xml version=\"1.0\"?>",
        "",
        "<robot",
        "<!-- unclosed <robot>",
    ] {
        assert!(!super::declares_robot(other), "{other:?}");
    }
}
