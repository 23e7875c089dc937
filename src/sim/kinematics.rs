//! Closed-form kinematics of the initial posture (docs/robot.md, "Task and initial state").
//!
//! The checker needs the state at t = 0 (to evaluate est-metrics and to bound the
//! first event's time for Constraint 7) without running the simulator; the simulator's
//! own initial observation must agree with this one.

use super::dynamics::Model;
use super::observe::{JointObservation, Observation};
use super::world::{N_JOINTS, N_LINKS, World};

/// The observation at t = 0: at rest, base upright, joints at their initial angles, the
/// top end of L0 at `drop_height` above the unloaded trampoline surface (z_s = 0).
pub fn initial_observation(world: &World) -> Observation {
    let mut obs = Observation::default();
    // Planar chain in x-z: link k's axis points along (-sin φ, 0, -cos φ) with φ the sum
    // of the joint angles above it (a positive q is right-handed about y).
    let mut phi = 0.0_f64;
    let mut top = [0.0, 0.0, world.drop_height];
    let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..N_LINKS {
        if k > 0 {
            phi += world.robot.joints[k - 1].initial_angle();
        }
        let (s, c) = phi.sin_cos();
        let l = world.robot.links[k].length;
        let dir = [-s, 0.0, -c];
        let bottom = [top[0] + l * dir[0], top[1], top[2] + l * dir[2]];
        let link = &mut obs.links[k];
        link.pos = [(top[0] + bottom[0]) / 2.0, 0.0, (top[2] + bottom[2]) / 2.0];
        // R_y(φ), row-major.
        link.rot = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]];
        lowest = lowest.min(top[2]).min(bottom[2]);
        highest = highest.max(top[2]).max(bottom[2]);
        obs.contact[k] = world.trampoline.is_some() && top[2].min(bottom[2]) < 0.0;
        top = bottom;
    }
    for j in 0..N_JOINTS {
        obs.joints[j] = JointObservation {
            q: world.robot.joints[j].initial_angle(),
            dq: 0.0,
            u: 0.0,
        };
    }
    obs.height = lowest;
    obs.top = highest;
    obs.clearance = lowest;
    obs.fill_whole_body(&Model::new(&world.robot));
    obs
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
