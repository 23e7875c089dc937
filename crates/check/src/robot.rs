//! Robot statements: a `robot NAME { ... }` block becomes a [`Robot`] (a tree of links
//! and joints, docs/robots.md), every problem reported on the property, link or joint
//! it is about.
//!
//! A link is its mass and its shapes: the centre of mass defaults to the first shape's
//! centre and the inertia to that shape's as a solid of the link's mass, so the thesis'
//! cylinders need no more than `mass` and `shape`. A joint defaults to a revolute joint
//! about y at the parent's origin, without limits.

use std::collections::HashMap;
use std::sync::LazyLock;

use nalgebra::{Matrix3, Vector3};

use egc_diag::{Diagnostic, codes};
use egc_sim::names::{Names, RESERVED};
use egc_sim::robot::{
    Base, Geometry, INERTIA_HELP, Joint, JointKind, Link, MAX_MASS_OR_INERTIA, Pose, Robot, Shape,
    inertia_problem, unit_axis,
};
use egc_syntax::ast::{
    self, ExprKind, JointEntry, LinkEntry, Property, PropertyValue, RobotEntry, Span, WorldValue,
};

use super::expr::Lowerer;
use super::suggest::{self, Otherwise};

/// Limit spring and damper of a joint with a range whose file gives neither: stiff
/// enough that a 1 kg m^2 link pressing with 10 Nm stays within 0.1 rad of its bound.
pub const LIMIT_STIFFNESS: f64 = 100.0;
pub const LIMIT_DAMPING: f64 = 1.0;

const LINK_PROPERTIES: &[&str] = &["mass", "shape", "com", "inertia"];
const JOINT_PROPERTIES: &[&str] = &[
    "type",
    "axis",
    "origin",
    "rpy",
    "range",
    "stiffness",
    "damping",
    "armature",
    "friction",
    "q0",
];
const SHAPES: &[&str] = &["sphere", "cylinder", "capsule", "box"];
const KINDS: &[&str] = &["revolute", "continuous", "prismatic", "fixed"];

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

impl super::Checker {
    /// `robot NAME from "PATH";`: the URDF file read, relative to the file's directory.
    /// Its problems are reported on the URDF file itself; the statement gets one error
    /// if there are any errors there.
    pub(super) fn import_robot(
        &mut self,
        name: &ast::Ident,
        path: &ast::StrLit,
    ) -> Option<(Robot, [f64; 3])> {
        // `..` taken away lexically: the importing file's directory need not exist yet
        // (an experiment's copy is checked before its directory is made).
        let full: std::path::PathBuf = match &self.dir {
            Some(dir) => super::lexical(&dir.join(&path.value)),
            None => std::path::PathBuf::from(&path.value),
        };
        let shown = full.display().to_string();
        let cannot_read = |why: String, label: &str| {
            let d = Diagnostic::error(
                codes::ROBOT_IMPORT,
                format!(
                    "cannot read robot `{}` from `{}`: {why}",
                    name.name, path.value
                ),
                path.span,
                label.to_string(),
            );
            if std::path::Path::new(&path.value).is_absolute() {
                d
            } else {
                d.with_help("the path is relative to the directory of this file")
            }
        };
        // A line break in the path would not survive the copy of this file that
        // `learn` and `evolve` keep (nor a terminal's or a log's line of it).
        if path.value.chars().any(char::is_control) {
            self.diagnostics.push(
                cannot_read(
                    "the path holds a line break or another control character".to_string(),
                    "a control character in the path",
                )
                .with_help("name the file by a path without control characters"),
            );
            return None;
        }
        let text = match read_robot_file(&full) {
            Ok(text) => text,
            Err(e) => {
                self.diagnostics.push(cannot_read(e, "not read"));
                return None;
            }
        };
        let defaults = egc_urdf::Defaults {
            limit_stiffness: LIMIT_STIFFNESS,
            limit_damping: LIMIT_DAMPING,
            armature: 0.0,
        };
        let to_diagnostic = |d: egc_urdf::UrdfDiagnostic, error: bool| {
            let span = Span::new(d.span.start, d.span.end);
            let out = if error {
                Diagnostic::error(codes::ROBOT_IMPORT, d.message, span, d.label)
            } else {
                Diagnostic::warning(codes::ROBOT_IMPORT_PARTIAL, d.message, span, d.label)
            };
            d.related
                .into_iter()
                .fold(out, |out, (r, label)| {
                    out.with_secondary(Span::new(r.start, r.end), label)
                })
                .with_help_opt(d.help)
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
                let warnings = imported
                    .warnings
                    .into_iter()
                    .map(|d| to_diagnostic(d, false))
                    .collect();
                (Some((robot, at)), warnings)
            }
            Err(_) if !egc_urdf::declares_robot(&text) => {
                // Not meant as a robot: said on the statement, and nothing of the file is
                // shown (it may be anything the path names, `/etc/shadow` as well).
                self.diagnostics.push(
                    cannot_read("it is not a URDF file".to_string(), "not a URDF file").with_help(
                        "a URDF file is XML whose first element is `<robot name=\"...\">`; \
                         nothing of a file that is not one is shown",
                    ),
                );
                return None;
            }
            Err(errors) => {
                let n = errors.len();
                self.diagnostics.push(
                    Diagnostic::error(
                        codes::ROBOT_IMPORT,
                        format!(
                            "robot `{}`: `{}` has {n} error{}",
                            name.name,
                            path.value,
                            if n == 1 { "" } else { "s" }
                        ),
                        path.span,
                        "read from here",
                    )
                    .with_help("the errors are reported on the URDF file"),
                );
                (
                    None,
                    errors.into_iter().map(|d| to_diagnostic(d, true)).collect(),
                )
            }
        };
        let mut diagnostics: Vec<Diagnostic> = diagnostics;
        egc_diag::sort(&mut diagnostics);
        self.imports.push(super::ImportedFile {
            name: shown,
            text,
            diagnostics,
        });
        robot
    }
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
                let key = s.key_text();
                if let Some(first) = settings.insert(key.clone(), s.key_span()) {
                    lw.diagnostics.push(
                        Diagnostic::error(
                            codes::DUPLICATE_KEY,
                            format!("`{key}` is set twice"),
                            s.key_span(),
                            "set again here",
                        )
                        .with_secondary(first, "first set here")
                        .with_help("remove one of them"),
                    );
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
                Diagnostic::error(
                    codes::BAD_ROBOT_VALUE,
                    format!("`{}` cannot name a link or a joint", declared.name),
                    declared.span,
                    "a reserved name",
                )
                .with_help(format!(
                    "`{}.…` reads the whole robot or the world; choose another name",
                    declared.name
                )),
            );
        } else if let Some(first) = names.insert(&declared.name, declared.span) {
            lw.diagnostics.push(
                Diagnostic::error(
                    codes::DUPLICATE_NAME,
                    format!(
                        "`{}` names two parts of robot `{}`",
                        declared.name, name.name
                    ),
                    declared.span,
                    "declared again here",
                )
                .with_secondary(first, "first declared here")
                .with_help("links and joints share one namespace: rename one of them"),
            );
            continue;
        }
        match entry {
            RobotEntry::Link(l) => links.push((lower_link(l, lw), l)),
            RobotEntry::Joint(j) => joints.push((lower_joint(j, lw), j)),
            RobotEntry::Setting(_) => {}
        }
    }
    let robot = assemble(name, base, links, joints, lw)?;
    let errors_after = lw.diagnostics.iter().filter(|d| d.is_error()).count();
    (errors_after == errors_before).then_some(robot)
}

/// `base = floating | fixed;`: the one setting of a robot block.
fn lower_setting(s: &ast::WorldEntry, lw: &mut Lowerer) -> Option<Base> {
    let key = s.key_text();
    if key != "base" {
        lw.diagnostics.push(
            Diagnostic::error(
                codes::UNKNOWN_ROBOT_PROPERTY,
                format!("unknown robot setting `{key}`"),
                s.key_span(),
                "not a robot setting",
            )
            .with_help(suggest::help(
                &key,
                ["base"],
                Otherwise::List("a robot block sets"),
            )),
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
            lw.diagnostics.push(
                Diagnostic::error(
                    codes::BAD_ROBOT_VALUE,
                    "`base` is `floating` or `fixed`",
                    span,
                    "bad value",
                )
                .with_help(
                    "`floating`: the root link flies and falls; `fixed`: it is bolted to the world",
                ),
            );
            None
        }
    }
}

/// A bare word (`fixed`, `revolute`): a one-part name.
fn word(e: &ast::Expr) -> Option<&str> {
    match &e.kind {
        ExprKind::Name(parts) if parts.len() == 1 => Some(parts[0].name.as_str()),
        _ => None,
    }
}

fn bad(lw: &mut Lowerer, span: Span, message: String, help: &str) {
    lw.diagnostics.push(
        Diagnostic::error(codes::BAD_ROBOT_VALUE, message, span, "bad value")
            .with_help(help.to_string()),
    );
}

/// A constant number, `None` after reporting.
fn number(p: &Property, lw: &mut Lowerer) -> Option<f64> {
    match &p.value {
        PropertyValue::Expr(e) => {
            let x = lw.constant(e, "a robot property")?;
            if x.is_finite() {
                Some(x)
            } else {
                bad(
                    lw,
                    e.span,
                    format!(
                        "`{}` must be finite, not {}",
                        p.name.name,
                        egc_sim::compact(x)
                    ),
                    "write a finite number",
                );
                None
            }
        }
        PropertyValue::Vector(v) => {
            bad(
                lw,
                v.span,
                format!("`{}` takes a number, not a vector", p.name.name),
                "write one number",
            );
            None
        }
    }
}

/// A number that must be > 0 (`positive`) or >= 0.
fn sized(p: &Property, lw: &mut Lowerer, positive: bool) -> Option<f64> {
    let x = number(p, lw)?;
    if (positive && x > 0.0) || (!positive && x >= 0.0) {
        return Some(x);
    }
    let need = if positive { "> 0" } else { ">= 0" };
    bad(
        lw,
        p.value.span(),
        format!(
            "`{}` must be {need}, not {}",
            p.name.name,
            egc_sim::compact(x)
        ),
        "see the robot properties in docs/robots.md",
    );
    None
}

/// The numbers of a vector of one of the lengths `lens` (constant, finite).
fn vector(v: &ast::Vector, what: &str, lens: &[usize], lw: &mut Lowerer) -> Option<Vec<f64>> {
    if !lens.contains(&v.items.len()) {
        let want = lens
            .iter()
            .map(|n| n.to_string())
            .collect::<Vec<_>>()
            .join(" or ");
        bad(
            lw,
            v.span,
            format!("`{what}` takes {want} numbers, not {}", v.items.len()),
            "write `[x, y, z]`",
        );
        return None;
    }
    let mut out = Vec::with_capacity(v.items.len());
    for e in &v.items {
        let x = lw.constant(e, "a robot property")?;
        if !x.is_finite() {
            bad(
                lw,
                e.span,
                format!("`{what}` must be finite, not {}", egc_sim::compact(x)),
                "write finite numbers",
            );
            return None;
        }
        out.push(x);
    }
    Some(out)
}

fn vec_property(p: &Property, lens: &[usize], lw: &mut Lowerer) -> Option<Vec<f64>> {
    match &p.value {
        PropertyValue::Vector(v) => vector(v, &p.name.name, lens, lw),
        PropertyValue::Expr(e) => {
            bad(
                lw,
                e.span,
                format!("`{}` takes a vector `[x, y, z]`", p.name.name),
                "write `[x, y, z]`",
            );
            None
        }
    }
}

fn vec3(xs: &[f64]) -> Vector3<f64> {
    Vector3::new(xs[0], xs[1], xs[2])
}

/// `at [x, y, z]` belongs to shapes only.
fn no_at(p: &Property, lw: &mut Lowerer) {
    if let Some(at) = &p.at {
        bad(
            lw,
            at.span,
            format!("`{}` takes no `at`", p.name.name),
            "only a `shape` is placed with `at [x, y, z]`",
        );
    }
}

/// Every property once (except `shape`), and only known ones.
fn check_names(properties: &[Property], known: &[&str], what: &str, lw: &mut Lowerer) -> Vec<bool> {
    let mut seen: HashMap<&str, Span> = HashMap::new();
    properties
        .iter()
        .map(|p| {
            let n = p.name.name.as_str();
            if !known.contains(&n) {
                lw.diagnostics.push(
                    Diagnostic::error(
                        codes::UNKNOWN_ROBOT_PROPERTY,
                        format!("a {what} has no property `{n}`"),
                        p.name.span,
                        "unknown property",
                    )
                    .with_help(suggest::help(
                        n,
                        known.iter().copied(),
                        Otherwise::List(&format!("a {what} has")),
                    )),
                );
                return false;
            }
            if n != "shape"
                && let Some(first) = seen.insert(n, p.name.span)
            {
                lw.diagnostics.push(
                    Diagnostic::error(
                        codes::DUPLICATE_KEY,
                        format!("`{n}` is given twice"),
                        p.name.span,
                        "given again here",
                    )
                    .with_secondary(first, "first given here")
                    .with_help("remove one of them"),
                );
                return false;
            }
            true
        })
        .collect()
}

fn lower_shape(p: &Property, lw: &mut Lowerer) -> Option<Shape> {
    let bad_shape = |lw: &mut Lowerer, span: Span| {
        bad(
            lw,
            span,
            "a shape is `sphere(r)`, `cylinder(r, l)`, `capsule(r, l)` or `box(x, y, z)`"
                .to_string(),
            "sizes in metres; a cylinder or capsule lies along the link's z axis",
        )
    };
    let PropertyValue::Expr(e) = &p.value else {
        bad_shape(lw, p.value.span());
        return None;
    };
    let ExprKind::Call(name, args) = &e.kind else {
        bad_shape(lw, e.span);
        return None;
    };
    if !SHAPES.contains(&name.name.as_str()) {
        lw.diagnostics.push(
            Diagnostic::error(
                codes::BAD_ROBOT_VALUE,
                format!("unknown shape `{}`", name.name),
                name.span,
                "not a shape",
            )
            .with_help(suggest::help(
                &name.name,
                SHAPES.iter().copied(),
                Otherwise::List("the shapes are"),
            )),
        );
        return None;
    }
    let arity = if name.name == "box" {
        3
    } else if name.name == "sphere" {
        1
    } else {
        2
    };
    if args.len() != arity {
        bad_shape(lw, e.span);
        return None;
    }
    let mut sizes = Vec::with_capacity(arity);
    for a in args {
        let x = lw.constant(a, "a shape's size")?;
        if !(x.is_finite() && x > 0.0) {
            bad(
                lw,
                a.span,
                format!("a shape's size must be > 0, not {}", egc_sim::compact(x)),
                "sizes are in metres",
            );
            return None;
        }
        sizes.push(x);
    }
    let geometry = match name.name.as_str() {
        "sphere" => Geometry::Sphere { radius: sizes[0] },
        "cylinder" => Geometry::Cylinder {
            radius: sizes[0],
            length: sizes[1],
        },
        "capsule" => Geometry::Capsule {
            radius: sizes[0],
            length: sizes[1],
        },
        _ => Geometry::Box { size: vec3(&sizes) },
    };
    let at = match &p.at {
        Some(v) => vec3(&vector(v, "at", &[3], lw)?),
        None => Vector3::zeros(),
    };
    Some(Shape {
        pose: Pose {
            translation: at,
            ..Pose::IDENTITY
        },
        geometry,
    })
}

fn lower_link(l: &LinkEntry, lw: &mut Lowerer) -> Link {
    let known = check_names(&l.properties, LINK_PROPERTIES, "link", lw);
    let mut link = Link {
        name: l.name.name.clone(),
        role: l.label.as_ref().map(|s| s.value.clone()),
        mass: 1.0,
        com: Vector3::zeros(),
        inertia: Matrix3::identity(),
        shapes: Vec::new(),
    };
    let (mut mass, mut com, mut inertia) = (None, None, None);
    for (p, _) in l.properties.iter().zip(known).filter(|(_, k)| *k) {
        if p.name.name != "shape" {
            no_at(p, lw);
        }
        match p.name.name.as_str() {
            "mass" => {
                mass = sized(p, lw, true).filter(|&m| {
                    let ok = m <= MAX_MASS_OR_INERTIA;
                    if !ok {
                        bad(
                            lw,
                            p.value.span(),
                            format!("`mass` must be at most {MAX_MASS_OR_INERTIA:e} kg"),
                            "see the robot properties in docs/robots.md",
                        );
                    }
                    ok
                })
            }
            "shape" => link.shapes.extend(lower_shape(p, lw)),
            "com" => com = vec_property(p, &[3], lw).map(|v| vec3(&v)),
            _ => {
                inertia = vec_property(p, &[3, 6], lw).and_then(|v| {
                    let m = if v.len() == 3 {
                        Matrix3::from_diagonal(&vec3(&v))
                    } else {
                        // URDF's order: ixx, iyy, izz, ixy, ixz, iyz.
                        Matrix3::new(v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2])
                    };
                    if let Some(why) = inertia_problem(&m) {
                        bad(
                            lw,
                            p.value.span(),
                            format!("the inertia is impossible: {why}"),
                            INERTIA_HELP,
                        );
                        None
                    } else {
                        Some(m)
                    }
                });
            }
        }
    }
    match mass {
        Some(m) => link.mass = m,
        None if !l.properties.iter().any(|p| p.name.name == "mass") => lw.diagnostics.push(
            Diagnostic::error(
                codes::BAD_ROBOT_VALUE,
                format!("link `{}` has no mass", l.name.name),
                l.name.span,
                "needs `mass: KG`",
            )
            .with_help("every link has a mass > 0, e.g. `mass: 1.2`"),
        ),
        None => {}
    }
    let first = link.shapes.first().copied();
    link.com = com
        .or(first.map(|s| s.pose.translation))
        .unwrap_or_else(Vector3::zeros);
    match (inertia, first) {
        (Some(i), _) => link.inertia = i,
        (None, Some(s)) => {
            link.inertia = s.geometry.solid_inertia(link.mass);
            // A huge shape's inertia overflows, though its sizes are finite.
            if let Some(why) = inertia_problem(&link.inertia)
                && let Some(shape) = l.properties.iter().find(|p| p.name.name == "shape")
            {
                bad(
                    lw,
                    shape.value.span(),
                    format!(
                        "the inertia of this shape as a solid of {} kg is impossible: {why}",
                        egc_sim::compact(link.mass)
                    ),
                    "give the link an `inertia`, or a smaller shape",
                );
            }
        }
        // A shape or an inertia that did not lower has been reported already.
        (None, None)
            if l.properties
                .iter()
                .any(|p| p.name.name == "shape" || p.name.name == "inertia") => {}
        (None, None) => lw.diagnostics.push(
            Diagnostic::error(codes::BAD_ROBOT_VALUE, format!("link `{}` has neither a shape nor an inertia", l.name.name), l.name.span, "its inertia is unknown")
                .with_help("give it a `shape: ...` (its inertia is then the solid shape's) or `inertia: [ixx, iyy, izz]`"),
        ),
    }
    link
}

fn lower_joint(j: &JointEntry, lw: &mut Lowerer) -> Joint {
    let known = check_names(&j.properties, JOINT_PROPERTIES, "joint", lw);
    let mut joint = Joint {
        name: j.name.name.clone(),
        role: j.label.as_ref().map(|s| s.value.clone()),
        kind: JointKind::Revolute,
        parent: 0,
        origin: Pose::IDENTITY,
        axis: Vector3::y(),
        range: (f64::NEG_INFINITY, f64::INFINITY),
        stiffness: LIMIT_STIFFNESS,
        damping: LIMIT_DAMPING,
        armature: 0.0,
        friction: 0.0,
        q0: None,
    };
    let mut rpy = [0.0; 3];
    let mut range_span = None;
    for (p, _) in j.properties.iter().zip(known).filter(|(_, k)| *k) {
        no_at(p, lw);
        match p.name.name.as_str() {
            "type" => {
                let w = match &p.value {
                    PropertyValue::Expr(e) => word(e),
                    PropertyValue::Vector(_) => None,
                };
                match w {
                    Some("revolute") => joint.kind = JointKind::Revolute,
                    Some("continuous") => joint.kind = JointKind::Continuous,
                    Some("prismatic") => joint.kind = JointKind::Prismatic,
                    Some("fixed") => joint.kind = JointKind::Fixed,
                    _ => lw.diagnostics.push(
                        Diagnostic::error(
                            codes::BAD_ROBOT_VALUE,
                            "unknown joint type",
                            p.value.span(),
                            "bad value",
                        )
                        .with_help(format!(
                            "a joint's type is one of {}",
                            KINDS
                                .iter()
                                .map(|k| format!("`{k}`"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        )),
                    ),
                }
            }
            "axis" => {
                if let Some(v) = vec_property(p, &[3], lw) {
                    let a = vec3(&v);
                    if let Some(unit) = unit_axis(&a) {
                        // A unit axis as written stays bit for bit.
                        joint.axis = if (a.norm() - 1.0).abs() < 1e-12 {
                            a
                        } else {
                            unit
                        };
                    } else {
                        bad(
                            lw,
                            p.value.span(),
                            "a joint's axis cannot be zero".into(),
                            "write the direction it turns about, e.g. `[0, 1, 0]`",
                        );
                    }
                }
            }
            "origin" => {
                if let Some(v) = vec_property(p, &[3], lw) {
                    joint.origin.translation = vec3(&v);
                }
            }
            "rpy" => {
                if let Some(v) = vec_property(p, &[3], lw) {
                    rpy = [v[0], v[1], v[2]];
                }
            }
            "range" => {
                if let Some(v) = vec_property(p, &[2], lw) {
                    if v[0] <= v[1] {
                        joint.range = (v[0], v[1]);
                        range_span = Some(p.value.span());
                    } else {
                        bad(
                            lw,
                            p.value.span(),
                            format!(
                                "the range [{}, {}] is empty",
                                egc_sim::compact(v[0]),
                                egc_sim::compact(v[1])
                            ),
                            "write `[lo, hi]` with lo <= hi",
                        );
                    }
                }
            }
            "stiffness" => joint.stiffness = sized(p, lw, false).unwrap_or(joint.stiffness),
            "damping" => joint.damping = sized(p, lw, false).unwrap_or(joint.damping),
            "armature" => joint.armature = sized(p, lw, false).unwrap_or(joint.armature),
            "friction" => joint.friction = sized(p, lw, false).unwrap_or(joint.friction),
            _ => joint.q0 = number(p, lw),
        }
    }
    if rpy != [0.0; 3] {
        joint.origin.rotation = Pose::from_xyz_rpy([0.0; 3], rpy).rotation;
    }
    if joint.kind == JointKind::Continuous
        && let Some(span) = range_span
    {
        bad(
            lw,
            span,
            "a continuous joint has no range".into(),
            "remove the range, or make the joint `revolute`",
        );
    }
    joint
}

/// Links and joints into the tree order of [`Robot`]: the root first, then breadth
/// first in the order the joints are written.
fn assemble(
    name: &ast::Ident,
    base: Base,
    links: Vec<(Link, &LinkEntry)>,
    joints: Vec<(Joint, &JointEntry)>,
    lw: &mut Lowerer,
) -> Option<Robot> {
    let index: HashMap<String, usize> = links
        .iter()
        .enumerate()
        .map(|(i, (l, _))| (l.name.clone(), i))
        .collect();
    let not_tree = |lw: &mut Lowerer, span: Span, message: String, label: &str, help: &str| {
        lw.diagnostics.push(
            Diagnostic::error(codes::ROBOT_NOT_TREE, message, span, label.to_string())
                .with_help(help.to_string()),
        );
    };
    let mut parent_of: Vec<Option<usize>> = vec![None; links.len()];
    let mut ok = true;
    for (k, (_, j)) in joints.iter().enumerate() {
        for end in [&j.parent, &j.child] {
            if !index.contains_key(end.name.as_str()) {
                lw.diagnostics.push(
                    Diagnostic::error(
                        codes::ROBOT_NOT_TREE,
                        format!("robot `{}` has no link `{}`", name.name, end.name),
                        end.span,
                        "unknown link",
                    )
                    .with_help(suggest::help(
                        &end.name,
                        links.iter().map(|(l, _)| l.name.as_str()),
                        Otherwise::List("its links are"),
                    )),
                );
                ok = false;
            }
        }
        let (Some(&p), Some(&c)) = (
            index.get(j.parent.name.as_str()),
            index.get(j.child.name.as_str()),
        ) else {
            continue;
        };
        if p == c {
            not_tree(
                lw,
                j.child.span,
                format!(
                    "joint `{}` joins link `{}` to itself",
                    j.name.name, j.child.name
                ),
                "the same link",
                "a joint joins a parent link to a child link",
            );
            ok = false;
        } else if let Some(first) = parent_of[c] {
            lw.diagnostics.push(
                Diagnostic::error(
                    codes::ROBOT_NOT_TREE,
                    format!("link `{}` is the child of two joints", j.child.name),
                    j.child.span,
                    "second parent joint",
                )
                .with_secondary(joints[first].1.child.span, "first parent joint")
                .with_help("in a tree every link but the root hangs from one joint"),
            );
            ok = false;
        } else {
            parent_of[c] = Some(k);
        }
    }
    if links.is_empty() {
        not_tree(
            lw,
            name.span,
            format!("robot `{}` has no link", name.name),
            "no `link` in it",
            "declare its links: `link body (mass: 1, shape: box(0.2, 0.2, 0.1));`",
        );
        return None;
    }
    if !ok {
        return None;
    }
    let roots: Vec<usize> = (0..links.len())
        .filter(|&i| parent_of[i].is_none())
        .collect();
    if roots.len() != 1 {
        let (first, rest) = match roots.split_first() {
            Some((f, r)) => (*f, r.to_vec()),
            // Every link has a parent: the joints go round in a cycle.
            None => {
                not_tree(
                    lw,
                    name.span,
                    format!("the joints of robot `{}` form a cycle", name.name),
                    "no root link",
                    "a tree has one link that hangs from no joint",
                );
                return None;
            }
        };
        let mut d = Diagnostic::error(
            codes::ROBOT_NOT_TREE,
            format!("robot `{}` has {} root links", name.name, roots.len()),
            links[rest[0]].1.name.span,
            "hangs from no joint",
        )
        .with_secondary(links[first].1.name.span, "also a root");
        for &r in &rest[1..] {
            d = d.with_secondary(links[r].1.name.span, "also a root");
        }
        lw.diagnostics
            .push(d.with_help("join every link but one to a parent with a `joint`"));
        return None;
    }
    // Breadth first from the root; a link never reached sits on a cycle.
    let mut order = vec![roots[0]];
    let mut new_index = vec![usize::MAX; links.len()];
    new_index[roots[0]] = 0;
    let mut joint_order = Vec::new();
    // Each link's joints in the order written: the walk is linear in the robot's size.
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
    for (k, (_, j)) in joints.iter().enumerate() {
        children[index[j.parent.name.as_str()]].push(k);
    }
    let mut at = 0;
    while at < order.len() {
        let p = order[at];
        for &k in &children[p] {
            let c = index[joints[k].1.child.name.as_str()];
            new_index[c] = order.len();
            order.push(c);
            joint_order.push(k);
        }
        at += 1;
    }
    if order.len() != links.len() {
        let lost = (0..links.len())
            .find(|&i| new_index[i] == usize::MAX)
            .unwrap_or(0);
        not_tree(
            lw,
            links[lost].1.name.span,
            format!("link `{}` is on a cycle of joints", links[lost].0.name),
            "not reachable from the root",
            "a tree has no loops: remove one joint of the cycle",
        );
        return None;
    }
    let mut link_slots: Vec<Option<Link>> = links.into_iter().map(|(l, _)| Some(l)).collect();
    let mut joint_slots: Vec<Option<Joint>> = joints.iter().map(|(j, _)| Some(j.clone())).collect();
    let links = order.iter().filter_map(|&i| link_slots[i].take()).collect();
    let joints = joint_order
        .iter()
        .filter_map(|&k| {
            let mut j = joint_slots[k].take()?;
            j.parent = new_index[index[joints[k].1.parent.name.as_str()]];
            Some(j)
        })
        .collect();
    Some(Robot {
        name: name.name.clone(),
        base,
        links,
        joints,
    })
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
            .filter(|d| d.code.starts_with("EG1") && d.code != codes::MISSING_START_END)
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
