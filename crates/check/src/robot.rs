//! Robot statements: a `robot NAME { ... }` block becomes a [`Robot`] (a tree of links
//! and joints, docs/robots.md), every problem reported on the property, link or joint
//! it is about. Below it: `parts` (links and joints, property by property), `values`
//! (a property's value) and `tree` (links and joints joined into a tree).

use std::collections::HashMap;
use std::sync::LazyLock;

use nalgebra::Matrix3;

use egc_diag::Diagnostic;
use egc_diag::problems::robot::{
    BadBase, CannotReadRobot, DuplicatePartName, ReservedPartName, UnknownRobotSetting,
    UrdfHasErrors,
};
use egc_sim::names::{Names, RESERVED};
use egc_sim::robot::{Base, Joint, Link, Pose, Robot};
use egc_syntax::ast::{self, JointEntry, LinkEntry, RobotEntry, Span, WorldValue};

use super::expr::Lowerer;
use super::suggest::{self, Otherwise};

mod parts;
mod tree;
mod values;

use parts::{lower_joint, lower_link};
use tree::assemble;
use values::word;

/// Limit spring and damper of an imported URDF joint (URDF has neither): stiff enough
/// that a 1 kg m^2 link pressing with 10 Nm stays within 0.1 rad of its bound. A robot
/// block's joint gets a stop tuned to what it moves instead ([`default_stops`]).
pub const LIMIT_STIFFNESS: f64 = 100.0;
pub const LIMIT_DAMPING: f64 = 1.0;

/// The most bytes a robot file may have: 16 MiB, some 80,000 links of a typical URDF
/// file, and a tenth of a GB of memory to read (docs/robots.md, "URDF files"). A larger
/// file is refused before it is read, so that no import makes a check slow or large.
pub const MAX_ROBOT_FILE: u64 = 16 << 20;

/// The text of the robot file `path`, or why it is not read: it must be a regular file
/// (a FIFO would block the check until someone writes to it, and a device such as
/// `/dev/zero` never ends) of at most [`MAX_ROBOT_FILE`] bytes, in UTF-8.
pub fn read_robot_file(path: &std::path::Path) -> Result<String, String> {
    use std::io::Read;
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        // Opening a FIFO for reading waits for a writer; non-blocking, it opens at once
        // and is refused below. (The flag does nothing to a regular file's reads.)
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path).map_err(|e| e.to_string())?;
    // The opened file's own type and size, not the path's: nothing can be swapped in
    // between the look and the read.
    let meta = file.metadata().map_err(|e| e.to_string())?;
    if meta.is_dir() {
        return Err("it is a directory".to_string());
    }
    if !meta.is_file() {
        return Err(
            "it is not a regular file (a FIFO, a device or a socket): robots are read from \
             regular files only"
                .to_string(),
        );
    }
    let limit = format!(
        "the {MAX_ROBOT_FILE} bytes ({} MiB) a robot file may have",
        MAX_ROBOT_FILE >> 20
    );
    if meta.len() > MAX_ROBOT_FILE {
        return Err(format!("it has {} bytes, more than {limit}", meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // Bounded all the same: the file may grow while it is read.
    file.take(MAX_ROBOT_FILE + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > MAX_ROBOT_FILE {
        return Err(format!("it grew past {limit} while it was read"));
    }
    egc_diag::source_text(bytes)
}

/// `robot NAME from "PATH";`: the URDF file read, relative to the file's directory.
/// Its problems are reported on the URDF file itself (it joins `imports`); the statement
/// gets one error if there are any errors there.
pub(super) fn import_robot(
    name: &ast::Ident,
    path: &ast::StrLit,
    reader: &super::setting::Reader,
    imports: &mut Vec<super::ImportedFile>,
    sink: &mut Vec<Diagnostic>,
) -> Option<(Robot, [f64; 3])> {
    let full = reader.full(&path.value);
    let shown = full.display().to_string();
    let cannot_read = |why: String, label: &'static str, hint: Option<&'static str>| {
        Diagnostic::from(CannotReadRobot {
            robot: name.name.clone(),
            path: path.value.clone(),
            why,
            span: path.span,
            label,
            hint,
        })
    };
    // A line break in the path would not survive the copy of this file that
    // `learn` and `evolve` keep (nor a terminal's or a log's line of it).
    if path.value.chars().any(char::is_control) {
        sink.push(cannot_read(
            "the path holds a line break or another control character".to_string(),
            "a control character in the path",
            Some("name the file by a path without control characters"),
        ));
        return None;
    }
    let text = match reader.files.read(&full) {
        Ok(text) => text,
        Err(e) => {
            sink.push(cannot_read(e, "not read", None));
            return None;
        }
    };
    let defaults = egc_urdf::Defaults {
        limit_stiffness: LIMIT_STIFFNESS,
        limit_damping: LIMIT_DAMPING,
        armature: 0.0,
    };
    let (robot, diagnostics) = match egc_urdf::read(&text, &defaults) {
        Ok(imported) => {
            let mut robot = imported.robot;
            robot.name = name.name.clone();
            // A fixed base starts where the URDF bolts it to the world, turned as the
            // mount turns it: the turn is folded into the root link, whose frame then
            // stays parallel to the world's.
            let at = imported.mount.map_or([0.0; 3], |m| m.translation.into());
            if let Some(mount) = imported.mount {
                turn_root(&mut robot, &mount.rotation);
            }
            (Some((robot, at)), imported.warnings)
        }
        Err(_) if !egc_urdf::declares_robot(&text) => {
            // Not meant as a robot: said on the statement, and nothing of the file is
            // shown (it may be anything the path names, `/etc/shadow` as well).
            sink.push(cannot_read(
                "it is not a URDF file".to_string(),
                "not a URDF file",
                Some(
                    "a URDF file is XML whose first element is `<robot name=\"...\">`; \
                         nothing of a file that is not one is shown",
                ),
            ));
            return None;
        }
        Err(errors) => {
            let n = errors.len();
            sink.push(
                UrdfHasErrors {
                    robot: name.name.clone(),
                    path: path.value.clone(),
                    count: n,
                    span: path.span,
                }
                .into(),
            );
            (None, errors)
        }
    };
    let mut diagnostics: Vec<Diagnostic> = diagnostics;
    egc_diag::sort(&mut diagnostics);
    imports.push(super::ImportedFile {
        name: shown,
        text,
        diagnostics,
    });
    robot
}

/// Express the root link in a frame turned by `r` (the root's old frame is `r` in the
/// new one): its centre of mass, inertia and shapes, and the origins of the joints on it.
fn turn_root(robot: &mut Robot, r: &Matrix3<f64>) {
    if *r == Matrix3::identity() {
        return;
    }
    let root = &mut robot.links[0];
    root.com = r * root.com;
    root.inertia = r * root.inertia * r.transpose();
    for shape in &mut root.shapes {
        shape.pose = Pose {
            translation: r * shape.pose.translation,
            rotation: r * shape.pose.rotation,
        };
    }
    for joint in robot.joints.iter_mut().filter(|j| j.parent == 0) {
        joint.origin = Pose {
            translation: r * joint.origin.translation,
            rotation: r * joint.origin.rotation,
        };
    }
}

/// The robots every file may select by name without declaring them.
const BUILTIN: &[(&str, &str)] = &[("hopper", include_str!("../../../robots/hopper.egraph"))];

/// A built-in robot, lowered from its shipped text once.
pub fn builtin(name: &str) -> Option<&'static Robot> {
    static LOWERED: LazyLock<Vec<(&'static str, Robot)>> = LazyLock::new(|| {
        BUILTIN
            .iter()
            .filter_map(|&(name, text)| {
                let file = egc_syntax::parse(text);
                let robot = file.items.iter().find_map(|item| match item {
                    ast::Item::Robot(ast::RobotDecl {
                        name,
                        body: ast::RobotBody::Block(entries),
                        ..
                    }) => {
                        let (mut diagnostics, mut params) = (Vec::new(), Vec::new());
                        let mut lw =
                            Lowerer::new(&mut diagnostics, &mut params, 9.8, Names::hopper());
                        lower_block(name, entries, &mut lw)
                    }
                    _ => None,
                })?;
                Some((name, robot))
            })
            .collect()
    });
    LOWERED.iter().find(|(n, _)| *n == name).map(|(_, r)| r)
}

/// A robot block, lowered: `None` after an error in it.
pub fn lower_block(name: &ast::Ident, entries: &[RobotEntry], lw: &mut Lowerer) -> Option<Robot> {
    let errors_before = lw.diagnostics.iter().filter(|d| d.is_error()).count();
    let mut base = Base::Floating;
    let mut links: Vec<(Link, &LinkEntry)> = Vec::new();
    let mut joints: Vec<(Joint, &JointEntry)> = Vec::new();
    let mut names: HashMap<&str, Span> = HashMap::new();
    let mut settings: HashMap<String, Span> = HashMap::new();
    for entry in entries {
        let declared = match entry {
            RobotEntry::Setting(s) => {
                if !lw.first_setting(&mut settings, &s.key_text(), s.key_span()) {
                    continue;
                }
                if let Some(b) = lower_setting(s, lw) {
                    base = b;
                }
                continue;
            }
            RobotEntry::Link(l) => &l.name,
            RobotEntry::Joint(j) => &j.name,
        };
        if RESERVED.contains(&declared.name.as_str()) {
            lw.diagnostics.push(
                ReservedPartName {
                    name: declared.name.clone(),
                    span: declared.span,
                }
                .into(),
            );
        } else if let Some(first) = names.insert(&declared.name, declared.span) {
            lw.diagnostics.push(
                DuplicatePartName {
                    name: declared.name.clone(),
                    robot: name.name.clone(),
                    span: declared.span,
                    first,
                }
                .into(),
            );
            continue;
        }
        match entry {
            RobotEntry::Link(l) => links.push((lower_link(l, lw), l)),
            RobotEntry::Joint(j) => joints.push((lower_joint(j, lw), j)),
            RobotEntry::Setting(_) => {}
        }
    }
    // The joints whose `range` is a stop by default: no `stiffness` or no `damping` given.
    let unset: HashMap<String, (bool, bool)> = joints
        .iter()
        .map(|(_, j)| {
            let given = |key: &str| j.properties.iter().any(|p| p.name.name == key);
            (
                j.name.name.clone(),
                (!given("stiffness"), !given("damping")),
            )
        })
        .collect();
    let mut robot = assemble(name, base, links, joints, lw)?;
    let errors_after = lw.diagnostics.iter().filter(|d| d.is_error()).count();
    if errors_after != errors_before {
        return None;
    }
    default_stops(&mut robot, &unset);
    Some(robot)
}

/// A robot block's `range` is a stop: where the block gives no `stiffness` (`damping`),
/// the limit spring (damper) is the one that makes the joint ring at
/// [`egc_sim::robot::STOP_FREQUENCY`] against the links it moves, so that a learned
/// motion cannot press far past the range as it could past a soft spring of a fixed
/// stiffness. (An imported URDF file keeps [`LIMIT_STIFFNESS`] and [`LIMIT_DAMPING`].)
fn default_stops(robot: &mut Robot, unset: &HashMap<String, (bool, bool)>) {
    if !robot
        .joints
        .iter()
        .any(|j| j.range.0.is_finite() || j.range.1.is_finite())
    {
        return;
    }
    let inertias = egc_sim::dynamics::joint_inertias(robot);
    for (joint, inertia) in robot.joints.iter_mut().zip(inertias) {
        let Some(&(stiffness, damping)) = unset.get(&joint.name) else {
            continue;
        };
        let (k, d) = egc_sim::robot::stop(inertia);
        if stiffness {
            joint.stiffness = k;
        }
        if damping {
            joint.damping = d;
        }
    }
}

/// `base = floating | fixed;`: the one setting of a robot block.
fn lower_setting(s: &ast::WorldEntry, lw: &mut Lowerer) -> Option<Base> {
    let key = s.key_text();
    if key != "base" {
        let suggestion = suggest::help(&key, ["base"], Otherwise::List("a robot block sets"));
        lw.diagnostics.push(
            UnknownRobotSetting {
                key,
                span: s.key_span(),
                suggestion,
            }
            .into(),
        );
        return None;
    }
    let word = match &s.value {
        WorldValue::Expr(e) => word(e),
        _ => None,
    };
    match word {
        Some("floating") => Some(Base::Floating),
        Some("fixed") => Some(Base::Fixed),
        _ => {
            let span = match &s.value {
                WorldValue::Expr(e) => e.span,
                WorldValue::Range(_, _, sp) | WorldValue::Off(sp) | WorldValue::Unset(sp) => *sp,
            };
            lw.diagnostics.push(BadBase { span }.into());
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_hopper_lowers_without_a_diagnostic() {
        let text = BUILTIN[0].1;
        let checked = crate::check_source(text);
        let robot_problems: Vec<_> = checked
            .diagnostics
            .iter()
            .filter(|d| d.code.starts_with("EG1") && d.code != egc_diag::codes::MISSING_START_END)
            .collect();
        assert!(robot_problems.is_empty(), "{robot_problems:?}");
        let hopper = builtin("hopper").expect("the hopper lowers");
        hopper.validate().expect("a valid tree");
        let names: Vec<&str> = hopper.links.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(names, ["L0", "L1", "L2", "L3"]);
        let names: Vec<&str> = hopper.joints.iter().map(|j| j.name.as_str()).collect();
        assert_eq!(names, ["J1", "J2", "J3"]);
        assert_eq!(Names::of(hopper), *Names::hopper());
    }

    /// The shipped text and the thesis' parameters are one robot, to the last bit.
    #[test]
    fn the_shipped_hopper_is_the_thesis_hopper() {
        let shipped = builtin("hopper").expect("the hopper lowers");
        let thesis = egc_sim::Hopper::default().robot();
        assert_eq!(format!("{shipped:?}"), format!("{thesis:?}"));
        assert_eq!(*shipped, thesis);
    }
}
