//! The description of the built-in world (docs/robot.md): robot, trampoline, task settings.
//!
//! Every number is overridable; the language's `world` block fills this struct.
//! `Default` is the thesis' human-like robot on the trampoline (thesis 5.3.2, appendix E).

use std::f64::consts::PI;

/// Number of links (L0 is the free-floating base, L3 the foot).
pub const N_LINKS: usize = 4;
/// Number of revolute joints (J1..J3).
pub const N_JOINTS: usize = 3;

/// One link: a solid cylinder with its centre of mass at its geometric centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkParams {
    /// Mass [kg].
    pub mass: f64,
    /// Length along the cylinder axis [m].
    pub length: f64,
    /// Diameter [m].
    pub diameter: f64,
}

/// One revolute joint J_j, between L_{j-1} and L_j.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointParams {
    /// Allowed range `[lo, hi]` [rad]; beyond it the limit spring/damper acts.
    pub range: (f64, f64),
    /// Limit stiffness K_J [Nm/rad].
    pub stiffness: f64,
    /// Limit damping D_J [Nms/rad].
    pub damping: f64,
    /// Armature (rotor inertia) μ [kg m^2] (eq. E.11).
    pub armature: f64,
    /// Initial angle [rad]; `None` = the in-range value nearest to zero.
    pub q0: Option<f64>,
}

/// The trampoline of thesis E.3.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trampoline {
    /// Surface mass M_f [kg].
    pub mass: f64,
    /// Surface spring K_f [N/m].
    pub stiffness: f64,
    /// Surface damper D_f [Ns/m].
    pub damping: f64,
    /// Restoring ("buoyancy") coefficient K_d [N/m^3].
    pub depth_stiffness: f64,
    /// Viscous coefficient D_d [Ns/m^3].
    pub depth_damping: f64,
}

/// The robot: links L0..L3 and joints J1..J3 (`joints[0]` is J1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Robot {
    pub links: [LinkParams; N_LINKS],
    pub joints: [JointParams; N_JOINTS],
}

/// Everything the simulator needs to run one episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct World {
    pub robot: Robot,
    /// `None` = no trampoline (free flight).
    pub trampoline: Option<Trampoline>,
    /// Gravitational acceleration g [m/s^2], along -z.
    pub gravity: f64,
    /// Height of L0's top end above the unloaded trampoline surface at t = 0 [m].
    pub drop_height: f64,
    /// Simulator and controller step [s].
    pub dt: f64,
    /// Time limit of one run [s].
    pub duration: f64,
}

impl Default for Trampoline {
    fn default() -> Self {
        Trampoline {
            mass: 1.0,
            stiffness: 5.0e2,
            damping: 1.0e2,
            depth_stiffness: 5.0e4,
            depth_damping: 1.0e4,
        }
    }
}

impl Default for Robot {
    fn default() -> Self {
        let link = |mass, length, diameter| LinkParams {
            mass,
            length,
            diameter,
        };
        let joint = |lo, hi, stiffness, damping, armature| JointParams {
            range: (lo, hi),
            stiffness,
            damping,
            armature,
            q0: None,
        };
        Robot {
            links: [
                link(2.75, 0.25, 0.25),
                link(2.10, 0.70, 0.10),
                link(2.10, 0.70, 0.10),
                link(1.20, 0.40, 0.10),
            ],
            joints: [
                joint(-PI / 2.0, 0.0, 0.02, 2.50, 16e-4),
                joint(PI / 15.0, 11.5 * PI / 15.0, 0.02, 2.50, 4.41e-4),
                joint(-5.0 * PI / 6.0, 0.0, 0.01, 1.25, 4.41e-4),
            ],
        }
    }
}

impl Default for World {
    fn default() -> Self {
        World {
            robot: Robot::default(),
            trampoline: Some(Trampoline::default()),
            gravity: 9.8,
            drop_height: 2.7,
            dt: 0.001,
            duration: 4.0,
        }
    }
}

impl JointParams {
    /// The initial angle: `q0`, or the in-range value nearest to zero (thesis 5.3.1).
    pub fn initial_angle(&self) -> f64 {
        self.q0
            .unwrap_or_else(|| 0.0_f64.clamp(self.range.0, self.range.1))
    }
}
