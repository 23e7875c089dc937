//! The `world NAME { ... }` block: which robot runs (the built-in `hopper`, or a robot
//! the file declares), on what ground, from where, and the task's settings.
//!
//! Keys are the same for every robot, named after its joints and links (`JOINT.q0`,
//! `ROOT.z0`); the hopper keeps the thesis' own parameters besides (`Lk.mass`,
//! `Lk.length`, `Lk.diameter`, `drop_height`, `trampoline = off`).

use std::collections::HashMap;
use std::sync::Arc;

use egc_diag::Diagnostic;
use egc_diag::problems::world::{
    BadStepCount, BadWorldRange, CannotBeOff, DuplicateWorld, MasslessRootFloats, MujocoSpread,
    NotAWord, NotWhole, NumberNotRange, PlacedInGround, RangeNotNumber, StartsInGround,
    StepsAndDuration, StrayGroundKey, TrampolineTakesOff, UnknownMujocoSetting, UnknownWorld,
    UnknownWorldSetting, WrongNumber,
};
use egc_sim::names::Names;
use egc_sim::robot::{Base, Robot};
use egc_sim::{self as sim, Floor, Ground, HopperWorld, SimError, Trampoline, Variation, World};
use egc_syntax::ast::{self, ExprKind, Span, WorldValue};

use super::expr::Lowerer;
use super::settings::{self, HOPPER, MUJOCO, Need, WORLD};
use super::suggest::{self, Otherwise};

/// A robot the file declares: its name, the robot (`None` after an error in it), and
/// where its root starts unless the world says otherwise (a URDF's mount).
pub(crate) struct DeclaredRobot {
    pub name: ast::Ident,
    pub robot: Option<Robot>,
    pub base_position: [f64; 3],
}

/// The names of the built-in worlds.
const WORLDS: &[&str] = &["hopper"];

const GROUNDS: &[&str] = &["none", "floor", "trampoline"];

/// Whether `owner.field` is a key of the world block's [`WORLD`] table, or of the
/// hopper's [`HOPPER`] (owners as the tables write them: `JOINT`, `ROOT`, `Lk`).
fn is_key(owner: &str, field: &str) -> bool {
    settings::find(WORLD, Some(owner), field)
        .or_else(|| settings::find(HOPPER, Some(owner), field))
        .is_some()
}

/// The fields the table gives `owner`.
fn fields(table: &'static [settings::Setting], owner: &str) -> Vec<&'static str> {
    settings::of(table, Some(owner))
        .map(|s| s.field())
        .collect()
}

/// The world being lowered: the hopper's parameters, or any robot as data.
enum Subject {
    Hopper(Box<HopperWorld>),
    Robot {
        robot: Robot,
        base_position: [f64; 3],
    },
}

/// One joint setting, applied to the robot once it is built.
enum JointEdit {
    Range(f64, f64),
    Stiffness(f64),
    Damping(f64),
    Armature(f64),
    Friction(f64),
    Q0(f64),
}

/// Every world key of `names`' robot, for "did you mean".
fn world_keys(names: &Names, hopper: bool) -> Vec<String> {
    let mut v: Vec<String> = settings::of(WORLD, None)
        .map(|s| s.key.to_string())
        .collect();
    if hopper {
        v.extend(settings::of(HOPPER, None).map(|s| s.key.to_string()));
    }
    for owner in ["trampoline", "floor"] {
        v.extend(settings::of(WORLD, Some(owner)).map(|s| s.key.to_string()));
    }
    for j in &names.joints {
        for k in fields(WORLD, "JOINT") {
            v.push(format!("{}.{k}", j.name));
        }
    }
    if hopper {
        for l in &names.links {
            for k in fields(HOPPER, "Lk") {
                v.push(format!("{}.{k}", l.name));
            }
        }
    }
    if let Some(root) = names.links.first() {
        v.extend(
            fields(WORLD, "ROOT")
                .iter()
                .map(|k| format!("{}.{k}", root.name)),
        );
    }
    v
}

/// Fill a [`World`] from the file's world block (the default world if there is none),
/// with the state names of the robot it runs.
pub(crate) fn lower_world(
    blocks: &[&ast::WorldBlock],
    robots: &[DeclaredRobot],
    diagnostics: &mut Vec<Diagnostic>,
) -> (World, Names, Variation) {
    let Some(block) = blocks.first() else {
        return (
            World::default(),
            Names::hopper().clone(),
            Variation::default(),
        );
    };
    duplicate_worlds(blocks, diagnostics);
    let name = block.name.name.as_str();
    let mut subject = match robots.iter().find(|r| r.name.name == name) {
        // A robot with errors: nothing of the world can be checked against it, and
        // every name error would be a cascade.
        Some(DeclaredRobot { robot: None, .. }) => {
            return (World::default(), Names::unknown(name), Variation::default());
        }
        Some(DeclaredRobot {
            robot: Some(robot),
            base_position,
            ..
        }) => Subject::Robot {
            robot: robot.clone(),
            base_position: *base_position,
        },
        None => {
            if !WORLDS.contains(&name) {
                let declared: Vec<&str> = robots.iter().map(|r| r.name.name.as_str()).collect();
                let help = if declared.is_empty() {
                    suggest::help(
                        name,
                        WORLDS.iter().copied(),
                        Otherwise::List("the built-in world is"),
                    )
                } else {
                    suggest::help(
                        name,
                        WORLDS.iter().copied().chain(declared),
                        Otherwise::List(
                            "the worlds are the built-in `hopper` and the robots this file declares:",
                        ),
                    )
                };
                diagnostics.push(
                    UnknownWorld {
                        name: name.to_string(),
                        span: block.name.span,
                        suggestion: help,
                    }
                    .into(),
                );
                // Which robot runs is not known: its settings, joints and state names
                // are not checked against the hopper's (one mistake, one message).
                return (World::default(), Names::unknown(name), Variation::default());
            }
            Subject::Hopper(Box::default())
        }
    };
    let names = match &subject {
        Subject::Hopper(_) => Names::hopper().clone(),
        Subject::Robot { robot, .. } => Names::of(robot),
    };
    let hopper = matches!(subject, Subject::Hopper(_));
    let mut settings = Settings::default();
    let mut edits: Vec<(usize, JointEdit)> = Vec::new();
    let mut seen: HashMap<String, Span> = HashMap::new();
    let keys = world_keys(&names, hopper);
    let mut params = Vec::new();
    // World values are constants: they never create parameters, so the vector stays empty.
    let mut lw = Lowerer::new(diagnostics, &mut params, settings.gravity, &names);
    // `g` in later values means the gravity set here, so read `gravity` first.
    let mut entries: Vec<&ast::WorldEntry> = block.entries.iter().collect();
    entries.sort_by_key(|e| e.key_text() != "gravity");
    for entry in entries {
        let key = entry.key_text();
        let key_span = entry.key_span();
        if !lw.first_setting(&mut seen, &key, key_span) {
            continue;
        }
        let parts: Vec<&str> = entry.key.iter().map(|i| i.name.as_str()).collect();
        let value = Value { entry, key: &key };
        match parts.as_slice() {
            ["dt"] => set(
                &mut settings.dt,
                value.number(&mut lw, settings::need(WORLD, None, "dt")),
            ),
            ["duration"] => set(
                &mut settings.duration,
                value.number(&mut lw, settings::need(WORLD, None, "duration")),
            ),
            ["gravity"] => {
                if let Some(x) = value.number(&mut lw, settings::need(WORLD, None, "gravity")) {
                    settings.gravity = x;
                    lw.gravity = x;
                }
            }
            ["drop_height"] if hopper => {
                let need = settings::need(HOPPER, None, "drop_height");
                if let (Some(x), Subject::Hopper(h)) = (value.number(&mut lw, need), &mut subject) {
                    h.drop_height = x;
                }
            }
            ["trampoline"] if hopper => match &entry.value {
                WorldValue::Off(_) => settings.ground = Some(GroundKind::None),
                WorldValue::Expr(e) => value.bad(
                    &mut lw,
                    TrampolineTakesOff {
                        span: e.span,
                        range: false,
                    },
                ),
                WorldValue::Range(_, _, s) => value.bad(
                    &mut lw,
                    TrampolineTakesOff {
                        span: *s,
                        range: true,
                    },
                ),
                // Only a spread: [`super::vary`] says what is wrong with it.
                WorldValue::Unset(_) => {}
            },
            ["ground"] => {
                if let Some(w) = value.word(&mut lw, GROUNDS, "`none`, `floor` or `trampoline`") {
                    settings.ground = Some(match w {
                        "none" => GroundKind::None,
                        "floor" => GroundKind::Floor,
                        _ => GroundKind::Trampoline,
                    });
                }
            }
            ["base"] => {
                if let Some(w) =
                    value.word(&mut lw, &["floating", "fixed"], "`floating` or `fixed`")
                {
                    let massless_root = match &subject {
                        Subject::Robot { robot, .. } => robot
                            .links
                            .first()
                            .filter(|l| l.mass == egc_urdf::MOUNT_MASS)
                            .map(|l| l.name.clone()),
                        Subject::Hopper(_) => None,
                    };
                    match massless_root {
                        Some(root) if w == "floating" => value.bad(
                            &mut lw,
                            MasslessRootFloats {
                                root,
                                span: entry.span,
                            },
                        ),
                        _ => {
                            settings.base = Some(if w == "fixed" {
                                Base::Fixed
                            } else {
                                Base::Floating
                            })
                        }
                    }
                }
            }
            ["trampoline", field] if is_key("trampoline", field) => {
                let need = settings::need(WORLD, Some("trampoline"), field);
                if let Some(x) = value.number(&mut lw, need) {
                    let t = &mut settings.trampoline;
                    match *field {
                        "mass" => t.mass = x,
                        "stiffness" => t.stiffness = x,
                        "damping" => t.damping = x,
                        "depth_stiffness" => t.depth_stiffness = x,
                        _ => t.depth_damping = x,
                    }
                }
            }
            ["floor", field] if is_key("floor", field) => {
                let need = settings::need(WORLD, Some("floor"), field);
                if let Some(x) = value.number(&mut lw, need) {
                    let f = &mut settings.floor;
                    match *field {
                        "stiffness" => f.stiffness = x,
                        "damping" => f.damping = x,
                        "friction" => f.friction = x,
                        _ => f.slip_speed = x,
                    }
                }
            }
            [joint, field] if joint_index(&subject, joint).is_some() && is_key("JOINT", field) => {
                let j = joint_index(&subject, joint).unwrap_or(0);
                if *field == "range" {
                    if let Some((a, b)) = value.range(&mut lw) {
                        edits.push((j, JointEdit::Range(a, b)));
                    }
                } else {
                    let need = settings::need(WORLD, Some("JOINT"), field);
                    if let Some(x) = value.number(&mut lw, need) {
                        edits.push((
                            j,
                            match *field {
                                "stiffness" => JointEdit::Stiffness(x),
                                "damping" => JointEdit::Damping(x),
                                "armature" => JointEdit::Armature(x),
                                "friction" => JointEdit::Friction(x),
                                _ => JointEdit::Q0(x),
                            },
                        ));
                    }
                }
            }
            [link, field] if hopper && names.link(link).is_some() && is_key("Lk", field) => {
                let l = names.link(link).map_or(0, |l| l as usize);
                let need = settings::need(HOPPER, Some("Lk"), field);
                if let (Some(x), Subject::Hopper(h)) = (value.number(&mut lw, need), &mut subject) {
                    let lp = &mut h.robot.links[l];
                    match *field {
                        "mass" => lp.mass = x,
                        "length" => lp.length = x,
                        _ => lp.diameter = x,
                    }
                }
            }
            [root, field] if names.link(root) == Some(0) && is_key("ROOT", field) => {
                if let Some(x) = value.number(&mut lw, settings::need(WORLD, Some("ROOT"), field)) {
                    let axis = match *field {
                        "x0" => 0,
                        "y0" => 1,
                        _ => 2,
                    };
                    settings.base_position[axis] = Some(x);
                }
            }
            // A robot's link masses are its own block's, but they may vary.
            [link, "mass"]
                if !hopper
                    && names.link(link).is_some()
                    && matches!(entry.value, WorldValue::Unset(_)) => {}
            _ => {
                let (message, help) = unknown_key(&parts, &key, &names, hopper, &keys);
                lw.diagnostics.push(
                    UnknownWorldSetting {
                        message,
                        help,
                        span: key_span,
                    }
                    .into(),
                );
            }
        }
    }
    // How many steps a run takes, as the simulator will count them: none, or too many
    // to finish, is a mistake in `dt` or `duration`.
    if let Err(SimError::InvalidWorld(why)) = sim::steps_of(settings.dt, settings.duration) {
        let span = seen
            .get("dt")
            .or_else(|| seen.get("duration"))
            .copied()
            .unwrap_or(block.name.span);
        let help = if settings.dt > settings.duration {
            "make `dt` a small fraction of `duration` (the default `dt` is 0.001 s)"
        } else {
            "take a larger `dt` (the default is 0.001 s) or a shorter `duration`"
        };
        lw.diagnostics.push(
            BadStepCount {
                why: why.to_string(),
                span,
                hint: help,
            }
            .into(),
        );
    }
    let world = settings.finish(subject, edits);
    starts_clear(&world, &seen, block, lw.diagnostics);
    ground_keys_fit(&world, &seen, lw.diagnostics);
    let variation = super::vary::lower_spreads(block, &world, &names, hopper, &mut lw);
    (world, names, variation)
}

/// `trampoline.*` settings in a world whose ground is not a trampoline (and `floor.*`
/// where it is not a floor) would change nothing: refused where they are written.
fn ground_keys_fit(world: &World, seen: &HashMap<String, Span>, diagnostics: &mut Vec<Diagnostic>) {
    let ground = match world.ground {
        sim::Ground::None => "no ground (`ground = none`, or `trampoline = off`)",
        sim::Ground::Trampoline(_) => "the trampoline",
        sim::Ground::Floor(_) => "the floor",
    };
    let mut stray: Vec<(&String, &Span)> = seen
        .iter()
        .filter(|(k, _)| match world.ground {
            sim::Ground::Trampoline(_) => k.starts_with("floor."),
            sim::Ground::Floor(_) => k.starts_with("trampoline."),
            sim::Ground::None => k.starts_with("floor.") || k.starts_with("trampoline."),
        })
        .collect();
    stray.sort_by_key(|(_, s)| s.start);
    for (key, span) in stray {
        let owner = key.split('.').next().unwrap_or("");
        diagnostics.push(
            StrayGroundKey {
                key: key.clone(),
                owner: owner.to_string(),
                ground,
                span: *span,
            }
            .into(),
        );
    }
}

/// A robot placed (by `drop_height` or its root's `z0`) with part of it below the ground's
/// surface would be flung out of it at the first step: refused at the setting.
fn starts_clear(
    world: &World,
    seen: &HashMap<String, Span>,
    block: &ast::WorldBlock,
    diagnostics: &mut Vec<Diagnostic>,
) {
    if matches!(world.ground, sim::Ground::None) {
        return;
    }
    // The settings that place the robot, as accepted: the hopper's drop, or the root's
    // `z0` (another link's, refused already, places nothing).
    let root_z0 = world.robot.links.first().map(|l| format!("{}.z0", l.name));
    let placed = seen
        .iter()
        .filter(|(k, _)| *k == "drop_height" || Some(*k) == root_z0.as_ref())
        .min_by_key(|(_, s)| s.start);
    let clearance = sim::initial_observation(world).get(sim::Signal::Clearance);
    // A hair below (the default posture's rounding) is contact, not a mistake.
    if clearance.is_finite() && clearance >= -1e-9 {
        return;
    }
    let how_far = if clearance.is_finite() {
        format!("{:.3} m", -clearance)
    } else {
        "an unknown depth".to_string()
    };
    let Some((key, span)) = placed else {
        // Nothing places a floating robot of the file's own: its root starts where the
        // robot block puts it (z = 0 unless its URDF mounts it), inside the ground. Unless
        // a setting of this block was refused: it may be the misspelt `z0` (`torso.zz`),
        // and its error is the one message.
        let refused = diagnostics.iter().any(|d| {
            d.is_error()
                && [
                    egc_diag::codes::UNKNOWN_WORLD_KEY,
                    egc_diag::codes::BAD_WORLD_VALUE,
                ]
                .contains(&d.code)
                && block.span.start <= d.primary_span().start
                && d.primary_span().end <= block.span.end
        });
        if world.robot.base == Base::Floating
            && !refused
            && let Some(z0) = root_z0
        {
            let at = world.base_position[2];
            diagnostics.push(
                StartsInGround {
                    how_far,
                    span: block.name.span,
                    z0,
                    raise_to: super::fmt_num(((at - clearance) * 1000.0).ceil() / 1000.0),
                    at: super::fmt_num(at),
                }
                .into(),
            );
        }
        return;
    };
    diagnostics.push(
        PlacedInGround {
            key: key.clone(),
            how_far,
            span: *span,
        }
        .into(),
    );
}

/// What the block sets besides the robot itself.
struct Settings {
    dt: f64,
    duration: f64,
    gravity: f64,
    /// `None`: the robot's default ground.
    ground: Option<GroundKind>,
    base: Option<Base>,
    trampoline: Trampoline,
    floor: Floor,
    base_position: [Option<f64>; 3],
}

#[derive(Clone, Copy)]
enum GroundKind {
    None,
    Floor,
    Trampoline,
}

impl Default for Settings {
    fn default() -> Self {
        let h = HopperWorld::default();
        Settings {
            dt: h.dt,
            duration: h.duration,
            gravity: h.gravity,
            ground: None,
            base: None,
            trampoline: Trampoline::default(),
            floor: Floor::default(),
            base_position: [None; 3],
        }
    }
}

impl Settings {
    fn finish(self, subject: Subject, edits: Vec<(usize, JointEdit)>) -> World {
        let (mut robot, position, default_ground) = match subject {
            Subject::Hopper(mut h) => {
                h.dt = self.dt;
                h.duration = self.duration;
                h.gravity = self.gravity;
                h.trampoline = Some(self.trampoline);
                let w = h.world();
                // The shipped `robot hopper { ... }` is the hopper, unless the block
                // changes the thesis' cylinders (a test holds the two equal).
                let robot = match super::robot::builtin("hopper") {
                    Some(shipped) if h.robot.links == sim::Hopper::default().links => {
                        shipped.clone()
                    }
                    _ => Arc::unwrap_or_clone(w.robot),
                };
                (robot, w.base_position, GroundKind::Trampoline)
            }
            Subject::Robot {
                robot,
                base_position,
            } => {
                let ground = match self.base.unwrap_or(robot.base) {
                    Base::Fixed => GroundKind::None,
                    Base::Floating => GroundKind::Floor,
                };
                (robot, base_position, ground)
            }
        };
        for (j, edit) in edits {
            let joint = &mut robot.joints[j];
            match edit {
                JointEdit::Range(a, b) => joint.range = (a, b),
                JointEdit::Stiffness(x) => joint.stiffness = x,
                JointEdit::Damping(x) => joint.damping = x,
                JointEdit::Armature(x) => joint.armature = x,
                JointEdit::Friction(x) => joint.friction = x,
                JointEdit::Q0(x) => joint.q0 = Some(x),
            }
        }
        if let Some(base) = self.base {
            robot.base = base;
        }
        let mut base_position = position;
        for (p, set) in base_position.iter_mut().zip(self.base_position) {
            if let Some(x) = set {
                *p = x;
            }
        }
        World {
            robot: Arc::new(robot),
            ground: match self.ground.unwrap_or(default_ground) {
                GroundKind::None => Ground::None,
                GroundKind::Floor => Ground::Floor(self.floor),
                GroundKind::Trampoline => Ground::Trampoline(self.trampoline),
            },
            gravity: self.gravity,
            base_position,
            dt: self.dt,
            duration: self.duration,
            mujoco: None,
        }
    }
}

/// The index in the robot's `joints` of the joint called `name` (fixed ones included:
/// they have a range and the rest as well, if nothing to move).
fn joint_index(subject: &Subject, name: &str) -> Option<usize> {
    match subject {
        Subject::Hopper(_) => Names::hopper().joint(name).map(|j| j as usize - 1),
        Subject::Robot { robot, .. } => robot.joint(name),
    }
}

fn set(slot: &mut f64, x: Option<f64>) {
    if let Some(x) = x {
        *slot = x;
    }
}

/// One entry's value, read as the key needs it.
struct Value<'a> {
    entry: &'a ast::WorldEntry,
    key: &'a str,
}

impl Value<'_> {
    fn bad(&self, lw: &mut Lowerer, problem: impl Into<Diagnostic>) {
        lw.diagnostics.push(problem.into());
    }

    /// A plain number, checked against `need`.
    fn number(&self, lw: &mut Lowerer, need: Need) -> Option<f64> {
        let key = self.key;
        match &self.entry.value {
            WorldValue::Expr(e) => {
                let x = lw.constant(e, "a world setting")?;
                if need.holds(x) {
                    Some(x)
                } else {
                    self.bad(
                        lw,
                        WrongNumber {
                            key: key.to_string(),
                            need: need.text(),
                            value: egc_sim::compact(x),
                            span: e.span,
                        },
                    );
                    None
                }
            }
            WorldValue::Range(_, _, span) => {
                self.bad(
                    lw,
                    NumberNotRange {
                        key: key.to_string(),
                        span: *span,
                    },
                );
                None
            }
            WorldValue::Off(span) => {
                self.bad(
                    lw,
                    CannotBeOff {
                        key: key.to_string(),
                        span: *span,
                        hint: "only `trampoline` can be `off`",
                    },
                );
                None
            }
            // Only a spread: the world keeps its own value.
            WorldValue::Unset(_) => None,
        }
    }

    /// `[lo, hi]` with lo <= hi, both finite.
    fn range(&self, lw: &mut Lowerer) -> Option<(f64, f64)> {
        let key = self.key;
        match &self.entry.value {
            WorldValue::Range(lo, hi, span) => {
                let a = lw.constant(lo, "a world setting");
                let b = lw.constant(hi, "a world setting");
                let (a, b) = (a?, b?);
                if a.is_finite() && b.is_finite() && a <= b {
                    Some((a, b))
                } else {
                    self.bad(
                        lw,
                        BadWorldRange {
                            key: key.to_string(),
                            lo: a,
                            hi: b,
                            span: *span,
                        },
                    );
                    None
                }
            }
            WorldValue::Expr(e) => {
                self.bad(
                    lw,
                    RangeNotNumber {
                        key: key.to_string(),
                        span: e.span,
                    },
                );
                None
            }
            WorldValue::Off(s) => {
                self.bad(
                    lw,
                    CannotBeOff {
                        key: key.to_string(),
                        span: *s,
                        hint: "write `[lo, hi]` in radians",
                    },
                );
                None
            }
            WorldValue::Unset(_) => None,
        }
    }

    /// One of `words`.
    fn word<'w>(&self, lw: &mut Lowerer, words: &[&'w str], say: &str) -> Option<&'w str> {
        let (written, span) = match &self.entry.value {
            WorldValue::Expr(e) => match &e.kind {
                ExprKind::Name(p) if p.len() == 1 => (Some(p[0].name.as_str()), e.span),
                _ => (None, e.span),
            },
            WorldValue::Range(_, _, s) | WorldValue::Off(s) => (None, *s),
            WorldValue::Unset(_) => return None,
        };
        if let Some(w) = written.and_then(|w| words.iter().find(|x| **x == w)) {
            return Some(w);
        }
        let suggestion = written
            .map(|w| suggest::help(w, words.iter().copied(), Otherwise::List("it is one of")));
        self.bad(
            lw,
            NotAWord {
                key: self.key.to_string(),
                say: say.to_string(),
                written: written.map(str::to_string),
                suggestion,
                span,
            },
        );
        None
    }
}

/// The message and help for a key no arm takes.
fn unknown_key(
    parts: &[&str],
    key: &str,
    names: &Names,
    hopper: bool,
    keys: &[String],
) -> (String, String) {
    let first = parts.first().copied().unwrap_or("");
    if hopper && parts.len() == 2 {
        // The hopper's numbered names: `J4`, `L7` are near misses of its joints and links.
        if first.starts_with('J')
            && names.joint(first).is_none()
            && first[1..].parse::<usize>().is_ok()
        {
            return (
                format!("unknown joint `{first}`"),
                "the hopper's joints are `J1`, `J2`, `J3`".to_string(),
            );
        }
        if first.starts_with('L')
            && names.link(first).is_none()
            && first[1..].parse::<usize>().is_ok()
        {
            return (
                format!("unknown link `{first}`"),
                "the hopper's links are `L0`, `L1`, `L2`, `L3`".to_string(),
            );
        }
    }
    if !hopper
        && parts.len() == 2
        && names.link(first).is_some_and(|l| l > 0)
        && is_key("ROOT", parts[1])
    {
        let root = &names.links[0].name;
        return (
            format!("`{key}`: only the root link has a start position"),
            format!(
                "set `{root}.{}`: the other links follow from the joint angles",
                parts[1]
            ),
        );
    }
    if !hopper && let Some(root) = names.links.first() {
        // The hopper's own settings, written for another robot.
        let root = &root.name;
        let robot = names.robot_phrase();
        if matches!(key, "drop_height" | "trampoline") {
            return (
                format!("`{key}` is a setting of the hopper's world, not of {robot}'s"),
                if key == "drop_height" {
                    format!("set `{root}.z0`, the height the root link `{root}` starts at")
                } else {
                    "write `ground = none;` for free flight".to_string()
                },
            );
        }
        if parts.len() == 2 && names.link(first).is_some() && is_key("Lk", parts[1]) {
            return (
                format!("`{key}`: a link's `{}` is not a world setting", parts[1]),
                format!("set it on `link {first}` in {robot}'s block (`mass:`, `shape:`)"),
            );
        }
    }
    // A joint's setting on a joint the robot does not have: name the joints.
    if parts.len() == 2
        && names.joint(first).is_none()
        && names.link(first).is_none()
        && is_key("JOINT", parts[1])
        && !names.joints.is_empty()
    {
        let joints = names
            .joints
            .iter()
            .map(|j| format!("`{}`", j.name))
            .collect::<Vec<_>>()
            .join(", ");
        let near = suggest::closest(first, names.joints.iter().map(|j| j.name.as_str()));
        let help = match near {
            Some(j) => format!(
                "did you mean `{j}.{}`? ({}'s joints are {joints})",
                parts[1],
                names.robot_phrase()
            ),
            None => format!("{}'s joints are {joints}", names.robot_phrase()),
        };
        return (format!("unknown joint `{first}` in `{key}`"), help);
    }
    (
        format!("unknown world setting `{key}`"),
        suggest::help(
            key,
            keys.iter().map(String::as_str),
            Otherwise::Say("see the world's settings in the language reference".to_string()),
        ),
    )
}

/// The settings of a world that MuJoCo runs (`world NAME from "model.xml" { ... }`):
/// Gymnasium's conventions where the file asks for them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct MujocoSettings {
    /// MuJoCo steps per control step, ctrl held over them (Gymnasium's frame_skip).
    pub frame_skip: u32,
    /// Half-width of the uniform reset noise on qpos and qvel.
    pub reset_noise: f64,
    /// The seed the reset noise is drawn from (`egc simulate --seed` overrides it).
    pub seed: u64,
    /// Time limit of one run [s]; `None`: as many control steps as `steps` says, or
    /// Gymnasium's 1,000.
    pub duration: Option<f64>,
    /// Time limit as a number of control steps.
    pub steps: Option<u64>,
}

/// A whole number in [lo, hi], written as a number.
fn whole(value: &Value, lw: &mut Lowerer, lo: f64, hi: f64) -> Option<f64> {
    let x = value.number(lw, Need::Finite)?;
    if x.fract() == 0.0 && (lo..=hi).contains(&x) {
        Some(x)
    } else {
        let span = value.entry.span;
        value.bad(
            lw,
            NotWhole {
                key: value.key.to_string(),
                lo,
                hi,
                value: x,
                span,
            },
        );
        None
    }
}

/// Lower a MuJoCo world's block: its keys are [`MUJOCO`]'s, each at most once.
pub(crate) fn lower_mujoco_settings(
    block: &ast::WorldBlock,
    diagnostics: &mut Vec<Diagnostic>,
) -> MujocoSettings {
    let mut s = MujocoSettings {
        frame_skip: 1,
        reset_noise: 0.0,
        seed: 0,
        duration: None,
        steps: None,
    };
    let names = Names::unknown(&block.name.name);
    let mut params = Vec::new();
    let mut lw = Lowerer::new(
        diagnostics,
        &mut params,
        HopperWorld::default().gravity,
        &names,
    );
    let mut seen: HashMap<String, Span> = HashMap::new();
    for entry in &block.entries {
        let key = entry.key_text();
        let key_span = entry.key_span();
        if !lw.first_setting(&mut seen, &key, key_span) {
            continue;
        }
        if let Some(spread) = &entry.spread {
            // The model's own numbers are MuJoCo's; egc varies only its own worlds, and
            // a MuJoCo world's start is varied by `reset_noise`.
            lw.diagnostics.push(
                MujocoSpread {
                    key,
                    span: spread.span,
                }
                .into(),
            );
            continue;
        }
        let value = Value { entry, key: &key };
        match key.as_str() {
            "frame_skip" => {
                if let Some(x) = whole(&value, &mut lw, 1.0, 1e6) {
                    s.frame_skip = x as u32;
                }
            }
            "reset_noise" => {
                if let Some(x) = value.number(&mut lw, settings::need(MUJOCO, None, "reset_noise"))
                {
                    s.reset_noise = x;
                }
            }
            "seed" => {
                if let Some(x) = whole(&value, &mut lw, 0.0, 2f64.powi(53)) {
                    s.seed = x as u64;
                }
            }
            "duration" => {
                s.duration = value.number(&mut lw, settings::need(MUJOCO, None, "duration"))
            }
            "steps" => s.steps = whole(&value, &mut lw, 1.0, sim::MAX_STEPS).map(|x| x as u64),
            _ => {
                let help = suggest::help(
                    &key,
                    MUJOCO.iter().map(|s| s.key),
                    Otherwise::List("a MuJoCo world's settings are"),
                );
                lw.diagnostics.push(
                    UnknownMujocoSetting {
                        key,
                        span: key_span,
                        suggestion: help,
                    }
                    .into(),
                );
            }
        }
    }
    if let (Some(_), Some(span)) = (s.duration, seen.get("steps").filter(|_| s.steps.is_some())) {
        lw.diagnostics.push(StepsAndDuration { span: *span }.into());
    }
    s
}

/// More than one `world` block: the first one counts.
pub(crate) fn duplicate_worlds(blocks: &[&ast::WorldBlock], diagnostics: &mut Vec<Diagnostic>) {
    let Some(block) = blocks.first() else {
        return;
    };
    for extra in &blocks[1..] {
        diagnostics.push(
            DuplicateWorld {
                span: extra.name.span,
                first: block.name.span,
            }
            .into(),
        );
    }
}
