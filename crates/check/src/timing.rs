//! Timing analysis: in which order the point times are computed, and how early each
//! point can come.
//!
//! A point's time follows from its reference (the from-point of its incoming edge) or,
//! for a control point without one, from the anchors around it in its node (Algorithm
//! 13). If these dependencies form a cycle, no time can be computed: EG132. Otherwise,
//! in that order, every point's time is bounded relative to the event its control-only
//! subgraph hangs from, by interval arithmetic over the metrics and the primitives'
//! widths, over the `learn` bounds and at the initial values. From these bounds
//! [`super::order`] checks Constraint 7, and a control node that cannot start before the
//! world's `duration` is EG201 (a warning).

use egc_diag::Diagnostic;
use egc_diag::problems::metrics::{NeverActive, TimingCycle};
use egc_graph::{Expr, Point, PointId, PointOwner};
use egc_sim::{World, initial_observation};
use egc_syntax::ast::Span;

use super::interval::{self, Interval};
use super::metric_sign::Signs;
use super::suggest::code_list;
use super::{Analysis, EdgeInfo, fmt_num, order};

/// What the timing analysis reads of the checked file.
pub(crate) struct Model<'a> {
    pub points: &'a [Point],
    pub edges: &'a [EdgeInfo],
    /// Which edges lead, and below which timing is not analysed.
    pub signs: &'a Signs,
    pub control_widths: Vec<&'a [Option<Expr>]>,
    pub control_points: Vec<&'a [PointId]>,
    pub control_spans: Vec<(&'a str, Span)>,
    pub event_points: Vec<PointId>,
    pub event_names: Vec<&'a str>,
    pub start: usize,
    /// Parameter ranges: over their bounds, and at their initial values.
    pub bounds: &'a [Interval],
    pub init: &'a [Interval],
    pub init_values: &'a [f64],
    pub world: &'a World,
}

/// A point's time relative to one event E: over all learnable values, and at the
/// initial values.
#[derive(Clone, Copy, Debug)]
pub(super) struct Rel {
    /// E, the event the point hangs from.
    pub root: usize,
    pub bounds: Interval,
    pub init: Interval,
}

impl Rel {
    /// Later by `(bounds, init)`.
    fn plus(&self, (b, i): (Interval, Interval)) -> Rel {
        Rel {
            root: self.root,
            bounds: self.bounds.plus(b),
            init: self.init.plus(i),
        }
    }

    /// Earlier by `(bounds, init)`.
    fn minus(&self, (b, i): (Interval, Interval)) -> Rel {
        Rel {
            root: self.root,
            bounds: self.bounds.minus(b),
            init: self.init.minus(i),
        }
    }
}

/// What is known of the delay of the EE edge into an event.
#[derive(Clone, Copy, Debug)]
pub(super) enum Delay {
    /// Lower bounds of the delay: over the learnable values, and at the initial values.
    Known {
        lo: f64,
        init: f64,
        edge: usize,
        predicted: bool,
    },
    /// Neither `by` nor `predict`.
    Unpredicted { edge: usize },
}

/// The points an unanchored control point is placed from (Algorithm 13): the anchors
/// before and after it in its node.
fn neighbours(m: &Model, node: usize, index: usize) -> (Option<usize>, Option<usize>) {
    let pts = m.control_points[node];
    let anchored = |i: usize| m.points[pts[i]].incoming.is_some();
    let before = (0..index).rev().find(|&i| anchored(i));
    let after = (index + 1..pts.len()).find(|&i| anchored(i));
    (before, after)
}

/// The timing passes: EG132, then Constraint 7 ([`order`]) and EG201.
pub(super) fn check_timing(a: &Analysis, signs: &Signs, sink: &mut Vec<Diagnostic>) {
    let (d, l) = (a.declared, a.lowered);
    let init: Vec<Interval> = l.params.iter().map(|p| Interval::point(p.init)).collect();
    let init_values: Vec<f64> = l.params.iter().map(|p| p.init).collect();
    let model = Model {
        points: &l.points,
        edges: &l.edges,
        signs,
        control_widths: l.controls.iter().map(|c| c.widths.as_slice()).collect(),
        control_points: d.controls.iter().map(|c| c.points.as_slice()).collect(),
        control_spans: d
            .controls
            .iter()
            .map(|c| (c.name.as_str(), c.name_span))
            .collect(),
        event_points: d.events.iter().map(|e| e.point).collect(),
        event_names: d.events.iter().map(|e| e.name.as_str()).collect(),
        start: d.start.unwrap_or(0),
        bounds: &a.bounds,
        init: &init,
        init_values: &init_values,
        world: &a.setting.world,
    };
    let found = match Times::of(&model) {
        Ok(times) => {
            let mut found = order::check(&model, &times);
            found.extend(never_active(&model, &times));
            found
        }
        Err(cycle) => vec![*cycle],
    };
    sink.extend(found);
}

/// How early every point can come.
pub(super) struct Times {
    /// Per point: its time relative to each event it hangs from.
    pub rel: Vec<Vec<Rel>>,
    /// Per event: the lower bound of its absolute time.
    pub event_abs: Vec<f64>,
    /// Per event: the delay of its incoming EE edge, if it has one.
    pub delays: Vec<Option<Delay>>,
    /// Per event that heads a loop: the delay of its `repeat` edge, which makes that
    /// edge's from-event its previous event from the second lap on (Constraint 7 per
    /// lap).
    pub back_delays: Vec<Option<Delay>>,
}

impl Times {
    /// The bounds of every point's time, or EG132 if the times depend on each other in a
    /// cycle.
    fn of(m: &Model) -> Result<Times, Box<Diagnostic>> {
        let n = m.points.len();
        // The points each point's time is computed from.
        let mut deps: Vec<Vec<PointId>> = vec![Vec::new(); n];
        for (p, point) in m.points.iter().enumerate() {
            if let Some(e) = point.incoming {
                deps[p].push(m.edges[e].from);
            } else if let PointOwner::Control { node, index } = point.owner {
                let (a, b) = neighbours(m, node, index);
                let pts = m.control_points[node];
                deps[p].extend(a.map(|i| pts[i]));
                deps[p].extend(b.map(|i| pts[i]));
            }
        }
        // Kahn's algorithm: a topological order, or the points caught in a cycle.
        let mut indegree: Vec<usize> = deps.iter().map(Vec::len).collect();
        let mut dependents: Vec<Vec<PointId>> = vec![Vec::new(); n];
        for (p, d) in deps.iter().enumerate() {
            for &q in d {
                dependents[q].push(p);
            }
        }
        let mut order: Vec<PointId> = (0..n).filter(|&p| indegree[p] == 0).collect();
        let mut head = 0;
        while head < order.len() {
            let p = order[head];
            head += 1;
            for &q in &dependents[p] {
                indegree[q] -= 1;
                if indegree[q] == 0 {
                    order.push(q);
                }
            }
        }
        if order.len() < n {
            return Err(Box::new(cycle(m, &deps, &indegree)));
        }
        Ok(Times::in_order(m, &order))
    }

    /// The bounds, computed point by point in a topological `order`.
    fn in_order(m: &Model, order: &[PointId]) -> Times {
        let n = m.points.len();
        let widths: Vec<Vec<(Interval, Interval)>> = m
            .control_widths
            .iter()
            .map(|ws| {
                ws.iter()
                    .map(|w| match w {
                        Some(w) => (interval::range(w, m.bounds), interval::range(w, m.init)),
                        None => (Interval::ALL, Interval::ALL),
                    })
                    .collect()
            })
            .collect();
        let metric = |e: &EdgeInfo| match &e.m0 {
            Some(x) => (interval::range(x, m.bounds), interval::range(x, m.init)),
            None => (Interval::point(0.0), Interval::point(0.0)),
        };
        let obs = initial_observation(m.world);
        // The delay of the EE edge `e`: by its metric or, without one, by its est-metric
        // before any execution (the prediction at t = 0).
        let delay_of = |e: usize| {
            let edge = &m.edges[e];
            match (&edge.m0, &edge.m) {
                (Some(_), _) => {
                    let (b, i) = metric(edge);
                    Delay::Known {
                        lo: b.lo,
                        init: i.lo,
                        edge: e,
                        predicted: false,
                    }
                }
                (None, Some(pred)) => {
                    let v = pred.eval(m.init_values, &obs);
                    Delay::Known {
                        lo: v,
                        init: v,
                        edge: e,
                        predicted: true,
                    }
                }
                (None, None) => Delay::Unpredicted { edge: e },
            }
        };

        let mut rel: Vec<Vec<Rel>> = vec![Vec::new(); n];
        // Absolute lower bound of each event's time, for "never active".
        let mut event_abs: Vec<f64> = vec![0.0; m.event_points.len()];
        let mut delays: Vec<Option<Delay>> = vec![None; m.event_points.len()];
        for &p in order {
            match m.points[p].owner {
                PointOwner::Event(ev) => {
                    rel[p] = vec![Rel {
                        root: ev,
                        bounds: Interval::point(0.0),
                        init: Interval::point(0.0),
                    }];
                    if let Some(e) = m.points[p].incoming {
                        let edge = &m.edges[e];
                        let prev = match m.points[edge.from].owner {
                            PointOwner::Event(pe) => event_abs[pe],
                            PointOwner::Control { .. } => 0.0,
                        };
                        let delay = delay_of(e);
                        // A metric's lower bound delays the event after its previous one;
                        // a prediction is no bound, and leaves it at the previous one.
                        event_abs[ev] = match delay {
                            Delay::Known {
                                lo,
                                predicted: false,
                                ..
                            } => prev + lo.max(0.0),
                            _ => prev,
                        };
                        delays[ev] = Some(delay);
                    }
                }
                PointOwner::Control { node, index } => {
                    if let Some(e) = m.points[p].incoming {
                        if m.signs.broken[e] {
                            continue; // reported already; nothing to say below it
                        }
                        let shift = metric(&m.edges[e]);
                        rel[p] = rel[m.edges[e].from].iter().map(|r| r.plus(shift)).collect();
                        continue;
                    }
                    // Algorithm 13: step back from the next anchor, forward from the
                    // previous one, or split the time between the two.
                    let pts = m.control_points[node];
                    let w = &widths[node];
                    if m.control_widths[node].iter().any(Option::is_none) {
                        continue; // a width is missing or wrong, reported already
                    }
                    let sum = |from: usize, to: usize| {
                        (from..to).fold((Interval::point(0.0), Interval::point(0.0)), |acc, j| {
                            let (b, i) =
                                w.get(j).copied().unwrap_or((Interval::ALL, Interval::ALL));
                            (acc.0.plus(b), acc.1.plus(i))
                        })
                    };
                    rel[p] = match neighbours(m, node, index) {
                        (None, Some(b)) => {
                            let shift = sum(index, b);
                            rel[pts[b]].iter().map(|r| r.minus(shift)).collect()
                        }
                        (Some(a), None) => {
                            let shift = sum(a, index);
                            rel[pts[a]].iter().map(|r| r.plus(shift)).collect()
                        }
                        (Some(a), Some(b)) => rel[pts[a]]
                            .iter()
                            .map(|ra| {
                                match rel[pts[b]].iter().find(|rb| rb.root == ra.root) {
                                    Some(rb) => Rel {
                                        root: ra.root,
                                        bounds: ra.bounds.hull(rb.bounds),
                                        init: ra.init.hull(rb.init),
                                    },
                                    // The later anchor hangs from another event: the point
                                    // is at least as late as the earlier anchor.
                                    None => Rel {
                                        root: ra.root,
                                        bounds: Interval::new(ra.bounds.lo, f64::INFINITY),
                                        init: Interval::new(ra.init.lo, f64::INFINITY),
                                    },
                                }
                            })
                            .collect(),
                        (None, None) => Vec::new(),
                    };
                }
            }
        }
        // The `repeat` edges: their delays, as an incoming edge's above.
        let mut back_delays: Vec<Option<Delay>> = vec![None; m.event_points.len()];
        for (e, edge) in m.edges.iter().enumerate().filter(|(_, e)| e.is_back) {
            let PointOwner::Event(ev) = m.points[edge.to].owner else {
                continue;
            };
            back_delays[ev] = Some(delay_of(e));
        }
        Times {
            rel,
            event_abs,
            delays,
            back_delays,
        }
    }
}

/// EG201: control nodes whose earliest point comes after the world's `duration`.
fn never_active(m: &Model, t: &Times) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for (node, pts) in m.control_points.iter().enumerate() {
        let (cname, cspan) = m.control_spans[node];
        let earliest_abs = pts
            .iter()
            .flat_map(|&p| &t.rel[p])
            .map(|r| t.event_abs[r.root] + r.bounds.lo)
            .fold(f64::INFINITY, f64::min);
        if earliest_abs.is_finite()
            && earliest_abs > m.world.duration + TOLERANCE
            && root_is_start_connected(m)
        {
            let help = if earliest_abs >= 5.0
                && earliest_abs > 2.0 * m.world.duration
                && earliest_abs / 1000.0 < m.world.duration
            {
                format!(
                    "the world's `duration` is {} s, and times are in seconds: if the delays are milliseconds, divide them by 1000 ({} ms is `{}`)",
                    fmt_num(m.world.duration),
                    fmt_num(earliest_abs),
                    fmt_num(earliest_abs / 1000.0)
                )
            } else {
                format!(
                    "the world's `duration` is {} s; shorten the delays or raise `duration`",
                    fmt_num(m.world.duration)
                )
            };
            out.push(
                NeverActive {
                    node: cname.to_string(),
                    earliest: fmt_num(earliest_abs),
                    span: cspan,
                    help,
                }
                .into(),
            );
        }
    }
    out
}

/// How much earlier than a bound a time must be to break it [s].
pub(super) const TOLERANCE: f64 = 1e-9;

/// Absolute times are measured from the start node, which always has time 0.
fn root_is_start_connected(m: &Model) -> bool {
    m.start < m.event_points.len()
}

/// EG132: the points whose times depend on each other in a cycle.
fn cycle(m: &Model, deps: &[Vec<PointId>], indegree: &[usize]) -> Diagnostic {
    let n = m.points.len();
    // Left after Kahn's algorithm: cycles and what hangs below them. Peel off the points
    // nothing left depends on, to keep the cycles themselves.
    let mut left: Vec<bool> = indegree.iter().map(|&d| d > 0).collect();
    let mut outdeg = vec![0usize; n];
    for p in 0..n {
        if left[p] {
            for &q in &deps[p] {
                if left[q] {
                    outdeg[q] += 1;
                }
            }
        }
    }
    let mut stack: Vec<PointId> = (0..n).filter(|&p| left[p] && outdeg[p] == 0).collect();
    while let Some(p) = stack.pop() {
        left[p] = false;
        for &q in &deps[p] {
            if left[q] {
                outdeg[q] -= 1;
                if outdeg[q] == 0 {
                    stack.push(q);
                }
            }
        }
    }
    let mut spans: Vec<(Span, &str)> = m
        .edges
        .iter()
        .filter(|e| left[e.from] && left[e.to])
        .map(|e| (e.span, e.name.as_str()))
        .collect();
    spans.sort();
    let names: Vec<&str> = m
        .points
        .iter()
        .enumerate()
        .filter(|(p, _)| left[*p])
        .map(|(_, pt)| pt.name.as_str())
        .take(6)
        .collect();
    let primary = spans.first().map_or(Span::new(0, 0), |s| s.0);
    TimingCycle {
        points: code_list(&names),
        span: primary,
        others: spans
            .iter()
            .skip(1)
            .take(4)
            .map(|s| (s.0, s.1.to_string()))
            .collect(),
    }
    .into()
}
