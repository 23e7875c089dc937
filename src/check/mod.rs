//! The checker: semantic passes over the AST (names, types, the eight constraints of
//! thesis appendix B, sign and timing analysis) and lowering to the compiled graph.
//!
//! Every pass pushes its problems into one list and goes on; the list is sorted by
//! position at the end. The program is built only when there is no error.

pub mod expr;
pub mod interval;
pub mod suggest;
#[doc(hidden)]
pub mod testgen;
mod timing;
mod world;

use std::collections::HashMap;

use crate::diag::{self, Diagnostic, codes};
use crate::graph::{
    self, ControlNode, Edge, EventGraph, EventKind, EventNode, Expr, Objective, OutputPort, Param,
    ParamSite, Point, PointId, PointOwner, Primitive, PrimitiveKind, Program,
};
use crate::syntax::{self, ast};
use ast::{Item, Span};

use expr::{LearnParam, LearnRule, Lowerer, Ty};
use interval::Interval;
use suggest::did_you_mean;

/// A checked file.
#[derive(Clone, Debug)]
pub struct Checked {
    pub file: syntax::ast::File,
    /// Sorted by position; errors and warnings.
    pub diagnostics: Vec<diag::Diagnostic>,
    /// Some iff there is no error.
    pub program: Option<graph::Program>,
    /// Per entry of `program.graph.params` (same index): where its `learn INIT in [..]`
    /// is written: the whole `learn ...` expression span and the INIT expression span,
    /// so `learn` can write `best.egraph` with the learned values filled in.
    pub param_spans: Vec<ParamSpans>,
}

impl Checked {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Where one `learn` parameter is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParamSpans {
    pub learn: Span,
    pub init: Span,
}

/// Parse, check and lower one file.
pub fn check_source(source: &str) -> Checked {
    let file = syntax::parse(source);
    let (diagnostics, program, param_spans) = check_file(&file);
    Checked {
        file,
        diagnostics,
        program,
        param_spans,
    }
}

/// Check and lower a parsed file: (sorted diagnostics, program iff no error, parameter
/// spans).
pub fn check_file(file: &ast::File) -> (Vec<Diagnostic>, Option<Program>, Vec<ParamSpans>) {
    let mut cx = Checker::default();
    cx.run(file);
    let mut diagnostics = cx.diagnostics;
    diag::sort(&mut diagnostics);
    let ok = !diagnostics.iter().any(Diagnostic::is_error);
    let spans = cx.params.iter().map(|p| p.spans).collect();
    let program = if ok { cx.program } else { None };
    (diagnostics, program, if ok { spans } else { Vec::new() })
}

/// A node name's meaning.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum NodeRef {
    Event(usize),
    Control(usize),
}

struct EventInfo {
    name: String,
    name_span: Span,
    decl_span: Span,
    label: Option<String>,
    kind: EventKind,
    point: PointId,
    condition: Option<Expr>,
}

struct ControlInfo {
    name: String,
    name_span: Span,
    decl_span: Span,
    label: Option<String>,
    port: Option<usize>,
    kind: Option<PrimitiveKind>,
    /// Lowered widths and values; `None` where an argument is missing or wrong.
    widths: Vec<Option<Expr>>,
    values: Vec<Option<Expr>>,
    points: Vec<PointId>,
}

struct PortInfo {
    name: String,
    name_span: Span,
    joint: Option<u8>,
    used: bool,
}

/// An edge whose ends resolved.
pub(crate) struct EdgeInfo {
    pub span: Span,
    pub from: PointId,
    pub to: PointId,
    pub m0: Option<Expr>,
    pub m: Option<Expr>,
    pub by_span: Option<Span>,
    pub is_ee: bool,
    pub is_lead: bool,
    /// The metric failed to lower or its sign is wrong: timing below it is not analysed.
    pub broken: bool,
    /// The text `E1->C11.peak`.
    pub name: String,
}

#[derive(Default)]
struct Checker {
    diagnostics: Vec<Diagnostic>,
    params: Vec<LearnParam>,
    /// `params`' ranges, as far as computed.
    param_bounds: Vec<Interval>,
    world: crate::sim::World,
    nodes: HashMap<String, (NodeRef, Span)>,
    events: Vec<EventInfo>,
    controls: Vec<ControlInfo>,
    ports: Vec<PortInfo>,
    port_names: HashMap<String, usize>,
    points: Vec<Point>,
    /// For each point: the span of its node's name (labels point there).
    point_spans: Vec<Span>,
    edges: Vec<EdgeInfo>,
    /// Nodes named by an edge that did not resolve: not reported unreachable again.
    broken_refs: std::collections::HashSet<String>,
    start: Option<usize>,
    end: Option<usize>,
    objective: Option<Objective>,
    learn: graph::LearnSettings,
    program: Option<Program>,
}

/// `E1` or `C11.peak` as written.
fn ref_text(r: &ast::PointRef) -> String {
    match &r.point {
        Some(p) => format!("{}.{}", r.node.name, p.name),
        None => r.node.name.clone(),
    }
}

impl Checker {
    fn push(&mut self, d: Diagnostic) {
        self.diagnostics.push(d);
    }

    fn run(&mut self, file: &ast::File) {
        for e in &file.errors {
            self.push(e.to_diagnostic());
        }
        let worlds: Vec<&ast::WorldBlock> = file
            .items
            .iter()
            .filter_map(|i| match i {
                Item::World(w) => Some(w),
                _ => None,
            })
            .collect();
        self.world = world::lower_world(&worlds, &mut self.diagnostics);
        self.declare(file);
        self.lower_items(file);
        let learns: Vec<&ast::LearnBlock> = file
            .items
            .iter()
            .filter_map(|i| match i {
                Item::Learn(l) => Some(l),
                _ => None,
            })
            .collect();
        {
            let mut unused = Vec::new();
            let mut lw = Lowerer::new(&mut self.diagnostics, &mut unused, self.world.gravity);
            self.learn = world::lower_learn(&learns, &mut lw);
        }
        self.check_start_end(file);
        self.check_ports();
        if self.start.is_some() {
            self.check_signs();
            self.check_reachability();
            let param_bounds: Vec<Interval> = self
                .params
                .iter()
                .map(|p| Interval::new(p.lo, p.hi))
                .collect();
            let param_init: Vec<Interval> = self
                .params
                .iter()
                .map(|p| Interval::point(p.init))
                .collect();
            let init_values: Vec<f64> = self.params.iter().map(|p| p.init).collect();
            let model = timing::Model {
                points: &self.points,
                edges: &self.edges,
                control_widths: self.controls.iter().map(|c| c.widths.as_slice()).collect(),
                control_points: self.controls.iter().map(|c| c.points.as_slice()).collect(),
                control_spans: self
                    .controls
                    .iter()
                    .map(|c| (c.name.as_str(), c.name_span))
                    .collect(),
                event_points: self.events.iter().map(|e| e.point).collect(),
                event_names: self.events.iter().map(|e| e.name.as_str()).collect(),
                start: self.start.unwrap_or(0),
                bounds: &param_bounds,
                init: &param_init,
                init_values: &init_values,
                world: &self.world,
            };
            let found = timing::analyse(&model);
            self.diagnostics.extend(found);
        }
        if !self.diagnostics.iter().any(Diagnostic::is_error) {
            self.program = Some(self.build());
        }
    }

    /// Pass 1: every node, point and port name.
    fn declare(&mut self, file: &ast::File) {
        for item in &file.items {
            match item {
                Item::Port(p) => {
                    if let Some(&first) = self.port_names.get(&p.name.name) {
                        let first_span = self.ports[first].name_span;
                        self.duplicate(&p.name, first_span, "port");
                        continue;
                    }
                    let joint = expr::joint_number(&p.joint.name);
                    if joint.is_none() {
                        self.push(
                            Diagnostic::error(
                                codes::UNKNOWN_JOINT,
                                format!(
                                    "port `{}` drives an unknown joint `{}`",
                                    p.name.name, p.joint.name
                                ),
                                p.joint.span,
                                "not a joint of the hopper",
                            )
                            .with_help(
                                did_you_mean(&p.joint.name, ["J1", "J2", "J3"]).unwrap_or_else(
                                    || "the hopper's joints are `J1`, `J2`, `J3`".into(),
                                ),
                            ),
                        );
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
                    let kind = match c.primitive.name.as_str() {
                        "bell" => Some(PrimitiveKind::Bell),
                        other => {
                            self.push(
                                Diagnostic::error(
                                    codes::UNKNOWN_PRIMITIVE,
                                    format!("unknown primitive `{other}`"),
                                    c.primitive.span,
                                    "not a primitive",
                                )
                                .with_help(
                                    did_you_mean(other, ["bell"]).unwrap_or_else(|| {
                                        "the built-in primitive is `bell`".into()
                                    }),
                                ),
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
                        self.point_spans.push(c.name.span);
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
                        points,
                    });
                }
                _ => {}
            }
        }
    }

    fn duplicate(&mut self, name: &ast::Ident, first: Span, what: &str) {
        self.push(
            Diagnostic::error(
                codes::DUPLICATE_NAME,
                format!("the {what} `{}` is declared twice", name.name),
                name.span,
                "declared again here",
            )
            .with_secondary(first, "first declared here")
            .with_help(format!("give each {what} its own name")),
        );
    }

    fn declare_event(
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
                        Diagnostic::error(
                            codes::DUPLICATE_START_END,
                            format!("more than one {word} node"),
                            name.span,
                            format!("second {word} node"),
                        )
                        .with_secondary(first_span, format!("first {word} node"))
                        .with_help(format!(
                            "a graph has exactly one {word} node; make this one an `event`"
                        )),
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
        self.point_spans.push(name.span);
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

    /// The node a name refers to, or a reported error.
    fn node(&mut self, name: &ast::Ident) -> Option<NodeRef> {
        if let Some(&(n, _)) = self.nodes.get(&name.name) {
            return Some(n);
        }
        let help = did_you_mean(&name.name, self.nodes.keys().map(String::as_str))
            .unwrap_or_else(|| "declare it with `event`, `start`, `end` or `control`".into());
        self.push(
            Diagnostic::error(
                codes::UNKNOWN_NODE,
                format!("unknown node `{}`", name.name),
                name.span,
                "not declared",
            )
            .with_help(help),
        );
        None
    }

    /// Resolve `E1` or `C11.peak` to a point.
    fn point(&mut self, r: &ast::PointRef) -> Option<PointId> {
        match (self.node(&r.node)?, &r.point) {
            (NodeRef::Event(e), None) => Some(self.events[e].point),
            (NodeRef::Event(_), Some(p)) => {
                self.push(
                    Diagnostic::error(
                        codes::POINT_FORM,
                        format!("the event `{}` has no point `{}`", r.node.name, p.name),
                        r.span,
                        "an event is a single point",
                    )
                    .with_help(format!("write just `{}`", r.node.name)),
                );
                None
            }
            (NodeRef::Control(c), None) => {
                let names = self.controls[c].kind.map_or(&[][..], |k| k.point_names());
                let listed = names
                    .iter()
                    .map(|n| format!("`{}.{n}`", r.node.name))
                    .collect::<Vec<_>>();
                self.push(
                    Diagnostic::error(
                        codes::POINT_FORM,
                        format!("the control node `{}` is not a point", r.node.name),
                        r.span,
                        "name one of its points",
                    )
                    .with_help(format!("write one of {}", listed.join(", "))),
                );
                None
            }
            (NodeRef::Control(c), Some(p)) => {
                // An unknown primitive was reported already; its points are unknown.
                let kind = self.controls[c].kind?;
                let names = kind.point_names();
                if let Some(i) = names.iter().position(|n| *n == p.name) {
                    return Some(self.controls[c].points[i]);
                }
                let help = did_you_mean(&p.name, names.iter().copied()).unwrap_or_else(|| {
                    format!(
                        "a `bell` has the points {}",
                        names
                            .iter()
                            .map(|n| format!("`{n}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                });
                self.push(
                    Diagnostic::error(
                        codes::UNKNOWN_POINT,
                        format!(
                            "the control node `{}` has no point `{}`",
                            r.node.name, p.name
                        ),
                        p.span,
                        "no such point",
                    )
                    .with_help(help),
                );
                None
            }
        }
    }

    /// Pass 2, in source order (so parameters come in source order): conditions,
    /// primitive arguments, edges, the objective.
    fn lower_items(&mut self, file: &ast::File) {
        let mut maximize: Option<Span> = None;
        for item in &file.items {
            match item {
                Item::Event(e) | Item::End(e) => {
                    let Some(&(NodeRef::Event(id), _)) = self.nodes.get(&e.name.name) else {
                        continue;
                    };
                    if self.events[id].decl_span != e.span {
                        continue; // a duplicate, reported
                    }
                    let mut lw =
                        Lowerer::new(&mut self.diagnostics, &mut self.params, self.world.gravity);
                    let c = lw.expect(
                        &e.condition,
                        Ty::Bool,
                        &LearnRule::Forbidden("an event condition"),
                        "an event condition",
                    );
                    self.events[id].condition = c;
                }
                Item::Control(c) => self.lower_control(c),
                Item::Edge(e) => self.lower_edge(e),
                Item::Maximize(m) => {
                    if let Some(first) = maximize {
                        self.push(
                            Diagnostic::error(
                                codes::DUPLICATE_MAXIMIZE,
                                "more than one `maximize`",
                                m.span,
                                "second objective",
                            )
                            .with_secondary(first, "first objective")
                            .with_help(
                                "a file has one objective; combine the terms into one expression",
                            ),
                        );
                        continue;
                    }
                    maximize = Some(m.span);
                    let at = match &m.at {
                        None => None,
                        Some(name) => match self.node(name) {
                            Some(NodeRef::Event(e)) => Some(e),
                            Some(NodeRef::Control(_)) => {
                                self.push(
                                    Diagnostic::error(
                                        codes::BAD_OBJECTIVE_EVENT,
                                        format!("`maximize at` needs an event, and `{}` is a control node", name.name),
                                        name.span,
                                        "a control node",
                                    )
                                    .with_help("name the event at whose occurrence the objective is read"),
                                );
                                None
                            }
                            None => {
                                // `node` reported EG101; say what `at` needs as well.
                                if let Some(d) = self.diagnostics.last_mut()
                                    && d.code == codes::UNKNOWN_NODE
                                {
                                    d.code = codes::BAD_OBJECTIVE_EVENT;
                                    d.message = format!(
                                        "`maximize at` names an unknown event `{}`",
                                        name.name
                                    );
                                }
                                None
                            }
                        },
                    };
                    let mut lw =
                        Lowerer::new(&mut self.diagnostics, &mut self.params, self.world.gravity);
                    if let Some(x) = lw.expect(
                        &m.expr,
                        Ty::Real,
                        &LearnRule::Forbidden("the objective"),
                        "the objective",
                    ) {
                        self.objective = Some(Objective { expr: x, at });
                    }
                }
                _ => {}
            }
        }
    }

    fn lower_control(&mut self, c: &ast::ControlDecl) {
        let Some(&(NodeRef::Control(id), _)) = self.nodes.get(&c.name.name) else {
            return;
        };
        if self.controls[id].decl_span != c.span {
            return; // a duplicate, reported
        }
        match self.port_names.get(&c.port.name) {
            Some(&p) => {
                self.controls[id].port = Some(p);
                self.ports[p].used = true;
            }
            None => {
                let help = did_you_mean(&c.port.name, self.port_names.keys().map(String::as_str))
                    .unwrap_or_else(|| format!("declare it: `port {} -> J1;`", c.port.name));
                self.push(
                    Diagnostic::error(
                        codes::UNKNOWN_PORT,
                        format!("unknown port `{}`", c.port.name),
                        c.port.span,
                        "not declared",
                    )
                    .with_help(help),
                );
            }
        }
        let Some(kind) = self.controls[id].kind else {
            // Unknown primitive: still check the argument expressions.
            for a in &c.args {
                let mut lw =
                    Lowerer::new(&mut self.diagnostics, &mut self.params, self.world.gravity);
                let rule = LearnRule::Allowed {
                    name: format!("{}.{}", c.name.name, a.name.name),
                    site: ParamSite::PrimitiveArg { node: id, arg: 0 },
                };
                lw.lower(&a.value, &rule);
            }
            return;
        };
        let arg_names: Vec<&str> = kind
            .width_names()
            .iter()
            .chain(kind.value_names())
            .copied()
            .collect();
        let mut lowered: Vec<Option<Expr>> = vec![None; arg_names.len()];
        let mut given: Vec<Option<Span>> = vec![None; arg_names.len()];
        let n_widths = kind.width_names().len();
        for a in &c.args {
            let Some(i) = arg_names.iter().position(|n| *n == a.name.name) else {
                let help =
                    did_you_mean(&a.name.name, arg_names.iter().copied()).unwrap_or_else(|| {
                        format!(
                            "a `bell` takes {}",
                            arg_names
                                .iter()
                                .map(|n| format!("`{n}`"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    });
                self.push(
                    Diagnostic::error(
                        codes::UNKNOWN_ARGUMENT,
                        format!(
                            "the primitive `{}` has no argument `{}`",
                            c.primitive.name, a.name.name
                        ),
                        a.name.span,
                        "unknown argument",
                    )
                    .with_help(help),
                );
                continue;
            };
            if let Some(first) = given[i] {
                self.push(
                    Diagnostic::error(
                        codes::DUPLICATE_ARGUMENT,
                        format!("the argument `{}` is given twice", a.name.name),
                        a.name.span,
                        "given again here",
                    )
                    .with_secondary(first, "first given here")
                    .with_help("remove one of them"),
                );
                continue;
            }
            given[i] = Some(a.name.span);
            let rule = LearnRule::Allowed {
                name: format!("{}.{}", c.name.name, a.name.name),
                site: ParamSite::PrimitiveArg { node: id, arg: i },
            };
            let mut lw = Lowerer::new(&mut self.diagnostics, &mut self.params, self.world.gravity);
            let what = if i < n_widths {
                "a primitive width"
            } else {
                "a primitive argument"
            };
            let x = lw.expect(&a.value, Ty::Real, &rule, what);
            if i < n_widths
                && let Some(x) = &x
            {
                // Extend the cached bounds by the parameters made since (no rescans).
                let known = self.param_bounds.len();
                self.param_bounds.extend(
                    self.params[known..]
                        .iter()
                        .map(|p| Interval::new(p.lo, p.hi)),
                );
                let r = interval::range(x, &self.param_bounds);
                if r.lo <= 0.0 {
                    let certain = r.hi <= 0.0;
                    let msg = if certain {
                        format!(
                            "the width `{}` of `{}` is never positive",
                            a.name.name, c.name.name
                        )
                    } else {
                        format!(
                            "the width `{}` of `{}` can be zero or negative",
                            a.name.name, c.name.name
                        )
                    };
                    self.push(
                        Diagnostic::error(codes::WIDTH_NOT_POSITIVE, msg, a.value.span, format!("can be as low as {}", fmt_num(r.lo)))
                            .with_help("a width is the time between two points of the primitive and must be > 0, e.g. `learn 0.1 in [0.01, 0.4]`"),
                    );
                }
            }
            lowered[i] = x;
        }
        let missing: Vec<&str> = arg_names
            .iter()
            .zip(&given)
            .filter(|(_, g)| g.is_none())
            .map(|(n, _)| *n)
            .collect();
        if !missing.is_empty() {
            let list = missing
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ");
            let plural = if missing.len() == 1 { "" } else { "s" };
            self.push(
                Diagnostic::error(
                    codes::MISSING_ARGUMENT,
                    format!(
                        "the control node `{}` is missing the argument{plural} {list}",
                        c.name.name
                    ),
                    c.primitive.span,
                    format!("`{}` needs {list}", c.primitive.name),
                )
                .with_help(format!(
                    "add {}",
                    missing
                        .iter()
                        .map(|n| format!("`{n}: ...`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )),
            );
        }
        self.controls[id].values = lowered.split_off(n_widths);
        self.controls[id].widths = lowered;
    }

    fn lower_edge(&mut self, e: &ast::EdgeDecl) {
        let from = self.point(&e.from);
        let to = self.point(&e.to);
        let name = format!("{}->{}", ref_text(&e.from), ref_text(&e.to));
        let id = self.edges.len();
        let is_ee = match (from, to) {
            (Some(f), Some(t)) => self.event_of(f).is_some() && self.event_of(t).is_some(),
            _ => false,
        };
        let rule = LearnRule::Allowed {
            name: name.clone(),
            site: ParamSite::EdgeMetric(id),
        };
        let mut lw = Lowerer::new(&mut self.diagnostics, &mut self.params, self.world.gravity);
        let m0 =
            e.by.as_ref()
                .and_then(|b| lw.expect(b, Ty::Real, &rule, "a metric"));
        let m = e.predict.as_ref().and_then(|p| {
            lw.expect(
                p,
                Ty::Real,
                &LearnRule::Forbidden("a prediction"),
                "a prediction",
            )
        });
        let (Some(from), Some(to)) = (from, to) else {
            return;
        };
        if let Some(p) = &e.predict
            && !is_ee
        {
            self.push(
                Diagnostic::error(
                    codes::PREDICT_NOT_EE,
                    format!("`predict` on `{name}`, which is not an edge between two events"),
                    p.span,
                    "a prediction",
                )
                .with_help("only an event edge predicts its to-event's time; give a control point's offset with `by`"),
            );
        }
        if from == to {
            self.push(
                Diagnostic::error(
                    codes::SELF_EDGE,
                    format!("the edge `{name}` goes from a point to itself"),
                    e.span,
                    "a point cannot be its own reference",
                )
                .with_help("an edge times its to-point from another point"),
            );
            return;
        }
        if let Some(ev) = self.event_of(to) {
            if self.events[ev].kind == EventKind::Start {
                self.push(
                    Diagnostic::error(
                        codes::EDGE_INTO_START,
                        format!(
                            "the start node `{}` is the to-point of `{name}`",
                            self.events[ev].name
                        ),
                        e.span,
                        "an edge into the start node",
                    )
                    .with_help("the start node occurs when execution starts; it has no reference"),
                );
                return;
            }
            if self.event_of(from).is_none() {
                // Constraint 5.
                self.push(
                    Diagnostic::error(
                        codes::EDGE_INTO_EVENT,
                        format!("the event `{}` is the to-point of an edge from the control point `{}`", self.events[ev].name, ref_text(&e.from)),
                        e.span,
                        "an edge into an event must come from an event",
                    )
                    .with_help("events cannot be controlled: connect an event only from its previous event (Constraint 5)"),
                );
                return;
            }
        }
        if let Some(first) = self.points[to].incoming {
            // Constraint 6.
            let first_span = self.edges[first].span;
            self.push(
                Diagnostic::error(
                    codes::TWO_INCOMING_EDGES,
                    format!("`{}` is the to-point of two edges", ref_text(&e.to)),
                    e.span,
                    "second edge into it",
                )
                .with_secondary(first_span, "first edge into it")
                .with_help("a point's time has one reference (Constraint 6); remove one edge or chain them"),
            );
            return;
        }
        let broken = e.by.is_some() && m0.is_none();
        self.points[to].incoming = Some(id);
        self.points[from].outgoing.push(id);
        self.edges.push(EdgeInfo {
            span: e.span,
            from,
            to,
            m0,
            m,
            by_span: e.by.as_ref().map(|b| b.span),
            is_ee,
            is_lead: false,
            broken,
            name,
        });
    }

    fn event_of(&self, p: PointId) -> Option<usize> {
        match self.points[p].owner {
            PointOwner::Event(e) => Some(e),
            PointOwner::Control { .. } => None,
        }
    }

    fn check_start_end(&mut self, file: &ast::File) {
        let span = file.items.first().map_or(Span::new(0, 0), |i| {
            Span::new(i.span().start, i.span().start)
        });
        if self.start.is_none() {
            self.push(
                Diagnostic::error(
                    codes::MISSING_START_END,
                    "the graph has no start node",
                    span,
                    "expected `start NAME;` in this file",
                )
                .with_help("add `start Es;` and connect the first event from it: `Es -> E1;`"),
            );
        }
        if self.end.is_none() {
            self.push(
                Diagnostic::error(codes::MISSING_START_END, "the graph has no end node", span, "expected `end NAME when ...;` in this file")
                    .with_help("add an end node, e.g. `end Ee \"apex\" when L0.vz <= 0;`, and connect it from the last event"),
            );
        }
    }

    fn check_ports(&mut self) {
        let mut by_joint: HashMap<u8, usize> = HashMap::new();
        let mut found = Vec::new();
        for (i, p) in self.ports.iter().enumerate() {
            if let Some(j) = p.joint {
                if let Some(&first) = by_joint.get(&j) {
                    found.push(
                        Diagnostic::error(
                            codes::JOINT_TWO_PORTS,
                            format!("the ports `{}` and `{}` both drive `J{j}`", self.ports[first].name, p.name),
                            p.name_span,
                            "second port on this joint",
                        )
                        .with_secondary(self.ports[first].name_span, "first port on this joint")
                        .with_help("a port already sums its inputs: write every control node for this joint `on` one port"),
                    );
                } else {
                    by_joint.insert(j, i);
                }
            }
            if !p.used {
                found.push(
                    Diagnostic::warning(
                        codes::UNUSED_PORT,
                        format!("the port `{}` is not written by any control node", p.name),
                        p.name_span,
                        "unused",
                    )
                    .with_help("remove it, or write a control node `on` it"),
                );
            }
        }
        self.diagnostics.extend(found);
    }

    /// Constraints 3, 4 and 8: the sign of every metric (thesis appendix B).
    fn check_signs(&mut self) {
        let bounds: Vec<Interval> = self
            .params
            .iter()
            .map(|p| Interval::new(p.lo, p.hi))
            .collect();
        let mut found = Vec::new();
        for e in &mut self.edges {
            let Some(m0) = &e.m0 else { continue };
            let span = e.by_span.unwrap_or(e.span);
            let r = interval::range(m0, &bounds);
            if e.is_ee {
                if r.lo <= 0.0 {
                    e.broken = true;
                    let msg = if r.hi <= 0.0 {
                        format!(
                            "the metric of the event edge `{}` is never positive",
                            e.name
                        )
                    } else {
                        format!(
                            "the metric of the event edge `{}` can be zero or negative",
                            e.name
                        )
                    };
                    found.push(
                        Diagnostic::error(codes::EE_METRIC_NOT_POSITIVE, msg, span, format!("can be as low as {}", fmt_num(r.lo)))
                            .with_secondary(e.span, "an edge between two events")
                            .with_help("events cannot be controlled, so between two events there is only delay (Constraint 3): make the metric positive"),
                    );
                }
                continue;
            }
            if r.lo >= 0.0 {
                continue; // a delay
            }
            if r.hi <= 0.0 {
                e.is_lead = true;
                if !m0.is_state_free() {
                    e.broken = true;
                    found.push(
                        Diagnostic::error(
                            codes::LEAD_READS_STATE,
                            format!("the negative metric of `{}` reads the state", e.name),
                            span,
                            "a lead that depends on the state",
                        )
                        .with_help("a lead's to-point comes before its reference, so its metric is fixed when execution starts (Constraint 4): use constants and `learn` only"),
                    );
                }
                continue;
            }
            e.broken = true;
            let (msg, help) = if m0.is_state_free() {
                (
                    format!("the metric of `{}` can be negative or positive", e.name),
                    "whether an edge leads or delays is fixed when execution starts (Constraint 8): keep its `learn` range on one side of zero",
                )
            } else {
                (
                    format!("the sign of the metric of `{}` cannot be proved", e.name),
                    "whether an edge leads or delays is fixed when execution starts (Constraint 8): make the metric provably >= 0, e.g. with `abs(..)` or `max(0, ..)`",
                )
            };
            found.push(
                Diagnostic::error(
                    codes::SIGN_NOT_FIXED,
                    msg,
                    span,
                    format!("ranges over [{}, {}]", fmt_num(r.lo), fmt_num(r.hi)),
                )
                .with_help(help),
            );
        }
        // Constraint 3, second part: a lead needs a prediction of its reference event.
        for e in &self.edges {
            if !e.is_lead {
                continue;
            }
            let PointOwner::Event(ev) = self.points[e.from].owner else {
                continue;
            };
            let incoming = self.points[e.from].incoming.map(|i| &self.edges[i]);
            let predicted = incoming.is_some_and(|i| i.m.is_some() || i.m0.is_some());
            if !predicted {
                let mut d = Diagnostic::error(
                    codes::EE_METRIC_NOT_POSITIVE,
                    format!(
                        "`{}` leads the event `{}`, which is not predicted",
                        self.points[e.to].name, self.events[ev].name
                    ),
                    e.span,
                    "a lead from this event",
                );
                d = match incoming {
                    Some(i) => d
                        .with_secondary(i.span, "this edge has neither `by` nor `predict`")
                        .with_help(format!(
                            "give `{}` a prediction so the lead can be scheduled before it happens",
                            i.name
                        )),
                    None => d.with_help(
                        "nothing can happen before the start node; make the metric a delay",
                    ),
                };
                found.push(d);
            }
        }
        self.diagnostics.extend(found);
    }

    /// Constraints 1 and 2.
    fn check_reachability(&mut self) {
        let Some(start) = self.start else { return };
        let n = self.points.len();
        // Constraint 2: events and EE edges only.
        let mut ee_seen = vec![false; n];
        let mut stack = vec![self.events[start].point];
        ee_seen[self.events[start].point] = true;
        while let Some(p) = stack.pop() {
            for &e in &self.points[p].outgoing {
                let to = self.edges[e].to;
                if self.edges[e].is_ee && !ee_seen[to] {
                    ee_seen[to] = true;
                    stack.push(to);
                }
            }
        }
        // Constraint 1: every edge, and every point of a reached C-node.
        let mut seen = vec![false; n];
        let mut node_seen = vec![false; self.controls.len()];
        let mut stack = vec![self.events[start].point];
        seen[self.events[start].point] = true;
        while let Some(p) = stack.pop() {
            if let PointOwner::Control { node, .. } = self.points[p].owner
                && !node_seen[node]
            {
                node_seen[node] = true;
                for &q in &self.controls[node].points {
                    if !seen[q] {
                        seen[q] = true;
                        stack.push(q);
                    }
                }
            }
            for &e in &self.points[p].outgoing {
                let to = self.edges[e].to;
                if !seen[to] {
                    seen[to] = true;
                    stack.push(to);
                }
            }
        }
        let mut found = Vec::new();
        let start_name = self.events[start].name.clone();
        for (i, ev) in self.events.iter().enumerate() {
            if Some(i) == self.end && !ee_seen[ev.point] {
                found.push(
                    Diagnostic::error(
                        codes::END_UNREACHABLE,
                        format!("the end node `{}` cannot be reached from `{start_name}` through events", ev.name),
                        ev.name_span,
                        "not reached along event edges",
                    )
                    .with_help("connect the events in the order they occur, from the start node to the end node (Constraint 2)"),
                );
            } else if !seen[ev.point]
                && (ev.kind == EventKind::Event || Some(i) == self.start || Some(i) == self.end)
                && !self.broken_refs.contains(&ev.name)
            {
                found.push(
                    Diagnostic::error(
                        codes::UNREACHABLE_NODE,
                        format!(
                            "the event `{}` is not reachable from `{start_name}`",
                            ev.name
                        ),
                        ev.name_span,
                        "never reached",
                    )
                    .with_help(format!(
                        "add an edge into `{}` from its previous event (Constraint 1)",
                        ev.name
                    )),
                );
            }
        }
        for (i, c) in self.controls.iter().enumerate() {
            if c.points.is_empty() || node_seen[i] || self.broken_refs.contains(&c.name) {
                continue;
            }
            let anchored = c.points.iter().any(|&p| self.points[p].incoming.is_some());
            let help = if anchored {
                "its reference is not reachable either; connect the chain to an event (Constraint 1)".to_string()
            } else {
                format!(
                    "give one of its points a reference, e.g. `E1 -> {}.start by 0.05;` (Constraint 1)",
                    c.name
                )
            };
            found.push(
                Diagnostic::error(
                    codes::UNREACHABLE_NODE,
                    format!(
                        "the control node `{}` is not reachable from `{start_name}`",
                        c.name
                    ),
                    c.name_span,
                    "never placed on the time axis",
                )
                .with_help(help),
            );
        }
        self.diagnostics.extend(found);
    }

    /// Lowering: the compiled graph (only called without errors).
    fn build(&mut self) -> Program {
        let edges: Vec<Edge> = self
            .edges
            .iter_mut()
            .map(|e| Edge {
                from: e.from,
                to: e.to,
                m0: e.m0.take(),
                m: e.m.take(),
                is_ee: e.is_ee,
                is_lead: e.is_lead,
            })
            .collect();
        let events = self
            .events
            .iter()
            .map(|e| EventNode {
                name: e.name.clone(),
                label: e.label.clone(),
                kind: e.kind,
                point: e.point,
                condition: if e.kind == EventKind::Start {
                    None
                } else {
                    e.condition.clone()
                },
            })
            .collect();
        let controls = self
            .controls
            .iter()
            .map(|c| ControlNode {
                name: c.name.clone(),
                label: c.label.clone(),
                port: c.port.unwrap_or(0),
                primitive: Primitive {
                    kind: c.kind.unwrap_or(PrimitiveKind::Bell),
                    widths: c
                        .widths
                        .iter()
                        .map(|w| w.clone().unwrap_or(Expr::Const(0.0)))
                        .collect(),
                    values: c
                        .values
                        .iter()
                        .map(|w| w.clone().unwrap_or(Expr::Const(0.0)))
                        .collect(),
                },
                points: c.points.clone(),
            })
            .collect();
        let ports = self
            .ports
            .iter()
            .map(|p| OutputPort {
                name: p.name.clone(),
                joint: p.joint.unwrap_or(1),
            })
            .collect();
        let params = self
            .params
            .iter()
            .map(|p| Param {
                name: p.name.clone(),
                init: p.init,
                lo: p.lo,
                hi: p.hi,
                site: p.site,
            })
            .collect();
        let mut graph = EventGraph {
            points: std::mem::take(&mut self.points),
            edges,
            events,
            controls,
            ports,
            start: self.start.unwrap_or(0),
            end: self.end.unwrap_or(0),
            params,
            objective: self.objective.clone(),
            aggregates: Vec::new(),
        };
        // Lowering leaves every aggregate at slot 0; the slots are the graph's.
        graph.number_aggregates();
        Program {
            graph,
            world: self.world,
            learn: self.learn.clone(),
        }
    }
}

/// A number for messages: short, without noise digits.
pub(crate) fn fmt_num(x: f64) -> String {
    if x.is_infinite() {
        return if x > 0.0 {
            "+inf".into()
        } else {
            "-inf".into()
        };
    }
    let r = (x * 1e6).round() / 1e6;
    format!("{r}")
}

#[cfg(test)]
mod tests;
