//! The forces on the robot (docs/robot.md, "Dynamics", "Joint limits"): each link's
//! weight, the trampoline's reaction on its cylinders (thesis E.3) and the surface's
//! own acceleration (eq. E.19), the floor's reaction, and at the joints the commanded
//! torques with each joint's limit spring/damper and viscous friction.
//!
//! Written once for both algebras the derivative runs in ([`ForceAlgebra`]: the 3-D
//! path's spatial vectors and the planar path's three components), so the two paths
//! assemble the same forces in the same order of floating-point operations.

use nalgebra::{Vector2, Vector3};

use super::aba::Algebra;
use super::dynamics::{Kinematics, Space};
use super::floor::FloorContact;
use super::planar::{self, PlanarKinematics, Plane};
use super::plant::Plant;
use super::robot::Joint;
use super::spatial::force_at;
use super::trampoline;
use super::world::Trampoline;

/// An algebra the forces are assembled in: its kinematics, points, and the few
/// reactions whose closed forms it has of its own.
pub(crate) trait ForceAlgebra: Algebra {
    type Kinematics;
    type Point;

    /// Each link's centre of mass.
    fn com(kin: &Self::Kinematics) -> &[Self::Point];
    /// Each link's spatial velocity.
    fn xi(kin: &Self::Kinematics) -> &[Self::Vector];
    /// Per cylinder of the model: its axis' two ends.
    fn ends(kin: &Self::Kinematics) -> &[(Self::Point, Self::Point)];
    /// The weight of a link of `mass` at `com` under `gravity` along -z, about the origin.
    fn weight(gravity: f64, mass: f64, com: &Self::Point) -> Self::Vector;
    /// The trampoline's reaction on one cylinder ([`trampoline::reaction`]).
    fn reaction(
        tramp: &Trampoline,
        diameter: f64,
        a: &Self::Point,
        b: &Self::Point,
        xi: &Self::Vector,
        zs: f64,
        vzs: f64,
    ) -> Option<Self::Vector>;
    /// A force's vertical component.
    fn vertical(f: &Self::Vector) -> f64;
    /// Adds the floor's reaction on each link to `f_ext`.
    fn add_floor(floor: &FloorContact, kin: &Self::Kinematics, f_ext: &mut [Self::Vector]);
}

impl ForceAlgebra for Space {
    type Kinematics = Kinematics;
    type Point = Vector3<f64>;

    #[inline]
    fn com(kin: &Kinematics) -> &[Vector3<f64>] {
        &kin.com
    }
    #[inline]
    fn xi(kin: &Kinematics) -> &[Self::Vector] {
        &kin.xi
    }
    #[inline]
    fn ends(kin: &Kinematics) -> &[(Vector3<f64>, Vector3<f64>)] {
        &kin.ends
    }
    #[inline]
    fn weight(gravity: f64, mass: f64, com: &Vector3<f64>) -> Self::Vector {
        force_at(&(Vector3::new(0.0, 0.0, -gravity) * mass), com)
    }
    #[inline]
    fn reaction(
        tramp: &Trampoline,
        diameter: f64,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        xi: &Self::Vector,
        zs: f64,
        vzs: f64,
    ) -> Option<Self::Vector> {
        trampoline::reaction(tramp, diameter, a, b, xi, zs, vzs)
    }
    #[inline]
    fn vertical(f: &Self::Vector) -> f64 {
        f[2]
    }
    #[inline]
    fn add_floor(floor: &FloorContact, kin: &Kinematics, f_ext: &mut [Self::Vector]) {
        floor.add_forces(kin, f_ext);
    }
}

impl ForceAlgebra for Plane {
    type Kinematics = PlanarKinematics;
    type Point = Vector2<f64>;

    #[inline]
    fn com(kin: &PlanarKinematics) -> &[Vector2<f64>] {
        &kin.com
    }
    #[inline]
    fn xi(kin: &PlanarKinematics) -> &[Self::Vector] {
        &kin.xi
    }
    #[inline]
    fn ends(kin: &PlanarKinematics) -> &[(Vector2<f64>, Vector2<f64>)] {
        &kin.ends
    }
    #[inline]
    fn weight(gravity: f64, mass: f64, com: &Vector2<f64>) -> Self::Vector {
        planar::force_at(&Vector2::new(0.0, -gravity * mass), com)
    }
    #[inline]
    fn reaction(
        tramp: &Trampoline,
        diameter: f64,
        a: &Vector2<f64>,
        b: &Vector2<f64>,
        xi: &Self::Vector,
        zs: f64,
        vzs: f64,
    ) -> Option<Self::Vector> {
        planar::reaction(tramp, diameter, a, b, xi, zs, vzs)
    }
    #[inline]
    fn vertical(f: &Self::Vector) -> f64 {
        f[1]
    }
    #[inline]
    fn add_floor(floor: &FloorContact, kin: &PlanarKinematics, f_ext: &mut [Self::Vector]) {
        floor.add_planar_forces(kin, f_ext);
    }
}

/// Torque (force) of a joint's limit spring/damper, zero inside the range
/// (docs/robot.md, "Joint limits"), plus its viscous friction.
#[inline]
pub fn limit_torque(joint: &Joint, q: f64, dq: f64) -> f64 {
    DofLimit::of(joint).torque(q, dq)
}

/// One moving joint's limit spring/damper and friction: the numbers the derivative's
/// joint loop reads, kept side by side per degree of freedom ([`Plant::limits`]) rather
/// than looked up through the robot's joint list at every derivative.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DofLimit {
    range: (f64, f64),
    stiffness: f64,
    damping: f64,
    friction: f64,
}

impl DofLimit {
    pub(crate) fn of(joint: &Joint) -> DofLimit {
        DofLimit {
            range: joint.range,
            stiffness: joint.stiffness,
            damping: joint.damping,
            friction: joint.friction,
        }
    }

    /// [`limit_torque`] at angle `q` and rate `dq`.
    #[inline]
    fn torque(&self, q: f64, dq: f64) -> f64 {
        let (lo, hi) = self.range;
        let limit = if q < lo {
            -self.stiffness * (q - lo) - self.damping * dq
        } else if q > hi {
            -self.stiffness * (q - hi) - self.damping * dq
        } else {
            0.0
        };
        if self.friction == 0.0 {
            limit
        } else {
            limit - self.friction * dq
        }
    }
}

/// The surface's acceleration for a total vertical reaction `f_z` on the robot
/// (eq. E.19, weight taken by the preload).
#[inline]
fn surface_acceleration(tramp: &Trampoline, zs: f64, vzs: f64, f_z: f64) -> f64 {
    // M_f z̈_s = -K_f z_s - D_f ż_s - F_z
    (-tramp.stiffness * zs - tramp.damping * vzs - f_z) / tramp.mass
}

impl Plant {
    /// The external force on each link into `f_ext` for kinematics `kin` of a state
    /// whose surface is at height `zs` with speed `vzs`: its weight, then the
    /// trampoline's reaction on its cylinders, then the floor's. Returns the surface's
    /// acceleration z̈_s (0 without a trampoline).
    #[inline]
    pub(crate) fn external_forces<A: ForceAlgebra>(
        &self,
        kin: &A::Kinematics,
        zs: f64,
        vzs: f64,
        f_ext: &mut [A::Vector],
    ) -> f64 {
        let model = &self.model;
        let gravity = self.world.gravity;
        for ((f, &mass), com) in f_ext.iter_mut().zip(&model.mass).zip(A::com(kin)) {
            *f = A::weight(gravity, mass, com);
        }
        let mut tramp_acc = 0.0;
        if let Some(tramp) = self.world.trampoline() {
            let xi = A::xi(kin);
            let mut f_z = 0.0;
            for (seg, (a, b)) in model.segments.iter().zip(A::ends(kin)) {
                let k = seg.link;
                if let Some(r) = A::reaction(tramp, seg.diameter, a, b, &xi[k], zs, vzs) {
                    f_ext[k] += r;
                    f_z += A::vertical(&r);
                }
            }
            tramp_acc = surface_acceleration(tramp, zs, vzs, f_z);
        }
        if let Some(floor) = &self.floor {
            A::add_floor(floor, kin, f_ext);
        }
        tramp_acc
    }

    /// The commanded torques plus each joint's limit torque, into `tau`.
    #[inline]
    pub(crate) fn joint_torques(&self, torques: &[f64], q: &[f64], dq: &[f64], tau: &mut [f64]) {
        let n = tau.len();
        let each = torques[..n].iter().zip(&q[..n]).zip(&dq[..n]);
        for ((t, ((u, &q), &dq)), limit) in tau.iter_mut().zip(each).zip(&self.limits[..n]) {
            *t = u + limit.torque(q, dq);
        }
    }
}
