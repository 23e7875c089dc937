//! Stage 2, declarations: every node, point and port name, before any name is used.
//!
//! A name is declared once (EG102); a graph has one start node and one end node (EG125,
//! EG126, checked after lowering); a control node's primitive is a known one (EG105), which gives it its points;
//! a port drives a joint of the hopper (EG122), one port a joint (EG123), and a port no
//! control node writes is a warning (EG200).

use std::collections::{HashMap, HashSet};

use egc_diag::Diagnostic;
use egc_diag::problems::names::{
    DeclaredTwice, FixedJointDriven, JointTwoPorts, NoEnd, NoEndBut, NoStart, SecondStartEnd,
    UnknownJoint, UnknownPrimitive, UnusedPort,
};
use egc_graph::{EventKind, Point, PointOwner, PrimitiveKind};
use egc_syntax::ast::{self, DeclKind, Item, Salvaged, Span};

use super::setting::Setting;
use super::suggest::{self, Otherwise};
use super::{Analysis, ControlInfo, EventInfo, NodeRef, PortInfo, mujoco};

/// Every name of the graph and what it stands for, fixed before any is used: lowering
/// and the analyses resolve names against it, so a name used before the statement that
/// declares it resolves the same as one used after.
#[derive(Default)]
pub(crate) struct Declared {
    pub nodes: HashMap<String, (NodeRef, Span)>,
    pub events: Vec<EventInfo>,
    pub controls: Vec<ControlInfo>,
    pub ports: Vec<PortInfo>,
    pub port_names: HashMap<String, usize>,
    /// Every point, with no edge yet: lowering links them ([`super::lower::Lowered`]).
    pub points: Vec<Point>,
    pub start: Option<usize>,
    pub end: Option<usize>,
    /// Ports declared by statements that did not parse (their joints are unknown).
    pub unknown_ports: HashSet<String>,
    /// Start and end nodes declared by statements that did not parse.
    pub unknown_start: bool,
    pub unknown_end: bool,
    /// A control node was declared by a statement that did not parse (its port is
    /// unknown).
    pub unknown_control: bool,
}

/// Stage 2: every node, point and port name of the file, in the setting's world.
pub(super) fn declare(file: &ast::File, setting: &Setting, sink: &mut Vec<Diagnostic>) -> Declared {
    let mut d = Declared::default();
    for item in &file.items {
        match item {
            Item::Port(p) => d.declare_port(p, setting, sink),
            Item::Start(s) => d.declare_event(&s.name, s.span, None, EventKind::Start, sink),
            Item::Event(e) => d.declare_event(
                &e.name,
                e.span,
                e.label.as_ref().map(|l| l.value.clone()),
                EventKind::Event,
                sink,
            ),
            Item::End(e) => d.declare_event(
                &e.name,
                e.span,
                e.label.as_ref().map(|l| l.value.clone()),
                EventKind::End,
                sink,
            ),
            Item::Control(c) => d.declare_control(c, sink),
            _ => {}
        }
    }
    d.declare_salvaged(file);
    d
}

impl Declared {
    fn declare_port(&mut self, p: &ast::PortDecl, setting: &Setting, sink: &mut Vec<Diagnostic>) {
        if let Some(&first) = self.port_names.get(&p.name.name) {
            duplicate(&p.name, self.ports[first].name_span, "port", sink);
            return;
        }
        let names = &setting.names;
        let robot = &setting.world.robot;
        let joint = names.joint(&p.joint.name);
        let welded = robot
            .joint(&p.joint.name)
            .is_some_and(|j| !robot.joints[j].moves());
        if joint.is_none() && !names.unknown && welded {
            let moving = suggest::code_list(names.joints.iter().map(|j| j.name.as_str()));
            sink.push(
                FixedJointDriven {
                    port: p.name.name.clone(),
                    joint: p.joint.name.clone(),
                    robot: names.robot_phrase(),
                    moving,
                    span: p.joint.span,
                }
                .into(),
            );
        } else if joint.is_none() && !names.unknown {
            let suggestion = suggest::help(
                &p.joint.name,
                names.joints.iter().map(|j| j.name.as_str()),
                Otherwise::List(&format!("{}'s joints are", names.robot_phrase())),
            );
            sink.push(
                UnknownJoint {
                    port: p.name.name.clone(),
                    joint: p.joint.name.clone(),
                    robot: names.robot_phrase(),
                    span: p.joint.span,
                    suggestion,
                }
                .into(),
            );
        }
        if let Some(j) = joint {
            mujoco::check_actuated(setting, p, j, sink);
        }
        self.port_names
            .insert(p.name.name.clone(), self.ports.len());
        self.ports.push(PortInfo {
            name: p.name.name.clone(),
            name_span: p.name.span,
            joint,
        });
    }

    fn declare_control(&mut self, c: &ast::ControlDecl, sink: &mut Vec<Diagnostic>) {
        if let Some(&(_, first)) = self.nodes.get(&c.name.name) {
            duplicate(&c.name, first, "node", sink);
            return;
        }
        let kind = match PrimitiveKind::from_name(&c.primitive.name) {
            Some(kind) => Some(kind),
            None => {
                let other = c.primitive.name.as_str();
                let suggestion = suggest::help(
                    other,
                    PrimitiveKind::ALL.iter().map(|(n, _)| *n),
                    Otherwise::List("the built-in primitives are"),
                );
                sink.push(
                    UnknownPrimitive {
                        name: other.to_string(),
                        span: c.primitive.span,
                        suggestion,
                    }
                    .into(),
                );
                None
            }
        };
        let id = self.controls.len();
        let mut points = Vec::new();
        for (index, pn) in kind.map_or(&[][..], |k| k.point_names()).iter().enumerate() {
            points.push(self.points.len());
            self.points.push(Point {
                name: format!("{}.{pn}", c.name.name),
                owner: PointOwner::Control { node: id, index },
                incoming: None,
                outgoing: Vec::new(),
            });
        }
        self.nodes
            .insert(c.name.name.clone(), (NodeRef::Control(id), c.name.span));
        self.controls.push(ControlInfo {
            name: c.name.name.clone(),
            name_span: c.name.span,
            decl_span: c.span,
            label: c.label.as_ref().map(|l| l.value.clone()),
            kind,
            points,
        });
    }

    fn declare_salvaged(&mut self, file: &ast::File) {
        // The names of statements that did not parse, where no statement that did
        // declares them: known, with unknown contents, and never reported on.
        let declared = file
            .errors
            .iter()
            .filter_map(|e| match e.salvaged.as_deref() {
                Some(Salvaged::Declares(d)) => Some(d),
                _ => None,
            });
        for declared in declared {
            let name = &declared.name.name;
            match declared.kind {
                DeclKind::Port => {
                    if !self.port_names.contains_key(name) {
                        self.unknown_ports.insert(name.clone());
                    }
                }
                kind => {
                    self.nodes
                        .entry(name.clone())
                        .or_insert((NodeRef::Unknown, declared.name.span));
                    self.unknown_start |= kind == DeclKind::Start;
                    self.unknown_end |= kind == DeclKind::End;
                    self.unknown_control |= kind == DeclKind::Control;
                }
            }
        }
    }

    fn declare_event(
        &mut self,
        name: &ast::Ident,
        span: Span,
        label: Option<String>,
        kind: EventKind,
        sink: &mut Vec<Diagnostic>,
    ) {
        if let Some(&(_, first)) = self.nodes.get(&name.name) {
            duplicate(name, first, "node", sink);
            return;
        }
        let id = self.events.len();
        match kind {
            EventKind::Start | EventKind::End => {
                let slot = if kind == EventKind::Start {
                    self.start
                } else {
                    self.end
                };
                if let Some(first) = slot {
                    let word = if kind == EventKind::Start {
                        "start"
                    } else {
                        "end"
                    };
                    let first_span = self.events[first].name_span;
                    sink.push(
                        SecondStartEnd {
                            word,
                            span: name.span,
                            first: first_span,
                        }
                        .into(),
                    );
                } else if kind == EventKind::Start {
                    self.start = Some(id);
                } else {
                    self.end = Some(id);
                }
            }
            EventKind::Event => {}
        }
        self.nodes
            .insert(name.name.clone(), (NodeRef::Event(id), name.span));
        let point = self.points.len();
        self.points.push(Point {
            name: name.name.clone(),
            owner: PointOwner::Event(id),
            incoming: None,
            outgoing: Vec::new(),
        });
        self.events.push(EventInfo {
            name: name.name.clone(),
            name_span: name.span,
            decl_span: span,
            label,
            kind,
            point,
        });
    }
}

/// EG102: `name` declared a second time, as a `what`, first at `first`.
pub(super) fn duplicate(name: &ast::Ident, first: Span, what: &str, sink: &mut Vec<Diagnostic>) {
    sink.push(
        DeclaredTwice {
            what: what.to_string(),
            name: name.name.clone(),
            span: name.span,
            first,
        }
        .into(),
    );
}

/// EG125 and EG126: one start node and one end node. Checked after lowering, as the
/// likely end node is an event no edge leads out of.
pub(super) fn check_start_end(a: &Analysis, file: &ast::File, sink: &mut Vec<Diagnostic>) {
    let d = a.declared;
    let span = file.items.first().map_or(Span::new(0, 0), |i| {
        Span::new(i.span().start, i.span().start)
    });
    if d.start.is_none() && !d.unknown_start {
        sink.push(NoStart { span }.into());
    }
    if d.end.is_none() && !d.unknown_end {
        // The likely end node: the last event nothing follows, declared `event`.
        let edges = &a.lowered.edges;
        let candidate = d
            .events
            .iter()
            .filter(|e| e.kind == EventKind::Event)
            .filter(|e| !edges.iter().any(|x| x.from == e.point && !x.is_back))
            .max_by_key(|e| e.decl_span.start);
        if let Some(e) = candidate {
            let found = NoEndBut {
                event: e.name.clone(),
                span: e.name_span,
            };
            sink.push(found.into());
            return;
        }
        let condition = super::expr::example_condition(&a.setting.names);
        sink.push(NoEnd { span, condition }.into());
    }
}

/// The name of the `j`-th moving joint (1-based), as messages write it.
fn joint_name(names: &egc_sim::names::Names, j: egc_sim::PartIndex) -> String {
    let k = (j as usize).wrapping_sub(1);
    names
        .joints
        .get(k)
        .map_or_else(|| format!("J{j}"), |p| p.name.clone())
}

/// EG123 and EG200: one port a joint, and every port written by a control node (known
/// once the control nodes are lowered).
pub(super) fn check_ports(a: &Analysis, sink: &mut Vec<Diagnostic>) {
    let d = a.declared;
    let mut by_joint: HashMap<egc_sim::PartIndex, usize> = HashMap::new();
    for (i, p) in d.ports.iter().enumerate() {
        if let Some(j) = p.joint {
            if let Some(&first) = by_joint.get(&j) {
                sink.push(
                    JointTwoPorts {
                        first_port: d.ports[first].name.clone(),
                        port: p.name.clone(),
                        joint: joint_name(&a.setting.names, j),
                        span: p.name_span,
                        first: d.ports[first].name_span,
                    }
                    .into(),
                );
            } else {
                by_joint.insert(j, i);
            }
        }
        // A control node that did not parse may well be written `on` this port.
        if !a.lowered.port_used[i] && !d.unknown_control {
            sink.push(
                UnusedPort {
                    port: p.name.clone(),
                    span: p.name_span,
                }
                .into(),
            );
        }
    }
}
