//! The compiled EventGraph (thesis 3.3): points and edges below, nodes above.
//!
//! Plain indices everywhere; names are kept only to report results. Nothing here reads
//! text, and nothing is looked up by name when the graph is evaluated.

pub mod expr;

pub use expr::{AggKind, BinOp, Expr, Func, State, WithAggregates};

use egc_sim::World;

pub type PointId = usize;
pub type EdgeId = usize;
pub type EventId = usize;
pub type ControlId = usize;
pub type PortId = usize;
pub type ParamId = usize;

/// Who a point belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointOwner {
    Event(EventId),
    /// Control point `index` (0-based, in time order) of a C-node.
    Control {
        node: ControlId,
        index: usize,
    },
}

/// A control point or an event's instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// `E1` or `C11.peak`, for reports.
    pub name: String,
    pub owner: PointOwner,
    /// The edge this point is the to-point of (at most one, Constraint 6).
    pub incoming: Option<EdgeId>,
    /// Edges whose reference this point is.
    pub outgoing: Vec<EdgeId>,
}

/// An edge: `to` depends on `from`, offset by the metric (thesis 3.3).
#[derive(Clone, Debug, PartialEq)]
pub struct Edge {
    pub from: PointId,
    pub to: PointId,
    /// m0: signed offset [s], evaluated when `from` occurs (`by`).
    pub m0: Option<Expr>,
    /// m: remaining time [s] to `to`, re-evaluated each step (`predict`, EE edges only).
    pub m: Option<Expr>,
    /// Both ends are event points.
    pub is_ee: bool,
    /// The metric is negative (a lead); fixed when execution starts (Constraint 8).
    pub is_lead: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    Start,
    Event,
    End,
}

/// An E-node: one point and an event condition.
#[derive(Clone, Debug, PartialEq)]
pub struct EventNode {
    pub name: String,
    pub label: Option<String>,
    pub kind: EventKind,
    pub point: PointId,
    /// `None` for the start node (its condition is "execution starts").
    pub condition: Option<Expr>,
}

/// The shape of a primitive's signal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PrimitiveKind {
    /// Points start, peak, end; widths width_b, width_f; value peak (eq. 5.5).
    Bell,
}

impl PrimitiveKind {
    /// The names of the control points, in time order.
    pub fn point_names(self) -> &'static [&'static str] {
        match self {
            PrimitiveKind::Bell => &["start", "peak", "end"],
        }
    }

    /// The names of the width arguments (one per interval between points).
    pub fn width_names(self) -> &'static [&'static str] {
        match self {
            PrimitiveKind::Bell => &["width_b", "width_f"],
        }
    }

    /// The names of the value arguments.
    pub fn value_names(self) -> &'static [&'static str] {
        match self {
            PrimitiveKind::Bell => &["peak"],
        }
    }

    /// The signal at `t`, given the points' current times and the value arguments.
    pub fn output(self, t: f64, times: &[f64], values: &[f64]) -> f64 {
        match self {
            PrimitiveKind::Bell => {
                // eq. 5.5: two half-Gaussians meeting at the peak; a half of zero width
                // contributes nothing.
                let (t1, t2, t3, peak) = (times[0], times[1], times[2], values[0]);
                let sigma = if t < t2 { t2 - t1 } else { t3 - t2 };
                if sigma <= 0.0 {
                    return 0.0;
                }
                let d = t - t2;
                peak * (-(d * d) / (2.0 * sigma * sigma)).exp()
            }
        }
    }
}

/// A primitive: its kind, widths Δt_j and value arguments, each an expression.
#[derive(Clone, Debug, PartialEq)]
pub struct Primitive {
    pub kind: PrimitiveKind,
    /// One per interval between consecutive points (`kind.width_names()` order).
    pub widths: Vec<Expr>,
    /// `kind.value_names()` order.
    pub values: Vec<Expr>,
}

/// A C-node: the points of one primitive and the port input it writes.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlNode {
    pub name: String,
    pub label: Option<String>,
    pub port: PortId,
    pub primitive: Primitive,
    /// In time order, `primitive.kind.point_names()` order.
    pub points: Vec<PointId>,
}

/// An output port: sums its inputs into one joint's torque.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputPort {
    pub name: String,
    /// Joint number, 1..=3.
    pub joint: u8,
}

/// Where a `learn` value lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamSite {
    /// The m0 (`by`) of an edge.
    EdgeMetric(EdgeId),
    /// Argument `arg` (name from the primitive's width then value names) of a C-node.
    PrimitiveArg { node: ControlId, arg: usize },
}

/// One entry of the parameter vector X (thesis eq. 5.2-5.4).
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// A stable name for files: `C11.width_b`, `E1->C11.peak`.
    pub name: String,
    pub init: f64,
    pub lo: f64,
    pub hi: f64,
    pub site: ParamSite,
}

/// What `learn` maximises.
#[derive(Clone, Debug, PartialEq)]
pub struct Objective {
    pub expr: Expr,
    /// Evaluated at this event's occurrence (`None`: the end node's), or at the end of
    /// the run if it never occurs.
    pub at: Option<EventId>,
}

/// A running aggregate of the graph: slot `i` of [`EventGraph::aggregates`].
#[derive(Clone, Debug, PartialEq)]
pub struct Aggregate {
    pub kind: AggKind,
    /// The argument, as in the `Expr::Aggregate` node (aggregates nested in it have
    /// lower slots).
    pub arg: Expr,
}

/// The compiled EventGraph = (Points, Edges, E-nodes, C-nodes, start, end).
#[derive(Clone, Debug, PartialEq)]
pub struct EventGraph {
    pub points: Vec<Point>,
    pub edges: Vec<Edge>,
    pub events: Vec<EventNode>,
    pub controls: Vec<ControlNode>,
    pub ports: Vec<OutputPort>,
    pub start: EventId,
    pub end: EventId,
    pub params: Vec<Param>,
    pub objective: Option<Objective>,
    /// Every running aggregate of the expressions above, by slot, in update order:
    /// an aggregate comes after every aggregate nested in its argument. Filled by
    /// [`EventGraph::number_aggregates`].
    pub aggregates: Vec<Aggregate>,
}

impl EventGraph {
    /// The initial values of the parameter vector.
    pub fn initial_params(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.init).collect()
    }

    /// The event whose point is `p`, if any.
    pub fn event_of(&self, p: PointId) -> Option<EventId> {
        match self.points[p].owner {
            PointOwner::Event(e) => Some(e),
            PointOwner::Control { .. } => None,
        }
    }

    /// Give every `Expr::Aggregate` of the graph its slot and list the aggregates in
    /// update order (inner before outer). Two aggregates with the same kind and argument
    /// share a slot: they have the same value at every instant, so one is kept once.
    pub fn number_aggregates(&mut self) {
        let mut list: Vec<Aggregate> = Vec::new();
        let mut number = |x: &mut Expr| {
            let Expr::Aggregate { kind, slot, arg } = x else {
                return;
            };
            // The argument's own aggregates are numbered already (post-order), so equal
            // arguments compare equal here.
            *slot = match list.iter().position(|a| a.kind == *kind && a.arg == **arg) {
                Some(i) => i,
                None => {
                    list.push(Aggregate {
                        kind: *kind,
                        arg: (**arg).clone(),
                    });
                    list.len() - 1
                }
            };
        };
        for ev in &mut self.events {
            if let Some(c) = &mut ev.condition {
                c.visit_aggregates_mut(&mut number);
            }
        }
        for e in &mut self.edges {
            for x in e.m0.iter_mut().chain(e.m.iter_mut()) {
                x.visit_aggregates_mut(&mut number);
            }
        }
        for c in &mut self.controls {
            let p = &mut c.primitive;
            for x in p.widths.iter_mut().chain(p.values.iter_mut()) {
                x.visit_aggregates_mut(&mut number);
            }
        }
        if let Some(o) = &mut self.objective {
            o.expr.visit_aggregates_mut(&mut number);
        }
        self.aggregates = list;
    }

    /// The EE edge leading into event `e` (its previous event is that edge's `from`).
    pub fn incoming_ee(&self, e: EventId) -> Option<EdgeId> {
        self.points[self.events[e].point]
            .incoming
            .filter(|&i| self.edges[i].is_ee)
    }
}

/// Defaults for `learn` from the file's `learn { }` block (command-line flags override).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LearnSettings {
    pub population: Option<usize>,
    pub children: Option<usize>,
    pub parents: Option<usize>,
    pub mutation: Option<f64>,
    pub generations: Option<usize>,
    pub evaluations: Option<usize>,
    pub runs: Option<usize>,
    pub seed: Option<u64>,
    /// `mgg-spx`, `cmaes`, `sep-cmaes`, `random`.
    pub optimizer: Option<String>,
    /// Initial spread as a fraction of each parameter's range.
    pub init_spread: Option<f64>,
    /// `individual` (thesis D.2) or `gene`.
    pub mutation_mode: Option<String>,
    /// `end` or `fail`: what a candidate whose objective event never occurs is worth.
    pub missed_objective: Option<String>,
    /// CMA-ES samples per generation.
    pub lambda: Option<usize>,
    /// CMA-ES initial step size, as a fraction of each range.
    pub sigma0: Option<f64>,
    /// CMA-ES restarts after every this many evaluations.
    pub restart_every: Option<usize>,
}

/// A checked file: the graph, the world it runs in, and the learning defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    pub graph: EventGraph,
    pub world: World,
    pub learn: LearnSettings,
}
