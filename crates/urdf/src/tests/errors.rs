//! Files that must not read: each error on the element or attribute it is about,
//! every error of a file reported, and no input that panics.

use egc_sim::robot::Base;

use super::{DEFAULTS, LIMIT, error, errors, found, joint, link, ok, robot, says, warnings};
use crate::{names, read};

#[test]
fn malformed_xml_points_at_where_the_parser_stopped() {
    let text = "<robot name=\"bot\">\n  <link name=\"a\">\n  </lnk>\n</robot>";
    let (e, _) = error(text);
    assert!(e.message.starts_with("malformed XML"), "{}", e.message);
    let line = text[..e.primary.span.start].matches('\n').count() + 1;
    assert_eq!(line, 3, "{e:#?}");
}

#[test]
fn a_file_that_is_not_a_robot_is_an_error() {
    says(
        "<model name=\"m\"/>",
        "a URDF file holds a `<robot>`, not a `<model>`",
        "model",
    );
}

#[test]
fn a_malformed_number_is_an_error_at_its_attribute() {
    let text = robot(&[link(
        "body",
        r#"<collision><origin xyz="1 2 x"/><geometry><sphere radius="0"/></geometry></collision>"#,
    )]);
    found(
        &text,
        &[
            ("`xyz` must be 3 numbers separated by spaces", "1 2 x"),
            ("`radius` must be > 0", "0"),
        ],
    );
}

#[test]
fn missing_parts_are_errors_at_their_element() {
    let text = r#"<robot name="bot">
<link name="a"><inertial><inertia ixx="1" ixy="0" ixz="0" iyy="1" izz="1"/></inertial>
<collision><geometry></geometry></collision></link>
<joint name="j" type="fixed"><parent link="a"/></joint>
</robot>"#;
    found(
        text,
        &[
            ("`<inertial>` needs a `<mass>`", "inertial"),
            ("`<inertia>` needs a `iyz` attribute", "inertia"),
            ("`<geometry>` is empty", "geometry"),
            ("`<joint>` needs a `<child>`", "joint"),
        ],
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
        let e = says(&text, message, kind);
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
    says(
        &text,
        "link `b` has no `<inertial>`, and joint `j` moves it",
        "b",
    );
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
    says(&text, "the root link `frame` has no `<inertial>`", "frame");
}

#[test]
fn the_joint_from_world_must_be_one_and_fixed() {
    let moving = robot(&[
        "<link name=\"world\"/>".to_string(),
        link("b", ""),
        joint("j", "continuous", "world", "b", ""),
    ]);
    says(
        &moving,
        "joint `j` from `world` must be fixed",
        "continuous",
    );
    let two = robot(&[
        "<link name=\"world\"/>".to_string(),
        link("b", ""),
        link("c", ""),
        joint("j", "fixed", "world", "b", ""),
        joint("k", "fixed", "world", "c", ""),
    ]);
    says(&two, "`world` must have exactly one joint, not 2", "world");
}

#[test]
fn several_roots_are_an_error_naming_them() {
    let text = robot(&[link("a", ""), link("b", ""), link("c", "")]);
    says(&text, "several root links: `a`, `b`, `c`", "b");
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
    says(
        &beside_a_root,
        "the joints form a cycle through `c`, `b`, apart from the root `root`",
        "b",
    );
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
    found(
        &text,
        &[
            ("joint `j`: no link called `nowhere`", "nowhere"),
            ("joint `k` joins link `b` to itself", "b"),
        ],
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
            let related = &e.secondary[0];
            (
                e.primary.span.start,
                related.span.start,
                related.message.as_str(),
            )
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
        assert!(names::is_name(suggestion), "{suggestion}");
    }
    let joint = robot(&[
        link("a", ""),
        link("b", ""),
        joint("in", "fixed", "a", "b", ""),
    ]);
    says(&joint, "joint `in` is not a name in EventGraph", "in");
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
                &text[e.primary.span.range()],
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
    found(
        &text,
        &[
            ("joint `zero`: the axis is zero", "0 0 0"),
            (
                "joint `empty`: the lower limit 1 is above the upper -1",
                "limit",
            ),
            (
                "joint `unlimited`: a prismatic joint needs a `<limit>`",
                "prismatic",
            ),
        ],
    );
}

#[test]
fn a_mass_that_is_not_positive_and_an_inertia_that_is_not_definite_are_errors() {
    let text = r#"<robot name="bot"><link name="a"><inertial>
        <mass value="0"/>
        <inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial></link></robot>"#;
    found(
        text,
        &[
            ("link `a`: the mass must be > 0", "0"),
            (
                "link `a`: the inertia is impossible: it is not positive definite: its \
                 principal moments are -1, 1 and 3",
                "inertia",
            ),
        ],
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
    found(
        text,
        &[
            ("link `a`: the mass must be > 0", "-1"),
            ("joint `spin`: the axis is zero", "0 0 0"),
        ],
    );
}
