//! The observed state Q (`language.md`, "State names"): what a controller can read.
//!
//! The simulator fills an [`Observation`] after every step; [`Signal`] names one real
//! quantity of it without any text, so compiled expressions index it directly.

use super::world::{N_JOINTS, N_LINKS};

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

/// One real quantity of the observed state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Signal {
    /// Simulated time [s].
    Time,
    /// `Lk.…`, k = 0..3.
    Link(u8, LinkQuantity),
    /// `Jk.…`, k = 1..3 (stored as 1..3, as written).
    Joint(u8, JointQuantity),
    /// Trampoline surface height z_s [m] and speed [m/s].
    TrampZ,
    TrampVz,
    /// z of the lowest point of the links' axes [m].
    Height,
    /// z of the highest point of the links' axes [m].
    Top,
    /// `Height` minus z_s [m].
    Clearance,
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

/// Everything the controller can read at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Observation {
    pub t: f64,
    pub links: [LinkObservation; N_LINKS],
    /// `joints[0]` is J1.
    pub joints: [JointObservation; N_JOINTS],
    pub tramp_z: f64,
    pub tramp_vz: f64,
    pub height: f64,
    pub top: f64,
    pub clearance: f64,
    /// `contact[k]`: some part of link k's axis is below the trampoline surface.
    pub contact: [bool; N_LINKS],
}

impl Observation {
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
        }
    }

    /// `contact(L)` for one link, or `contact()` (any link) for `None`.
    pub fn contact(&self, link: Option<u8>) -> bool {
        match link {
            Some(k) => self.contact[k as usize],
            None => self.contact.iter().any(|&c| c),
        }
    }
}
