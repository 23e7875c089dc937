//! From `urdf-rs`'s model to a [`Robot`]: the tree (joined by
//! [`egc_sim::robot::topology`], as a robot block's is), massless links merged into
//! their parents on its walk, and each link's and joint's numbers.

use std::collections::HashMap;

use nalgebra::{Matrix3, Vector3};
use roxmltree::Node;

use super::xml::{File, attr_span, element, tag_span};
use super::{Defaults, names};
use egc_diag::Diagnostic;
use egc_diag::problems::urdf::{
    AxisIsZero, CycleApartFromRoot, DefinedTwice, JointJoinsItself, LimitsReversed,
    LinkAndJointName, LinkInertiaImpossible, LinkMassTooLarge, MassNotPositive, MasslessMerged,
    MasslessMoved, MasslessOnlyLink, MasslessRoot, NegativeDamping, NoLimit, NoSuchLink,
    NoUrdfLinks, NoUrdfRoot, NotAName, NotSimulatable, ReadersDisagree, ReservedUrdfName,
    SecondParent, SeveralRoots, WorldJointMoves, WorldJoints,
};
use egc_sim::robot::topology::{self, End, JointProblem, NotATree, Tree};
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
    warnings: &mut Vec<Diagnostic>,
) -> Result<(Robot, Option<Pose>), Vec<Diagnostic>> {
    if model.links.len() != file.links.len() || model.joints.len() != file.joints.len() {
        // Both read the `<link>` and `<joint>` children of `<robot>` in order; this
        // would be a disagreement between the two XML readers.
        return Err(vec![
            ReadersDisagree {
                span: tag_span(file.robot),
            }
            .into(),
        ]);
    }
    let tree = tree(file, model)?;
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
        vec![
            NotSimulatable {
                why,
                span: tag_span(file.robot),
            }
            .into(),
        ]
    })?;
    Ok((robot, mount))
}

/// The file's links and joints as a tree: each name once, a link's and a joint's
/// different, the joints joining the links into one tree.
fn tree(file: &File<'_, '_>, model: &urdf_rs::Robot) -> Result<Tree, Vec<Diagnostic>> {
    if model.links.is_empty() {
        return Err(vec![
            NoUrdfLinks {
                span: tag_span(file.robot),
            }
            .into(),
        ]);
    }
    let mut errors = Vec::new();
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
                LinkAndJointName {
                    name: joint.name.clone(),
                    span: attr_span(file.joints[j], "name"),
                    link: attr_span(file.links[k], "name"),
                }
                .into(),
            );
        }
    }
    let joined = topology::join(
        model.links.iter().map(|l| l.name.as_str()),
        model
            .joints
            .iter()
            .map(|j| (j.parent.link.as_str(), j.child.link.as_str())),
    );
    let link_names = |ks: &[usize]| ks.iter().map(|&k| model.links[k].name.clone()).collect();
    let error: Diagnostic = match joined {
        Err(NotATree::Joints(problems)) => {
            errors.extend(problems.into_iter().map(|p| joint_problem(file, model, p)));
            return Err(errors);
        }
        // As after a joint's error, the whole is not looked at after a name's.
        _ if !errors.is_empty() => return Err(errors),
        Ok(tree) => return Ok(tree),
        Err(NotATree::NoRoot { cycle }) => NoUrdfRoot {
            cycle: link_names(&cycle),
            span: tag_span(file.robot),
        }
        .into(),
        Err(NotATree::SeveralRoots { roots }) => SeveralRoots {
            span: attr_span(file.links[roots[1]], "name"),
            roots: link_names(&roots),
        }
        .into(),
        Err(NotATree::Unreached { link, root, cycle }) => CycleApartFromRoot {
            cycle: link_names(&cycle),
            root: model.links[root].name.clone(),
            span: attr_span(file.links[link], "name"),
        }
        .into(),
    };
    Err(vec![error])
}

/// A joint's end that does not join, in the words of URDF.
fn joint_problem(file: &File<'_, '_>, model: &urdf_rs::Robot, problem: JointProblem) -> Diagnostic {
    // The `<child link>` of joint `j`.
    let child_span = |j: usize| {
        let node = file.joints[j];
        attr_span(element(node, "child").unwrap_or(node), "link")
    };
    match problem {
        JointProblem::UnknownLink { joint, end } => {
            let (m, node) = (&model.joints[joint], file.joints[joint]);
            let (end, link) = match end {
                End::Parent => ("parent", &m.parent.link),
                End::Child => ("child", &m.child.link),
            };
            NoSuchLink {
                joint: m.name.clone(),
                link: link.clone(),
                end,
                span: element(node, end).map_or_else(|| tag_span(node), |e| attr_span(e, "link")),
            }
            .into()
        }
        JointProblem::ToItself { joint } => JointJoinsItself {
            joint: model.joints[joint].name.clone(),
            link: model.joints[joint].child.link.clone(),
            span: child_span(joint),
        }
        .into(),
        JointProblem::TwoParents { joint, first } => SecondParent {
            link: model.joints[joint].child.link.clone(),
            first_joint: model.joints[first].name.clone(),
            joint: model.joints[joint].name.clone(),
            span: child_span(joint),
            first: child_span(first),
        }
        .into(),
    }
}

/// A second `what` called `name`.
fn again(what: &'static str, name: &str, first: Node<'_, '_>, second: Node<'_, '_>) -> Diagnostic {
    DefinedTwice {
        what,
        name: name.to_string(),
        span: attr_span(second, "name"),
        first: attr_span(first, "name"),
    }
    .into()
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

/// Where the children of a visited link hang: the robot's link (`None` when it could
/// not be read) and the offset, as [`Visit`] has them.
type Hook = (Option<usize>, Pose);

struct Builder<'f, 'a, 'input, 'w> {
    file: &'f File<'a, 'input>,
    model: &'f urdf_rs::Robot,
    defaults: &'f Defaults,
    tree: &'f Tree,
    links: Vec<Link>,
    joints: Vec<Joint>,
    /// For each robot link, the file's link it came from.
    origin_of: Vec<usize>,
    errors: Vec<Diagnostic>,
    warnings: &'w mut Vec<Diagnostic>,
    /// The root has no `<inertial>`: the robot is a fixed base's.
    massless_root: bool,
}

/// The mass [kg] (and each principal moment [kg m^2]) of a massless root link, which a
/// fixed base never moves: it counts for nothing in `com.*` at any robot's scale.
pub const MOUNT_MASS: f64 = 1e-9;

impl Builder<'_, '_, '_, '_> {
    /// The link the robot's tree starts from, and the mount of a fixed base.
    fn base(&mut self) -> Result<(usize, Option<Pose>), Vec<Diagnostic>> {
        let root = self.tree.root;
        let node = self.file.links[root];
        if self.model.links[root].name != WORLD || element(node, "inertial").is_some() {
            return Ok((root, None));
        }
        match self.tree.children[root][..] {
            [j] if self.model.joints[j].joint_type == urdf_rs::JointType::Fixed => {
                let joint = &self.model.joints[j];
                Ok((self.tree.child[j], Some(pose(&joint.origin))))
            }
            [j] => Err(vec![
                WorldJointMoves {
                    joint: self.model.joints[j].name.clone(),
                    span: attr_span(self.file.joints[j], "type"),
                }
                .into(),
            ]),
            _ => Err(vec![
                WorldJoints {
                    count: self.tree.children[root].len(),
                    span: attr_span(node, "name"),
                }
                .into(),
            ]),
        }
    }

    /// Visits the tree from `root` in the tree's order (depth first, children in
    /// document order), so that every parent comes before its children (the order
    /// `Robot` requires).
    fn walk(&mut self, root: usize) {
        let tree = self.tree;
        let mut hooks: Vec<Hook> = vec![(None, Pose::IDENTITY); self.model.links.len()];
        for step in tree.depth_first(root) {
            let hook = step.joint.map(|j| hooks[tree.parent[j]]);
            let (parent, offset) = hook.unwrap_or((None, Pose::IDENTITY));
            hooks[step.link] = self.visit(&Visit {
                link: step.link,
                joint: step.joint,
                parent,
                offset,
            });
        }
    }

    /// Adds the link (or merges it into its parent); returns the robot link and offset
    /// its children hang on (no link when it could not be read).
    fn visit(&mut self, visit: &Visit) -> Hook {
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
                    MasslessOnlyLink {
                        link: name.clone(),
                        span: attr_span(node, "name"),
                    }
                    .into(),
                );
                return (None, Pose::IDENTITY);
            }
            self.massless_root = true;
            self.warnings.push(
                MasslessRoot {
                    link: name.clone(),
                    span: attr_span(node, "name"),
                }
                .into(),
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
                MasslessMoved {
                    link: name.clone(),
                    joint: joint.name.clone(),
                    span: attr_span(node, "name"),
                }
                .into(),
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
            MasslessMerged {
                link: name.clone(),
                parent: parent.name.clone(),
                joint: joint.name.clone(),
                span: attr_span(node, "name"),
            }
            .into(),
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
                MassNotPositive {
                    link: name.clone(),
                    span: at,
                }
                .into(),
            );
            ok = false;
        } else if mass > MAX_MASS_OR_INERTIA {
            let at =
                element(node, "mass").map_or_else(|| tag_span(node), |m| attr_span(m, "value"));
            self.errors.push(
                LinkMassTooLarge {
                    link: name.clone(),
                    max: MAX_MASS_OR_INERTIA,
                    span: at,
                }
                .into(),
            );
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
                LinkInertiaImpossible {
                    link: name.clone(),
                    why,
                    hint: INERTIA_HELP,
                    span: at,
                }
                .into(),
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
            self.errors.push(
                AxisIsZero {
                    joint: name.clone(),
                    span: at,
                }
                .into(),
            );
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
                        NoLimit {
                            joint: name.clone(),
                            kind: if kind == JointKind::Revolute {
                                "revolute"
                            } else {
                                "prismatic"
                            },
                            span: attr_span(node, "type"),
                        }
                        .into(),
                    );
                    ok = false;
                    (0.0, 0.0)
                }
                Some(limit) => {
                    let (lo, hi) = (joint.limit.lower, joint.limit.upper);
                    if lo > hi {
                        self.errors.push(
                            LimitsReversed {
                                joint: name.clone(),
                                lower: lo,
                                upper: hi,
                                span: tag_span(limit),
                            }
                            .into(),
                        );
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
            self.errors.push(
                NegativeDamping {
                    joint: name.clone(),
                    span: at,
                }
                .into(),
            );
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
    errors: &mut Vec<Diagnostic>,
) {
    let mut check = |what: &'static str, name: &str, node: Node<'_, '_>| {
        let span = attr_span(node, "name");
        if !names::is_name(name) {
            errors.push(
                NotAName {
                    what,
                    name: name.to_string(),
                    suggestion: names::suggest(name),
                    span,
                }
                .into(),
            );
        } else if names::is_reserved(name) {
            errors.push(
                ReservedUrdfName {
                    what,
                    name: name.to_string(),
                    span,
                }
                .into(),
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
