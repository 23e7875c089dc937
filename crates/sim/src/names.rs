//! The state names (docs/language.md, "State names"): the one table of what an
//! expression may read, with meaning and unit. The checker resolves names with it, the
//! language server describes and completes them from it, the trajectory writer takes its
//! values through it, and a test holds docs/language.md to it.

use super::observe::{BodyQuantity, JointQuantity, LinkQuantity, PartIndex, Signal};
use std::collections::HashMap;
use std::sync::LazyLock;

use super::robot::Robot;

/// Who a state name belongs to: what is written before the dot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Owner {
    /// `t`, `height`, `top`, `clearance`: no dot.
    Global,
    /// `Lk.…`, k = 0..3.
    Link,
    /// `Jk.…`, k = 1..3.
    Joint,
    /// `tramp.…`.
    Trampoline,
    /// `com.…`: the centre of mass of the whole robot.
    Com,
    /// `mom.…`: the angular momentum about the centre of mass.
    Momentum,
}

/// What a row reads, given the link or joint it is written for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reads {
    /// One quantity whatever the owner (`t`, `tramp.z`, `com.vz`).
    Fixed(Signal),
    /// A quantity of the link named before the dot.
    Link(LinkQuantity),
    /// A quantity of the joint named before the dot.
    Joint(JointQuantity),
}

/// One row: the quantity's name after the owner's dot (the whole name for
/// [`Owner::Global`]), its meaning (`{}` stands for the link or joint), its unit.
pub struct Quantity {
    pub owner: Owner,
    pub name: &'static str,
    pub meaning: &'static str,
    pub unit: &'static str,
    pub reads: Reads,
}

const fn q(
    owner: Owner,
    name: &'static str,
    meaning: &'static str,
    unit: &'static str,
    reads: Reads,
) -> Quantity {
    Quantity {
        owner,
        name,
        meaning,
        unit,
        reads,
    }
}

use Owner::{Com, Global, Joint, Link, Momentum, Trampoline};

const fn link(
    name: &'static str,
    meaning: &'static str,
    unit: &'static str,
    lq: LinkQuantity,
) -> Quantity {
    q(Link, name, meaning, unit, Reads::Link(lq))
}

const fn rot(name: &'static str, meaning: &'static str, r: u8, c: u8) -> Quantity {
    link(name, meaning, "1", LinkQuantity::R(r, c))
}

const fn body(
    owner: Owner,
    name: &'static str,
    meaning: &'static str,
    unit: &'static str,
    b: BodyQuantity,
) -> Quantity {
    q(owner, name, meaning, unit, Reads::Fixed(Signal::Body(b)))
}

/// Every state name, world frame, z up, SI units.
#[rustfmt::skip]
pub(crate) const QUANTITIES: &[Quantity] = &[
    q(Global, "t", "simulated time", "s", Reads::Fixed(Signal::Time)),
    q(Global, "height", "z of the lowest point of the links' axes", "m", Reads::Fixed(Signal::Height)),
    q(Global, "top", "z of the highest point of the links' axes", "m", Reads::Fixed(Signal::Top)),
    q(Global, "clearance", "`height` minus the trampoline surface height z_s", "m", Reads::Fixed(Signal::Clearance)),
    link("x", "x coordinate of link {}'s centre of mass", "m", LinkQuantity::X),
    link("y", "y coordinate of link {}'s centre of mass", "m", LinkQuantity::Y),
    link("z", "height (z) of link {}'s centre of mass", "m", LinkQuantity::Z),
    link("vx", "horizontal (x) velocity of link {}'s centre of mass", "m/s", LinkQuantity::Vx),
    link("vy", "horizontal (y) velocity of link {}'s centre of mass", "m/s", LinkQuantity::Vy),
    link("vz", "vertical velocity of link {}'s centre of mass", "m/s", LinkQuantity::Vz),
    link("wx", "angular velocity of link {} about the world x axis", "rad/s", LinkQuantity::Wx),
    link("wy", "angular velocity of link {} about the world y axis", "rad/s", LinkQuantity::Wy),
    link("wz", "angular velocity of link {} about the world z axis", "rad/s", LinkQuantity::Wz),
    link("pitch", "angle of link {} about the world y axis, in the x-z plane: atan2(R13, R33), 0 when upright", "rad", LinkQuantity::Pitch),
    rot("R11", "rotation matrix of link {} (link -> world), row 1 column 1", 0, 0),
    rot("R12", "rotation matrix of link {} (link -> world), row 1 column 2", 0, 1),
    rot("R13", "rotation matrix of link {} (link -> world), row 1 column 3", 0, 2),
    rot("R21", "rotation matrix of link {} (link -> world), row 2 column 1", 1, 0),
    rot("R22", "rotation matrix of link {} (link -> world), row 2 column 2", 1, 1),
    rot("R23", "rotation matrix of link {} (link -> world), row 2 column 3", 1, 2),
    rot("R31", "rotation matrix of link {} (link -> world), row 3 column 1", 2, 0),
    rot("R32", "rotation matrix of link {} (link -> world), row 3 column 2", 2, 1),
    rot("R33", "rotation matrix of link {} (link -> world), row 3 column 3: cos θ cos φ in Z-Y-X Euler angles, 1 when upright", 2, 2),
    q(Joint, "q", "angle of joint {}", "rad", Reads::Joint(JointQuantity::Q)),
    q(Joint, "dq", "rate of joint {}", "rad/s", Reads::Joint(JointQuantity::Dq)),
    q(Joint, "u", "torque commanded on joint {} over the current step", "Nm", Reads::Joint(JointQuantity::U)),
    q(Trampoline, "z", "trampoline surface height z_s (0 = unloaded rest)", "m", Reads::Fixed(Signal::TrampZ)),
    q(Trampoline, "vz", "trampoline surface speed", "m/s", Reads::Fixed(Signal::TrampVz)),
    body(Com, "x", "x coordinate of the robot's centre of mass", "m", BodyQuantity::X),
    body(Com, "y", "y coordinate of the robot's centre of mass", "m", BodyQuantity::Y),
    body(Com, "z", "height (z) of the robot's centre of mass", "m", BodyQuantity::Z),
    body(Com, "vx", "horizontal (x) velocity of the robot's centre of mass", "m/s", BodyQuantity::Vx),
    body(Com, "vy", "horizontal (y) velocity of the robot's centre of mass", "m/s", BodyQuantity::Vy),
    body(Com, "vz", "vertical velocity of the robot's centre of mass (in flight it falls at g: the apex is `com.vz <= 0`, `com.vz / g` ahead)", "m/s", BodyQuantity::Vz),
    body(Momentum, "wx", "angular momentum of the robot about its centre of mass, world x axis (constant in flight)", "kg m^2/s", BodyQuantity::Hx),
    body(Momentum, "wy", "angular momentum of the robot about its centre of mass, world y axis (constant in flight; the hopper turns about y)", "kg m^2/s", BodyQuantity::Hy),
    body(Momentum, "wz", "angular momentum of the robot about its centre of mass, world z axis (constant in flight)", "kg m^2/s", BodyQuantity::Hz),
];

/// The hopper's links, top to foot, with their role.
pub const LINKS: &[(&str, &str)] = &[
    ("L0", "trunk"),
    ("L1", "thigh"),
    ("L2", "shank"),
    ("L3", "foot"),
];

/// The hopper's joints, with their role.
pub const JOINTS: &[(&str, &str)] = &[("J1", "hip"), ("J2", "knee"), ("J3", "ankle")];

/// The owners' names as written before the dot.
pub(crate) const TRAMPOLINE: &str = "tramp";
pub(crate) const COM: &str = "com";
pub(crate) const MOMENTUM: &str = "mom";

/// Names a link or joint may not take: they own whole-body state names (the owners
/// above), or name the world's grounds. Here, with the state names, so that the robot
/// block's checker and the URDF reader share it.
pub const RESERVED: &[&str] = &[COM, MOMENTUM, TRAMPOLINE, "floor", "trampoline"];

/// One link or joint: its name and role.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Part {
    pub name: String,
    pub role: Option<String>,
}

/// The state names of one robot: the rows of [`QUANTITIES`] for each of its links and
/// moving joints. Link `k` is `Signal::Link(k, ..)`; the `k`-th moving joint (1-based,
/// in the robot's joint order: the hopper's `Jk`) is `Signal::Joint(k, ..)`, and a
/// port that drives it adds to the simulator's `k`-th torque.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Names {
    /// The robot's name (`hopper`).
    pub robot: String,
    pub links: Vec<Part>,
    pub joints: Vec<Part>,
    /// The robot has errors: its links and joints are not known, and a name that does
    /// not resolve is no mistake of its own.
    pub unknown: bool,
    /// Each link's and moving joint's position in `links` and `joints`, made with them
    /// (which are not changed after): a name resolves in constant time, so that a robot
    /// of many parts checks, and writes its trajectory's columns, in linear time.
    index: Index,
}

#[derive(Clone, Debug, Default, PartialEq, Eq)]
struct Index {
    links: HashMap<String, usize>,
    joints: HashMap<String, usize>,
}

impl Index {
    fn of(links: &[Part], joints: &[Part]) -> Index {
        // The first of two parts of one name wins, as a search from the front found it.
        let positions = |parts: &[Part]| {
            let mut map = HashMap::with_capacity(parts.len());
            for (k, p) in parts.iter().enumerate() {
                map.entry(p.name.clone()).or_insert(k);
            }
            map
        };
        Index {
            links: positions(links),
            joints: positions(joints),
        }
    }
}

impl Default for Names {
    fn default() -> Self {
        Names::hopper().clone()
    }
}

impl Names {
    /// The names of `robot`'s links and joints.
    pub fn of(robot: &Robot) -> Names {
        let part = |name: &str, role: &Option<String>| Part {
            name: name.to_string(),
            role: role.clone(),
        };
        Names::new(
            &robot.name,
            robot.links.iter().map(|l| part(&l.name, &l.role)).collect(),
            // A fixed joint has no angle, rate or torque: it owns no state names.
            robot
                .joints
                .iter()
                .filter(|j| j.moves())
                .map(|j| part(&j.name, &j.role))
                .collect(),
        )
    }

    fn new(robot: &str, links: Vec<Part>, joints: Vec<Part>) -> Names {
        Names {
            robot: robot.to_string(),
            index: Index::of(&links, &joints),
            links,
            joints,
            unknown: false,
        }
    }

    /// A robot whose declaration has errors.
    pub fn unknown(robot: &str) -> Names {
        Names {
            robot: robot.to_string(),
            links: Vec::new(),
            joints: Vec::new(),
            unknown: true,
            index: Index::default(),
        }
    }

    /// The thesis' hopper: L0..L3 and J1..J3.
    pub fn hopper() -> &'static Names {
        static HOPPER: LazyLock<Names> = LazyLock::new(|| {
            let parts = |list: &[(&str, &str)]| {
                list.iter()
                    .map(|(n, r)| Part {
                        name: n.to_string(),
                        role: Some(r.to_string()),
                    })
                    .collect()
            };
            Names::new("hopper", parts(LINKS), parts(JOINTS))
        });
        &HOPPER
    }

    /// "the hopper", "robot `arm`": the robot as a message names it.
    pub fn robot_phrase(&self) -> String {
        if self.robot == "hopper" {
            "the hopper".to_string()
        } else {
            format!("robot `{}`", self.robot)
        }
    }

    /// The index of the link called `name`.
    pub fn link(&self, name: &str) -> Option<PartIndex> {
        let k = *self.index.links.get(name)?;
        PartIndex::try_from(k).ok()
    }

    /// The 1-based number of the joint called `name`.
    pub fn joint(&self, name: &str) -> Option<PartIndex> {
        let k = *self.index.joints.get(name)?;
        PartIndex::try_from(k + 1).ok()
    }

    /// The owner written before a dot (`L0`, `J2`, `tramp`, `com`, `mom`).
    fn owner_of(&self, who: &str) -> Option<Owner> {
        Some(match who {
            TRAMPOLINE => Trampoline,
            COM => Com,
            MOMENTUM => Momentum,
            _ if self.link(who).is_some() => Link,
            _ if self.joint(who).is_some() => Joint,
            _ => return None,
        })
    }

    /// Split a full name into the text before the dot and its row.
    fn lookup<'n>(&self, name: &'n str) -> Option<(&'n str, &'static Quantity)> {
        let (owner, who, quantity) = match name.split_once('.') {
            None => (Global, "", name),
            Some((who, quantity)) => (self.owner_of(who)?, who, quantity),
        };
        let row = QUANTITIES
            .iter()
            .find(|r| r.owner == owner && r.name == quantity)?;
        Some((who, row))
    }

    /// The signal a full state name reads: `L0.vz` -> `Signal::Link(0, Vz)`.
    pub fn resolve(&self, name: &str) -> Option<Signal> {
        let (who, row) = self.lookup(name)?;
        Some(match row.reads {
            Reads::Fixed(s) => s,
            Reads::Link(q) => Signal::Link(self.link(who)?, q),
            Reads::Joint(q) => Signal::Joint(self.joint(who)?, q),
        })
    }

    /// A state name's meaning and unit: `L0.vz` -> ("vertical velocity of link L0's
    /// centre of mass", "m/s").
    pub fn describe(&self, name: &str) -> Option<(String, &'static str)> {
        let (who, row) = self.lookup(name)?;
        Some((row.meaning.replace("{}", who), row.unit))
    }

    /// The quantities after `who.`: a link's, a joint's, the trampoline's, `com`'s or
    /// `mom`'s.
    pub fn quantities_of(&self, who: &str) -> Vec<&'static Quantity> {
        match self.owner_of(who) {
            Some(owner) => QUANTITIES.iter().filter(|r| r.owner == owner).collect(),
            None => Vec::new(),
        }
    }

    /// Every full state name (`t`, `L0.x`, ..., `tramp.vz`, `com.x`, ..., `mom.wz`).
    pub fn all_names(&self) -> Vec<String> {
        let mut names = Vec::new();
        for row in QUANTITIES {
            match row.owner {
                Global => names.push(row.name.to_string()),
                Link => names.extend(
                    self.links
                        .iter()
                        .map(|l| format!("{}.{}", l.name, row.name)),
                ),
                Joint => names.extend(
                    self.joints
                        .iter()
                        .map(|j| format!("{}.{}", j.name, row.name)),
                ),
                Trampoline => names.push(format!("{TRAMPOLINE}.{}", row.name)),
                Com => names.push(format!("{COM}.{}", row.name)),
                Momentum => names.push(format!("{MOMENTUM}.{}", row.name)),
            }
        }
        names
    }

    /// A link's or joint's role (`L3` -> "foot", `J1` -> "hip").
    pub fn role(&self, who: &str) -> Option<&str> {
        let link = self.index.links.get(who).map(|&k| &self.links[k]);
        let joint = || self.index.joints.get(who).map(|&k| &self.joints[k]);
        link.or_else(joint).and_then(|p| p.role.as_deref())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_resolves_to_a_distinct_signal() {
        let h = Names::hopper();
        let names = h.all_names();
        let mut seen = std::collections::HashSet::new();
        for n in &names {
            let s = h
                .resolve(n)
                .unwrap_or_else(|| panic!("`{n}` does not resolve"));
            assert!(
                seen.insert(s),
                "`{n}` reads the same signal as another name"
            );
            assert!(h.describe(n).is_some(), "`{n}` has no meaning");
        }
        assert_eq!(names.len(), 4 + 4 * 19 + 3 * 3 + 2 + 6 + 3);
    }

    #[test]
    fn unknown_owners_and_quantities_resolve_to_nothing() {
        for n in [
            "L4.x", "J0.q", "J4.q", "L0.q", "J1.x", "tramp.x", "com.q", "mom.x", "L00.x", "x",
        ] {
            assert_eq!(Names::hopper().resolve(n), None, "{n}");
        }
    }
}
