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
        Target::Function(f) => function_meaning(f).map(|m| format!("`{f}`: {m}")),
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
pub fn point_meaning(point: &str) -> Option<&'static str> {
    match point {
        "start" => Some("the pulse begins (torque 0)"),
        "peak" => Some("the torque reaches `peak`, `width_b` after `start`"),
        "end" => Some("the pulse ends (torque 0), `width_f` after `peak`"),
        _ => None,
    }
}

/// The arguments of a `bell`.
pub fn argument_meaning(arg: &str) -> Option<&'static str> {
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
pub fn function_meaning(f: &str) -> Option<&'static str> {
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
        "contact" => "`contact(L)`: link L touches the trampoline; `contact()`: any link does",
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
