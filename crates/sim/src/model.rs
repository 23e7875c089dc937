//! A robot's numbers as the dynamics read them, precomputed once from a [`Robot`].
//!
//! Vectors and rotations of the robot's description are classified here, once, so that
//! the kinematics can take the cheap exact form where one applies: an offset along the
//! frame's z axis is one column times a number, an identity rotation is skipped, an axis
//! equal to y turns the frame by two written-out columns, a diagonal inertia is rotated as
//! `Σ_a I_a r_a r_aᵀ`. These are the operations the thesis' chain was computed with, so
//! its results stay the same to the last bit.

use nalgebra::{Matrix3, Vector3};

use super::aba::{Topology, is_chain};
use super::robot::{Base, Geometry, JointKind, Robot};

/// A vector given in a link's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Offset {
    Zero,
    /// Along the frame's z axis.
    Z(f64),
    General(Vector3<f64>),
}

impl Offset {
    pub fn new(v: &Vector3<f64>) -> Offset {
        if v.x == 0.0 && v.y == 0.0 {
            if v.z == 0.0 {
                Offset::Zero
            } else {
                Offset::Z(v.z)
            }
        } else {
            Offset::General(*v)
        }
    }

    /// `origin + r v` for a frame at `origin` with rotation `r`.
    #[inline]
    pub fn place(&self, origin: &Vector3<f64>, r: &Matrix3<f64>) -> Vector3<f64> {
        match self {
            Offset::Zero => *origin,
            Offset::Z(z) => origin + r.column(2) * *z,
            Offset::General(v) => origin + r * v,
        }
    }

    pub fn vector(&self) -> Vector3<f64> {
        match self {
            Offset::Zero => Vector3::zeros(),
            Offset::Z(z) => Vector3::new(0.0, 0.0, *z),
            Offset::General(v) => *v,
        }
    }
}

/// A joint's axis in the child's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Axis {
    /// `(0, 1, 0)` exactly.
    Y,
    General(Vector3<f64>),
}

/// How a joint moves its child.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    Turn,
    Slide,
    Weld,
}

/// A link's rotational inertia about its centre of mass, link axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Inertia {
    Diagonal(Vector3<f64>),
    Full(Matrix3<f64>),
}

impl Inertia {
    /// `R I Rᵀ`: world axes for a link of rotation `r`.
    #[inline]
    pub fn rotated(&self, r: &Matrix3<f64>) -> Matrix3<f64> {
        match self {
            Inertia::Diagonal(d) => {
                // Σ_a I_a r_a r_aᵀ over the columns r_a of R.
                let mut ic = Matrix3::zeros();
                for a in 0..3 {
                    let col = r.column(a);
                    ic += (col * col.transpose()) * d[a];
                }
                ic
            }
            Inertia::Full(i) => r * i * r.transpose(),
        }
    }

    pub fn matrix(&self) -> Matrix3<f64> {
        match self {
            Inertia::Diagonal(d) => Matrix3::from_diagonal(d),
            Inertia::Full(i) => *i,
        }
    }
}

/// One joint, indexed by its child link `k >= 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointModel {
    pub parent: usize,
    pub translation: Offset,
    /// `None` for the identity.
    pub rotation: Option<Matrix3<f64>>,
    pub axis: Axis,
    pub motion: Motion,
    /// Its degree of freedom, `None` for a weld.
    pub dof: Option<usize>,
}

/// A cylinder of a link, as the trampoline sees it: its axis from `end_a` (the shape's +z
/// end) to `end_b`, in the link's frame, and its diameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub link: usize,
    pub end_a: Offset,
    pub end_b: Offset,
    pub diameter: f64,
}

/// The robot's numbers, as the dynamics read them.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub floating: bool,
    pub mass: Vec<f64>,
    /// Centre of mass in the link frame.
    pub com: Vec<Offset>,
    pub inertia: Vec<Inertia>,
    /// `joints[k]` for link `k >= 1`; `joints[0]` is a placeholder for the root.
    pub joints: Vec<JointModel>,
    /// `parent[k]` (0 for the root) and `dof[k]` (None for the root), for the ABA.
    pub parent: Vec<usize>,
    pub dof: Vec<Option<usize>>,
    /// Whether the links form a plain chain without welds ([`is_chain`]).
    pub chain: bool,
    /// Per degree of freedom: the index of its joint in `Robot::joints`, and its armature.
    pub dof_joint: Vec<usize>,
    pub armature: Vec<f64>,
    /// Every shape, as the trampoline sees it ([`trampoline_axis`]).
    pub segments: Vec<Segment>,
}

impl Model {
    pub fn new(robot: &Robot) -> Model {
        let n = robot.links.len();
        let mut joints = vec![
            JointModel {
                parent: 0,
                translation: Offset::Zero,
                rotation: None,
                axis: Axis::Y,
                motion: Motion::Weld,
                dof: None,
            };
            n
        ];
        let (mut dof_joint, mut armature) = (Vec::new(), Vec::new());
        for (j, joint) in robot.joints.iter().enumerate() {
            let motion = match joint.kind {
                JointKind::Revolute | JointKind::Continuous => Motion::Turn,
                JointKind::Prismatic => Motion::Slide,
                JointKind::Fixed => Motion::Weld,
            };
            let dof = (motion != Motion::Weld).then(|| {
                dof_joint.push(j);
                armature.push(joint.armature);
                dof_joint.len() - 1
            });
            let r = joint.origin.rotation;
            joints[j + 1] = JointModel {
                parent: joint.parent,
                translation: Offset::new(&joint.origin.translation),
                rotation: (r != Matrix3::identity()).then_some(r),
                axis: if joint.axis == Vector3::y() {
                    Axis::Y
                } else {
                    Axis::General(joint.axis)
                },
                motion,
                dof,
            };
        }
        let mut segments = Vec::new();
        for (k, link) in robot.links.iter().enumerate() {
            for shape in &link.shapes {
                let (axis, length, diameter) = trampoline_axis(&shape.geometry);
                let (t, r) = (shape.pose.translation, shape.pose.rotation);
                let half = r.column(axis) * (length / 2.0);
                let (end_a, end_b) =
                    if axis == 2 && r == Matrix3::identity() && t.x == 0.0 && t.y == 0.0 {
                        // Along z: the ends as numbers on the axis.
                        (
                            Offset::new(&Vector3::new(0.0, 0.0, t.z + length / 2.0)),
                            Offset::new(&Vector3::new(0.0, 0.0, t.z - length / 2.0)),
                        )
                    } else {
                        (Offset::new(&(t + half)), Offset::new(&(t - half)))
                    };
                segments.push(Segment {
                    link: k,
                    end_a,
                    end_b,
                    diameter,
                });
            }
        }
        let parent: Vec<usize> = joints.iter().map(|j| j.parent).collect();
        let dof: Vec<Option<usize>> = joints.iter().map(|j| j.dof).collect();
        Model {
            chain: is_chain(&parent, &dof),
            floating: robot.base == Base::Floating,
            mass: robot.links.iter().map(|l| l.mass).collect(),
            com: robot.links.iter().map(|l| Offset::new(&l.com)).collect(),
            inertia: robot
                .links
                .iter()
                .map(|l| {
                    let i = l.inertia;
                    if i == Matrix3::from_diagonal(&i.diagonal()) {
                        Inertia::Diagonal(i.diagonal())
                    } else {
                        Inertia::Full(i)
                    }
                })
                .collect(),
            parent,
            dof,
            joints,
            dof_joint,
            armature,
            segments,
        }
    }

    /// The links' shape, as the recursions walk it.
    pub(crate) fn topology(&self) -> Topology<'_> {
        Topology {
            parent: &self.parent,
            dof: &self.dof,
            n_dofs: self.n_joint_dofs(),
            chain: self.chain,
        }
    }

    pub fn n_links(&self) -> usize {
        self.mass.len()
    }

    /// Degrees of freedom of the joints.
    pub fn n_joint_dofs(&self) -> usize {
        self.armature.len()
    }

    /// Degrees of freedom of the root: 6 if it floats, else 0.
    pub fn n_base_dofs(&self) -> usize {
        if self.floating { 6 } else { 0 }
    }

    /// Total mass of the robot.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }
}

/// A shape as the trampoline's thin-cylinder model (thesis E.3) sees it: the axis (0, 1
/// or 2 of the shape's frame), length and diameter of a cylinder. A cylinder is itself;
/// a capsule is the cylinder from cap tip to cap tip; a box is the cylinder along its
/// longest side with the area of its cross-section; a sphere is a cylinder along its z
/// axis as long and as wide as the sphere.
fn trampoline_axis(geometry: &Geometry) -> (usize, f64, f64) {
    match *geometry {
        Geometry::Cylinder { radius, length } => (2, length, 2.0 * radius),
        Geometry::Capsule { radius, length } => (2, length + 2.0 * radius, 2.0 * radius),
        Geometry::Sphere { radius } => (2, 2.0 * radius, 2.0 * radius),
        Geometry::Box { size } => {
            // The longest side; among equals the last, so that a cube stands along z.
            let axis = (0..3).fold(0, |best, k| if size[k] >= size[best] { k } else { best });
            let (a, b) = (size[(axis + 1) % 3], size[(axis + 2) % 3]);
            (
                axis,
                size[axis],
                2.0 * (a * b / std::f64::consts::PI).sqrt(),
            )
        }
    }
}
