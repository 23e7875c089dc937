//! Whole files: URDF versions 1.1 and 1.2, nesting depth, reading time against a
//! robot's size, and whether a file declares a robot at all.

use nalgebra::{Matrix3, Vector3};

use super::{close_v, joint, link, ok, robot, says, warnings};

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
    says(&text, "elements are nested more than 64 deep", "x");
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
        assert!(crate::declares_robot(robot), "{robot:?}");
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
        assert!(!crate::declares_robot(other), "{other:?}");
    }
}
