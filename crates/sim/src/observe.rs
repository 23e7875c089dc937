//! The observed state Q (`language.md`, "State names"): what a controller can read.
//!
//! The simulator fills an [`Observation`] after every step ([`Plant::observe`], on the
//! path the step took); [`Signal`] names one real quantity of it without any text, so
//! compiled expressions index it directly.

use super::dynamics::Kinematics;
use super::model::{Inertia, Model};
use super::planar::PlanarKinematics;
use super::plant::Plant;

/// A real-valued quantity of a link.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LinkQuantity {
    /// Centre of mass, world frame [m].
    X,
    Y,
    Z,
    /// Centre-of-mass velocity, world frame [m/s].
    Vx,
    Vy,
    Vz,
    /// Angular velocity, world frame [rad/s].
    Wx,
    Wy,
    Wz,
    /// Element (row, column) of the rotation matrix (link frame -> world), 0-based.
    R(u8, u8),
    /// The angle of the link about the world y axis, seen in the x-z plane:
    /// atan2(R13, R33) [rad], 0 upright, in (-π, π]; its rate is `Wy` in the plane.
    Pitch,
}

/// A real-valued quantity of a joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointQuantity {
    /// Angle [rad].
    Q,
    /// Rate [rad/s].
    Dq,
    /// Commanded torque (the port output) applied over the current step [Nm].
    U,
}

/// The index of a link in a [`Signal`] (0-based), or of a moving joint (1-based): as
/// wide as a robot's parts can be many. (A `u8` once made every part from the 257th on
/// unknown.)
pub type PartIndex = u32;

/// One real quantity of the observed state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Signal {
    /// Simulated time [s].
    Time,
    /// `Lk.…`, k = 0..3.
    Link(PartIndex, LinkQuantity),
    /// `Jk.…`, k = 1..3 (stored as 1..3, as written).
    Joint(PartIndex, JointQuantity),
    /// Trampoline surface height z_s [m] and speed [m/s].
    TrampZ,
    TrampVz,
    /// z of the lowest point of the links' axes [m].
    Height,
    /// z of the highest point of the links' axes [m].
    Top,
    /// `Height` minus z_s [m].
    Clearance,
    /// `com.…` and `mom.…`: the whole body.
    Body(BodyQuantity),
}

/// A real-valued quantity of the whole robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BodyQuantity {
    /// Centre of mass, world frame [m].
    X,
    Y,
    Z,
    /// Centre-of-mass velocity, world frame [m/s].
    Vx,
    Vy,
    Vz,
    /// Angular momentum about the centre of mass, world axes [kg m^2/s].
    Hx,
    Hy,
    Hz,
}

/// Observed state of one link.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinkObservation {
    /// Centre of mass [m].
    pub pos: [f64; 3],
    /// Centre-of-mass velocity [m/s].
    pub vel: [f64; 3],
    /// Angular velocity, world frame [rad/s].
    pub omega: [f64; 3],
    /// Rotation matrix, row-major: `rot[r][c]`.
    pub rot: [[f64; 3]; 3],
}

/// Observed state of one joint.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointObservation {
    pub q: f64,
    pub dq: f64,
    pub u: f64,
}

/// Everything the controller can read at one instant, sized by the robot.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Observation {
    pub t: f64,
    /// In the robot's link order.
    pub links: Vec<LinkObservation>,
    /// One per moving joint, in the robot's joint order (`joints[0]` is the hopper's J1).
    pub joints: Vec<JointObservation>,
    pub tramp_z: f64,
    pub tramp_vz: f64,
    pub height: f64,
    pub top: f64,
    pub clearance: f64,
    /// `contact[k]`: link k touches the ground (for the trampoline: some part of one of
    /// its cylinders' axes is below the surface).
    pub contact: Vec<bool>,
    /// The robot's centre of mass [m] and its velocity [m/s].
    pub com: [f64; 3],
    pub com_vel: [f64; 3],
    /// Angular momentum about the centre of mass, world axes [kg m^2/s].
    pub momentum: [f64; 3],
}

impl Observation {
    /// All zero, for a robot of `links` links and `joints` moving joints.
    pub fn sized(links: usize, joints: usize) -> Observation {
        Observation {
            links: vec![LinkObservation::default(); links],
            joints: vec![JointObservation::default(); joints],
            contact: vec![false; links],
            ..Observation::default()
        }
    }

    /// The value of one real quantity.
    pub fn get(&self, signal: Signal) -> f64 {
        match signal {
            Signal::Time => self.t,
            Signal::Link(k, q) => {
                let l = &self.links[k as usize];
                match q {
                    LinkQuantity::X => l.pos[0],
                    LinkQuantity::Y => l.pos[1],
                    LinkQuantity::Z => l.pos[2],
                    LinkQuantity::Vx => l.vel[0],
                    LinkQuantity::Vy => l.vel[1],
                    LinkQuantity::Vz => l.vel[2],
                    LinkQuantity::Wx => l.omega[0],
                    LinkQuantity::Wy => l.omega[1],
                    LinkQuantity::Wz => l.omega[2],
                    LinkQuantity::R(r, c) => l.rot[r as usize][c as usize],
                    LinkQuantity::Pitch => l.rot[0][2].atan2(l.rot[2][2]),
                }
            }
            Signal::Joint(k, q) => {
                let j = &self.joints[k as usize - 1];
                match q {
                    JointQuantity::Q => j.q,
                    JointQuantity::Dq => j.dq,
                    JointQuantity::U => j.u,
                }
            }
            Signal::TrampZ => self.tramp_z,
            Signal::TrampVz => self.tramp_vz,
            Signal::Height => self.height,
            Signal::Top => self.top,
            Signal::Clearance => self.clearance,
            Signal::Body(q) => match q {
                BodyQuantity::X => self.com[0],
                BodyQuantity::Y => self.com[1],
                BodyQuantity::Z => self.com[2],
                BodyQuantity::Vx => self.com_vel[0],
                BodyQuantity::Vy => self.com_vel[1],
                BodyQuantity::Vz => self.com_vel[2],
                BodyQuantity::Hx => self.momentum[0],
                BodyQuantity::Hy => self.momentum[1],
                BodyQuantity::Hz => self.momentum[2],
            },
        }
    }

    /// The whole-body quantities from the links' if `on`, else NaN: a run whose
    /// controller never reads them need not pay for them at every step, and a NaN shows
    /// a read that should not have happened.
    pub(crate) fn whole_body(&mut self, model: &Model, on: bool) {
        if on {
            self.fill_whole_body(model);
        } else {
            self.com = [f64::NAN; 3];
            self.com_vel = [f64::NAN; 3];
            self.momentum = [f64::NAN; 3];
        }
    }

    /// Fill the whole-body quantities from the links': the centre of mass c = Σ m_k p_k / M,
    /// its velocity, and the angular momentum about it,
    /// h = Σ (R_k I_k R_kᵀ ω_k + m_k (p_k - c) × (v_k - v_c)),
    /// with I_k link k's inertia in its own frame (eq. E.1 for a cylinder).
    fn fill_whole_body(&mut self, model: &Model) {
        let (mass, inertias) = (&model.mass, &model.inertia);
        let total = model.total_mass();
        let (mut c, mut v) = ([0.0; 3], [0.0; 3]);
        for (l, &m) in self.links.iter().zip(mass) {
            for i in 0..3 {
                c[i] += m * l.pos[i];
                v[i] += m * l.vel[i];
            }
        }
        for i in 0..3 {
            c[i] /= total;
            v[i] /= total;
        }
        let mut h = [0.0; 3];
        for ((l, &m), inertia) in self.links.iter().zip(mass).zip(inertias) {
            let r = &l.rot;
            // ω in the link frame (Rᵀ ω), times the inertia, back to world.
            let mut body = [0.0; 3];
            for (j, bj) in body.iter_mut().enumerate() {
                *bj = r[0][j] * l.omega[0] + r[1][j] * l.omega[1] + r[2][j] * l.omega[2];
            }
            let local = match inertia {
                Inertia::Diagonal(d) => [d[0] * body[0], d[1] * body[1], d[2] * body[2]],
                Inertia::Full(i) => {
                    let v = i * nalgebra::Vector3::from(body);
                    [v.x, v.y, v.z]
                }
            };
            let d = [l.pos[0] - c[0], l.pos[1] - c[1], l.pos[2] - c[2]];
            let u = [l.vel[0] - v[0], l.vel[1] - v[1], l.vel[2] - v[2]];
            let cross = [
                d[1] * u[2] - d[2] * u[1],
                d[2] * u[0] - d[0] * u[2],
                d[0] * u[1] - d[1] * u[0],
            ];
            for i in 0..3 {
                h[i] += r[i][0] * local[0] + r[i][1] * local[1] + r[i][2] * local[2] + m * cross[i];
            }
        }
        self.com = c;
        self.com_vel = v;
        self.momentum = h;
    }

    /// `contact(L)` for one link, or `contact()` (any link) for `None`.
    pub fn contact(&self, link: Option<PartIndex>) -> bool {
        match link {
            Some(k) => self.contact[k as usize],
            None => self.contact.iter().any(|&c| c),
        }
    }
}

impl Plant {
    /// The observation of state `x` into `obs` (time not set, and the whole body left to
    /// [`Observation::whole_body`]), with `torques` as the joints' `u`; returns whether `x` takes the planar path, whose kinematics are then
    /// in `pk`.
    pub(crate) fn observe(
        &self,
        kin: &mut Kinematics,
        x: &[f64],
        torques: &[f64],
        planar_path: bool,
        obs: &mut Observation,
        pk: &mut PlanarKinematics,
    ) -> bool {
        let l = &self.layout;
        let model = &self.model;
        let zs = x[l.tramp_z];
        obs.tramp_z = zs;
        obs.tramp_vz = x[l.tramp_vz];
        let planar = planar_path && self.is_planar(x);
        // The lowest and highest z of each cylinder's axis.
        let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
        obs.contact.fill(false);
        let tramp = self.world.trampoline().is_some();
        let mut ends = |k: usize, a: f64, b: f64| {
            let (low, high) = (a.min(b), a.max(b));
            lowest = lowest.min(low);
            highest = highest.max(high);
            obs.contact[k] |= tramp && low < zs;
        };
        if planar {
            pk.update(model, &self.planar_state(x));
            for (seg, (a, b)) in model.segments.iter().zip(&pk.ends) {
                ends(seg.link, a.y, b.y);
            }
            if let Some(floor) = &self.floor {
                floor.touching_planar(pk, &mut obs.contact);
            }
            for (k, link) in obs.links.iter_mut().enumerate() {
                let ((c, s), com, xi) = (pk.pitch[k], pk.com[k], pk.xi[k]);
                *link = LinkObservation {
                    pos: [com.x, 0.0, com.y],
                    // v_o + ω × c in the plane.
                    vel: [xi[0] + xi[2] * com.y, 0.0, xi[1] - xi[2] * com.x],
                    omega: [0.0, xi[2], 0.0],
                    rot: [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
                };
            }
        } else {
            kin.update(model, &self.tree_state(x), false);
            for (seg, (a, b)) in model.segments.iter().zip(&kin.ends) {
                ends(seg.link, a.z, b.z);
            }
            if let Some(floor) = &self.floor {
                floor.touching(kin, &mut obs.contact);
            }
            for (k, link) in obs.links.iter_mut().enumerate() {
                let r = &kin.rot[k];
                *link = LinkObservation {
                    pos: kin.com[k].into(),
                    vel: kin.com_velocity(k).into(),
                    omega: super::spatial::angular(&kin.xi[k]).into(),
                    rot: [
                        [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
                        [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
                        [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
                    ],
                };
            }
        }
        // A link without cylinders counts by its centre of mass (the hopper's lie between
        // its axis' ends, so they change nothing there).
        for link in &obs.links {
            lowest = lowest.min(link.pos[2]);
            highest = highest.max(link.pos[2]);
        }
        for (j, joint) in obs.joints.iter_mut().enumerate() {
            *joint = JointObservation {
                q: x[l.q + j],
                dq: x[l.dq + j],
                u: torques[j],
            };
        }
        obs.height = lowest;
        obs.top = highest;
        obs.clearance = lowest - zs;
        planar
    }
}
