//! Why a world cannot be run: each kind of problem one variant with its sentence,
//! written once here, so that the simulator, the MuJoCo engine and the executor build
//! the same problem by name, and a caller (the checker's step count) can tell them
//! apart without reading prose.

use std::path::PathBuf;

use super::simulator::MAX_STEPS;

/// A world, or a state set on it, the simulator refuses.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorldProblem {
    /// A number outside the bound its key's settings table gives.
    #[error("`{key}` must be {bound}")]
    OutOfBound { key: String, bound: String },
    /// The robot itself is not one the simulator can run (`Robot::validate`).
    #[error("{0}")]
    Robot(String),
    #[error("link `{link}`: a shape's sizes must be > 0")]
    ShapeSize { link: String },
    #[error("`{joint}.range` must be an interval [lo, hi] with lo <= hi")]
    EmptyRange { joint: String },
    #[error("`dt` ({dt} s) is larger than `duration` ({duration} s): the run would have no step")]
    NoStep { dt: f64, duration: f64 },
    #[error(
        "`duration` / `dt` is {steps:.3e} steps, more than the {MAX_STEPS:.0e} one run may take"
    )]
    TooManySteps { steps: f64 },
    #[error("the state needs {joints} joint positions and rates")]
    StateLength { joints: usize },
    #[error("state `{quantity}` must be finite, got {value}")]
    NotFinite { quantity: String, value: f64 },
    #[error("state orientation must be a non-zero quaternion")]
    ZeroQuaternion,
    #[error("the world is a MuJoCo model: the built-in simulator does not run it")]
    MujocoWorld,
    #[error("the world is a MuJoCo model, and this egc is built without MuJoCo")]
    NoMujoco,
    #[error("the world names no MuJoCo model")]
    NoMujocoModel,
    /// The MuJoCo model did not load: MuJoCo's own message.
    #[error("{0}")]
    MujocoLoad(String),
    #[error("`{}` has changed since it was checked", path.display())]
    MujocoChanged { path: PathBuf },
}
