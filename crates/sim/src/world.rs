//! The description of a world (docs/robot.md): a robot, the ground it meets, task settings.
//!
//! [`World`] holds any [`Robot`]; [`Hopper`] is the thesis' human-like robot as its
//! parameters, and `World::default()` that robot on the trampoline (thesis 5.3.2,
//! appendix E). Every number is overridable; the language's `world` block fills them.

use std::f64::consts::PI;
use std::sync::Arc;

use nalgebra::Vector3;

use super::robot::{self, Base, Geometry, Joint, JointKind, Link, Pose, Robot, Shape};

/// The hopper's number of links (L0 is the free-floating base, L3 the foot).
pub const N_LINKS: usize = 4;
/// The hopper's number of revolute joints (J1..J3).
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

/// The thesis' robot as parameters: links L0..L3 and joints J1..J3 (`joints[0]` is J1);
/// [`Hopper::robot`] builds it as data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hopper {
    pub links: [LinkParams; N_LINKS],
    pub joints: [JointParams; N_JOINTS],
}

/// A rigid floor at z = 0 with compliant penalty contact: a spring-damper normal force
/// on each contact point's penetration and a regularised Coulomb friction force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Floor {
    /// Normal stiffness per contact point [N/m].
    pub stiffness: f64,
    /// Normal damping per contact point [Ns/m] (acts only while penetrating).
    pub damping: f64,
    /// Coulomb friction coefficient [-].
    pub friction: f64,
    /// Sliding speed below which friction grows linearly from zero [m/s].
    pub slip_speed: f64,
}

/// What the robot stands on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ground {
    /// Nothing: free flight.
    None,
    /// The trampoline of thesis E.3 (its surface height and speed are in the state).
    Trampoline(Trampoline),
    /// A rigid floor at z = 0.
    Floor(Floor),
}

/// Everything the simulator needs to run one episode.
#[derive(Clone, Debug, PartialEq)]
pub struct World {
    pub robot: Arc<Robot>,
    pub ground: Ground,
    /// Gravitational acceleration g [m/s^2], along -z.
    pub gravity: f64,
    /// Initial position of the root link's frame origin, world frame [m] (the root's
    /// orientation starts as the identity).
    pub base_position: [f64; 3],
    /// Simulator and controller step [s].
    pub dt: f64,
    /// Time limit of one run [s].
    pub duration: f64,
    /// Run in MuJoCo on this MJCF model instead of the built-in simulator (`world NAME
    /// from "model.xml"`); `robot` then only names the model's bodies and joints.
    pub mujoco: Option<Arc<MujocoWorld>>,
}

/// A world that MuJoCo simulates: the MJCF model and Gymnasium's conventions as the
/// file sets them. Plain data: the engine that reads it is the optional `egc-mujoco`.
#[derive(Clone, Debug, PartialEq)]
pub struct MujocoWorld {
    /// The model file, as resolved against the `.egraph` file's directory.
    pub path: std::path::PathBuf,
    /// MuJoCo steps per control step (Gymnasium's frame_skip): ctrl is held over them,
    /// and `World::dt` is `frame_skip` times the model's timestep.
    pub frame_skip: u32,
    /// Half-width of the uniform noise added to every qpos and qvel at reset (0: none).
    pub reset_noise: f64,
    /// The seed the reset noise is drawn from.
    pub seed: u64,
    /// Per moving joint (in `robot`'s order): the actuator that drives it, if any.
    pub actuators: Vec<Option<Actuator>>,
}

/// A MuJoCo motor on one joint: torque = gear × ctrl, ctrl clipped to `ctrl_range`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator {
    /// Index of the actuator in the model.
    pub index: usize,
    pub gear: f64,
    /// `None` where the model does not limit ctrl.
    pub ctrl_range: Option<(f64, f64)>,
}

/// The thesis' world as its parameters: the hopper, the trampoline (`None` = free
/// flight), and the drop height; [`HopperWorld::world`] builds the [`World`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HopperWorld {
    pub robot: Hopper,
    pub trampoline: Option<Trampoline>,
    pub gravity: f64,
    /// Height of L0's top end above the unloaded trampoline surface at t = 0 [m].
    pub drop_height: f64,
    pub dt: f64,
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

impl Default for Floor {
    /// Stiff enough that a 1 kg sphere sinks 0.1 mm (m g / k), damped at ζ ≈ 0.3 for it.
    /// RK4 at dt = 1 ms stays stable while c n dt / m ≲ 2 (n points of a link of mass m
    /// touching) and μ g dt / v_slip ≲ 0.7 (docs/robots.md, "Contact").
    fn default() -> Self {
        Floor {
            stiffness: 1.0e5,
            damping: 200.0,
            friction: 0.8,
            slip_speed: 0.02,
        }
    }
}

impl Default for Hopper {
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
        Hopper {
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

/// The links' names and roles, and the joints', in the order of [`Hopper`].
const LINK_NAMES: [(&str, &str); N_LINKS] = [
    ("L0", "trunk"),
    ("L1", "thigh"),
    ("L2", "shank"),
    ("L3", "foot"),
];
const JOINT_NAMES: [(&str, &str); N_JOINTS] = [("J1", "hip"), ("J2", "knee"), ("J3", "ankle")];

impl Hopper {
    /// The thesis' chain as data (docs/robot.md, "Frames and geometry"): L0's frame at
    /// its centre of mass (the base pose is L0's), every other link's frame at its top
    /// end, where its joint sits; each link one solid cylinder along its frame's z axis,
    /// hanging down (eq. E.1 inertia); every joint revolute about its parent's y axis.
    pub fn robot(&self) -> Robot {
        let links = self
            .links
            .iter()
            .zip(LINK_NAMES)
            .enumerate()
            .map(|(k, (p, (name, role)))| {
                let geometry = p.geometry();
                // L0's frame is at its centre; the others' at their top end.
                let centre = if k == 0 { 0.0 } else { -(p.length / 2.0) };
                Link {
                    name: name.into(),
                    role: Some(role.into()),
                    mass: p.mass,
                    com: Vector3::new(0.0, 0.0, centre),
                    inertia: geometry.solid_inertia(p.mass),
                    shapes: vec![Shape {
                        pose: Pose::at(0.0, 0.0, centre),
                        geometry,
                    }],
                }
            })
            .collect();
        let joints = self
            .joints
            .iter()
            .zip(JOINT_NAMES)
            .enumerate()
            .map(|(j, (p, (name, role)))| {
                // J_{j+1} at the bottom end of its parent L_j.
                let parent = &self.links[j];
                let drop = if j == 0 {
                    -(parent.length / 2.0)
                } else {
                    -parent.length
                };
                Joint {
                    name: name.into(),
                    role: Some(role.into()),
                    kind: JointKind::Revolute,
                    parent: j,
                    origin: Pose::at(0.0, 0.0, drop),
                    axis: Vector3::y(),
                    range: p.range,
                    stiffness: p.stiffness,
                    damping: p.damping,
                    armature: p.armature,
                    friction: 0.0,
                    q0: p.q0,
                }
            })
            .collect();
        Robot {
            name: "hopper".into(),
            base: Base::Floating,
            links,
            joints,
        }
    }
}

impl Default for HopperWorld {
    fn default() -> Self {
        HopperWorld {
            robot: Hopper::default(),
            trampoline: Some(Trampoline::default()),
            gravity: 9.8,
            drop_height: 2.7,
            dt: 0.001,
            duration: 4.0,
        }
    }
}

impl HopperWorld {
    /// The world: the hopper's top end at `drop_height`, so L0's centre (its frame) half
    /// its length below.
    pub fn world(&self) -> World {
        let half = self.robot.links[0].length / 2.0;
        World {
            robot: Arc::new(self.robot.robot()),
            ground: match self.trampoline {
                Some(t) => Ground::Trampoline(t),
                None => Ground::None,
            },
            gravity: self.gravity,
            base_position: [0.0, 0.0, self.drop_height - half],
            dt: self.dt,
            duration: self.duration,
            mujoco: None,
        }
    }
}

impl Default for World {
    /// The thesis' hopper on the trampoline (thesis 5.3.2, appendix E).
    fn default() -> Self {
        HopperWorld::default().world()
    }
}

impl LinkParams {
    /// The link's cylinder, as [`Hopper::robot`] builds it.
    pub fn geometry(&self) -> Geometry {
        Geometry::Cylinder {
            radius: self.diameter / 2.0,
            length: self.length,
        }
    }
}

impl World {
    /// The trampoline, if the ground is one.
    pub fn trampoline(&self) -> Option<&Trampoline> {
        match &self.ground {
            Ground::Trampoline(t) => Some(t),
            _ => None,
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

impl robot::Link {
    /// The first cylinder of the link, with its centre in the link frame: what the
    /// trampoline and the pictures see of it.
    pub fn cylinder(&self) -> Option<(Vector3<f64>, f64, f64)> {
        self.shapes.iter().find_map(|s| match s.geometry {
            Geometry::Cylinder { radius, length } => {
                Some((s.pose.translation, 2.0 * radius, length))
            }
            _ => None,
        })
    }
}
