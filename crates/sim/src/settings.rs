//! The settings of a world, declared once: the keys of the `world` block for any robot,
//! the hopper's own and a MuJoCo world's, each with its value, default and meaning, and
//! for a number what it must satisfy.
//!
//! [`crate::simulator::validate`] checks a [`crate::World`]'s numbers by these needs; the
//! checker's key lists, its "did you mean" and bounds, the language server's completion
//! and hover, and the tables of docs/language.md read the same tables, so that a world
//! the checker accepts is one the simulator runs.

/// What a number must satisfy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Need {
    Finite,
    Positive,
    NonNegative,
}

impl Need {
    pub fn holds(self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Need::Finite => true,
                Need::Positive => x > 0.0,
                Need::NonNegative => x >= 0.0,
            }
    }

    /// The bound as the simulator's errors say it: `> 0`, `>= 0`, `finite`.
    pub fn bound(self) -> &'static str {
        match self {
            Need::Finite => "finite",
            Need::Positive => "> 0",
            Need::NonNegative => ">= 0",
        }
    }

    pub fn text(self) -> &'static str {
        match self {
            Need::Finite => "a finite number",
            Need::Positive => "positive",
            Need::NonNegative => "zero or positive",
        }
    }
}

/// One setting.
#[derive(Clone, Copy, Debug)]
pub struct Setting {
    /// As the docs write it: `dt`, `floor.stiffness`, `JOINT.q0` (JOINT, ROOT and `Lk`
    /// stand for the robot's own names).
    pub key: &'static str,
    /// What it takes: `real [s]`, `` `none`, `floor` ``, `integer >= 1`.
    pub value: &'static str,
    /// Its default, as the docs say it (empty for the `learn` block, whose meanings
    /// give it).
    pub default: &'static str,
    pub meaning: &'static str,
    /// For a number: what it must satisfy.
    pub need: Option<Need>,
}

impl Setting {
    /// The part after the owner: `stiffness` of `floor.stiffness`, `dt` of `dt`.
    pub fn field(&self) -> &'static str {
        self.key.rsplit_once('.').map_or(self.key, |(_, f)| f)
    }

    /// The owner: `floor` of `floor.stiffness`, `JOINT` of `JOINT.q0`; none for `dt`.
    pub fn owner(&self) -> Option<&'static str> {
        self.key.split_once('.').map(|(o, _)| o)
    }

    /// The line completion and hover show: the meaning, what it takes and its default.
    pub fn summary(&self) -> String {
        if self.default.is_empty() {
            format!("{} ({})", self.meaning, self.value)
        } else {
            format!(
                "{} ({}; default {})",
                self.meaning, self.value, self.default
            )
        }
    }
}

/// A number and what it must satisfy.
pub const fn number(
    key: &'static str,
    value: &'static str,
    default: &'static str,
    meaning: &'static str,
    need: Need,
) -> Setting {
    Setting {
        key,
        value,
        default,
        meaning,
        need: Some(need),
    }
}

/// A setting that is not a number (a word, a range, an integer checked on its own).
pub const fn other(
    key: &'static str,
    value: &'static str,
    default: &'static str,
    meaning: &'static str,
) -> Setting {
    let mut s = number(key, value, default, meaning, Need::Finite);
    s.need = None;
    s
}

use Need::{Finite, NonNegative, Positive};

/// The `world` block's keys for every robot.
pub const WORLD: &[Setting] = &[
    number(
        "dt",
        "real [s]",
        "0.001",
        "simulator and controller step; at most `duration`",
        Positive,
    ),
    number(
        "duration",
        "real [s]",
        "4.0",
        "time limit of one run; at most 10^7 steps of `dt` (EG119)",
        Positive,
    ),
    number(
        "gravity",
        "real [m/s^2]",
        "9.8",
        "gravitational acceleration, along -z",
        NonNegative,
    ),
    other(
        "ground",
        "`none`, `floor`, `trampoline`",
        "hopper: `trampoline`; a floating robot: `floor`; a fixed one: `none`",
        "what the robot meets ([robots.md](robots.md), \"Contact\")",
    ),
    other(
        "base",
        "`floating`, `fixed`",
        "the robot's",
        "how the root link is held",
    ),
    number(
        "ROOT.x0",
        "real [m]",
        "0 (a URDF's mount for a fixed base)",
        "where the root link's frame starts, along x",
        Finite,
    ),
    number(
        "ROOT.y0",
        "real [m]",
        "0 (a URDF's mount for a fixed base)",
        "where the root link's frame starts, along y",
        Finite,
    ),
    number(
        "ROOT.z0",
        "real [m]",
        "0 (a URDF's mount for a fixed base; the hopper: from `drop_height`)",
        "where the root link's frame starts, along z",
        Finite,
    ),
    other(
        "JOINT.range",
        "`[lo, hi]` [rad or m]",
        "the robot's",
        "outside it the limit spring/damper acts",
    ),
    number(
        "JOINT.stiffness",
        "real [Nm/rad]",
        "the robot's",
        "limit stiffness K_J",
        NonNegative,
    ),
    number(
        "JOINT.damping",
        "real [Nms/rad]",
        "the robot's",
        "limit damping D_J",
        NonNegative,
    ),
    number(
        "JOINT.armature",
        "real [kg m^2]",
        "the robot's",
        "armature (rotor inertia) μ",
        NonNegative,
    ),
    number(
        "JOINT.friction",
        "real [Nms/rad]",
        "the robot's",
        "viscous friction, everywhere in the range",
        NonNegative,
    ),
    number(
        "JOINT.q0",
        "real [rad]",
        "in-range value nearest 0",
        "initial angle",
        Finite,
    ),
    number(
        "floor.stiffness",
        "real [N/m]",
        "1.0e5",
        "normal stiffness per contact point",
        NonNegative,
    ),
    number(
        "floor.damping",
        "real [Ns/m]",
        "200",
        "normal damping per contact point, while it penetrates",
        NonNegative,
    ),
    number(
        "floor.friction",
        "real",
        "0.8",
        "Coulomb friction coefficient",
        NonNegative,
    ),
    number(
        "floor.slip_speed",
        "real [m/s]",
        "0.02",
        "below it friction grows linearly from zero",
        Positive,
    ),
    number(
        "trampoline.mass",
        "real [kg]",
        "1.0",
        "surface mass M_f",
        Positive,
    ),
    number(
        "trampoline.stiffness",
        "real [N/m]",
        "5.0e2",
        "surface spring K_f",
        NonNegative,
    ),
    number(
        "trampoline.damping",
        "real [Ns/m]",
        "1.0e2",
        "surface damper D_f",
        NonNegative,
    ),
    number(
        "trampoline.depth_stiffness",
        "real [N/m^3]",
        "5.0e4",
        "restoring coefficient K_d",
        NonNegative,
    ),
    number(
        "trampoline.depth_damping",
        "real [Ns/m^3]",
        "1.0e4",
        "viscous coefficient D_d",
        NonNegative,
    ),
];

/// The hopper's own keys, the thesis' parameters, besides [`WORLD`]'s.
pub const HOPPER: &[Setting] = &[
    number(
        "drop_height",
        "real [m]",
        "2.7",
        "trampoline surface to the top of the robot at t = 0",
        Finite,
    ),
    number(
        "Lk.mass",
        "real [kg]",
        "see below",
        "link k's mass (k = 0..3)",
        Positive,
    ),
    number(
        "Lk.length",
        "real [m]",
        "see below",
        "link k's length",
        Positive,
    ),
    number(
        "Lk.diameter",
        "real [m]",
        "see below",
        "link k's diameter",
        Positive,
    ),
    other(
        "trampoline",
        "`off`",
        "on",
        "no trampoline (free flight), as `ground = none`",
    ),
];

/// A MuJoCo world's keys (Gymnasium's conventions).
pub const MUJOCO: &[Setting] = &[
    other(
        "frame_skip",
        "integer >= 1",
        "1",
        "MuJoCo steps per control step, the ctrl held over them; the controller's `dt` is \
         `frame_skip` times the model's timestep",
    ),
    number(
        "reset_noise",
        "real >= 0",
        "0",
        "every qpos and qvel starts at the model's initial value plus a uniform draw in \
         [-`reset_noise`, `reset_noise`)",
        NonNegative,
    ),
    other(
        "seed",
        "integer",
        "0",
        "the seed the reset noise is drawn from (`egc simulate --seed S` overrides it)",
    ),
    other(
        "steps",
        "integer",
        "1,000",
        "time limit in control steps (Gymnasium's `max_episode_steps`)",
    ),
    number(
        "duration",
        "real [s]",
        "`steps` × `dt`",
        "time limit in seconds, instead of `steps`",
        Positive,
    ),
];

/// The settings of `table` whose owner is `owner` (`None`: the keys without one).
pub fn of(
    table: &'static [Setting],
    owner: Option<&str>,
) -> impl Iterator<Item = &'static Setting> {
    table.iter().filter(move |s| s.owner() == owner)
}

/// The setting `owner.field` (or `field`) of `table`.
pub fn find(
    table: &'static [Setting],
    owner: Option<&str>,
    field: &str,
) -> Option<&'static Setting> {
    of(table, owner).find(|s| s.field() == field)
}

/// What the number `owner.field` of `table` must satisfy (finite where the table says
/// nothing).
pub fn need(table: &'static [Setting], owner: Option<&str>, field: &str) -> Need {
    find(table, owner, field)
        .and_then(|s| s.need)
        .unwrap_or(Need::Finite)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Floor, HopperWorld, Trampoline};

    /// A default as the table writes it, read as a number.
    fn default_of(table: &'static [Setting], owner: Option<&str>, field: &str) -> f64 {
        find(table, owner, field).unwrap().default.parse().unwrap()
    }

    #[test]
    fn the_numeric_defaults_are_the_simulators() {
        let h = HopperWorld::default();
        assert_eq!(default_of(WORLD, None, "dt"), h.dt);
        assert_eq!(default_of(WORLD, None, "duration"), h.duration);
        assert_eq!(default_of(WORLD, None, "gravity"), h.gravity);
        assert_eq!(default_of(HOPPER, None, "drop_height"), h.drop_height);
        let f = Floor::default();
        assert_eq!(default_of(WORLD, Some("floor"), "stiffness"), f.stiffness);
        assert_eq!(default_of(WORLD, Some("floor"), "damping"), f.damping);
        assert_eq!(default_of(WORLD, Some("floor"), "friction"), f.friction);
        assert_eq!(default_of(WORLD, Some("floor"), "slip_speed"), f.slip_speed);
        let t = Trampoline::default();
        let tramp = |field| default_of(WORLD, Some("trampoline"), field);
        assert_eq!(tramp("mass"), t.mass);
        assert_eq!(tramp("stiffness"), t.stiffness);
        assert_eq!(tramp("damping"), t.damping);
        assert_eq!(tramp("depth_stiffness"), t.depth_stiffness);
        assert_eq!(tramp("depth_damping"), t.depth_damping);
    }
}
