//! The built-in world: the thesis' 4-link robot on a trampoline (`model.md`, appendix E).
//!
//! Knows nothing of EventGraphs: it takes joint torques and gives observations.

pub mod dynamics;
pub mod kinematics;
pub mod observe;
pub mod simulator;
pub mod spatial;
pub mod trampoline;
pub mod world;

pub use kinematics::initial_observation;
pub use observe::{JointQuantity, LinkQuantity, Observation, Signal};
pub use simulator::{SimError, Simulator, State};
pub use world::{JointParams, LinkParams, N_JOINTS, N_LINKS, Robot, Trampoline, World};
