//! The floor's reaction (docs/robots.md, "Contact"): a rigid plane at z = 0 met by
//! compliant penalty contact at a few points of each link's shapes.
//!
//! Per contact point with penetration d > 0 and point velocity v, a spring-damper normal
//! force that never pulls, f_n = max(0, k d + c ḋ) with ḋ = -v_z, and regularised
//! Coulomb friction f_t = -μ f_n v_t / max(|v_t|, v_slip): viscous below the slip speed,
//! so that it is continuous in v and a resting body stays put rather than chattering.
//! The sum over a link's points is one world-frame spatial force about the origin, as
//! the trampoline's reaction is.

use std::f64::consts::FRAC_1_SQRT_2;

use nalgebra::{Matrix3, Vector2, Vector3};

use super::dynamics::Kinematics;
use super::planar::{self, PlanarKinematics, PlanarVector};
use super::robot::{Geometry, Robot, Shape};
use super::spatial::{SpatialVector, angular, force_at, join, linear};
use super::world::Floor;

/// Rim points per end of a cylinder: 8, at every 45°, so that a cylinder lying on its
/// side rests on two lines of points and one standing on an end on a ring.
const RIM: [(f64, f64); 8] = [
    (1.0, 0.0),
    (FRAC_1_SQRT_2, FRAC_1_SQRT_2),
    (0.0, 1.0),
    (-FRAC_1_SQRT_2, FRAC_1_SQRT_2),
    (-1.0, 0.0),
    (-FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
    (0.0, -1.0),
    (FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
];

/// One contact point of a link: a sphere of `radius` about `centre` (link frame) that
/// meets the floor at its lowest point; a corner or a rim point has radius 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ContactPoint {
    pub link: usize,
    pub centre: Vector3<f64>,
    pub radius: f64,
}

/// The floor and the contact points of one robot's shapes.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FloorContact {
    floor: Floor,
    points: Vec<ContactPoint>,
}

impl FloorContact {
    /// The contact points of every shape of `robot`: a sphere's lowest point, a
    /// capsule's two cap spheres, a cylinder's two rims of 8 points, a box's 8 corners.
    pub fn new(floor: Floor, robot: &Robot) -> FloorContact {
        let mut points = Vec::new();
        for (link, l) in robot.links.iter().enumerate() {
            for shape in &l.shapes {
                shape_points(shape, |centre, radius| {
                    points.push(ContactPoint {
                        link,
                        centre,
                        radius,
                    })
                });
            }
        }
        FloorContact { floor, points }
    }

    /// Whether every link's points are symmetric about its frame's x-z plane (each
    /// point has its mirror image in y, bit for bit): then, for a state in that plane,
    /// the reaction's out-of-plane parts vanish and the planar path may drop them.
    pub(crate) fn mirror_symmetric(&self) -> bool {
        self.points.iter().all(|p| {
            p.centre.y == 0.0
                || self.points.iter().any(|q| {
                    q.link == p.link
                        && q.radius == p.radius
                        && q.centre.x == p.centre.x
                        && q.centre.z == p.centre.z
                        && q.centre.y == -p.centre.y
                })
        })
    }

    /// Adds the floor's reaction on each link to `f_ext` (3-D kinematics `kin`).
    #[inline]
    pub(crate) fn add_forces(&self, kin: &Kinematics, f_ext: &mut [SpatialVector]) {
        for p in &self.points {
            let k = p.link;
            let centre = kin.origin[k] + kin.rot[k] * p.centre;
            if let Some((at, f)) = self.point_force(&centre, p.radius, &kin.xi[k]) {
                f_ext[k] += force_at(&f, &at);
            }
        }
    }

    /// Adds the floor's reaction on each link to `f_ext` for a planar state (planar
    /// kinematics `kin`): the 3-D forces' x-z components and their moment about y, the
    /// rest being zero when [`Self::mirror_symmetric`].
    #[inline]
    pub(crate) fn add_planar_forces(&self, kin: &PlanarKinematics, f_ext: &mut [PlanarVector]) {
        for p in &self.points {
            let k = p.link;
            let centre = planar_place(kin, k, &p.centre);
            let xi = kin.xi[k];
            let xi = join(
                &Vector3::new(xi[0], 0.0, xi[1]),
                &Vector3::new(0.0, xi[2], 0.0),
            );
            if let Some((at, f)) = self.point_force(&centre, p.radius, &xi) {
                f_ext[k] += planar::force_at(&Vector2::new(f.x, f.z), &Vector2::new(at.x, at.z));
            }
        }
    }

    /// Marks in `contact` every link one of whose points is below the floor (3-D).
    pub fn touching(&self, kin: &Kinematics, contact: &mut [bool]) {
        for p in &self.points {
            let k = p.link;
            contact[k] |= (kin.origin[k] + kin.rot[k] * p.centre).z < p.radius;
        }
    }

    /// [`Self::touching`] for a planar state.
    pub(crate) fn touching_planar(&self, kin: &PlanarKinematics, contact: &mut [bool]) {
        for p in &self.points {
            contact[p.link] |= planar_place(kin, p.link, &p.centre).z < p.radius;
        }
    }

    /// The force on the point of a sphere (`centre` in the world, `radius`) that is
    /// lowest, of a body of spatial velocity `xi`, and that point; `None` while the
    /// sphere does not reach below z = 0.
    #[inline]
    fn point_force(
        &self,
        centre: &Vector3<f64>,
        radius: f64,
        xi: &SpatialVector,
    ) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let depth = radius - centre.z;
        if depth <= 0.0 {
            return None;
        }
        let at = Vector3::new(centre.x, centre.y, -depth);
        // The velocity of the body's material point at `at`: v_o + ω × p.
        let v = linear(xi) + angular(xi).cross(&at);
        let Floor {
            stiffness,
            damping,
            friction,
            slip_speed,
        } = self.floor;
        // ḋ = -v_z; no pulling: the damper may only push.
        let normal = (stiffness * depth - damping * v.z).max(0.0);
        let slide = Vector2::new(v.x, v.y);
        let tangential = slide * (-friction * normal / slide.norm().max(slip_speed));
        Some((at, Vector3::new(tangential.x, tangential.y, normal)))
    }
}

/// A point of link `k` (link frame) in the world, for a planar state: R is a pitch,
/// its columns 0 and 2 `(c, -s)` and `(s, c)` in (x, z), and y is kept.
#[inline]
fn planar_place(kin: &PlanarKinematics, k: usize, p: &Vector3<f64>) -> Vector3<f64> {
    let (c, s) = kin.pitch[k];
    let o = kin.origin[k];
    Vector3::new(o.x + c * p.x + s * p.z, p.y, o.y - s * p.x + c * p.z)
}

/// Calls `point(centre, radius)` for each contact point of `shape`, in the link frame.
fn shape_points(shape: &Shape, mut point: impl FnMut(Vector3<f64>, f64)) {
    let (t, r): (Vector3<f64>, Matrix3<f64>) = (shape.pose.translation, shape.pose.rotation);
    let mut at = |x: f64, y: f64, z: f64, radius: f64| point(t + r * Vector3::new(x, y, z), radius);
    match shape.geometry {
        Geometry::Sphere { radius } => at(0.0, 0.0, 0.0, radius),
        // The two cap spheres: a capsule lying flat rests on both, standing on one.
        Geometry::Capsule { radius, length } => {
            at(0.0, 0.0, length / 2.0, radius);
            at(0.0, 0.0, -length / 2.0, radius);
        }
        Geometry::Cylinder { radius, length } => {
            for z in [length / 2.0, -length / 2.0] {
                for (c, s) in RIM {
                    at(radius * c, radius * s, z, 0.0);
                }
            }
        }
        Geometry::Box { size } => {
            let h = size / 2.0;
            for x in [h.x, -h.x] {
                for y in [h.y, -h.y] {
                    for z in [h.z, -h.z] {
                        at(x, y, z, 0.0);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::Pose;

    fn points(geometry: Geometry) -> Vec<(Vector3<f64>, f64)> {
        let mut out = Vec::new();
        let shape = Shape {
            pose: Pose::at(0.0, 0.0, 1.0),
            geometry,
        };
        shape_points(&shape, |c, r| out.push((c, r)));
        out
    }

    #[test]
    fn shapes_give_their_extreme_points() {
        let sphere = points(Geometry::Sphere { radius: 0.1 });
        assert_eq!(sphere, vec![(Vector3::new(0.0, 0.0, 1.0), 0.1)]);
        let capsule = points(Geometry::Capsule {
            radius: 0.1,
            length: 0.4,
        });
        assert_eq!(capsule.len(), 2);
        assert_eq!(capsule[1], (Vector3::new(0.0, 0.0, 0.8), 0.1));
        let cylinder = points(Geometry::Cylinder {
            radius: 0.1,
            length: 0.4,
        });
        assert_eq!(cylinder.len(), 16);
        for (c, r) in &cylinder {
            assert_eq!(*r, 0.0);
            assert!(((c.x * c.x + c.y * c.y).sqrt() - 0.1).abs() < 1e-15);
            assert!(((c.z - 1.0).abs() - 0.2).abs() < 1e-15);
        }
        let cube = points(Geometry::Box {
            size: Vector3::new(0.2, 0.4, 0.6),
        });
        assert_eq!(cube.len(), 8);
        let lowest = cube.iter().map(|(c, _)| c.z).fold(f64::INFINITY, f64::min);
        assert_eq!(lowest, 0.7);
    }

    #[test]
    fn a_point_is_pushed_up_and_held_by_friction() {
        let floor = Floor::default();
        let contact = FloorContact {
            floor,
            points: Vec::new(),
        };
        let at = Vector3::new(0.3, 0.0, -0.001);
        // At rest 1 mm deep: the spring alone, through the point.
        let (p, f) = contact
            .point_force(&at, 0.0, &SpatialVector::zeros())
            .unwrap();
        assert_eq!(p, at);
        assert_eq!(f, Vector3::new(0.0, 0.0, floor.stiffness * 0.001));
        // Sliding fast along x while rising faster than the spring pushes: no force.
        let rising = join(&Vector3::new(1.0, 0.0, 1.0e3), &Vector3::zeros());
        let (_, f) = contact.point_force(&at, 0.0, &rising).unwrap();
        assert_eq!(f, Vector3::zeros());
        // Sliding fast along x: friction μ f_n against the motion.
        let sliding = join(&Vector3::new(2.0, 0.0, 0.0), &Vector3::zeros());
        let (_, f) = contact.point_force(&at, 0.0, &sliding).unwrap();
        assert!((f.x + floor.friction * f.z).abs() < 1e-12 * f.z);
        // Below the slip speed, friction in proportion to the speed.
        let creeping = join(
            &Vector3::new(0.0, floor.slip_speed / 4.0, 0.0),
            &Vector3::zeros(),
        );
        let (_, f) = contact.point_force(&at, 0.0, &creeping).unwrap();
        assert!((f.y + floor.friction * f.z / 4.0).abs() < 1e-12 * f.z);
        // Above the floor: nothing.
        let above = Vector3::new(0.0, 0.0, 0.05);
        assert!(contact.point_force(&above, 0.04, &rising).is_none());
    }
}
