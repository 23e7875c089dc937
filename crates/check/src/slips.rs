//! Slips that check clean but cannot be meant, warned with their likely fix:
//! - a joint that starts outside its range (EG204);
//! - a revolute joint's range or initial angle of more than a turn, as degrees written
//!   for radians give (EG205);
//! - a file that learns but has nothing to maximise (EG207);
//! - `tramp.z` or `tramp.vz` read in a world without a trampoline, where they are 0
//!   at every instant (EG208).
//!
//! A width longer than the run (EG206) is warned where it is lowered
//! ([`super::lower`]).

use std::collections::HashMap;
use std::f64::consts::TAU;

use egc_diag::problems::slips::{
    NoTrampolineToRead, NothingToMaximize, RangeInDegrees, StartInDegrees, StartOutsideRange,
};
use egc_sim::robot::JointKind;
use egc_syntax::ast::{self, Item, Span};

use egc_diag::Diagnostic;

use super::{Analysis, fmt_num};

/// Where a joint's `q0` and `range` are written, by joint name: the world block's
/// setting over the robot block's property.
#[derive(Default)]
struct Written {
    q0: HashMap<String, Span>,
    range: HashMap<String, Span>,
}

impl Written {
    fn of(file: &ast::File, robot: &str) -> Written {
        let mut w = Written::default();
        for item in &file.items {
            if let Item::Robot(r) = item
                && r.name.name == robot
                && let ast::RobotBody::Block(entries) = &r.body
            {
                for entry in entries {
                    if let ast::RobotEntry::Joint(j) = entry {
                        for p in &j.properties {
                            let slot = match p.name.name.as_str() {
                                "q0" => &mut w.q0,
                                "range" => &mut w.range,
                                _ => continue,
                            };
                            slot.insert(j.name.name.clone(), p.value.span());
                        }
                    }
                }
            }
        }
        if let Some(block) = file.items.iter().find_map(|i| match i {
            Item::World(b) if b.name.name == robot => Some(b),
            _ => None,
        }) {
            for e in &block.entries {
                if let [joint, field] = e.key.as_slice() {
                    let slot = match field.name.as_str() {
                        "q0" => &mut w.q0,
                        "range" => &mut w.range,
                        _ => continue,
                    };
                    slot.insert(joint.name.clone(), e.span);
                }
            }
        }
        w
    }
}

/// `x` rad in degrees, if it reads as a count of degrees (more than a turn, at most two).
fn as_degrees(x: f64) -> Option<f64> {
    (x.abs() > TAU && x.abs() <= 720.0).then(|| x.to_radians())
}

/// EG204, EG205, EG207 and EG208.
pub(super) fn check_slips(a: &Analysis, file: &ast::File, sink: &mut Vec<Diagnostic>) {
    check_nothing_to_maximize(a, file, sink);
    let (world, names) = (&a.setting.world, &a.setting.names);
    if names.unknown || world.mujoco.is_some() {
        return;
    }
    if world.trampoline().is_none() {
        check_no_trampoline_to_read(a, file, sink);
    }
    let robot = world.robot.clone();
    let written = Written::of(file, &names.robot);
    let mut found = Vec::new();
    for joint in robot.joints.iter().filter(|j| j.moves()) {
        let name = &joint.name;
        let revolute = joint.kind == JointKind::Revolute;
        let (lo, hi) = joint.range;
        let q0_span = written.q0.get(name).copied();
        let range_span = written.range.get(name).copied();
        let bounded = lo.is_finite() && hi.is_finite();
        let range_text = format!("[{}, {}]", fmt_num(lo), fmt_num(hi));
        let range_in_degrees = revolute
            && bounded
            && (hi - lo > TAU || lo.abs() > TAU || hi.abs() > TAU)
            && lo.abs() <= 720.0
            && hi.abs() <= 720.0;
        if range_in_degrees && let Some(span) = range_span {
            found.push(
                RangeInDegrees {
                    joint: name.to_string(),
                    range: range_text.clone(),
                    lo: fmt_num((lo.to_radians() * 1e3).round() / 1e3),
                    hi: fmt_num((hi.to_radians() * 1e3).round() / 1e3),
                    span,
                }
                .into(),
            );
        }
        let Some(q0) = joint.q0 else { continue };
        let Some(span) = q0_span.or(range_span) else {
            continue;
        };
        let degrees = if revolute { as_degrees(q0) } else { None };
        let unit = if joint.kind == JointKind::Prismatic {
            "m"
        } else {
            "rad"
        };
        if bounded && !(lo..=hi).contains(&q0) && !range_in_degrees {
            let help = match degrees {
                Some(r) => format!(
                    "angles are in radians: {}° is `{}`",
                    fmt_num(q0),
                    fmt_num((r * 1e3).round() / 1e3)
                ),
                None => format!(
                    "start it inside the range (`{name}.q0 = {};`), or widen the range",
                    fmt_num(q0.clamp(lo, hi))
                ),
            };
            found.push(
                StartOutsideRange {
                    joint: name.to_string(),
                    start: fmt_num(q0),
                    unit,
                    range: range_text.clone(),
                    span,
                    help,
                }
                .into(),
            );
        } else if let Some(r) = degrees
            && !range_in_degrees
        {
            found.push(
                StartInDegrees {
                    joint: name.to_string(),
                    start: fmt_num(q0),
                    radians: fmt_num((r * 1e3).round() / 1e3),
                    span,
                }
                .into(),
            );
        }
    }
    sink.extend(found);
}

/// EG208: every `tramp.z` and `tramp.vz` of the file's expressions, in a world
/// whose robot meets no trampoline.
fn check_no_trampoline_to_read(a: &Analysis, file: &ast::File, sink: &mut Vec<Diagnostic>) {
    let mut found = Vec::new();
    let mut look = |e: &ast::Expr| tramp_names(e, &mut found);
    for item in &file.items {
        match item {
            Item::Event(e) | Item::End(e) => look(&e.condition),
            Item::Control(c) => c.args.iter().for_each(|a| look(&a.value)),
            Item::Edge(e) => {
                for x in [&e.by, &e.predict].into_iter().flatten() {
                    look(x);
                }
                if let Some(x) = &e.after {
                    look(x);
                }
            }
            Item::Maximize(m) => look(&m.expr),
            Item::Stop(s) => look(&s.condition),
            _ => {}
        }
    }
    let ground = match a.setting.world.ground {
        egc_sim::Ground::Floor(_) => "the floor",
        _ => "no ground",
    };
    for (name, span) in found {
        sink.push(
            NoTrampolineToRead {
                name,
                robot: a.setting.names.robot_phrase(),
                ground,
                span,
            }
            .into(),
        );
    }
}

/// EG207: parameters to learn, or a `learn` block, and no objective.
fn check_nothing_to_maximize(a: &Analysis, file: &ast::File, sink: &mut Vec<Diagnostic>) {
    // A `maximize` may be in a statement that did not parse.
    if a.lowered.objective.is_some() || !file.errors.is_empty() {
        return;
    }
    let block = file.items.iter().find_map(|i| match i {
        Item::Learn(b) => Some(b.span),
        _ => None,
    });
    let Some(span) = block.or(a.lowered.params.first().map(|p| p.spans.learn)) else {
        return;
    };
    // A `maximize` that did not lower is reported already.
    if file.items.iter().any(|i| matches!(i, Item::Maximize(_))) {
        return;
    }
    let end = a
        .declared
        .events
        .iter()
        .find(|e| e.kind == egc_graph::EventKind::End)
        .map_or("Ee".to_string(), |e| e.name.clone());
    sink.push(NothingToMaximize { end, span }.into());
}

/// The `tramp.*` names of `e` and their spans, in the order written.
fn tramp_names(e: &ast::Expr, out: &mut Vec<(String, Span)>) {
    use ast::ExprKind;
    match &e.kind {
        ExprKind::Name(parts) | ExprKind::Sampled { state: parts, .. } => {
            if parts.len() == 2 && parts[0].name == "tramp" {
                out.push((format!("tramp.{}", parts[1].name), e.span));
            }
        }
        ExprKind::Unary(_, x) | ExprKind::Paren(x) => tramp_names(x, out),
        ExprKind::Binary(_, a, b) => {
            tramp_names(a, out);
            tramp_names(b, out);
        }
        ExprKind::Call(_, args) => args.iter().for_each(|a| tramp_names(a, out)),
        ExprKind::Learn { init, lo, hi } => {
            for x in [init, lo, hi] {
                tramp_names(x, out);
            }
        }
        ExprKind::Number(_) | ExprKind::Bool(_) => {}
    }
}
