//! What the reader passes over and names in a warning: meshes, transmissions, Gazebo
//! and unknown elements, mimic and safety settings, Coulomb friction.

use super::{LIMIT, joint, link, ok, robot, warned, warnings};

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
    warned(
        &text,
        &[
            ("unknown element `<sensor>` is ignored", "sensor"),
            ("`<transmission>` is ignored", "transmission"),
            ("`<gazebo>` extensions are ignored", "gazebo"),
            (
                "unknown element `<ros2_control>` is ignored",
                "ros2_control",
            ),
        ],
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
    warned(
        &text,
        &[
            ("joint `j`: `<mimic>` is ignored", "mimic"),
            (
                "joint `j`: `<safety_controller>` is ignored",
                "safety_controller",
            ),
            ("joint `j`: `<calibration>` is ignored", "calibration"),
            ("joint `j`: Coulomb friction is ignored", "0.3"),
        ],
    );
    assert_eq!(ok(&text).robot.joints[0].friction, 0.1);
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
