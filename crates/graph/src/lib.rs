//! The compiled EventGraph (thesis 3.3): points and edges below, nodes above.
//!
//! Plain indices everywhere; names are kept only to report results. Nothing here reads
//! text, and nothing is looked up by name when the graph is evaluated.

pub mod expr;

pub use expr::{AggKind, BinOp, Expr, Func, State, WithAggregates};

use egc_sim::{Signal, Variation, World};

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
    /// EE edges: the hold-off [s] (`after`): the to-event is watched for only from this
    /// long after `from` occurred. Evaluated when `from` occurs.
    pub hold_off: Option<Expr>,
    /// The `repeat` edge of a [`Loop`]: from a lap's last event back to its head. It is
    /// not the head's `incoming` edge (that is the loop's way in), and nothing is timed
    /// along it before `from` occurs.
    pub is_back: bool,
}

/// A loop (`repeat FROM -> HEAD ...`): its lap is the head event, every event after it
/// (up to the back edge's `from`, and the branches on the way) and the C-nodes hanging
/// from them. Every node of a lap is re-armed when the next lap reaches it.
#[derive(Clone, Debug, PartialEq)]
pub struct Loop {
    /// The lap's first event.
    pub head: EventId,
    /// The `repeat` edge, from the lap's last event to `head`.
    pub back_edge: EdgeId,
    /// `until N laps`: no more than this many laps (the first counts).
    pub max_laps: Option<u64>,
    /// `until EVENT`: no lap begins once one of these events has occurred.
    pub exits: Vec<EventId>,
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
    /// A saturated PD servo (the closed-loop primitive beside the bell, thesis chapter
    /// 6's "primitives beyond the bell"): points start, end; width `width`; values
    /// target, kp, kd, limit (fixed when it starts); signals state, rate (read at every
    /// instant). Output: clamp(kp (target - state) - kd rate, -|limit|, |limit|).
    Servo,
}

impl PrimitiveKind {
    /// Every primitive, by the name a file calls it.
    pub const ALL: [(&'static str, PrimitiveKind); 2] = [
        ("bell", PrimitiveKind::Bell),
        ("servo", PrimitiveKind::Servo),
    ];

    /// The primitive a file names `name`.
    pub fn from_name(name: &str) -> Option<PrimitiveKind> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|&(_, k)| k)
    }

    /// How a file names it.
    pub fn name(self) -> &'static str {
        match self {
            PrimitiveKind::Bell => "bell",
            PrimitiveKind::Servo => "servo",
        }
    }

    /// The names of the control points, in time order.
    pub fn point_names(self) -> &'static [&'static str] {
        match self {
            PrimitiveKind::Bell => &["start", "peak", "end"],
            PrimitiveKind::Servo => &["start", "end"],
        }
    }

    /// The names of the width arguments (one per interval between points).
    pub fn width_names(self) -> &'static [&'static str] {
        match self {
            PrimitiveKind::Bell => &["width_b", "width_f"],
            PrimitiveKind::Servo => &["width"],
        }
    }

    /// The names of the value arguments, evaluated when the node starts.
    pub fn value_names(self) -> &'static [&'static str] {
        match self {
            PrimitiveKind::Bell => &["peak"],
            PrimitiveKind::Servo => &["target", "kp", "kd", "limit"],
        }
    }

    /// The names of the signal arguments, evaluated at every instant the node is active.
    pub(crate) fn signal_names(self) -> &'static [&'static str] {
        match self {
            PrimitiveKind::Bell => &[],
            PrimitiveKind::Servo => &["state", "rate"],
        }
    }

    /// Every argument name: widths, values, signals (the order of [`Primitive`]'s
    /// vectors, and of a parameter's `arg` index).
    pub fn arg_names(self) -> impl Iterator<Item = &'static str> {
        let k = self;
        k.width_names()
            .iter()
            .chain(k.value_names())
            .chain(k.signal_names())
            .copied()
    }

    /// The signal at `t`, given the points' current times, the value arguments and the
    /// signal arguments' values now.
    pub fn output(self, t: f64, times: &[f64], values: &[f64], signals: &[f64]) -> f64 {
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
            PrimitiveKind::Servo => {
                let (target, kp, kd, limit) = (values[0], values[1], values[2], values[3]);
                let (x, v) = (signals[0], signals[1]);
                let u = kp * (target - x) - kd * v;
                let limit = limit.abs();
                // NaN stays NaN (the port skips it) rather than being clamped to a bound.
                if u.is_nan() {
                    u
                } else {
                    u.clamp(-limit, limit)
                }
            }
        }
    }
}

/// A primitive: its kind, widths Δt_j, value and signal arguments, each an expression.
#[derive(Clone, Debug, PartialEq)]
pub struct Primitive {
    pub kind: PrimitiveKind,
    /// One per interval between consecutive points (`kind.width_names()` order).
    pub widths: Vec<Expr>,
    /// `kind.value_names()` order.
    pub values: Vec<Expr>,
    /// `kind.signal_names()` order.
    pub signals: Vec<Expr>,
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
    /// The moving joint's number, from 1 (the hopper's 1..=3).
    pub joint: egc_sim::PartIndex,
}

/// Where a `learn` value lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamSite {
    /// The m0 (`by`) of an edge.
    EdgeMetric(EdgeId),
    /// Argument `arg` (name from the primitive's width then value names) of a C-node.
    PrimitiveArg { node: ControlId, arg: usize },
    /// The hold-off (`after`) of an EE edge.
    EdgeHoldOff(EdgeId),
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
    /// `maximize at stop:`: evaluated when the run ends, however it ends (`at` is then
    /// `None` and not read).
    pub at_stop: bool,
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
    /// The loops (`repeat` edges); empty for a one-shot graph.
    pub loops: Vec<Loop>,
    /// The values recorded at events (`X@E`, `count(E)`) the expressions read, by slot.
    pub samples: Vec<Sample>,
    /// `stop when COND;`: the run ends at the first instant COND holds.
    pub stop: Option<Expr>,
}

/// What the executor records when an event occurs: a sampled value `X@E`, or the
/// number of times it has occurred, `count(E)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Recorded {
    Value(Signal),
    Count,
}

/// One recorded value of an event.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    pub recorded: Recorded,
    pub event: EventId,
    /// Where the executor keeps it in the parameter vector (after the `learn` ones).
    pub index: usize,
}

impl EventGraph {
    /// The initial values of the parameter vector.
    pub fn initial_params(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.init).collect()
    }

    /// Every expression of the graph, each once (not those nested in others):
    /// conditions, metrics, hold-offs, primitive arguments, the objective, the `stop`
    /// rule. The aggregates' own copies of their arguments are not among them.
    pub fn exprs(&self) -> impl Iterator<Item = &Expr> {
        let conditions = self.events.iter().filter_map(|e| e.condition.as_ref());
        let edges = self
            .edges
            .iter()
            .flat_map(|e| e.m0.iter().chain(&e.m).chain(&e.hold_off));
        let controls = self.controls.iter().flat_map(|c| {
            let p = &c.primitive;
            p.widths.iter().chain(&p.values).chain(&p.signals)
        });
        conditions
            .chain(edges)
            .chain(controls)
            .chain(self.objective.iter().map(|o| &o.expr))
            .chain(&self.stop)
    }

    /// Whether an expression reads a whole-body quantity (`com.…`, `mom.…`): a run of a
    /// graph that reads none need not compute them at every step.
    pub fn reads_whole_body(&self) -> bool {
        self.exprs()
            .any(|e| e.reads(&|s| matches!(s, Signal::Body(_))))
    }

    /// [`EventGraph::exprs`], to rewrite them.
    pub(crate) fn exprs_mut(&mut self) -> impl Iterator<Item = &mut Expr> {
        let conditions = self.events.iter_mut().filter_map(|e| e.condition.as_mut());
        let edges = self
            .edges
            .iter_mut()
            .flat_map(|e| e.m0.iter_mut().chain(&mut e.m).chain(&mut e.hold_off));
        let controls = self.controls.iter_mut().flat_map(|c| {
            let p = &mut c.primitive;
            p.widths
                .iter_mut()
                .chain(&mut p.values)
                .chain(&mut p.signals)
        });
        conditions
            .chain(edges)
            .chain(controls)
            .chain(self.objective.iter_mut().map(|o| &mut o.expr))
            .chain(&mut self.stop)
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
        for x in self.exprs_mut() {
            x.visit_aggregates_mut(&mut number);
        }
        self.aggregates = list;
    }

    /// Give every `Expr::Sampled` its place in the parameter vector: slot `i` of
    /// [`EventGraph::samples`] at `params.len() + i`.
    pub fn number_samples(&mut self) {
        let base = self.params.len();
        let mut visit = |x: &mut Expr| {
            if let Expr::Sampled { slot, index, .. } | Expr::Count { slot, index } = x {
                *index = base + *slot;
            }
        };
        for x in self.exprs_mut() {
            x.visit_samples_mut(&mut visit);
        }
        // Aggregates keep a copy of their argument (for states with no history).
        for a in &mut self.aggregates {
            a.arg.visit_samples_mut(&mut visit);
        }
        for (i, s) in self.samples.iter_mut().enumerate() {
            s.index = base + i;
        }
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
    /// Worlds each candidate is scored on, drawn from the world block's spreads.
    pub worlds: Option<usize>,
    /// `mean` or `worst`: how a candidate's scores on its worlds make its fitness.
    pub score: Option<String>,
}

/// A checked file: the graph, the world it runs in, and the learning defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    pub graph: EventGraph,
    pub world: World,
    /// The worlds around `world` that the file's spreads declare (empty: `world` only).
    pub variation: Variation,
    pub learn: LearnSettings,
}
