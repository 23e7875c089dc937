//! A robot as data: a tree of rigid links joined by joints, on a floating or a fixed base.
//!
//! The conventions are URDF's, so that a URDF file maps onto this one to one:
//! - every link has its own frame; its centre of mass, inertia and contact shapes are
//!   given in it;
//! - a joint's `origin` places the child link's frame in the parent link's frame at
//!   q = 0; the joint then turns (or slides) the child about (along) `axis`, a unit
//!   vector in the child's frame;
//! - the root link is `links[0]`; with [`Base::Floating`] its frame moves freely (six
//!   degrees of freedom), with [`Base::Fixed`] it is fixed to the world.
//!
//! The order is topological and one-to-one: link `k >= 1` is the child of `joints[k - 1]`,
//! whose `parent` is a link before it. So a tree of n links has n - 1 joints, and the
//! articulated-body recursions run over plain index ranges. Builders (the `robot` block,
//! the URDF reader) sort into this order, both by [`topology`] (depth first).

pub mod topology;

use nalgebra::{Matrix3, Rotation3, Vector3};

/// How the root link is held.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Base {
    /// Six degrees of freedom: the root link flies, falls and lands.
    Floating,
    /// Bolted to the world at its initial pose.
    Fixed,
}

/// A rigid transform: a point `p` of the child frame is `translation + rotation p` in
/// the parent frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub translation: Vector3<f64>,
    pub rotation: Matrix3<f64>,
}

impl Pose {
    pub const IDENTITY: Pose = Pose {
        translation: Vector3::new(0.0, 0.0, 0.0),
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
    };

    /// A pure translation.
    pub fn at(x: f64, y: f64, z: f64) -> Pose {
        Pose {
            translation: Vector3::new(x, y, z),
            ..Pose::IDENTITY
        }
    }

    /// URDF's `<origin xyz rpy>`: roll about x, then pitch about y, then yaw about z, all
    /// about the parent's fixed axes (R = Rz(yaw) Ry(pitch) Rx(roll)).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
        Pose {
            translation: Vector3::from(xyz),
            rotation: *Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).matrix(),
        }
    }
}

/// The shape of a contact body, centred on its pose's origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Geometry {
    Sphere {
        radius: f64,
    },
    /// Along the shape frame's z axis.
    Cylinder {
        radius: f64,
        length: f64,
    },
    /// A cylinder with hemispherical caps; `length` is the distance between the caps'
    /// centres, along z.
    Capsule {
        radius: f64,
        length: f64,
    },
    /// Full edge lengths along x, y, z.
    Box {
        size: Vector3<f64>,
    },
}

impl Geometry {
    /// The rotational inertia of a solid of this shape and `mass` [kg], uniform density,
    /// about its centre, in the shape frame's axes [kg m^2]. The cylinder is thesis eq.
    /// E.1, written as the thesis writes it (with the diameter d = 2r).
    pub fn solid_inertia(&self, mass: f64) -> Matrix3<f64> {
        let m = mass;
        let (across, along) = match *self {
            Geometry::Sphere { radius } => {
                let i = 0.4 * m * radius * radius;
                (i, i)
            }
            Geometry::Cylinder { radius, length } => {
                let (d, l) = (2.0 * radius, length);
                // eq. E.1
                (m * (0.75 * d * d + l * l) / 12.0, m * d * d / 8.0)
            }
            Geometry::Capsule { radius, length } => {
                // A cylinder of `length` and two hemispheres, each of their mass in
                // proportion to their volume; the hemispheres' centres of mass sit
                // 3r/8 beyond the cylinder's ends (parallel-axis theorem).
                let (r, l) = (radius, length);
                let (v_cyl, v_caps) = (l, 4.0 / 3.0 * r);
                let m_cyl = m * v_cyl / (v_cyl + v_caps);
                let m_caps = m - m_cyl;
                let cyl_across = m_cyl * (3.0 * r * r + l * l) / 12.0;
                let caps_across = m_caps * (0.4 * r * r + l * l / 4.0 + 3.0 * l * r / 8.0);
                (
                    cyl_across + caps_across,
                    m_cyl * r * r / 2.0 + 0.4 * m_caps * r * r,
                )
            }
            Geometry::Box { size } => {
                let (x2, y2, z2) = (size.x * size.x, size.y * size.y, size.z * size.z);
                return Matrix3::from_diagonal(&Vector3::new(
                    m * (y2 + z2) / 12.0,
                    m * (x2 + z2) / 12.0,
                    m * (x2 + y2) / 12.0,
                ));
            }
        };
        Matrix3::from_diagonal(&Vector3::new(across, across, along))
    }
}

/// The largest mass [kg] and moment of inertia [kg m^2] a link may have, 1e50: far past
/// any body's, and small enough that the simulator's products of them (squares, times
/// lengths and rates) stay within a double's range (about 1e308) where a larger one
/// would overflow to infinity in the first step.
pub const MAX_MASS_OR_INERTIA: f64 = 1e50;

/// What an inertia must be, as a diagnostic's help says it.
pub const INERTIA_HELP: &str = "about the centre of mass, kg m^2: the moments ixx, iyy, izz > 0, \
     each at most the sum of the other two (with products ixy, ixz, iyz: the principal \
     moments), none above 1e50";

/// Why `inertia` (about the centre of mass, in some frame's axes [kg m^2]) is not the
/// inertia of a rigid body, or one the simulator can compute with; `None` when it is.
/// A body's principal moments are positive and each at most the sum of the other two
/// (the "triangle inequalities": I_zz = ∫(x² + y²) dm <= I_xx + I_yy, equal for a flat
/// plate), here up to a millionth of their sum for values rounded in a file. The reason
/// names the written moments `ixx`, `iyy`, `izz` when the products are zero.
pub fn inertia_problem(inertia: &Matrix3<f64>) -> Option<String> {
    let i = inertia;
    if !i.iter().all(|x| x.is_finite()) {
        return Some("it is not finite".to_string());
    }
    let largest = i.amax();
    if largest > MAX_MASS_OR_INERTIA {
        return Some(format!(
            "it is too large: {} is more than {MAX_MASS_OR_INERTIA:e} kg m^2",
            crate::compact(largest)
        ));
    }
    if (i - i.transpose()).amax() > 1e-9 * largest {
        return Some("it is not symmetric".to_string());
    }
    let diagonal = [i[(0, 1)], i[(0, 2)], i[(1, 2)]] == [0.0; 3];
    let moments: [f64; 3] = if diagonal {
        [i[(0, 0)], i[(1, 1)], i[(2, 2)]]
    } else {
        let mut m: Vec<f64> = i.symmetric_eigenvalues().iter().copied().collect();
        m.sort_by(f64::total_cmp);
        [m[0], m[1], m[2]]
    };
    let names = if diagonal {
        ["ixx", "iyy", "izz"]
    } else {
        [
            "the principal moment",
            "the principal moment",
            "the principal moment",
        ]
    };
    if let Some(k) = (0..3).find(|&k| moments[k] <= 0.0) {
        return Some(if diagonal {
            format!("{} is {}, not > 0", names[k], crate::compact(moments[k]))
        } else {
            format!(
                "it is not positive definite: its principal moments are {}, {} and {}",
                crate::compact(moments[0]),
                crate::compact(moments[1]),
                crate::compact(moments[2])
            )
        });
    }
    let sum: f64 = moments.iter().sum();
    for k in 0..3 {
        let others = sum - moments[k];
        if moments[k] > others + 1e-6 * sum {
            let (a, b) = ((k + 1) % 3, (k + 2) % 3);
            let (a, b) = (a.min(b), a.max(b));
            return Some(if diagonal {
                format!(
                    "no body has it: {} ({}) is more than {} + {} ({})",
                    names[k],
                    crate::compact(moments[k]),
                    names[a],
                    names[b],
                    crate::compact(others)
                )
            } else {
                format!(
                    "no body has it: its largest principal moment ({}) is more than the sum \
                     of the other two ({})",
                    crate::compact(moments[k]),
                    crate::compact(others)
                )
            });
        }
    }
    None
}

/// `axis` as a unit vector, or `None` when it has no direction (zero, or not finite).
/// Scaled before it is measured, so that a long axis (`[1e308, 1e308, 0]`) is a
/// direction, not an overflow.
pub fn unit_axis(axis: &Vector3<f64>) -> Option<Vector3<f64>> {
    let scale = axis.amax();
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    let scaled = axis / scale;
    Some(scaled / scaled.norm())
}

/// One contact body of a link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shape {
    /// The shape's frame in the link's frame.
    pub pose: Pose,
    pub geometry: Geometry,
}

/// One rigid link.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// An identifier: state names are `NAME.x`, `NAME.vz`, ... .
    pub name: String,
    /// What the link is for ("trunk", "foot"), shown next to its name in pictures.
    pub role: Option<String>,
    /// Mass [kg], > 0.
    pub mass: f64,
    /// Centre of mass in the link frame [m].
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, link-frame axes [kg m^2]: symmetric
    /// positive definite.
    pub inertia: Matrix3<f64>,
    /// Contact geometry (may be empty: the link then touches nothing).
    pub shapes: Vec<Shape>,
}

/// How a joint moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Turns about `axis`, limited to `range`.
    Revolute,
    /// Turns about `axis` without limits.
    Continuous,
    /// Slides along `axis`, limited to `range`.
    Prismatic,
    /// Welds the child to the parent: no degree of freedom.
    Fixed,
}

/// One joint: between `parent` and the link after it in the order (see the module comment).
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// An identifier: state names are `NAME.q`, `NAME.dq`, `NAME.u`; ports drive it by it.
    pub name: String,
    pub role: Option<String>,
    pub kind: JointKind,
    /// Index of the parent link.
    pub parent: usize,
    /// The child link's frame in the parent's at q = 0.
    pub origin: Pose,
    /// Unit axis in the child's frame.
    pub axis: Vector3<f64>,
    /// Allowed range `[lo, hi]` [rad or m]; beyond it the limit spring and damper act.
    /// `(-inf, inf)` for a continuous joint.
    pub range: (f64, f64),
    /// Limit stiffness [Nm/rad or N/m].
    pub stiffness: f64,
    /// Limit damping [Nms/rad or Ns/m].
    pub damping: f64,
    /// Armature (rotor inertia) [kg m^2 or kg], added to the joint's own acceleration
    /// only (thesis eq. E.11).
    pub armature: f64,
    /// Viscous friction acting everywhere in the range [Nms/rad or Ns/m].
    pub friction: f64,
    /// Initial position; `None` = the in-range value nearest to zero.
    pub q0: Option<f64>,
}

/// A robot: links, joints and how its base is held.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// The name `world NAME { }` selects it by.
    pub name: String,
    pub base: Base,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
}

impl Joint {
    /// The initial position: `q0`, or the in-range value nearest to zero.
    pub fn initial_position(&self) -> f64 {
        self.q0
            .unwrap_or_else(|| 0.0_f64.clamp(self.range.0, self.range.1))
    }

    /// Whether the joint has a degree of freedom.
    pub fn moves(&self) -> bool {
        self.kind != JointKind::Fixed
    }
}

impl Robot {
    /// The index of the link called `name`.
    pub fn link(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// The index of the joint called `name`.
    pub fn joint(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The parent link of link `k >= 1`.
    pub fn parent(&self, k: usize) -> usize {
        self.joints[k - 1].parent
    }

    /// Total mass [kg].
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass).sum()
    }

    /// Why this is not a well-formed tree, if it is not: the order of the module comment,
    /// finite numbers, positive masses, symmetric positive definite inertias, unit axes.
    /// Names are the builders' concern (they have the spans); this checks the numbers a
    /// simulator relies on.
    pub fn validate(&self) -> Result<(), String> {
        if self.links.is_empty() {
            return Err("a robot needs at least one link".into());
        }
        if self.joints.len() + 1 != self.links.len() {
            return Err(format!(
                "{} links need {} joints, not {}",
                self.links.len(),
                self.links.len() - 1,
                self.joints.len()
            ));
        }
        for (k, link) in self.links.iter().enumerate() {
            let name = &link.name;
            if !(link.mass.is_finite() && link.mass > 0.0) {
                return Err(format!("link `{name}`: the mass must be > 0"));
            }
            if !link.com.iter().all(|x| x.is_finite()) {
                return Err(format!("link `{name}`: the centre of mass must be finite"));
            }
            if link.mass > MAX_MASS_OR_INERTIA {
                return Err(format!(
                    "link `{name}`: the mass must be at most {MAX_MASS_OR_INERTIA:e} kg"
                ));
            }
            if let Some(why) = inertia_problem(&link.inertia) {
                return Err(format!("link `{name}`: the inertia is impossible: {why}"));
            }
            if k > 0 && self.joints[k - 1].parent >= k {
                return Err(format!(
                    "joint `{}`: its parent must come before its child",
                    self.joints[k - 1].name
                ));
            }
        }
        for joint in &self.joints {
            let name = &joint.name;
            if (joint.axis.norm() - 1.0).abs() > 1e-9 {
                return Err(format!("joint `{name}`: the axis must be a unit vector"));
            }
            let (lo, hi) = joint.range;
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(format!("joint `{name}`: the range must have lo <= hi"));
            }
            for (what, v) in [
                ("stiffness", joint.stiffness),
                ("damping", joint.damping),
                ("armature", joint.armature),
                ("friction", joint.friction),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(format!("joint `{name}`: the {what} must be >= 0"));
                }
            }
            if !joint.initial_position().is_finite() {
                return Err(format!(
                    "joint `{name}`: the initial position must be finite"
                ));
            }
        }
        Ok(())
    }
}

/// The angular frequency [rad/s] at which a joint stop rings by default: period 63 ms,
/// sixty steps of 1 ms; stiff enough that a link pressing on its stop with its own
/// weight's moment stays within about a hundredth of a radian of it, and far from RK4's
/// stability limit at the steps worlds use.
pub const STOP_FREQUENCY: f64 = 100.0;

/// The limit spring and damper of a stop for a joint that moves the inertia `inertia`
/// ([`crate::dynamics::joint_inertias`]): ringing at [`STOP_FREQUENCY`] with a damping
/// ratio of 1/2 (K = I ω², D = 2 ζ I ω). On a floating base the links before the joint
/// give way, so the inertia a torque meets is smaller and the stop rings faster: some
/// five times for a root a tenth as heavy as what the joint moves, still within RK4's
/// stability at 1 ms.
pub fn stop(inertia: f64) -> (f64, f64) {
    let omega = STOP_FREQUENCY;
    (inertia * omega * omega, inertia * omega)
}
