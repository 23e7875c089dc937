//! A distribution of worlds: the world a file declares, with some of its numbers drawn
//! anew for each world (docs/language.md, "Worlds that vary"). Learning scores a
//! candidate on several worlds drawn from it, and `egc simulate --worlds` measures on
//! held-out ones how often a motion still succeeds.
//!
//! Every spread is uniform: a value `x +/- s` is `x + s u` and `x +/- s%` is
//! `x (1 + u s / 100)`, with `u` uniform in [-1, 1]. The draws come from the caller, so
//! that this crate stays free of random-number generators and the caller decides the
//! seeds.

use std::sync::Arc;

use super::world::{Ground, World};

/// One number of a world that a spread may vary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Knob {
    /// The root's initial position along x, y or z [m] (`drop_height`, `ROOT.z0`, ...).
    BasePosition(usize),
    /// Gravitational acceleration [m/s^2].
    Gravity,
    /// A trampoline parameter.
    Trampoline(TrampolineKnob),
    /// A floor parameter.
    Floor(FloorKnob),
    /// A link's mass; its rotational inertia scales with it (the same shape, denser).
    LinkMass(usize),
    /// A joint's parameter, by index in the robot's joints.
    Joint(usize, JointKnob),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrampolineKnob {
    Mass,
    Stiffness,
    Damping,
    DepthStiffness,
    DepthDamping,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FloorKnob {
    Stiffness,
    Damping,
    Friction,
    SlipSpeed,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKnob {
    Stiffness,
    Damping,
    Armature,
    Friction,
    /// The initial position (its default is the in-range value nearest to zero).
    Q0,
}

impl Knob {
    /// The knob's value in `world`; `None` where the world has no such number (a
    /// trampoline's on a floor, a link or joint past the robot's).
    pub fn get(self, world: &World) -> Option<f64> {
        Some(match self {
            Knob::BasePosition(axis) => *world.base_position.get(axis)?,
            Knob::Gravity => world.gravity,
            Knob::Trampoline(k) => {
                let Ground::Trampoline(t) = &world.ground else {
                    return None;
                };
                match k {
                    TrampolineKnob::Mass => t.mass,
                    TrampolineKnob::Stiffness => t.stiffness,
                    TrampolineKnob::Damping => t.damping,
                    TrampolineKnob::DepthStiffness => t.depth_stiffness,
                    TrampolineKnob::DepthDamping => t.depth_damping,
                }
            }
            Knob::Floor(k) => {
                let Ground::Floor(f) = &world.ground else {
                    return None;
                };
                match k {
                    FloorKnob::Stiffness => f.stiffness,
                    FloorKnob::Damping => f.damping,
                    FloorKnob::Friction => f.friction,
                    FloorKnob::SlipSpeed => f.slip_speed,
                }
            }
            Knob::LinkMass(l) => world.robot.links.get(l)?.mass,
            Knob::Joint(j, k) => {
                let joint = world.robot.joints.get(j)?;
                match k {
                    JointKnob::Stiffness => joint.stiffness,
                    JointKnob::Damping => joint.damping,
                    JointKnob::Armature => joint.armature,
                    JointKnob::Friction => joint.friction,
                    JointKnob::Q0 => joint.initial_position(),
                }
            }
        })
    }
}

/// How far a value may move from the declared one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Spread {
    /// `+/- s`, in the value's own unit.
    Absolute(f64),
    /// `+/- s%` of the value, as a fraction (`0.2` for 20 %).
    Relative(f64),
}

impl Spread {
    /// The value at the draw `u` in [-1, 1].
    pub fn apply(self, x: f64, u: f64) -> f64 {
        match self {
            Spread::Absolute(s) => x + s * u,
            Spread::Relative(s) => x * (1.0 + s * u),
        }
    }
}

/// One varied number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Varied {
    pub knob: Knob,
    pub spread: Spread,
}

/// The numbers that vary, in the order the file declares them (the order of the draws).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Variation {
    pub varied: Vec<Varied>,
}

impl Variation {
    pub fn is_empty(&self) -> bool {
        self.varied.is_empty()
    }

    /// One world of the distribution around `base`: each varied number takes the draw
    /// `draw()`, uniform in [-1, 1], one draw per number in declaration order.
    pub fn world(&self, base: &World, draw: &mut dyn FnMut() -> f64) -> World {
        let mut world = base.clone();
        let mut robot = None;
        for v in &self.varied {
            let u = draw();
            let f = |x: f64| v.spread.apply(x, u);
            match v.knob {
                Knob::BasePosition(axis) => {
                    world.base_position[axis] = f(world.base_position[axis]);
                }
                Knob::Gravity => world.gravity = f(world.gravity),
                Knob::Trampoline(k) => {
                    if let Ground::Trampoline(t) = &mut world.ground {
                        let slot = match k {
                            TrampolineKnob::Mass => &mut t.mass,
                            TrampolineKnob::Stiffness => &mut t.stiffness,
                            TrampolineKnob::Damping => &mut t.damping,
                            TrampolineKnob::DepthStiffness => &mut t.depth_stiffness,
                            TrampolineKnob::DepthDamping => &mut t.depth_damping,
                        };
                        *slot = f(*slot);
                    }
                }
                Knob::Floor(k) => {
                    if let Ground::Floor(fl) = &mut world.ground {
                        let slot = match k {
                            FloorKnob::Stiffness => &mut fl.stiffness,
                            FloorKnob::Damping => &mut fl.damping,
                            FloorKnob::Friction => &mut fl.friction,
                            FloorKnob::SlipSpeed => &mut fl.slip_speed,
                        };
                        *slot = f(*slot);
                    }
                }
                Knob::LinkMass(l) => {
                    let robot = robot.get_or_insert_with(|| (*world.robot).clone());
                    if let Some(link) = robot.links.get_mut(l) {
                        let mass = f(link.mass);
                        link.inertia *= mass / link.mass;
                        link.mass = mass;
                    }
                }
                Knob::Joint(j, k) => {
                    let robot = robot.get_or_insert_with(|| (*world.robot).clone());
                    if let Some(joint) = robot.joints.get_mut(j) {
                        match k {
                            JointKnob::Stiffness => joint.stiffness = f(joint.stiffness),
                            JointKnob::Damping => joint.damping = f(joint.damping),
                            JointKnob::Armature => joint.armature = f(joint.armature),
                            JointKnob::Friction => joint.friction = f(joint.friction),
                            JointKnob::Q0 => joint.q0 = Some(f(joint.initial_position())),
                        }
                    }
                }
            }
        }
        if let Some(robot) = robot {
            world.robot = Arc::new(robot);
        }
        world
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn variation() -> Variation {
        Variation {
            varied: vec![
                Varied {
                    knob: Knob::BasePosition(2),
                    spread: Spread::Absolute(0.3),
                },
                Varied {
                    knob: Knob::Trampoline(TrampolineKnob::Stiffness),
                    spread: Spread::Relative(0.2),
                },
                Varied {
                    knob: Knob::LinkMass(1),
                    spread: Spread::Relative(0.1),
                },
                Varied {
                    knob: Knob::Joint(0, JointKnob::Q0),
                    spread: Spread::Absolute(0.01),
                },
            ],
        }
    }

    #[test]
    fn each_number_takes_its_draw_in_declaration_order() {
        let base = World::default();
        let mut draws = [1.0, -1.0, 0.5, -0.5].into_iter();
        let w = variation().world(&base, &mut || draws.next().unwrap());
        assert_eq!(w.base_position[2], base.base_position[2] + 0.3);
        let (Ground::Trampoline(t), Ground::Trampoline(t0)) = (w.ground, base.ground) else {
            panic!("the hopper's world has a trampoline");
        };
        assert!((t.stiffness - t0.stiffness * 0.8).abs() < 1e-12);
        let (l, l0) = (&w.robot.links[1], &base.robot.links[1]);
        assert!((l.mass - l0.mass * 1.05).abs() < 1e-12);
        // The same shape, denser: the inertia scales with the mass.
        let ratio = l.inertia.component_div(&l0.inertia);
        for r in ratio.iter().filter(|r| r.is_finite()) {
            assert!((r - 1.05).abs() < 1e-12, "{ratio}");
        }
        let q0 = base.robot.joints[0].initial_position() - 0.005;
        assert_eq!(w.robot.joints[0].q0, Some(q0));
        // Nothing else moved.
        assert_eq!(w.gravity, base.gravity);
        assert_eq!(w.robot.links[0], base.robot.links[0]);
    }

    #[test]
    fn draws_of_zero_give_the_declared_world() {
        let base = World::default();
        let w = variation().world(&base, &mut || 0.0);
        assert_eq!(w.base_position, base.base_position);
        assert_eq!(w.ground, base.ground);
        assert_eq!(w.robot.links, base.robot.links);
    }
}
