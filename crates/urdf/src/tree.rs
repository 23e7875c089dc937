//! From `urdf-rs`'s model to a [`Robot`]: the root, the topological order, massless
//! links merged into their parents, and each link's and joint's numbers.

use std::collections::HashMap;

use nalgebra::{Matrix3, Vector3};
use roxmltree::Node;

use super::xml::{File, attr_span, element, tag_span};
use super::{Defaults, UrdfDiagnostic, names};
use egc_sim::robot::{
    Base, Geometry, INERTIA_HELP, Joint, JointKind, Link, MAX_MASS_OR_INERTIA, Pose, Robot, Shape,
    inertia_problem, unit_axis,
};

/// The link that makes a robot fixed-base, by the convention of ROS and Gazebo.
const WORLD: &str = "world";

/// Builds the robot, and where a fixed base is mounted.
pub(super) fn build(
    file: &File<'_, '_>,
    model: &urdf_rs::Robot,
    defaults: &Defaults,
    warnings: &mut Vec<UrdfDiagnostic>,
) -> Result<(Robot, Option<Pose>), Vec<UrdfDiagnostic>> {
    if model.links.len() != file.links.len() || model.joints.len() != file.joints.len() {
        // Both read the `<link>` and `<joint>` children of `<robot>` in order; this
        // would be a disagreement between the two XML readers.
        return Err(vec![UrdfDiagnostic::new(
            "the URDF reader and the XML reader disagree about this robot's links and joints",
            tag_span(file.robot),
            "in this robot",
        )]);
    }
    let tree = Tree::new(file, model)?;
    let mut builder = Builder {
        file,
        model,
        defaults,
        tree: &tree,
        links: Vec::new(),
        joints: Vec::new(),
        origin_of: Vec::new(),
        errors: Vec::new(),
        warnings,
        massless_root: false,
    };
    let (root, mount) = builder.base()?;
    builder.walk(root);
    let Builder {
        links,
        joints,
        origin_of,
        mut errors,
        massless_root,
        ..
    } = builder;
    names_are_names(file, model, &origin_of, &links, &joints, &mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }
    let robot = Robot {
        name: model.name.clone(),
        base: if mount.is_some() || massless_root {
            Base::Fixed
        } else {
            Base::Floating
        },
        links,
        joints,
    };
    // The checks above give every problem a place; this holds the robot to what the
    // simulator assumes, should one have been missed.
    robot.validate().map_err(|why| {
        vec![UrdfDiagnostic::new(
            format!("not a robot the simulator can run: {why}"),
            tag_span(file.robot),
            "this robot",
        )]
    })?;
    Ok((robot, mount))
}

/// Who is whose parent, by index into the file's links and joints.
struct Tree {
    /// The joints whose parent is each link, in document order.
    children: Vec<Vec<usize>>,
    /// The child link of each joint.
    child: Vec<usize>,
    /// The link that is no joint's child.
    root: usize,
}

impl Tree {
    fn new(file: &File<'_, '_>, model: &urdf_rs::Robot) -> Result<Tree, Vec<UrdfDiagnostic>> {
        let mut errors = Vec::new();
        if model.links.is_empty() {
            return Err(vec![UrdfDiagnostic::new(
                "the robot has no `<link>`",
                tag_span(file.robot),
                "no links in it",
            )]);
        }
        let mut index: HashMap<&str, usize> = HashMap::new();
        for (k, link) in model.links.iter().enumerate() {
            if let Some(&first) = index.get(link.name.as_str()) {
                errors.push(again("link", &link.name, file.links[first], file.links[k]));
            } else {
                index.insert(&link.name, k);
            }
        }
        let mut joint_names: HashMap<&str, usize> = HashMap::new();
        for (j, joint) in model.joints.iter().enumerate() {
            if let Some(&first) = joint_names.get(joint.name.as_str()) {
                errors.push(again(
                    "joint",
                    &joint.name,
                    file.joints[first],
                    file.joints[j],
                ));
            } else {
                joint_names.insert(&joint.name, j);
            }
            if let Some(&k) = index.get(joint.name.as_str()) {
                errors.push(
                    UrdfDiagnostic::new(
                        format!("`{}` names both a link and a joint", joint.name),
                        attr_span(file.joints[j], "name"),
                        "this joint",
                    )
                    .with_related(attr_span(file.links[k], "name"), "this link")
                    .with_help("state names would be ambiguous: rename the joint or the link"),
                );
            }
        }
        let mut children = vec![Vec::new(); model.links.len()];
        let mut joint_to: Vec<Option<usize>> = vec![None; model.links.len()];
        for (j, joint) in model.joints.iter().enumerate() {
            let node = file.joints[j];
            let end = |which: &'static str, name: &str, errors: &mut Vec<UrdfDiagnostic>| {
                let found = index.get(name).copied();
                if found.is_none() {
                    let at = element(node, which)
                        .map_or_else(|| tag_span(node), |e| attr_span(e, "link"));
                    errors.push(UrdfDiagnostic::new(
                        format!("joint `{}`: no link called `{name}`", joint.name),
                        at,
                        format!("unknown {which} link"),
                    ));
                }
                found
            };
            let parent = end("parent", &joint.parent.link, &mut errors);
            let child = end("child", &joint.child.link, &mut errors);
            let (Some(parent), Some(child)) = (parent, child) else {
                continue;
            };
            if parent == child {
                errors.push(UrdfDiagnostic::new(
                    format!(
                        "joint `{}` joins link `{}` to itself",
                        joint.name, joint.child.link
                    ),
                    attr_span(element(node, "child").unwrap_or(node), "link"),
                    "the parent again",
                ));
                continue;
            }
            if let Some(first) = joint_to[child] {
                errors.push(
                    UrdfDiagnostic::new(
                        format!(
                            "link `{}` is the child of two joints, `{}` and `{}`",
                            joint.child.link, model.joints[first].name, joint.name
                        ),
                        attr_span(element(node, "child").unwrap_or(node), "link"),
                        "a second parent",
                    )
                    .with_related(
                        attr_span(
                            element(file.joints[first], "child").unwrap_or(file.joints[first]),
                            "link",
                        ),
                        "the first",
                    )
                    .with_help(
                        "a URDF robot is a tree: every link but the root has one parent joint",
                    ),
                );
                continue;
            }
            joint_to[child] = Some(j);
            children[parent].push(j);
        }
        if !errors.is_empty() {
            return Err(errors);
        }
        let roots: Vec<usize> = (0..model.links.len())
            .filter(|&k| joint_to[k].is_none())
            .collect();
        let link_names = |ks: &[usize]| {
            ks.iter()
                .map(|&k| format!("`{}`", model.links[k].name))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let root = match roots[..] {
            [root] => root,
            [] => {
                return Err(vec![UrdfDiagnostic::new(
                    format!(
                        "no root link: the joints form a cycle through {}",
                        link_names(&cycle(&joint_to, model, &index, 0))
                    ),
                    tag_span(file.robot),
                    "in this robot",
                )]);
            }
            [_, second, ..] => {
                return Err(vec![
                    UrdfDiagnostic::new(
                        format!("several root links: {}", link_names(&roots)),
                        attr_span(file.links[second], "name"),
                        "no joint's child",
                    )
                    .with_help("a robot is one tree: join these links by joints (fixed, if they do not move)"),
                ]);
            }
        };
        // With one root, a link it does not reach lies on a cycle (or below one).
        let mut reached = vec![false; model.links.len()];
        let mut stack = vec![root];
        while let Some(k) = stack.pop() {
            reached[k] = true;
            stack.extend(
                children[k]
                    .iter()
                    .map(|&j| index[model.joints[j].child.link.as_str()]),
            );
        }
        if let Some(lost) = reached.iter().position(|r| !r) {
            return Err(vec![UrdfDiagnostic::new(
                format!(
                    "the joints form a cycle through {}, apart from the root `{}`",
                    link_names(&cycle(&joint_to, model, &index, lost)),
                    model.links[root].name
                ),
                attr_span(file.links[lost], "name"),
                "not reached from the root",
            )]);
        }
        let child = model
            .joints
            .iter()
            .map(|joint| index[joint.child.link.as_str()])
            .collect();
        Ok(Tree {
            children,
            child,
            root,
        })
    }

    /// The link joint `j` leads to.
    fn child(&self, j: usize) -> usize {
        self.child[j]
    }
}

/// The links on the cycle that following parents up from link `from` runs into.
fn cycle(
    joint_to: &[Option<usize>],
    model: &urdf_rs::Robot,
    index: &HashMap<&str, usize>,
    from: usize,
) -> Vec<usize> {
    let parent = |k: usize| {
        joint_to[k].and_then(|j| index.get(model.joints[j].parent.link.as_str()).copied())
    };
    let mut seen = vec![false; joint_to.len()];
    let mut k = from;
    while !seen[k] {
        seen[k] = true;
        match parent(k) {
            Some(p) => k = p,
            None => return vec![from],
        }
    }
    let start = k;
    let mut on_cycle = vec![start];
    while let Some(p) = parent(*on_cycle.last().unwrap_or(&start)) {
        if p == start {
            break;
        }
        on_cycle.push(p);
    }
    on_cycle.reverse();
    on_cycle
}

/// A second `what` called `name`.
fn again(what: &str, name: &str, first: Node<'_, '_>, second: Node<'_, '_>) -> UrdfDiagnostic {
    UrdfDiagnostic::new(
        format!("{what} `{name}` is defined twice"),
        attr_span(second, "name"),
        "again here",
    )
    .with_related(attr_span(first, "name"), "first here")
    .with_help(format!("give each {what} its own name"))
}

/// One link to visit: reached through `joint` (`None` for the root), to be hung on the
/// robot's link `parent` at `offset` (the pose of the joint's parent frame in that link's
/// frame: the identity unless massless links were merged on the way). `parent` is `None`
/// for the root, and below a link that could not be read: that part of the tree is
/// still checked, so that every error is reported at once.
struct Visit {
    link: usize,
    joint: Option<usize>,
    parent: Option<usize>,
    offset: Pose,
}

struct Builder<'f, 'a, 'input, 'w> {
    file: &'f File<'a, 'input>,
    model: &'f urdf_rs::Robot,
    defaults: &'f Defaults,
    tree: &'f Tree,
    links: Vec<Link>,
    joints: Vec<Joint>,
    /// For each robot link, the file's link it came from.
    origin_of: Vec<usize>,
    errors: Vec<UrdfDiagnostic>,
    warnings: &'w mut Vec<UrdfDiagnostic>,
    /// The root has no `<inertial>`: the robot is a fixed base's.
    massless_root: bool,
}

/// The mass [kg] (and each principal moment [kg m^2]) of a massless root link, which a
/// fixed base never moves: it counts for nothing in `com.*` at any robot's scale.
pub const MOUNT_MASS: f64 = 1e-9;

impl Builder<'_, '_, '_, '_> {
    /// The link the robot's tree starts from, and the mount of a fixed base.
    fn base(&mut self) -> Result<(usize, Option<Pose>), Vec<UrdfDiagnostic>> {
        let root = self.tree.root;
        let node = self.file.links[root];
        if self.model.links[root].name != WORLD || element(node, "inertial").is_some() {
            return Ok((root, None));
        }
        match self.tree.children[root][..] {
            [j] if self.model.joints[j].joint_type == urdf_rs::JointType::Fixed => {
                let joint = &self.model.joints[j];
                Ok((self.tree.child(j), Some(pose(&joint.origin))))
            }
            [j] => Err(vec![
                UrdfDiagnostic::new(
                    format!(
                        "joint `{}` from `world` must be fixed",
                        self.model.joints[j].name
                    ),
                    attr_span(self.file.joints[j], "type"),
                    "moves",
                )
                .with_help(
                    "`world` bolts the robot to the ground; a moving first joint needs a \
                     base link with a mass between them",
                ),
            ]),
            _ => Err(vec![
                UrdfDiagnostic::new(
                    format!(
                        "`world` must have exactly one joint, not {}",
                        self.tree.children[root].len()
                    ),
                    attr_span(node, "name"),
                    "the fixed base",
                )
                .with_help("join one base link to `world` by a fixed joint, and the rest to it"),
            ]),
        }
    }

    /// Visits the tree from `root` depth first, children in document order, so that
    /// every parent comes before its children (the order `Robot` requires).
    fn walk(&mut self, root: usize) {
        let mut stack = vec![Visit {
            link: root,
            joint: None,
            parent: None,
            offset: Pose::IDENTITY,
        }];
        while let Some(visit) = stack.pop() {
            let (parent, offset) = self.visit(&visit);
            for &j in self.tree.children[visit.link].iter().rev() {
                stack.push(Visit {
                    link: self.tree.child(j),
                    joint: Some(j),
                    parent,
                    offset,
                });
            }
        }
    }

    /// Adds the link (or merges it into its parent); returns the robot link and offset
    /// its children hang on (no link when it could not be read).
    fn visit(&mut self, visit: &Visit) -> (Option<usize>, Pose) {
        let node = self.file.links[visit.link];
        let link = &self.model.links[visit.link];
        let origin = visit
            .joint
            .map(|j| compose(&visit.offset, &pose(&self.model.joints[j].origin)));
        let shapes = self.shapes(visit.link);
        if element(node, "inertial").is_none() {
            return self.merge(visit, origin, shapes);
        }
        let inertial = self.inertial(visit.link);
        let joint = match (visit.joint, origin) {
            (Some(j), Some(origin)) => match (self.joint(j, origin), visit.parent) {
                (Some(joint), Some(parent)) => Some(Joint { parent, ..joint }),
                _ => return (None, Pose::IDENTITY),
            },
            _ => None,
        };
        let Some((mass, com, inertia)) = inertial else {
            return (None, Pose::IDENTITY);
        };
        let k = self.links.len();
        self.joints.extend(joint);
        self.links.push(Link {
            name: link.name.clone(),
            role: None,
            mass,
            com,
            inertia,
            shapes,
        });
        self.origin_of.push(visit.link);
        (Some(k), Pose::IDENTITY)
    }

    /// A link without `<inertial>`: merged into its parent if a fixed joint welds it
    /// there, an error otherwise.
    fn merge(
        &mut self,
        visit: &Visit,
        origin: Option<Pose>,
        shapes: Vec<Shape>,
    ) -> (Option<usize>, Pose) {
        let node = self.file.links[visit.link];
        let name = &self.model.links[visit.link].name;
        let (Some(j), Some(origin)) = (visit.joint, origin) else {
            // A massless root is a fixed base's mount (a fixed-base arm's root is commonly
            // massless; KDL requires it): the robot is bolted to the world at it. The
            // link keeps a negligible mass, which no fixed base moves.
            if self.tree.children[visit.link].is_empty() {
                self.errors.push(
                    UrdfDiagnostic::new(
                        format!("the root link `{name}` has no `<inertial>`"),
                        attr_span(node, "name"),
                        "massless",
                    )
                    .with_help("a robot of one massless link has nothing to simulate: give it an `<inertial>`"),
                );
                return (None, Pose::IDENTITY);
            }
            self.massless_root = true;
            self.warnings.push(
                UrdfDiagnostic::new(
                    format!(
                        "the root link `{name}` has no `<inertial>`: the robot is bolted to the world at it"
                    ),
                    attr_span(node, "name"),
                    "a fixed base",
                )
                .with_help(
                    "a massless root is a fixed base (`base = floating` is refused); give it an \
                     `<inertial>` for a robot that flies",
                ),
            );
            let k = self.links.len();
            self.links.push(Link {
                name: name.clone(),
                role: None,
                mass: MOUNT_MASS,
                com: Vector3::zeros(),
                inertia: Matrix3::identity() * MOUNT_MASS,
                shapes,
            });
            self.origin_of.push(visit.link);
            return (Some(k), Pose::IDENTITY);
        };
        let joint = &self.model.joints[j];
        if joint.joint_type != urdf_rs::JointType::Fixed {
            self.errors.push(
                UrdfDiagnostic::new(
                    format!(
                        "link `{name}` has no `<inertial>`, and joint `{}` moves it",
                        joint.name
                    ),
                    attr_span(node, "name"),
                    "massless",
                )
                .with_help("a massless link cannot be simulated: give it an `<inertial>`"),
            );
            return (None, Pose::IDENTITY);
        }
        let Some(parent) = visit.parent else {
            return (None, origin);
        };
        let parent = &mut self.links[parent];
        parent.shapes.extend(shapes.into_iter().map(|s| Shape {
            pose: compose(&origin, &s.pose),
            geometry: s.geometry,
        }));
        self.warnings.push(
            UrdfDiagnostic::new(
                format!(
                    "link `{name}` has no `<inertial>`: merged into `{}` through fixed joint `{}`",
                    parent.name, joint.name
                ),
                attr_span(node, "name"),
                "massless",
            )
            .with_help(format!(
                "its shapes and child joints belong to `{}` now; `{name}` and `{}` have no \
                 state names",
                parent.name, joint.name
            )),
        );
        (visit.parent, origin)
    }

    /// Mass, centre of mass and inertia in the link's axes.
    fn inertial(&mut self, k: usize) -> Option<(f64, Vector3<f64>, Matrix3<f64>)> {
        let inertial = &self.model.links[k].inertial;
        let name = &self.model.links[k].name;
        let node = element(self.file.links[k], "inertial")?;
        let mut ok = true;
        let mass = inertial.mass.value;
        if mass <= 0.0 {
            let at =
                element(node, "mass").map_or_else(|| tag_span(node), |m| attr_span(m, "value"));
            self.errors.push(
                UrdfDiagnostic::new(format!("link `{name}`: the mass must be > 0"), at, "not > 0")
                    .with_help("remove the `<inertial>` of a link that only marks a frame: a fixed joint then merges it into its parent"),
            );
            ok = false;
        } else if mass > MAX_MASS_OR_INERTIA {
            let at =
                element(node, "mass").map_or_else(|| tag_span(node), |m| attr_span(m, "value"));
            self.errors.push(UrdfDiagnostic::new(
                format!("link `{name}`: the mass must be at most {MAX_MASS_OR_INERTIA:e} kg"),
                at,
                "too large",
            ));
            ok = false;
        }
        let i = &inertial.inertia;
        let about_com = Matrix3::new(
            i.ixx, i.ixy, i.ixz, //
            i.ixy, i.iyy, i.iyz, //
            i.ixz, i.iyz, i.izz,
        );
        // The inertial origin's rpy gives the axes the tensor is written in; in the
        // link's axes it is R I Rᵀ.
        let frame = pose(&inertial.origin);
        let inertia = frame.rotation * about_com * frame.rotation.transpose();
        // The tensor as written, then as turned: a turn of a large one can overflow.
        let problem = inertia_problem(&about_com).or_else(|| inertia_problem(&inertia));
        if let Some(why) = problem {
            let at = element(node, "inertia").map_or_else(|| tag_span(node), tag_span);
            self.errors.push(
                UrdfDiagnostic::new(
                    format!("link `{name}`: the inertia is impossible: {why}"),
                    at,
                    "not a body's inertia",
                )
                .with_help(INERTIA_HELP),
            );
            ok = false;
        }
        ok.then_some((mass, frame.translation, inertia))
    }

    /// The contact shapes of link `k` (mesh geometry has none: `xml::unsupported` says so).
    fn shapes(&self, k: usize) -> Vec<Shape> {
        self.model.links[k]
            .collision
            .iter()
            .filter_map(|c| {
                let geometry = match c.geometry {
                    urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere { radius },
                    urdf_rs::Geometry::Box { size } => Geometry::Box {
                        size: Vector3::from(size.0),
                    },
                    urdf_rs::Geometry::Cylinder { radius, length } => {
                        Geometry::Cylinder { radius, length }
                    }
                    urdf_rs::Geometry::Capsule { radius, length } => {
                        Geometry::Capsule { radius, length }
                    }
                    urdf_rs::Geometry::Mesh { .. } => return None,
                };
                Some(Shape {
                    pose: pose(&c.origin),
                    geometry,
                })
            })
            .collect()
    }

    /// File joint `j` at `origin` (its parent to be set by the caller).
    fn joint(&mut self, j: usize, origin: Pose) -> Option<Joint> {
        let joint = &self.model.joints[j];
        let node = self.file.joints[j];
        let name = &joint.name;
        let kind = match joint.joint_type {
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            // The XML checks reject these with their place in the file.
            urdf_rs::JointType::Floating
            | urdf_rs::JointType::Planar
            | urdf_rs::JointType::Spherical => return None,
        };
        let mut ok = true;
        let axis = unit_axis(&Vector3::from(joint.axis.xyz.0));
        let axis = if let Some(axis) = axis {
            axis
        } else if kind == JointKind::Fixed {
            Vector3::x()
        } else {
            let at = element(node, "axis").map_or_else(|| tag_span(node), |a| attr_span(a, "xyz"));
            self.errors.push(UrdfDiagnostic::new(
                format!("joint `{name}`: the axis is zero"),
                at,
                "no direction",
            ));
            ok = false;
            Vector3::x()
        };
        let limit = element(node, "limit");
        let range = match kind {
            JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
            JointKind::Fixed => (0.0, 0.0),
            JointKind::Revolute | JointKind::Prismatic => match limit {
                None => {
                    self.errors.push(
                        UrdfDiagnostic::new(
                            format!(
                                "joint `{name}`: a {} joint needs a `<limit>`",
                                if kind == JointKind::Revolute { "revolute" } else { "prismatic" }
                            ),
                            attr_span(node, "type"),
                            "no `<limit>`",
                        )
                        .with_help("add `<limit lower=\"..\" upper=\"..\" effort=\"..\" velocity=\"..\"/>`, or make a turning joint without limits `continuous`"),
                    );
                    ok = false;
                    (0.0, 0.0)
                }
                Some(limit) => {
                    let (lo, hi) = (joint.limit.lower, joint.limit.upper);
                    if lo > hi {
                        self.errors.push(UrdfDiagnostic::new(
                            format!("joint `{name}`: the lower limit {lo} is above the upper {hi}"),
                            tag_span(limit),
                            "empty range",
                        ));
                        ok = false;
                    }
                    (lo, hi)
                }
            },
        };
        let friction = joint.dynamics.as_ref().map_or(0.0, |d| d.damping);
        if friction < 0.0 {
            let at = element(node, "dynamics")
                .map_or_else(|| tag_span(node), |d| attr_span(d, "damping"));
            self.errors.push(UrdfDiagnostic::new(
                format!("joint `{name}`: the damping must be >= 0"),
                at,
                "negative",
            ));
            ok = false;
        }
        ok.then(|| Joint {
            name: name.clone(),
            role: None,
            kind,
            parent: 0,
            origin,
            axis,
            range,
            stiffness: self.defaults.limit_stiffness,
            damping: self.defaults.limit_damping,
            armature: self.defaults.armature,
            friction,
            q0: None,
        })
    }
}

/// Every name the robot keeps is an EventGraph name that owns no whole-body state names.
/// (The robot's own name is not: the `robot NAME from` statement names it.)
fn names_are_names(
    file: &File<'_, '_>,
    model: &urdf_rs::Robot,
    origin_of: &[usize],
    links: &[Link],
    joints: &[Joint],
    errors: &mut Vec<UrdfDiagnostic>,
) {
    let mut check = |what: &str, name: &str, node: Node<'_, '_>| {
        let span = attr_span(node, "name");
        if !names::is_name(name) {
            errors.push(
                UrdfDiagnostic::new(
                    format!("{what} `{name}` is not a name in EventGraph"),
                    span,
                    "not a name",
                )
                .with_help(format!(
                    "state names are made of it; rename it, e.g. `{}` (letters, digits and \
                     `_`, not starting with a digit, not a keyword)",
                    names::suggest(name)
                )),
            );
        } else if names::is_reserved(name) {
            errors.push(
                UrdfDiagnostic::new(
                    format!("`{name}` cannot name a link or a joint"),
                    span,
                    "a reserved name",
                )
                .with_help(format!(
                    "`{name}.…` reads the whole robot or the world; rename it, e.g. \
                     `{name}_{what}`"
                )),
            );
        }
    };
    for (link, &k) in links.iter().zip(origin_of) {
        check("link", &link.name, file.links[k]);
    }
    // By name, in a map: a search of the file's joints for each would be quadratic.
    let mut of_file: HashMap<&str, usize> = HashMap::with_capacity(model.joints.len());
    for (j, m) in model.joints.iter().enumerate() {
        of_file.entry(m.name.as_str()).or_insert(j);
    }
    for joint in joints {
        if let Some(&j) = of_file.get(joint.name.as_str()) {
            check("joint", &joint.name, file.joints[j]);
        }
    }
}

/// URDF's `<origin xyz rpy>` as a pose.
fn pose(origin: &urdf_rs::Pose) -> Pose {
    Pose::from_xyz_rpy(origin.xyz.0, origin.rpy.0)
}

/// `a ∘ b`: frame `b` given in frame `a`, given in the parent of `a`.
fn compose(a: &Pose, b: &Pose) -> Pose {
    Pose {
        translation: a.translation + a.rotation * b.translation,
        rotation: a.rotation * b.rotation,
    }
}
