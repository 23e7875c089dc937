//! The built-in world: the thesis' 4-link robot on a trampoline (`model.md`, appendix E).
//!
//! Knows nothing of EventGraphs: it takes joint torques and gives observations.

pub mod observe;
pub mod world;

pub use observe::{JointQuantity, LinkQuantity, Observation, Signal};
pub use world::{JointParams, LinkParams, Robot, Trampoline, World, N_JOINTS, N_LINKS};
