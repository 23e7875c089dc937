//! The one seam between a run of a controller and the world it runs in: an [`Engine`]
//! is observed, given joint torques and stepped. The episode drives any engine through
//! it, monomorphised (no dynamic dispatch in the step loop), so the built-in simulator
//! keeps its speed and another engine (MuJoCo, behind its cargo feature) plugs in
//! without the episode knowing which it drives.

use crate::observe::Observation;
use crate::simulator::{SimError, Simulator};

/// A world that can be stepped under joint torques and observed.
pub trait Engine {
    /// The state at the current control instant, sized by the robot: its links, its
    /// moving joints (in the order ports number them) and their contacts.
    fn observation(&self) -> &Observation;

    /// Hold `torques` (one per moving joint, in [`Observation::joints`]' order) over one
    /// control step and advance to the next control instant.
    fn step(&mut self, torques: &[f64]) -> Result<(), SimError>;

    /// Simulated time at the current control instant [s].
    fn time(&self) -> f64;
}

impl Engine for Simulator {
    #[inline]
    fn observation(&self) -> &Observation {
        Simulator::observation(self)
    }

    #[inline]
    fn step(&mut self, torques: &[f64]) -> Result<(), SimError> {
        Simulator::step(self, torques)
    }

    #[inline]
    fn time(&self) -> f64 {
        Simulator::time(self)
    }
}
