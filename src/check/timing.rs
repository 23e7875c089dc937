//! Timing analysis: the order in which point times are computed (cycles), Constraint 7
//! (thesis appendix B) and the warnings about unpredicted events and idle nodes.
//!
//! Every point's time is bounded relative to the event its control-only subgraph hangs
//! from, by interval arithmetic over the metrics and the primitives' widths, placing
//! unanchored points as Algorithm 13 does.

use crate::diag::{Diagnostic, codes};
use crate::graph::{Expr, Point, PointId, PointOwner};
use crate::sim::{World, initial_observation};
use crate::syntax::ast::Span;

use super::interval::{self, Interval};
use super::{EdgeInfo, fmt_num};

/// What the timing analysis reads of the checked file.
pub(crate) struct Model<'a> {
    pub points: &'a [Point],
    pub edges: &'a [EdgeInfo],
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
struct Rel {
    root: usize,
    bounds: Interval,
    init: Interval,
}

/// What is known of the delay of the EE edge into an event.
#[derive(Clone, Copy, Debug)]
enum Delay {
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

pub(crate) fn analyse(m: &Model) -> Vec<Diagnostic> {
    let n = m.points.len();
    let mut out = Vec::new();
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
        out.push(cycle(m, &deps, &indegree));
        return out;
    }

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

    let mut rel: Vec<Vec<Rel>> = vec![Vec::new(); n];
    // Absolute lower bound of each event's time, for "never active".
    let mut event_abs: Vec<f64> = vec![0.0; m.event_points.len()];
    let mut delays: Vec<Option<Delay>> = vec![None; m.event_points.len()];
    for &p in &order {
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
                    delays[ev] = Some(match (&edge.m0, &edge.m) {
                        (Some(_), _) => {
                            let (b, i) = metric(edge);
                            event_abs[ev] = prev + b.lo.max(0.0);
                            Delay::Known {
                                lo: b.lo,
                                init: i.lo,
                                edge: e,
                                predicted: false,
                            }
                        }
                        (None, Some(pred)) => {
                            // The est-metric before any execution: the prediction at t = 0.
                            let v = pred.eval(m.init_values, &obs);
                            event_abs[ev] = prev;
                            Delay::Known {
                                lo: v,
                                init: v,
                                edge: e,
                                predicted: true,
                            }
                        }
                        (None, None) => {
                            event_abs[ev] = prev;
                            Delay::Unpredicted { edge: e }
                        }
                    });
                }
            }
            PointOwner::Control { node, index } => {
                if let Some(e) = m.points[p].incoming {
                    if m.edges[e].broken {
                        continue; // reported already; nothing to say below it
                    }
                    let (b, i) = metric(&m.edges[e]);
                    rel[p] = rel[m.edges[e].from]
                        .iter()
                        .map(|r| Rel {
                            root: r.root,
                            bounds: r.bounds.plus(b),
                            init: r.init.plus(i),
                        })
                        .collect();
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
                        let (b, i) = w.get(j).copied().unwrap_or((Interval::ALL, Interval::ALL));
                        (acc.0.plus(b), acc.1.plus(i))
                    })
                };
                rel[p] = match neighbours(m, node, index) {
                    (None, Some(b)) => {
                        let (sb, si) = sum(index, b);
                        rel[pts[b]]
                            .iter()
                            .map(|r| Rel {
                                root: r.root,
                                bounds: r.bounds.minus(sb),
                                init: r.init.minus(si),
                            })
                            .collect()
                    }
                    (Some(a), None) => {
                        let (sb, si) = sum(a, index);
                        rel[pts[a]]
                            .iter()
                            .map(|r| Rel {
                                root: r.root,
                                bounds: r.bounds.plus(sb),
                                init: r.init.plus(si),
                            })
                            .collect()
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
                                // The later anchor hangs from another event: the point is
                                // at least as late as the earlier anchor.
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

    let tol = 1e-9;
    for (node, pts) in m.control_points.iter().enumerate() {
        let (cname, cspan) = m.control_spans[node];
        // Per root event: the earliest point over the bounds, and at the initial values.
        let mut worst: Vec<(usize, PointId, f64, PointId, f64)> = Vec::new();
        let mut earliest_abs = f64::INFINITY;
        for &p in pts.iter() {
            for r in &rel[p] {
                earliest_abs = earliest_abs.min(event_abs[r.root] + r.bounds.lo);
                match worst.iter_mut().find(|w| w.0 == r.root) {
                    Some(w) => {
                        if r.bounds.lo < w.2 {
                            w.1 = p;
                            w.2 = r.bounds.lo;
                        }
                        if r.init.hi < w.4 {
                            w.3 = p;
                            w.4 = r.init.hi;
                        }
                    }
                    None => worst.push((r.root, p, r.bounds.lo, p, r.init.hi)),
                }
            }
        }
        for (root, p_lo, lo, p_init, init_hi) in worst {
            let ev_name = m.event_names[root];
            match delays[root] {
                Some(Delay::Known {
                    lo: d_lo,
                    init: d_init,
                    edge,
                    predicted,
                }) => {
                    // Constraint 7: no earlier than the previous event.
                    let prev = m.edges[edge].from;
                    let prev_name = &m.points[prev].name;
                    let edge_span = m.edges[edge].span;
                    let after = |d: f64, may: &str| {
                        if predicted {
                            format!(
                                "`{ev_name}` is predicted {} after `{prev_name}` at the start",
                                seconds(d)
                            )
                        } else {
                            format!("`{ev_name}` {may} {} after `{prev_name}`", seconds(d))
                        }
                    };
                    if init_hi < -d_init - tol {
                        out.push(
                            Diagnostic::error(
                                codes::BEFORE_PREVIOUS_EVENT,
                                format!("`{}` comes before `{prev_name}`, the event before `{ev_name}`", m.points[p_init].name),
                                cspan,
                                format!("`{}` is at least {} before `{ev_name}`", m.points[p_init].name, seconds(-init_hi)),
                            )
                            .with_secondary(edge_span, after(d_init, "comes at least"))
                            .with_help(format!("points hanging from `{ev_name}` must not come before `{prev_name}` (Constraint 7): shorten the lead or the widths of `{cname}`")),
                        );
                    } else if lo < -d_lo - tol {
                        out.push(
                            Diagnostic::warning(
                                codes::BEFORE_PREVIOUS_EVENT,
                                format!("`{}` can come before `{prev_name}`, the event before `{ev_name}`", m.points[p_lo].name),
                                cspan,
                                format!("`{}` can be {} before `{ev_name}`", m.points[p_lo].name, seconds(-lo)),
                            )
                            .with_secondary(edge_span, after(d_lo, "can come"))
                            .with_help(format!("some learnable values within their bounds break Constraint 7; tighten the bounds of `{cname}` or of its edge so it stays after `{prev_name}`")),
                        );
                    }
                }
                Some(Delay::Unpredicted { edge }) => {
                    // A direct lead from an unpredicted event is EG003 already.
                    let direct_lead = pts.iter().any(|&q| {
                        m.points[q].incoming.is_some_and(|e| {
                            m.edges[e].is_lead && m.edges[e].from == m.event_points[root]
                        })
                    });
                    if lo < -tol && !direct_lead {
                        out.push(
                            Diagnostic::warning(
                                codes::BEFORE_UNPREDICTED_EVENT,
                                format!("`{}` can be placed before `{ev_name}`, which is not predicted", m.points[p_lo].name),
                                cspan,
                                format!("`{}` can be {} before `{ev_name}`", m.points[p_lo].name, seconds(-lo)),
                            )
                            .with_secondary(m.edges[edge].span, "this edge has neither `by` nor `predict`")
                            .with_help(format!("`{ev_name}` has no estimate until it occurs, so `{cname}` waits for it and then starts late; predict `{ev_name}` or anchor `{cname}` at its first point")),
                        );
                    }
                }
                None => {}
            }
        }
        if earliest_abs.is_finite()
            && earliest_abs > m.world.duration + tol
            && root_is_start_connected(m)
        {
            out.push(
                Diagnostic::warning(
                    codes::NEVER_ACTIVE,
                    format!(
                        "the control node `{cname}` cannot become active before the time limit"
                    ),
                    cspan,
                    format!("starts at {} s at the earliest", fmt_num(earliest_abs)),
                )
                .with_help(format!(
                    "the world's `duration` is {} s; shorten the delays or raise `duration`",
                    fmt_num(m.world.duration)
                )),
            );
        }
    }
    out
}

/// A duration for messages; an unbounded one is "arbitrarily long".
fn seconds(x: f64) -> String {
    if x.is_infinite() {
        "arbitrarily long".to_string()
    } else {
        format!("{} s", fmt_num(x))
    }
}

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
    let mut d = Diagnostic::error(
        codes::CYCLE,
        format!(
            "the times of {} depend on each other in a cycle",
            names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        primary,
        "this edge closes a cycle",
    )
    .with_help(
        "every point's time must follow from the start node; break the cycle by removing an edge",
    );
    for s in spans.iter().skip(1).take(4) {
        d = d.with_secondary(s.0, format!("part of the cycle: `{}`", s.1));
    }
    d
}
