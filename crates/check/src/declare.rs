//! Pass 1, declarations: every node, point and port name, before any name is used.
//!
//! A name is declared once (EG102); a graph has one start node and one end node (EG125,
//! EG126); a control node's primitive is a known one (EG105), which gives it its points;
//! a port drives a joint of the hopper (EG122), one port a joint (EG123), and a port no
//! control node writes is a warning (EG200).

use std::collections::HashMap;

use egc_diag::problems::names::{
    DeclaredTwice, FixedJointDriven, JointTwoPorts, NoEnd, NoEndBut, NoStart, SecondStartEnd,
    UnknownJoint, UnknownPrimitive, UnusedPort,
};
use egc_graph::{EventKind, Point, PointOwner, PrimitiveKind};
use egc_syntax::ast::{self, DeclKind, Item, Salvaged, Span};

use super::suggest::{self, Otherwise};
use super::{Checker, ControlInfo, EventInfo, NodeRef, PortInfo};

impl Checker {
    /// Pass 1: every node, point and port name.
    pub(super) fn declare(&mut self, file: &ast::File) {
        for item in &file.items {
            match item {
                Item::Port(p) => {
                    if let Some(&first) = self.port_names.get(&p.name.name) {
                        let first_span = self.ports[first].name_span;
                        self.duplicate(&p.name, first_span, "port");
                        continue;
                    }
                    let joint = self.names.joint(&p.joint.name);
                    let welded = self
                        .world
                        .robot
                        .joint(&p.joint.name)
                        .is_some_and(|j| !self.world.robot.joints[j].moves());
                    if joint.is_none() && !self.names.unknown && welded {
                        let moving =
                            suggest::code_list(self.names.joints.iter().map(|j| j.name.as_str()));
                        self.push(
                            FixedJointDriven {
                                port: p.name.name.clone(),
                                joint: p.joint.name.clone(),
                                robot: self.names.robot_phrase(),
                                moving,
                                span: p.joint.span,
                            }
                            .into(),
                        );
                    } else if joint.is_none() && !self.names.unknown {
                        let suggestion = suggest::help(
                            &p.joint.name,
                            self.names.joints.iter().map(|j| j.name.as_str()),
                            Otherwise::List(&format!("{}'s joints are", self.names.robot_phrase())),
                        );
                        self.push(
                            UnknownJoint {
                                port: p.name.name.clone(),
                                joint: p.joint.name.clone(),
                                robot: self.names.robot_phrase(),
                                span: p.joint.span,
                                suggestion,
                            }
                            .into(),
                        );
                    }
                    if let Some(j) = joint {
                        self.check_actuated(p, j);
                    }
                    self.port_names
                        .insert(p.name.name.clone(), self.ports.len());
                    self.ports.push(PortInfo {
                        name: p.name.name.clone(),
                        name_span: p.name.span,
                        joint,
                        used: false,
                    });
                }
                Item::Start(s) => self.declare_event(&s.name, s.span, None, EventKind::Start),
                Item::Event(e) => self.declare_event(
                    &e.name,
                    e.span,
                    e.label.as_ref().map(|l| l.value.clone()),
                    EventKind::Event,
                ),
                Item::End(e) => self.declare_event(
                    &e.name,
                    e.span,
                    e.label.as_ref().map(|l| l.value.clone()),
                    EventKind::End,
                ),
                Item::Control(c) => {
                    if let Some(&(_, first)) = self.nodes.get(&c.name.name) {
                        self.duplicate(&c.name, first, "node");
                        continue;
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
                            self.push(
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
                    for (index, pn) in kind.map_or(&[][..], |k| k.point_names()).iter().enumerate()
                    {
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
                        port: None,
                        kind,
                        widths: Vec::new(),
                        values: Vec::new(),
                        signals: Vec::new(),
                        points,
                    });
                }
                _ => {}
            }
        }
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

    pub(super) fn duplicate(&mut self, name: &ast::Ident, first: Span, what: &str) {
        self.push(
            DeclaredTwice {
                what: what.to_string(),
                name: name.name.clone(),
                span: name.span,
                first,
            }
            .into(),
        );
    }

    pub(super) fn declare_event(
        &mut self,
        name: &ast::Ident,
        span: Span,
        label: Option<String>,
        kind: EventKind,
    ) {
        if let Some(&(_, first)) = self.nodes.get(&name.name) {
            self.duplicate(name, first, "node");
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
                    self.push(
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
            condition: None,
        });
    }

    pub(super) fn check_start_end(&mut self, file: &ast::File) {
        let span = file.items.first().map_or(Span::new(0, 0), |i| {
            Span::new(i.span().start, i.span().start)
        });
        if self.start.is_none() && !self.unknown_start {
            self.push(NoStart { span }.into());
        }
        if self.end.is_none() && !self.unknown_end {
            // The likely end node: the last event nothing follows, declared `event`.
            let candidate = self
                .events
                .iter()
                .filter(|e| e.kind == EventKind::Event)
                .filter(|e| !self.edges.iter().any(|x| x.from == e.point && !x.is_back))
                .max_by_key(|e| e.decl_span.start);
            if let Some(e) = candidate {
                let d = NoEndBut {
                    event: e.name.clone(),
                    span: e.name_span,
                };
                self.push(d.into());
                return;
            }
            let condition = super::expr::example_condition(&self.names);
            self.push(NoEnd { span, condition }.into());
        }
    }

    /// The name of the `j`-th moving joint (1-based), as messages write it.
    fn joint_name(&self, j: egc_sim::PartIndex) -> String {
        let k = (j as usize).wrapping_sub(1);
        self.names
            .joints
            .get(k)
            .map_or_else(|| format!("J{j}"), |p| p.name.clone())
    }

    pub(super) fn check_ports(&mut self) {
        let mut by_joint: HashMap<egc_sim::PartIndex, usize> = HashMap::new();
        let mut found = Vec::new();
        for (i, p) in self.ports.iter().enumerate() {
            if let Some(j) = p.joint {
                if let Some(&first) = by_joint.get(&j) {
                    found.push(
                        JointTwoPorts {
                            first_port: self.ports[first].name.clone(),
                            port: p.name.clone(),
                            joint: self.joint_name(j),
                            span: p.name_span,
                            first: self.ports[first].name_span,
                        }
                        .into(),
                    );
                } else {
                    by_joint.insert(j, i);
                }
            }
            // A control node that did not parse may well be written `on` this port.
            if !p.used && !self.unknown_control {
                found.push(
                    UnusedPort {
                        port: p.name.clone(),
                        span: p.name_span,
                    }
                    .into(),
                );
            }
        }
        self.diagnostics.extend(found);
    }
}
