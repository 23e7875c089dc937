//! The built-in world: the thesis' 4-link robot on a trampoline (docs/robot.md; thesis appendix E).
//!
//! Knows nothing of EventGraphs: it takes joint torques and gives observations.
//!
//! [`Simulator`] is the entry point: `new(&world)`, then `step(torques)` and read
//! `observation()`. Below it: `spatial` (6-D vector algebra), `dynamics` (kinematics,
//! the articulated-body algorithm, inverse dynamics and the unit vector method),
//! `trampoline` (the reaction on one link), `planar` (the same dynamics on the x-z plane's
//! components, taken while the state lies in it) and `simulator` (state vector, RK4,
//! joint limits, divergence checks, observation).

mod aba;
pub(crate) mod dynamics;
pub(crate) mod kinematics;
pub mod motion;
pub mod names;
pub(crate) mod observe;
pub(crate) mod planar;
pub mod robot;
pub(crate) mod simulator;
pub(crate) mod spatial;
pub(crate) mod trampoline;
pub mod world;

pub use kinematics::initial_observation;
pub use observe::{BodyQuantity, JointQuantity, LinkQuantity, Observation, Signal};
pub use simulator::{MAX_STEPS, SimError, Simulator, WorldState, steps};
pub use world::{JointParams, LinkParams, N_JOINTS, N_LINKS, Robot, Trampoline, World};
