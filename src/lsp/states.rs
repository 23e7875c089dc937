//! The state names an expression may read (the observed state Q), with meaning and unit:
//! the one table hover and completion use, written after the language reference's
//! "State names" table.

/// Who a state name belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Owner {
    /// `t`, `height`, `top`, `clearance`.
    Global,
    /// `Lk.…`, k = 0..3.
    Link,
    /// `Jk.…`, k = 1..3.
    Joint,
    /// `tramp.…`.
    Trampoline,
}

/// One row: the quantity's name after the owner's dot (the whole name for
/// [`Owner::Global`]), its meaning (`{}` stands for the link or joint), its unit.
pub struct Quantity {
    pub owner: Owner,
    pub name: &'static str,
    pub meaning: &'static str,
    pub unit: &'static str,
}

const fn q(
    owner: Owner,
    name: &'static str,
    meaning: &'static str,
    unit: &'static str,
) -> Quantity {
    Quantity {
        owner,
        name,
        meaning,
        unit,
    }
}

use Owner::{Global, Joint, Link, Trampoline};

/// Every state name, world frame, z up, SI units.
pub const QUANTITIES: &[Quantity] = &[
    q(Global, "t", "simulated time", "s"),
    q(
        Global,
        "height",
        "z of the lowest point of the links' axes",
        "m",
    ),
    q(
        Global,
        "top",
        "z of the highest point of the links' axes",
        "m",
    ),
    q(
        Global,
        "clearance",
        "`height` minus the trampoline surface height z_s",
        "m",
    ),
    q(Link, "x", "x coordinate of link {}'s centre of mass", "m"),
    q(Link, "y", "y coordinate of link {}'s centre of mass", "m"),
    q(Link, "z", "height (z) of link {}'s centre of mass", "m"),
    q(
        Link,
        "vx",
        "horizontal (x) velocity of link {}'s centre of mass",
        "m/s",
    ),
    q(
        Link,
        "vy",
        "horizontal (y) velocity of link {}'s centre of mass",
        "m/s",
    ),
    q(
        Link,
        "vz",
        "vertical velocity of link {}'s centre of mass",
        "m/s",
    ),
    q(
        Link,
        "wx",
        "angular velocity of link {} about the world x axis",
        "rad/s",
    ),
    q(
        Link,
        "wy",
        "angular velocity of link {} about the world y axis",
        "rad/s",
    ),
    q(
        Link,
        "wz",
        "angular velocity of link {} about the world z axis",
        "rad/s",
    ),
    q(
        Link,
        "R11",
        "rotation matrix of link {} (link -> world), row 1 column 1",
        "1",
    ),
    q(
        Link,
        "R12",
        "rotation matrix of link {} (link -> world), row 1 column 2",
        "1",
    ),
    q(
        Link,
        "R13",
        "rotation matrix of link {} (link -> world), row 1 column 3",
        "1",
    ),
    q(
        Link,
        "R21",
        "rotation matrix of link {} (link -> world), row 2 column 1",
        "1",
    ),
    q(
        Link,
        "R22",
        "rotation matrix of link {} (link -> world), row 2 column 2",
        "1",
    ),
    q(
        Link,
        "R23",
        "rotation matrix of link {} (link -> world), row 2 column 3",
        "1",
    ),
    q(
        Link,
        "R31",
        "rotation matrix of link {} (link -> world), row 3 column 1",
        "1",
    ),
    q(
        Link,
        "R32",
        "rotation matrix of link {} (link -> world), row 3 column 2",
        "1",
    ),
    q(
        Link,
        "R33",
        "rotation matrix of link {} (link -> world), row 3 column 3: cos θ cos φ in Z-Y-X Euler angles, 1 when upright",
        "1",
    ),
    q(Joint, "q", "angle of joint {}", "rad"),
    q(Joint, "dq", "rate of joint {}", "rad/s"),
    q(
        Joint,
        "u",
        "torque commanded on joint {} over the current step",
        "Nm",
    ),
    q(
        Trampoline,
        "z",
        "trampoline surface height z_s (0 = unloaded rest)",
        "m",
    ),
    q(Trampoline, "vz", "trampoline surface speed", "m/s"),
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
pub const TRAMPOLINE: &str = "tramp";

/// A state name's meaning and unit: `L0.vz` -> ("vertical velocity of link L0's centre
/// of mass", "m/s").
pub fn describe(name: &str) -> Option<(String, &'static str)> {
    let (owner, who, quantity) = match name.split_once('.') {
        None => (Global, "", name),
        Some((who, quantity)) => {
            let owner = if LINKS.iter().any(|(l, _)| *l == who) {
                Link
            } else if JOINTS.iter().any(|(j, _)| *j == who) {
                Joint
            } else if who == TRAMPOLINE {
                Trampoline
            } else {
                return None;
            };
            (owner, who, quantity)
        }
    };
    let row = QUANTITIES
        .iter()
        .find(|r| r.owner == owner && r.name == quantity)?;
    Some((row.meaning.replace("{}", who), row.unit))
}

/// The quantities after `who.`: a link's, a joint's or the trampoline's.
pub fn quantities_of(who: &str) -> Vec<&'static Quantity> {
    let owner = if LINKS.iter().any(|(l, _)| *l == who) {
        Link
    } else if JOINTS.iter().any(|(j, _)| *j == who) {
        Joint
    } else if who == TRAMPOLINE {
        Trampoline
    } else {
        return Vec::new();
    };
    QUANTITIES.iter().filter(|r| r.owner == owner).collect()
}

/// Every full state name (`t`, `L0.x`, ..., `tramp.vz`).
pub fn all_names() -> Vec<String> {
    let mut names = Vec::new();
    for row in QUANTITIES {
        match row.owner {
            Global => names.push(row.name.to_string()),
            Link => names.extend(LINKS.iter().map(|(l, _)| format!("{l}.{}", row.name))),
            Joint => names.extend(JOINTS.iter().map(|(j, _)| format!("{j}.{}", row.name))),
            Trampoline => names.push(format!("{TRAMPOLINE}.{}", row.name)),
        }
    }
    names
}

/// A link's or joint's role (`L3` -> "foot", `J1` -> "hip").
pub fn role(who: &str) -> Option<&'static str> {
    LINKS
        .iter()
        .chain(JOINTS)
        .find(|(n, _)| *n == who)
        .map(|(_, r)| *r)
}
