//! The initial posture's observation (docs/robot.md, "Task and initial state").
//!
//! The checker needs the state at t = 0 (to evaluate est-metrics and to bound the
//! first event's time for Constraint 7) without running the simulator: this is the
//! simulator's own observation of its initial state, before any step.

use super::observe::Observation;
use super::simulator::Simulator;
use super::world::World;

/// The observation at t = 0: at rest, the root upright at `base_position`, joints at
/// their initial positions, the trampoline surface at its unloaded height z_s = 0. A
/// world the simulator refuses observes as all zero (the checker reports why elsewhere).
pub fn initial_observation(world: &World) -> Observation {
    match Simulator::new(world) {
        Ok(sim) => sim.observation().clone(),
        Err(_) => {
            let joints = world.robot.joints.iter().filter(|j| j.moves()).count();
            Observation::sized(world.robot.links.len(), joints)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_landing_prediction_matches_free_fall() {
        // Foot height: 2.7 - 0.25 - 0.7 - (0.7 + 0.4) cos(pi/15).
        let w = World::default();
        let obs = initial_observation(&w);
        let h = 2.7 - 0.25 - 0.7 - 1.1 * (std::f64::consts::PI / 15.0).cos();
        assert!((obs.clearance - h).abs() < 1e-12);
        let t_land = (2.0 * h / w.gravity).sqrt();
        assert!((t_land - 0.371).abs() < 5e-4, "{t_land}");
        assert!((obs.top - 2.7).abs() < 1e-12);
        assert!(!obs.contact.iter().any(|&c| c));
    }
}
