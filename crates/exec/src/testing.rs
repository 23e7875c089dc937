//! Helpers for exercising the dispatcher without the parser or the simulator: a small
//! builder of compiled graphs and a scripted plant whose events happen at given times.

use std::fmt::Write as _;

use crate::Dispatcher;
use egc_graph::{
    ControlId, ControlNode, Edge, EdgeId, EventGraph, EventId, EventKind, EventNode, Expr,
    OutputPort, Param, ParamSite, Point, PointId, PointOwner, PortId, Primitive, PrimitiveKind,
    State,
};
use egc_sim::Signal;

/// Builds an [`EventGraph`] by hand. The start node is created with the builder.
#[derive(Clone, Debug)]
pub struct GraphBuilder {
    g: EventGraph,
}

impl Default for GraphBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl GraphBuilder {
    /// A graph holding only the start node `Es`; `end` must be declared before `build`.
    pub fn new() -> Self {
        let mut b = GraphBuilder {
            g: EventGraph {
                points: Vec::new(),
                edges: Vec::new(),
                events: Vec::new(),
                controls: Vec::new(),
                ports: Vec::new(),
                start: 0,
                end: 0,
                params: Vec::new(),
                objective: None,
                aggregates: Vec::new(),
                loops: Vec::new(),
                samples: Vec::new(),
                stop: None,
            },
        };
        b.add_event("Es", EventKind::Start, None);
        b
    }

    fn add_event(&mut self, name: &str, kind: EventKind, condition: Option<Expr>) -> EventId {
        let id = self.g.events.len();
        let point = self.g.points.len();
        self.g.points.push(Point {
            name: name.to_string(),
            owner: PointOwner::Event(id),
            incoming: None,
            outgoing: Vec::new(),
        });
        self.g.events.push(EventNode {
            name: name.to_string(),
            label: None,
            kind,
            point,
            condition,
        });
        id
    }

    /// The start node.
    pub fn start(&self) -> EventId {
        self.g.start
    }

    /// An event node.
    pub fn event(&mut self, name: &str, condition: Expr) -> EventId {
        self.add_event(name, EventKind::Event, Some(condition))
    }

    /// The end node.
    pub fn end(&mut self, name: &str, condition: Expr) -> EventId {
        let id = self.add_event(name, EventKind::End, Some(condition));
        self.g.end = id;
        id
    }

    /// An output port driving `joint`.
    pub fn port(&mut self, name: &str, joint: egc_sim::PartIndex) -> PortId {
        self.g.ports.push(OutputPort {
            name: name.to_string(),
            joint,
        });
        self.g.ports.len() - 1
    }

    /// A learnable parameter at `init`, for the metric of edge `site` or any other use.
    pub fn param(&mut self, name: &str, init: f64, lo: f64, hi: f64, site: ParamSite) -> Expr {
        self.g.params.push(Param {
            name: name.to_string(),
            init,
            lo,
            hi,
            site,
        });
        Expr::Param(self.g.params.len() - 1)
    }

    /// A bell C-node on `port` (points `NAME.start`, `NAME.peak`, `NAME.end`).
    pub fn bell(
        &mut self,
        name: &str,
        port: PortId,
        width_b: Expr,
        width_f: Expr,
        peak: Expr,
    ) -> ControlId {
        let primitive = Primitive {
            kind: PrimitiveKind::Bell,
            widths: vec![width_b, width_f],
            values: vec![peak],
            signals: Vec::new(),
        };
        self.control(name, port, primitive)
    }

    /// A bell whose widths and peak are constants, the form most hand-built graphs use.
    pub fn const_bell(
        &mut self,
        name: &str,
        port: PortId,
        width_b: f64,
        width_f: f64,
        peak: f64,
    ) -> ControlId {
        let (b, f, p) = (
            Expr::Const(width_b),
            Expr::Const(width_f),
            Expr::Const(peak),
        );
        self.bell(name, port, b, f, p)
    }

    /// A servo C-node on `port` (points `NAME.start`, `NAME.end`): `values` are target,
    /// kp, kd, limit; `signals` state and rate.
    pub fn servo(
        &mut self,
        name: &str,
        port: PortId,
        width: Expr,
        values: [Expr; 4],
        signals: [Expr; 2],
    ) -> ControlId {
        let primitive = Primitive {
            kind: PrimitiveKind::Servo,
            widths: vec![width],
            values: values.into(),
            signals: signals.into(),
        };
        self.control(name, port, primitive)
    }

    /// A C-node of `primitive` on `port`, with a point `NAME.POINT` for each of its
    /// kind's points.
    fn control(&mut self, name: &str, port: PortId, primitive: Primitive) -> ControlId {
        let id = self.g.controls.len();
        let mut points = Vec::new();
        for (index, pname) in primitive.kind.point_names().iter().enumerate() {
            points.push(self.g.points.len());
            self.g.points.push(Point {
                name: format!("{name}.{pname}"),
                owner: PointOwner::Control { node: id, index },
                incoming: None,
                outgoing: Vec::new(),
            });
        }
        self.g.controls.push(ControlNode {
            name: name.to_string(),
            label: None,
            port,
            primitive,
            points,
        });
        id
    }

    /// The point of event `e`.
    pub fn ev(&self, e: EventId) -> PointId {
        self.g.events[e].point
    }

    /// Control point `index` (0 start, 1 peak, 2 end for a bell) of C-node `c`.
    pub fn cp(&self, c: ControlId, index: usize) -> PointId {
        self.g.controls[c].points[index]
    }

    /// A bell's three points: start, peak, end.
    pub fn bell_points(&self, c: ControlId) -> (PointId, PointId, PointId) {
        (self.cp(c, 0), self.cp(c, 1), self.cp(c, 2))
    }

    /// A general edge. `is_lead` must agree with the metric's sign (Constraint 8).
    pub fn edge_full(
        &mut self,
        from: PointId,
        to: PointId,
        m0: Option<Expr>,
        m: Option<Expr>,
        is_lead: bool,
    ) -> EdgeId {
        let id = self.g.edges.len();
        let is_ee = matches!(self.g.points[from].owner, PointOwner::Event(_))
            && matches!(self.g.points[to].owner, PointOwner::Event(_));
        self.g.edges.push(Edge {
            from,
            to,
            m0,
            m,
            is_ee,
            is_lead,
            hold_off: None,
            is_back: false,
        });
        self.g.points[from].outgoing.push(id);
        self.g.points[to].incoming = Some(id);
        id
    }

    /// A loop: the `repeat` edge `from -> head` (with optional `by` and `predict`),
    /// at most `max_laps` laps, ending once one of `exits` has occurred.
    pub fn repeat(
        &mut self,
        from: EventId,
        head: EventId,
        m0: Option<Expr>,
        m: Option<Expr>,
        max_laps: Option<u64>,
        exits: Vec<EventId>,
    ) -> EdgeId {
        let id = self.g.edges.len();
        let (f, t) = (self.ev(from), self.ev(head));
        self.g.edges.push(Edge {
            from: f,
            to: t,
            m0,
            m,
            is_ee: true,
            is_lead: false,
            hold_off: None,
            is_back: true,
        });
        self.g.points[f].outgoing.push(id);
        self.g.loops.push(egc_graph::Loop {
            head,
            back_edge: id,
            max_laps,
            exits,
        });
        id
    }

    /// Give edge `e` a constant hold-off (`after`).
    pub fn hold_off(&mut self, e: EdgeId, seconds: f64) {
        self.g.edges[e].hold_off = Some(Expr::Const(seconds));
    }

    /// An edge with a constant offset `by` (a lead when negative).
    pub fn edge(&mut self, from: PointId, to: PointId, by: f64) -> EdgeId {
        self.edge_full(from, to, Some(Expr::Const(by)), None, by < 0.0)
    }

    /// An EE edge with optional `by` (m0) and `predict` (m) parts.
    pub fn ee(&mut self, from: EventId, to: EventId, m0: Option<Expr>, m: Option<Expr>) -> EdgeId {
        let (f, t) = (self.ev(from), self.ev(to));
        self.edge_full(f, t, m0, m, false)
    }

    /// The graph built so far.
    pub fn graph(&self) -> &EventGraph {
        &self.g
    }

    /// The graph, with its aggregates numbered (written with any slot, e.g. 0).
    pub fn build(mut self) -> EventGraph {
        self.g.number_aggregates();
        self.g
    }
}

/// A signal as a function of time.
pub type Script = Box<dyn Fn(f64) -> f64>;

/// A scripted plant: time, contact intervals per link and scripted signals.
pub struct ScriptedPlant {
    pub t: f64,
    /// (link, from, to): `contact(Llink)` holds for from <= t < to.
    contacts: Vec<(egc_sim::PartIndex, f64, f64)>,
    signals: Vec<(Signal, Script)>,
}

impl Default for ScriptedPlant {
    fn default() -> Self {
        Self::new()
    }
}

impl ScriptedPlant {
    pub fn new() -> Self {
        ScriptedPlant {
            t: 0.0,
            contacts: Vec::new(),
            signals: Vec::new(),
        }
    }

    /// `contact(Llink)` holds for `from <= t < to` (with the instants' tolerance).
    pub fn contact_between(mut self, link: egc_sim::PartIndex, from: f64, to: f64) -> Self {
        self.contacts.push((link, from, to));
        self
    }

    /// `signal` reads `f(t)`; unscripted signals read 0 (`Signal::Time` reads t).
    pub fn signal(mut self, signal: Signal, f: impl Fn(f64) -> f64 + 'static) -> Self {
        self.signals.push((signal, Box::new(f)));
        self
    }
}

impl State for ScriptedPlant {
    fn signal(&self, signal: Signal) -> f64 {
        if let Some((_, f)) = self.signals.iter().find(|(s, _)| *s == signal) {
            return f(self.t);
        }
        if signal == Signal::Time { self.t } else { 0.0 }
    }

    fn contact(&self, link: Option<egc_sim::PartIndex>) -> bool {
        self.contacts.iter().any(|&(l, from, to)| {
            link.is_none_or(|k| k == l) && self.t >= from - 1e-9 && self.t < to - 1e-9
        })
    }
}

/// Drive a dispatcher over the instants 0, dt, ..., duration; `each` sees it after every
/// step.
pub fn drive(
    d: &mut Dispatcher<'_>,
    plant: &mut ScriptedPlant,
    dt: f64,
    duration: f64,
    mut each: impl FnMut(&Dispatcher<'_>),
) {
    let steps = (duration / dt + 1e-9).floor() as usize;
    for k in 0..=steps {
        plant.t = k as f64 * dt;
        d.step(plant.t, plant);
        each(d);
    }
}

/// What a user sees of a run: events, points and diagnostics with their times.
pub fn trace(d: &Dispatcher<'_>) -> String {
    let g = d.graph();
    let mut s = String::new();
    for &(e, t) in d.occurred_events() {
        let _ = writeln!(s, "event {:<12} {t:.4}", g.events[e].name);
    }
    for &(p, t) in d.occurred_points() {
        let _ = writeln!(s, "point {:<12} {t:.4}", g.points[p].name);
    }
    for diag in d.diagnostics() {
        let _ = writeln!(
            s,
            "{} at {:.4} [{}]: {}",
            diag.code, diag.time, diag.subject, diag.message
        );
    }
    let _ = writeln!(s, "end reached: {}, over: {}", d.end_reached(), d.is_over());
    s
}

/// 12 C-nodes on Es/E1/E2 (thesis Fig. 5.2 layout: lead, brace, push, balance), plus
/// `extra` nodes hanging from an event behind two unpredicted events that never occur.
pub fn sized_graph(extra: usize) -> EventGraph {
    let mut b = GraphBuilder::new();
    let ports: Vec<_> = (1..=3).map(|j| b.port(&format!("u{j}"), j)).collect();
    let e1 = b.event("E1", Expr::Contact(Some(3)));
    let e2 = b.event("E2", Expr::Not(Box::new(Expr::Contact(None))));
    let e3 = b.event("E3", Expr::Contact(Some(0)));
    let e4 = b.event("E4", Expr::Contact(Some(1)));
    let ee = b.end("Ee", Expr::Contact(Some(2)));
    b.ee(
        b.start(),
        e1,
        Some(Expr::Const(0.1)),
        Some(Expr::Signal(Signal::Clearance)),
    );
    b.ee(e1, e2, Some(Expr::Const(0.2)), None);
    b.ee(e2, e3, None, None);
    b.ee(e3, e4, None, None);
    b.ee(e4, ee, None, None);
    let c = |x: f64| Expr::Const(x);
    for (j, &u) in ports.iter().enumerate() {
        let lead = b.bell(&format!("C{}1", j + 1), u, c(0.1), c(0.1), c(5.0));
        b.edge(b.ev(e1), b.cp(lead, 1), -0.1);
        let brace = b.bell(&format!("C{}2", j + 1), u, c(0.05), c(0.05), c(3.0));
        b.edge(b.ev(e1), b.cp(brace, 0), 0.01);
        let push = b.bell(&format!("C{}3", j + 1), u, c(0.05), c(0.1), c(-2.0));
        b.edge(b.cp(brace, 2), b.cp(push, 0), 0.02);
        let balance = b.bell(&format!("C{}4", j + 1), u, c(0.1), c(0.1), c(1.0));
        b.edge(b.ev(e2), b.cp(balance, 0), 0.05);
    }
    for i in 0..extra {
        let u = ports[i % 3];
        let x = b.bell(&format!("X{i}"), u, c(0.1), c(0.1), c(1.0));
        b.edge(b.ev(e4), b.cp(x, 0), 0.01 * (i % 50) as f64);
    }
    b.build()
}

/// The plant for [`sized_graph`]: landing at 0.52 (predicted by a falling remaining
/// time), take-off at 0.8; E3, E4 and the end never occur.
pub fn sized_graph_plant() -> ScriptedPlant {
    ScriptedPlant::new()
        .contact_between(3, 0.52, 0.8)
        .signal(Signal::Clearance, |t| (0.4 - t).max(0.01))
}
