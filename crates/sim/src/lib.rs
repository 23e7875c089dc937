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
//! on one cylinder), `floor` (penalty contact with a rigid floor), `planar` (the same
//! dynamics on the x-z plane's components, taken while the state lies in it, for robots
//! that keep it there), `state` (the state vector's layout, names and bounds), `plant`
//! (what a run does not change, and the state vector read through it), `forces` (gravity,
//! the trampoline's and the floor's reactions, joint limits and friction, assembled once
//! for both algebras), `ode` (ẋ = f(x, u) on either path), `integrate` (the RK4 step),
//! `observe` (the observation) and `simulator` (a run: stepping, divergence checks);
//! `vary` draws worlds from a declared distribution.

mod aba;
pub mod dynamics;
pub mod engine;
pub(crate) mod floor;
mod forces;
mod integrate;
pub(crate) mod kinematics;
pub mod model;
pub mod motion;
pub mod names;
pub(crate) mod observe;
mod ode;
pub mod planar;
mod plant;
pub mod problem;
pub mod robot;
pub mod settings;
pub(crate) mod simulator;
pub mod spatial;
mod state;
pub mod trampoline;
pub mod vary;
pub mod world;

pub use engine::Engine;
pub use forces::limit_torque;
pub use kinematics::initial_observation;
pub use observe::{BodyQuantity, JointQuantity, LinkQuantity, Observation, PartIndex, Signal};
pub use problem::WorldProblem;
pub use simulator::{MAX_STEPS, SimError, Simulator, WorldState, steps, steps_of};
pub use vary::Variation;
pub use world::{
    Actuator, Floor, Ground, Hopper, HopperWorld, JointParams, LinkParams, MujocoWorld, N_JOINTS,
    N_LINKS, Trampoline, World,
};

/// A number for a message: as written when that is short (`0.25`, `1e-7`, `inf`), else
/// to six significant digits (`0.3`, `123.457`, `1.23457e300`): never the 300 digits of
/// a large double, nor the noise digits of `0.1 + 0.2`.
pub fn compact(x: f64) -> String {
    let plain = format!("{x}");
    if plain.len() <= 12 || !x.is_finite() {
        return plain;
    }
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    let size = x.abs();
    if (1e-4..1e9).contains(&size) {
        let decimals = (5 - size.log10().floor() as i32).max(0) as usize;
        return trim(format!("{x:.decimals$}"));
    }
    let short = format!("{x:.5e}");
    match short.split_once('e') {
        Some((mantissa, exponent)) => format!("{}e{exponent}", trim(mantissa.to_string())),
        None => short,
    }
}

/// A measured value for a message, to `places` decimals (`18.4887`), or [`compact`]
/// past a billion in size, where fixed decimals would print every digit.
pub fn fixed(x: f64, places: usize) -> String {
    if x.abs() < 1e9 || !x.is_finite() {
        format!("{x:.places$}")
    } else {
        compact(x)
    }
}

#[cfg(test)]
mod compact_tests {
    use super::compact;

    #[test]
    fn numbers_in_messages_are_short() {
        for (x, shown) in [
            (0.25, "0.25"),
            (1e-7, "0.0000001"),
            (0.1 + 0.2, "0.3"),
            (123.456789123, "123.457"),
            (1e300, "1e300"),
            (-1.5e300, "-1.5e300"),
            (f64::MAX, "1.79769e308"),
            (1.234567e-9, "1.23457e-9"),
            (f64::INFINITY, "inf"),
            (123456789012345.0, "1.23457e14"),
        ] {
            assert_eq!(compact(x), shown, "{x:?}");
        }
        assert_eq!(super::fixed(18.48871, 4), "18.4887");
        assert_eq!(super::fixed(-2e300, 4), "-2e300");
        assert_eq!(super::fixed(f64::NAN, 4), "NaN");
    }
}
