//! The simulator: any robot tree ([`robot::Robot`]) on a ground, the thesis' 4-link
//! hopper on a trampoline by default (docs/robot.md; thesis appendix E).
//!
//! Knows nothing of EventGraphs: it takes joint torques and gives observations.
//!
//! [`Engine`] is the seam a run drives (observe, step under torques); [`Simulator`],
//! the built-in engine, is the entry point: `new(&world)`, then `step(&torques)` (one per
//! moving joint) and read `observation()`. Below it: `robot` (a robot as data), `world`
//! (the robot, its ground and the task settings; the hopper's parameters), `model` (a
//! robot's numbers as the dynamics read them), `spatial` (6-D vector algebra), `aba`
//! (the articulated-body algorithm on a tree, for either algebra), `dynamics`
//! (kinematics, inverse dynamics and the unit vector method), `trampoline` (the reaction
//! on one cylinder), `floor` (penalty contact with a rigid floor), `planar` (the same dynamics on the x-z plane's components, taken
//! while the state lies in it, for robots that keep it there), `state` (the state
//! vector's layout, names and bounds) and `simulator` (RK4, joint limits, divergence
//! checks, observation).

mod aba;
pub mod dynamics;
pub mod engine;
pub(crate) mod floor;
pub(crate) mod kinematics;
pub mod model;
pub mod motion;
pub mod names;
pub(crate) mod observe;
pub mod planar;
pub mod robot;
pub(crate) mod simulator;
pub mod spatial;
mod state;
pub mod trampoline;
pub mod world;

pub use engine::Engine;
pub use kinematics::initial_observation;
pub use observe::{BodyQuantity, JointQuantity, LinkQuantity, Observation, Signal};
pub use simulator::{MAX_STEPS, SimError, Simulator, WorldState, limit_torque, steps, steps_of};
pub use world::{
    Actuator, Floor, Ground, Hopper, HopperWorld, JointParams, LinkParams, MujocoWorld, N_JOINTS,
    N_LINKS, Trampoline, World,
};
