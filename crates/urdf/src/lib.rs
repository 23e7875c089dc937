//! URDF robots as data: a URDF file becomes a [`Robot`], with diagnostics that point
//! into the file: each is one of the kinds of [`egc_diag::problems::urdf`], errors
//! EG142 and warnings EG203.
//!
//! Two readers see the same text: `urdf-rs` reads the model's values (it knows the URDF
//! versions, `quat_xyzw`, the defaults of omitted attributes), and `roxmltree` gives
//! every element and attribute its byte range, so that a malformed file, a bad number or
//! an unsupported element is reported where it is written. The XML tree is checked
//! first ([`xml`]): whatever `urdf-rs` would reject without a position is caught there
//! with one.
//!
//! What becomes of each part of the file:
//! - `<link>`: `<inertial>` gives the mass, the centre of mass (`origin xyz`) and the
//!   inertia tensor, rotated into the link's axes by the origin's `rpy`
//!   (I_link = R I Rᵀ); `<collision>` gives the contact shapes (sphere, box, cylinder,
//!   capsule) with their origins; `<visual>` is ignored: it does not affect the motion.
//! - `<joint>`: `type` revolute, continuous, prismatic or fixed; `origin` places the
//!   child (roll, pitch, yaw about fixed axes); `axis` is normalised; `<limit lower
//!   upper>` is the range (continuous: unbounded); `<dynamics damping>` is the viscous
//!   friction. The limit spring and damper and the armature, which URDF does not have,
//!   come from [`Defaults`].
//! - The root link is the one that is no joint's child. The base is floating, unless
//!   the root is a link called `world` without `<inertial>` (the convention of ROS and
//!   Gazebo): then the robot is bolted to the world by the one fixed joint from `world`,
//!   whose origin is [`Imported::mount`].
//! - A link without `<inertial>` has no mass and cannot be simulated: if a fixed joint
//!   welds it to its parent, it is merged into the parent (its shapes and child joints
//!   move over, with a warning), otherwise it is an error. A massless root with joints
//!   below it is a fixed base's mount, kept with [`MOUNT_MASS`] (with a warning).
//! - Link and joint names must be EventGraph names, because they become state names
//!   (`LINK.x`, `JOINT.q`), and not the names of whole-body state (`com`, `floor`, ...);
//!   a link and a joint may not share one. The robot's own name is kept as written
//!   ([`Robot::name`]): the `robot NAME from "FILE"` statement gives it its EventGraph
//!   name.
//! - What the simulator has no use for is named in a warning, never dropped silently:
//!   mesh collision geometry, `<transmission>`, `<gazebo>`, `<mimic>`,
//!   `<safety_controller>`, `<calibration>`, Coulomb friction, unknown elements
//!   (`effort` and `velocity` limits, which URDF requires, are read past unwarned).
//!   Joint types floating, planar and spherical are errors.

mod names;
mod tree;
mod xml;

#[cfg(test)]
mod tests;

pub use tree::MOUNT_MASS;

use egc_diag::Diagnostic;
use egc_diag::problems::urdf::NotUrdf;
use egc_sim::robot::{Pose, Robot};

/// What a robot needs that URDF does not say: the same for every joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Defaults {
    /// Limit stiffness [Nm/rad or N/m], beyond a joint's range.
    pub limit_stiffness: f64,
    /// Limit damping [Nms/rad or Ns/m], beyond a joint's range.
    pub limit_damping: f64,
    /// Armature (rotor inertia) [kg m^2 or kg], of every joint (a fixed one has no motion
    /// for it to act on).
    pub armature: f64,
}

/// A URDF file read: the robot and what was left out of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Imported {
    pub robot: Robot,
    /// Where a fixed base is bolted: the root's frame in the world (the origin of the
    /// joint from the `world` link). `None` for a floating base.
    pub mount: Option<Pose>,
    /// What is read but not simulated, in the order of the file; each points into it.
    pub warnings: Vec<Diagnostic>,
}

/// Whether a file's diagnostics may show its text: it is meant as a URDF file, its first
/// element being `<robot>`. A file that is not, whatever it holds, is named in a
/// diagnostic and never quoted.
pub fn declares_robot(text: &str) -> bool {
    xml::declares_robot(text)
}

/// Reads a URDF robot. Errors come all together where they can (every bad name, every
/// bad number); the warnings of a file that has errors are dropped with it.
pub fn read(text: &str, defaults: &Defaults) -> Result<Imported, Vec<Diagnostic>> {
    let doc = xml::parse(text)?;
    let file = xml::File::new(&doc)?;
    let model = urdf_rs::read_from_string(text).map_err(|e| {
        // The XML checks catch what urdf-rs rejects, with a position; should one slip
        // through, it is reported on the robot element.
        vec![
            NotUrdf {
                why: e.to_string(),
                span: xml::tag_span(file.robot),
            }
            .into(),
        ]
    })?;
    let mut warnings = xml::unsupported(&file);
    let (robot, mount) = tree::build(&file, &model, defaults, &mut warnings)?;
    // In the order of the file, as a reader meets them.
    warnings.sort_by_key(|w| w.primary.span.start);
    Ok(Imported {
        robot,
        mount,
        warnings,
    })
}
