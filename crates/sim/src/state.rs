//! The RK4 state vector of a robot: where each part sits, its names and bounds, and
//! [`WorldState`], the same numbers by meaning.

use super::robot::Robot;

/// Speeds (m/s, rad/s) beyond which a run is declared diverged.
pub(super) const MAX_SPEED: f64 = 1e3;
/// Distance from the origin (m) beyond which a run is declared diverged.
pub(super) const MAX_DISTANCE: f64 = 1e6;

/// Where each part of the RK4 state vector sits. A floating base: its frame origin (3),
/// unit quaternion (4), the joint positions (n), its linear velocity (3) and angular
/// velocity (3), the joint rates (n); a fixed base: the joints' alone. Then z_s, ż_s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Layout {
    /// `Some((POS, QUAT, VEL, OMEGA))` for a floating base.
    pub base: Option<(usize, usize, usize, usize)>,
    pub q: usize,
    pub dq: usize,
    pub tramp_z: usize,
    pub tramp_vz: usize,
    pub len: usize,
    pub n: usize,
}

impl Layout {
    pub fn new(floating: bool, n: usize) -> Layout {
        if floating {
            Layout {
                base: Some((0, 3, 7 + n, 10 + n)),
                q: 7,
                dq: 13 + n,
                tramp_z: 13 + 2 * n,
                tramp_vz: 14 + 2 * n,
                len: 15 + 2 * n,
                n,
            }
        } else {
            Layout {
                base: None,
                q: 0,
                dq: n,
                tramp_z: 2 * n,
                tramp_vz: 2 * n + 1,
                len: 2 * n + 2,
                n,
            }
        }
    }
}

/// The full dynamic state, in the integrator's coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldState {
    /// The root link's frame origin, world frame [m] (ignored for a fixed base).
    pub base_position: [f64; 3],
    /// The root's orientation as a quaternion `[w, x, y, z]` (normalised when set).
    pub base_orientation: [f64; 4],
    /// Joint positions, per moving joint [rad or m].
    pub q: Vec<f64>,
    /// The root frame origin's velocity, world frame [m/s].
    pub base_velocity: [f64; 3],
    /// The root's angular velocity, world frame [rad/s].
    pub base_angular_velocity: [f64; 3],
    /// Joint rates [rad/s or m/s].
    pub dq: Vec<f64>,
    /// Trampoline surface height z_s [m] and speed [m/s].
    pub tramp_z: f64,
    pub tramp_vz: f64,
}

impl Layout {
    pub fn write(&self, state: &WorldState, x: &mut [f64]) {
        if let Some((pos, quat, vel, omega)) = self.base {
            x[pos..pos + 3].copy_from_slice(&state.base_position);
            x[quat..quat + 4].copy_from_slice(&state.base_orientation);
            x[vel..vel + 3].copy_from_slice(&state.base_velocity);
            x[omega..omega + 3].copy_from_slice(&state.base_angular_velocity);
        }
        x[self.q..self.q + self.n].copy_from_slice(&state.q);
        x[self.dq..self.dq + self.n].copy_from_slice(&state.dq);
        x[self.tramp_z] = state.tramp_z;
        x[self.tramp_vz] = state.tramp_vz;
    }

    pub fn read(&self, x: &[f64], fixed_base: &[f64; 3]) -> WorldState {
        let three = |at: usize| [x[at], x[at + 1], x[at + 2]];
        let (position, orientation, velocity, omega) = match self.base {
            Some((pos, quat, vel, omega)) => (
                three(pos),
                [x[quat], x[quat + 1], x[quat + 2], x[quat + 3]],
                three(vel),
                three(omega),
            ),
            None => (*fixed_base, [1.0, 0.0, 0.0, 0.0], [0.0; 3], [0.0; 3]),
        };
        WorldState {
            base_position: position,
            base_orientation: orientation,
            q: x[self.q..self.q + self.n].to_vec(),
            base_velocity: velocity,
            base_angular_velocity: omega,
            dq: x[self.dq..self.dq + self.n].to_vec(),
            tramp_z: x[self.tramp_z],
            tramp_vz: x[self.tramp_vz],
        }
    }

    /// Names of the state vector's entries (the language's state names where it has one).
    pub fn names(&self, robot: &Robot, moving: &[usize]) -> Vec<String> {
        let mut names = vec![String::new(); self.len];
        let root = &robot.links[0].name;
        if let Some((pos, quat, vel, omega)) = self.base {
            for (at, parts) in [
                (pos, &["x", "y", "z"][..]),
                (quat, &["qw", "qx", "qy", "qz"][..]),
                (vel, &["vx", "vy", "vz"][..]),
                (omega, &["wx", "wy", "wz"][..]),
            ] {
                for (i, part) in parts.iter().enumerate() {
                    names[at + i] = format!("{root}.{part}");
                }
            }
        }
        for (d, &j) in moving.iter().enumerate() {
            let name = &robot.joints[j].name;
            names[self.q + d] = format!("{name}.q");
            names[self.dq + d] = format!("{name}.dq");
        }
        names[self.tramp_z] = "tramp.z".into();
        names[self.tramp_vz] = "tramp.vz".into();
        names
    }

    /// Bound on the magnitude of each entry: positions and angles within
    /// [`MAX_DISTANCE`], quaternion entries within 2, speeds within [`MAX_SPEED`].
    pub fn bounds(&self) -> Vec<f64> {
        let mut b = vec![MAX_SPEED; self.len];
        if let Some((pos, quat, _, _)) = self.base {
            b[pos..pos + 3].fill(MAX_DISTANCE);
            b[quat..quat + 4].fill(2.0);
        }
        b[self.q..self.q + self.n].fill(MAX_DISTANCE);
        b[self.tramp_z] = MAX_DISTANCE;
        b
    }
}
