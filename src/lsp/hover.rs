//! Hover: what a name means (a state name's meaning and unit, a node's kind and label, a
//! port's joint) and what a `learn` tunes.

use lsp_types::{Hover, HoverContents, MarkupContent, MarkupKind};

use super::analysis::{Document, NodeKind, Target};

/// The hover text at a byte offset, if the offset is on something with a meaning.
pub fn hover(doc: &Document, offset: usize) -> Option<Hover> {
    let (span, target) = doc.target_at(offset)?;
    let value = describe(doc, &target)?;
    Some(Hover {
        contents: HoverContents::Markup(MarkupContent {
            kind: MarkupKind::Markdown,
            value,
        }),
        range: Some(doc.lines.range(&doc.text, span)),
    })
}

/// The Markdown text for a target.
pub fn describe(doc: &Document, target: &Target) -> Option<String> {
    match target {
        Target::Node(n) => describe_node(doc, n),
        Target::Point(n, p) => {
            let what = point_meaning(p).unwrap_or("not a point of a `bell`");
            let node = describe_node(doc, n).unwrap_or_else(|| format!("unknown node `{n}`"));
            Some(format!("point `{p}` of `{n}`: {what}\n\n{node}"))
        }
        Target::Port(p) => {
            let decl = doc.ports.get(p)?;
            let joint = &decl.joint.name;
            let names = &doc.names;
            Some(match (names.joint(joint), names.role(joint)) {
                (Some(_), Some(role)) => format!("port `{p}` -> joint `{joint}` ({role})"),
                (Some(_), None) => format!("port `{p}` -> joint `{joint}`"),
                (None, _) => format!(
                    "port `{p}` -> `{joint}` (not a joint of {})",
                    names.robot_phrase()
                ),
            })
        }
        Target::Name(n) => describe_name(doc, n),
        Target::Link(l) => {
            doc.names.link(l)?;
            Some(match doc.names.role(l) {
                Some(role) => format!("link `{l}` ({role})"),
                None => format!("link `{l}`"),
            })
        }
        Target::Primitive(p) => match p.as_str() {
            "bell" => Some(
                "primitive `bell`: one bell-shaped torque pulse, points `start`, `peak`, `end`; \
                 arguments `width_b` (start -> peak [s]), `width_f` (peak -> end [s]), `peak` \
                 (torque at the peak [Nm])"
                    .to_string(),
            ),
            "servo" => Some(
                "primitive `servo`: a PD servo between its points `start` and `end`, the \
                 torque `kp * (target - state) - kd * rate` held within `limit`; arguments \
                 `width` (start -> end [s]), `target`, `kp`, `kd`, `limit` (fixed when it \
                 starts) and `state`, `rate` (read at every instant)"
                    .to_string(),
            ),
            _ => None,
        },
        Target::Argument(a) => argument_meaning(a).map(|m| format!("`{a}`: {m}")),
        Target::Function(f) if f == "contact" => Some(format!(
            "`contact(L)`: link L touches {}; `contact()`: any link does",
            ground_phrase(doc)
        )),
        Target::Function(f) => function_meaning(f).map(|m| format!("`{f}`: {m}")),
        Target::Joint(n) => describe_part(doc, n),
        Target::WorldKey(k) => describe_world_key(doc, k),
        Target::Robot(r) => {
            let links = doc.names.links.len();
            let joints = doc.names.joints.len();
            Some(if doc.names.robot == *r && !doc.names.unknown {
                format!(
                    "robot `{r}`: {links} link{}, {joints} moving joint{}; the world `{r}` runs it on {}",
                    if links == 1 { "" } else { "s" },
                    if joints == 1 { "" } else { "s" },
                    ground_phrase(doc)
                )
            } else {
                format!("robot `{r}`: `world {r} {{ ... }}` runs it")
            })
        }
        Target::LearnBlock => Some(
            "`learn { ... }`: how `egc learn` tunes the file's `learn` values: `optimizer`, \
             `runs`, `evaluations` or `generations`, `seed`, and the optimiser's settings \
             (command-line flags override them)"
                .to_string(),
        ),
        Target::Learn {
            param,
            init,
            lo,
            hi,
        } => {
            let (init, lo, hi) = (
                doc.value_text(*init),
                doc.value_text(*lo),
                doc.value_text(*hi),
            );
            let bounds = format!("init `{init}`, range [`{lo}`, `{hi}`]");
            Some(match param {
                Some(p) => format!("learn parameter `{p}`\n\n{bounds}"),
                None => format!("`learn` where no parameter may stand\n\n{bounds}"),
            })
        }
    }
}

/// What the robot meets, as hover says it.
fn ground_phrase(doc: &Document) -> &'static str {
    match doc.ground {
        "floor" => "the floor",
        "trampoline" => "the trampoline",
        _ => "nothing (the world has no ground)",
    }
}

/// A link or joint of the file's robot.
fn describe_part(doc: &Document, name: &str) -> Option<String> {
    let names = &doc.names;
    let role = names
        .role(name)
        .map_or(String::new(), |r| format!(" ({r})"));
    let robot = names.robot_phrase();
    if names.joint(name).is_some() {
        Some(format!(
            "joint `{name}`{role} of {robot}: `{name}.q` [rad or m], `{name}.dq`, `{name}.u`; a port drives it"
        ))
    } else if names.link(name).is_some() {
        Some(format!(
            "link `{name}`{role} of {robot}: `{name}.x` .. `{name}.R33`, `contact({name})`"
        ))
    } else if doc.parts.contains_key(name) {
        Some(format!(
            "`{name}`: a fixed joint of {robot} (it welds two links; no state names)"
        ))
    } else {
        None
    }
}

/// A `world` block's setting, as the settings table says it.
fn describe_world_key(doc: &Document, key: &str) -> Option<String> {
    use crate::check::settings::{self, HOPPER, WORLD};
    let hopper = doc.names == *crate::sim::names::Names::hopper();
    let (owner, field) = match key.split_once('.') {
        Some((o, f)) => (Some(o), f),
        None => (None, key),
    };
    // The table's owner for this key's: the robot's joints are JOINT, its root link
    // ROOT, the hopper's links Lk.
    let table_owner = owner.map(|o| match o {
        "floor" | "trampoline" => o,
        _ if doc.names.link(o) == Some(0)
            && settings::find(WORLD, Some("ROOT"), field).is_some() =>
        {
            "ROOT"
        }
        _ if hopper && doc.names.link(o).is_some() => "Lk",
        // A joint, or a part of the file's robot block (whose robot may not be built).
        _ if doc.names.joint(o).is_some() || doc.parts.contains_key(o) => "JOINT",
        _ => o,
    });
    let s = settings::find(WORLD, table_owner, field)
        .or_else(|| settings::find(HOPPER, table_owner, field).filter(|_| hopper))?;
    let whose = match (owner, table_owner) {
        (Some(o), Some("JOINT")) => format!("joint `{o}`'s "),
        (Some(o), Some("ROOT")) => format!("the root link `{o}`: "),
        (Some(o), Some("Lk")) => format!("the hopper's link `{o}`: "),
        _ => String::new(),
    };
    Some(format!("world setting `{key}`: {whose}{}", s.summary()))
}

fn describe_node(doc: &Document, name: &str) -> Option<String> {
    let d = doc.nodes.get(name)?;
    let label = d
        .label
        .as_ref()
        .map_or(String::new(), |l| format!(" \"{l}\""));
    let when = d
        .condition
        .map_or(String::new(), |c| format!("\n\nwhen `{}`", doc.slice(c)));
    // The loops whose lap this event is on, with what the checker proved of them.
    let laps: String = doc
        .loops
        .iter()
        .filter(|l| l.cycle.iter().any(|e| e == name))
        .map(|l| format!("\n\n{}", l.describe()))
        .collect();
    Some(match d.kind {
        NodeKind::Start => format!("start node `{name}`{label}: occurs at t = 0"),
        NodeKind::Event => format!("event `{name}`{label}{when}{laps}"),
        NodeKind::End => {
            format!("end node `{name}`{label}: reaching it finishes the graph{when}{laps}")
        }
        NodeKind::Control => {
            let port = d.port.as_ref().map_or("?", |p| p.name.as_str());
            let joint = doc
                .ports
                .get(port)
                .map_or(String::new(), |p| format!(" (joint `{}`)", p.joint.name));
            let primitive = d.primitive.as_ref().map_or("?", |p| p.name.as_str());
            format!("control node `{name}`{label} on port `{port}`{joint}, `{primitive}`")
        }
    })
}

fn describe_name(doc: &Document, name: &str) -> Option<String> {
    match name {
        "pi" => Some("`pi`: the constant π = 3.14159…".into()),
        "g" => Some(
            "`g`: gravitational acceleration of the world [m/s^2] (9.8 unless the world sets `gravity`)"
                .into(),
        ),
        _ => {
            let (meaning, unit) = doc.names.describe(name)?;
            Some(format!("`{name}`: {meaning} [{unit}]"))
        }
    }
}

/// The points of a `bell` (thesis 3.2: a C-node's points); a `servo` has `start` and
/// `end`.
pub(crate) fn point_meaning(point: &str) -> Option<&'static str> {
    match point {
        "start" => Some("the pulse begins (torque 0)"),
        "peak" => Some("the torque reaches `peak`, `width_b` after `start`"),
        "end" => Some("the pulse ends (torque 0), `width_f` after `peak`"),
        _ => None,
    }
}

/// The arguments of a `bell`.
pub(crate) fn argument_meaning(arg: &str) -> Option<&'static str> {
    match arg {
        "width_b" => Some("time from `start` to `peak` [s]"),
        "width_f" => Some("time from `peak` to `end` [s]"),
        "peak" => Some("torque at the peak [Nm]"),
        "width" => Some("time from `start` to `end` of a `servo` [s]"),
        "target" => Some("the value a `servo` drives `state` toward, fixed when it starts"),
        "kp" => Some("a `servo`'s stiffness: torque per unit of `target - state`"),
        "kd" => Some("a `servo`'s damping: torque per unit of `rate`"),
        "limit" => Some("the most torque a `servo` gives, either way [Nm]"),
        "state" => Some("what a `servo` reads at every instant (a state name or expression)"),
        "rate" => Some("the rate of a `servo`'s `state`, read at every instant (damped by `kd`)"),
        _ => None,
    }
}

/// The built-in functions.
pub(crate) fn function_meaning(f: &str) -> Option<&'static str> {
    Some(match f {
        "sqrt" => "square root",
        "abs" => "absolute value",
        "sin" => "sine (radians)",
        "cos" => "cosine (radians)",
        "tan" => "tangent (radians)",
        "exp" => "exponential",
        "ln" => "natural logarithm",
        "min" => "the smallest argument",
        "max" => "the largest argument",
        "clamp" => "`clamp(x, lo, hi)`: x kept inside [lo, hi]",
        "norm" => "Euclidean norm of the arguments",
        "contact" => "`contact(L)`: link L touches the ground; `contact()`: any link does",
        "ever" => "`ever(c)`: c held at some instant of the run so far (from t = 0 to now)",
        "always" => "`always(c)`: c held at every instant of the run so far (from t = 0 to now)",
        "max_ever" => {
            "`max_ever(x)`: the largest value x had in the run so far (from t = 0 to now)"
        }
        "min_ever" => {
            "`min_ever(x)`: the smallest value x had in the run so far (from t = 0 to now)"
        }
        "if" => "`if(c, a, b)`: the number a where the condition c holds, else b",
        "integral" => {
            "`integral(x)`: the integral of x over the run so far (from t = 0 to now), [unit of x] s"
        }
        "count" => "`count(E)`: how many times the event E has occurred so far",
        _ => return None,
    })
}
