//! Loops: `repeat` edges, their laps, and what the checker proves of them.
//!
//! A loop is written as a `repeat` edge from the last event of a lap back to its first
//! (the head): `repeat Ap -> Td predict FALL until 20 laps;`. The head keeps its one way
//! in (its `incoming` edge, the entry) and gains this one way back, the only second
//! reference a point may have (Constraint 6 per lap). Every event after the head, and
//! every C-node hanging from those events, belongs to the lap.
//!
//! Checked here, for each loop:
//! - EG151: the edge joins two events, and its to-event is an earlier event of its
//!   from-event's path (or the same event: a lap of one event);
//! - EG152: `until` says how the loop ends: an event, `N laps` (a whole number of at
//!   least 1) or `duration`;
//! - EG153: no loop lies inside another's lap;
//! - EG150 (no Zeno loop): the lap's event edges hold a hold-off (`after`) whose lower
//!   bound is positive in sum, so that laps take a minimum time and the number of laps
//!   within `duration` is bounded. The dispatcher's one-instant wait between events is
//!   the sampler's, not the motion's (a chattering contact would lap every few steps),
//!   so it does not count;
//! - EG154: a hold-off only on an event edge, and never negative;
//! - EG210 (a warning): two pulses on one port, hanging from one event of the lap, whose
//!   active intervals can overlap.
//!
//! For each loop the checker reports its [`LoopBound`]: the proven minimum lap time, the
//! proven maximum number of laps, and the lap time the estimates give before a run (the
//! cycle time of the lap's timed event graph, thesis C.1's est-metrics as its delays).

use serde::Serialize;

use egc_diag::problems::loops::{
    BadLapCount, HoldOffNotEventEdge, LapOverlap, LoopWithoutUntil, NegativeHoldOff, NestedLoop,
    RepeatNotBack, RepeatNotEventEdge, TwoRepeatEdges, UntilControlNode, ZenoLoop,
};
use egc_graph::{self as graph, PointId, PointOwner};
use egc_sim::initial_observation;
use egc_syntax::ast::{self, Span};

use super::interval::{self, Interval};
use egc_diag::Diagnostic;

use super::lower::{Lowered, Lowering};
use super::{Analysis, NodeRef, fmt_num};

/// A `repeat` edge as lowered, before the loop passes.
#[derive(Clone)]
pub(crate) struct LoopInfo {
    /// Index into the checker's edges.
    pub edge: usize,
    pub span: Span,
    pub until: Option<ast::Until>,
    /// The head's event, and the resolved exits, once [`check_loops`] ran.
    pub head: usize,
    pub max_laps: Option<u64>,
    pub exits: Vec<usize>,
    pub bound: Option<LoopBound>,
}

/// What is proven of one loop, for `check --format json` and hover.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoopBound {
    /// The lap's first event.
    pub head: String,
    /// The `repeat` edge, `Ap->Td`.
    pub edge: String,
    /// The events of the cycle, head first.
    pub cycle: Vec<String>,
    /// The shortest a lap can take [s]: the sum of the cycle's hold-off lower bounds.
    pub min_lap_time: f64,
    /// The most laps a run can hold: `until N laps`, and within `duration`,
    /// 1 + floor(duration / min_lap_time).
    pub max_laps: u64,
    /// The lap time the estimates give before any run [s]: the sum of the cycle's
    /// est-metrics at the initial state and values; `None` where an edge is unpredicted.
    pub estimated_lap_time: Option<f64>,
    /// Where the `repeat` edge is written.
    #[serde(skip)]
    pub span: Span,
}

impl LoopBound {
    /// One line for people: hover and `egc check`'s notes.
    pub fn describe(&self) -> String {
        let est = match self.estimated_lap_time {
            Some(t) => format!("; about {} s a lap by the estimates", fmt_num(t)),
            None => String::new(),
        };
        format!(
            "loop `{}` ({}): a lap takes at least {} s, so at most {} laps{est}",
            self.edge,
            self.cycle.join(" -> "),
            fmt_num(self.min_lap_time),
            self.max_laps
        )
    }
}

impl Lowering<'_> {
    /// Whether the `repeat` edge `e` may join the graph; if so, it is recorded as a loop
    /// (its head keeps its entry as `incoming`).
    pub(super) fn repeat_fits(
        &mut self,
        e: &ast::EdgeDecl,
        repeat: &ast::Repeat,
        name: &str,
        is_ee: bool,
        to: PointId,
    ) -> bool {
        if !is_ee {
            self.sink.push(
                RepeatNotEventEdge {
                    edge: name.to_string(),
                    span: e.span,
                }
                .into(),
            );
            return false;
        }
        if let Some(first) = self
            .out
            .loops
            .iter()
            .find(|l| self.out.edges[l.edge].to == to)
        {
            let first_span = first.span;
            self.sink.push(
                TwoRepeatEdges {
                    point: ref_name(&e.to),
                    span: e.span,
                    first: first_span,
                }
                .into(),
            );
            return false;
        }
        self.out.loops.push(LoopInfo {
            edge: self.out.edges.len(),
            span: e.span,
            until: repeat.until.clone(),
            head: 0,
            max_laps: None,
            exits: Vec::new(),
            bound: None,
        });
        true
    }

    /// Whether an `after` clause may stand on the edge `name`.
    pub(super) fn hold_off_fits(
        &mut self,
        span: Span,
        name: &str,
        is_ee: bool,
        lowered: Option<&graph::Expr>,
    ) -> bool {
        if !is_ee {
            self.sink.push(
                HoldOffNotEventEdge {
                    edge: name.to_string(),
                    span,
                }
                .into(),
            );
            return false;
        }
        lowered.is_some()
    }
}

impl Lowered {
    /// Whether the event point `ancestor` lies on the chain of event edges that leads to
    /// the point `p` (or is `p`), over the edges lowered so far.
    pub(super) fn event_reaches(&self, ancestor: PointId, p: PointId) -> bool {
        let mut at = p;
        for _ in 0..=self.points.len() {
            if at == ancestor {
                return true;
            }
            match self.points[at].incoming {
                Some(e) if self.edges[e].is_ee => at = self.edges[e].from,
                _ => return false,
            }
        }
        false
    }
}

/// The loop passes (module docs): EG150-EG154 and EG210. The loops that check clean,
/// with their heads, exits and bounds: what the program and the report are given.
pub(super) fn check_loops(a: &Analysis, sink: &mut Vec<Diagnostic>) -> Vec<LoopInfo> {
    a.check_hold_off_signs(sink);
    let loops = &a.lowered.loops;
    if loops.is_empty() {
        return Vec::new();
    }
    let mut kept = Vec::with_capacity(loops.len());
    for l in loops {
        let mut l = l.clone();
        let edge = &a.lowered.edges[l.edge];
        let (from, to) = (edge.from, edge.to);
        let Some(head) = a.declared.event_of(to) else {
            continue;
        };
        l.head = head;
        if !a.lowered.event_reaches(to, from) {
            let points = &a.lowered.points;
            let (f, h) = (points[from].name.clone(), points[to].name.clone());
            let name = edge.name.clone();
            sink.push(
                RepeatNotBack {
                    edge: name.replace("->", " -> "),
                    last: h.to_string(),
                    first: f.to_string(),
                    span: l.span,
                }
                .into(),
            );
            continue;
        }
        if a.lower_until(&mut l, sink) {
            kept.push(l);
        }
    }
    a.check_nesting(&mut kept, sink);
    for l in &mut kept {
        l.bound = a.bound(l, sink);
    }
    a.check_overlaps(&kept, sink);
    kept
}

impl Analysis<'_> {
    /// Resolve `until`: its events and lap count (EG152, EG101).
    fn lower_until(&self, l: &mut LoopInfo, sink: &mut Vec<Diagnostic>) -> bool {
        let name = self.lowered.edges[l.edge].name.replace("->", " -> ");
        let Some(until) = l.until.clone() else {
            sink.push(
                LoopWithoutUntil {
                    edge: name.to_string(),
                    span: l.span,
                }
                .into(),
            );
            return false;
        };
        let mut ok = true;
        for exit in &until.exits {
            match exit {
                ast::LoopExit::Duration(_) => {}
                ast::LoopExit::Laps { count, span } => {
                    if !(count.is_finite() && *count >= 1.0 && count.fract() == 0.0) {
                        sink.push(
                            BadLapCount {
                                count: fmt_num(*count),
                                span: *span,
                            }
                            .into(),
                        );
                        ok = false;
                    } else if count > &(u64::MAX as f64) {
                        l.max_laps = Some(u64::MAX);
                    } else {
                        let n = *count as u64;
                        l.max_laps = Some(l.max_laps.map_or(n, |m| m.min(n)));
                    }
                }
                ast::LoopExit::Event(ident) => match self.declared.node(ident, sink) {
                    Some(NodeRef::Event(e)) => l.exits.push(e),
                    Some(NodeRef::Unknown) => ok = false,
                    Some(NodeRef::Control(_)) => {
                        sink.push(
                            UntilControlNode {
                                node: ident.name.clone(),
                                span: ident.span,
                            }
                            .into(),
                        );
                        ok = false;
                    }
                    None => ok = false, // `node` reported EG101
                },
            }
        }
        ok
    }

    /// The events of the lap of the loop whose head is `head`: the head and every event
    /// its event edges lead to (not along `repeat` edges).
    fn lap_events(&self, head: usize) -> Vec<usize> {
        let mut seen = vec![false; self.declared.events.len()];
        let mut stack = vec![head];
        seen[head] = true;
        let mut out = Vec::new();
        while let Some(ev) = stack.pop() {
            out.push(ev);
            for &e in &self.lowered.points[self.declared.events[ev].point].outgoing {
                let edge = &self.lowered.edges[e];
                if edge.is_ee
                    && !edge.is_back
                    && let Some(next) = self.declared.event_of(edge.to)
                    && !seen[next]
                {
                    seen[next] = true;
                    stack.push(next);
                }
            }
        }
        out
    }

    /// EG153: a loop whose head lies in another loop's lap.
    fn check_nesting(&self, loops: &mut Vec<LoopInfo>, sink: &mut Vec<Diagnostic>) {
        let laps: Vec<Vec<usize>> = loops.iter().map(|l| self.lap_events(l.head)).collect();
        let mut nested = vec![false; loops.len()];
        for (i, inner) in loops.iter().enumerate() {
            for (j, outer) in loops.iter().enumerate() {
                if i != j && !nested[j] && laps[j].contains(&inner.head) {
                    nested[i] = true;
                    let (iname, oname) = (
                        self.lowered.edges[inner.edge].name.replace("->", " -> "),
                        self.lowered.edges[outer.edge].name.replace("->", " -> "),
                    );
                    sink.push(
                        NestedLoop {
                            inner: iname.to_string(),
                            outer: oname.to_string(),
                            span: inner.span,
                            outer_span: outer.span,
                        }
                        .into(),
                    );
                    break;
                }
            }
        }
        let mut i = 0;
        loops.retain(|_| {
            i += 1;
            !nested[i - 1]
        });
    }

    /// The cycle of a loop, as edges head first (the entry chain from the head to the
    /// back edge's `from`, then the back edge).
    fn cycle_edges(&self, l: &LoopInfo) -> Vec<usize> {
        let mut chain = Vec::new();
        let head = self.declared.events[l.head].point;
        let mut at = self.lowered.edges[l.edge].from;
        while at != head {
            let Some(e) = self.lowered.points[at].incoming else {
                break;
            };
            chain.push(e);
            at = self.lowered.edges[e].from;
        }
        chain.reverse();
        chain.push(l.edge);
        chain
    }

    /// EG150, and the bound of a loop that has a minimum lap time.
    fn bound(&self, l: &LoopInfo, sink: &mut Vec<Diagnostic>) -> Option<LoopBound> {
        let cycle = self.cycle_edges(l);
        let bounds = &self.bounds;
        let min_lap: f64 = cycle
            .iter()
            .filter_map(|&e| self.lowered.edges[e].hold_off.as_ref())
            .map(|h| interval::range(h, bounds).lo.max(0.0))
            .sum();
        let name = self.lowered.edges[l.edge].name.clone();
        let events: Vec<String> = std::iter::once(self.declared.events[l.head].name.clone())
            .chain(
                cycle
                    .iter()
                    .take(cycle.len() - 1)
                    .map(|&e| self.lowered.points[self.lowered.edges[e].to].name.clone()),
            )
            .collect();
        // NaN bounds count as no minimum.
        if min_lap.is_nan() || min_lap <= 0.0 {
            let edges = cycle.iter().take(cycle.len() - 1).take(4);
            let d = ZenoLoop {
                edge: name.replace("->", " -> "),
                events: events.join(" -> "),
                span: l.span,
                edges: edges.map(|&e| self.lowered.edges[e].span).collect(),
            };
            sink.push(d.into());
            return None;
        }
        let duration = self.setting.world.duration;
        let by_time = (duration / min_lap).floor();
        let by_time = if by_time >= (u64::MAX - 1) as f64 {
            u64::MAX
        } else {
            by_time as u64 + 1
        };
        let max_laps = l.max_laps.map_or(by_time, |n| n.min(by_time));
        // The cycle time before any run: the est-metrics at the initial state (C.1).
        let obs = initial_observation(&self.setting.world);
        let init: Vec<f64> = self.lowered.params.iter().map(|p| p.init).collect();
        let estimated = cycle.iter().try_fold(0.0, |acc, &e| {
            let edge = &self.lowered.edges[e];
            if edge.m0.is_none() && edge.m.is_none() {
                return None;
            }
            let part = |x: &Option<graph::Expr>| x.as_ref().map_or(0.0, |x| x.eval(&init, &obs));
            let v = part(&edge.m0) + part(&edge.m);
            v.is_finite().then_some(acc + v)
        });
        Some(LoopBound {
            head: self.declared.events[l.head].name.clone(),
            edge: name,
            cycle: events,
            min_lap_time: min_lap,
            max_laps,
            estimated_lap_time: estimated,
            span: l.span,
        })
    }

    /// EG154: a hold-off whose lower bound is negative.
    fn check_hold_off_signs(&self, sink: &mut Vec<Diagnostic>) {
        let bounds = &self.bounds;
        let mut found = Vec::new();
        for e in &self.lowered.edges {
            let (Some(h), Some(span)) = (&e.hold_off, e.after_span) else {
                continue;
            };
            let r = interval::range(h, bounds);
            if r.lo.is_nan() || r.lo < 0.0 {
                found.push(
                    NegativeHoldOff {
                        edge: e.name.clone(),
                        low: fmt_num(r.lo),
                        span,
                    }
                    .into(),
                );
            }
        }
        sink.extend(found);
    }

    /// EG210: pulses on one port, hanging from one event of a lap, that may overlap.
    fn check_overlaps(&self, loops: &[LoopInfo], sink: &mut Vec<Diagnostic>) {
        let mut in_lap = vec![false; self.declared.events.len()];
        for l in loops {
            for ev in self.lap_events(l.head) {
                in_lap[ev] = true;
            }
        }
        let bounds = &self.bounds;
        // Per C-node: the event it hangs from and its active interval relative to it.
        let controls = &self.declared.controls;
        let ports = &self.lowered.controls;
        let spans: Vec<Option<(usize, Interval)>> = (0..controls.len())
            .map(|c| self.activity(c, bounds))
            .collect();
        let mut found = Vec::new();
        for a in 0..controls.len() {
            for b in a + 1..controls.len() {
                let (ca, cb) = (&controls[a], &controls[b]);
                let port = ports[a].port;
                if port.is_none() || port != ports[b].port {
                    continue;
                }
                let (Some((ra, ia)), Some((rb, ib))) = (spans[a], spans[b]) else {
                    continue;
                };
                if ra != rb || !in_lap[ra] {
                    continue;
                }
                if self.ordered(a, b, bounds) || self.ordered(b, a, bounds) {
                    continue;
                }
                if ia.hi > ib.lo + 1e-9 && ib.hi > ia.lo + 1e-9 {
                    let ev = &self.declared.events[ra].name;
                    let port = &self.declared.ports[port.unwrap_or(0)].name;
                    found.push(
                        LapOverlap {
                            first: ca.name.clone(),
                            second: cb.name.clone(),
                            port: port.clone(),
                            event: ev.to_string(),
                            span: cb.name_span,
                            active: span_text(ib),
                            first_span: ca.name_span,
                            first_active: span_text(ia),
                        }
                        .into(),
                    );
                }
            }
        }
        sink.extend(found);
    }

    /// The event a C-node hangs from and the interval in which it can be active,
    /// relative to that event: from the earliest its first point can come to the latest
    /// its last can, over the `learn` bounds. `None` when not bounded.
    fn activity(&self, c: usize, bounds: &[Interval]) -> Option<(usize, Interval)> {
        let widths = self.widths(c, bounds)?;
        // The anchored point with its offset from its root event.
        let points = &self.declared.controls[c].points;
        let (index, root, at) = points.iter().enumerate().find_map(|(i, &p)| {
            let (root, at) = self.offset_from_event(p, bounds)?;
            Some((i, root, at))
        })?;
        let before: Interval = widths[..index]
            .iter()
            .fold(Interval::point(0.0), |a, &w| a.plus(w));
        let after: Interval = widths[index..]
            .iter()
            .fold(Interval::point(0.0), |a, &w| a.plus(w));
        let first = at.minus(before);
        let last = at.plus(after);
        Some((root, Interval::new(first.lo, last.hi)))
    }

    /// A control point's time relative to the event it hangs from, along its incoming
    /// edges and the anchors of the nodes on the way.
    fn offset_from_event(&self, p: PointId, bounds: &[Interval]) -> Option<(usize, Interval)> {
        let mut at = p;
        let mut total = Interval::point(0.0);
        for _ in 0..=self.lowered.points.len() {
            if let PointOwner::Event(ev) = self.lowered.points[at].owner {
                return Some((ev, total));
            }
            let e = self.lowered.points[at].incoming?;
            let edge = &self.lowered.edges[e];
            let m = edge
                .m0
                .as_ref()
                .map_or(Interval::point(0.0), |x| interval::range(x, bounds));
            total = total.plus(m);
            let from = edge.from;
            if let PointOwner::Control { node, index } = self.lowered.points[from].owner {
                // Through the reference's node: from its anchored point.
                let (i, q) = self.declared.controls[node]
                    .points
                    .iter()
                    .enumerate()
                    .find(|(_, q)| self.lowered.points[**q].incoming.is_some())?;
                let widths = self.widths(node, bounds)?;
                let (lo, hi) = (i.min(index), i.max(index));
                let gap = widths[lo..hi]
                    .iter()
                    .fold(Interval::point(0.0), |a, &w| a.plus(w));
                total = if index >= i {
                    total.plus(gap)
                } else {
                    total.minus(gap)
                };
                at = *q;
            } else {
                at = from;
            }
        }
        None
    }

    /// The ranges of the widths of control node `c`, if every one lowered.
    fn widths(&self, c: usize, bounds: &[Interval]) -> Option<Vec<Interval>> {
        self.lowered.controls[c]
            .widths
            .iter()
            .map(|w| w.as_ref().map(|w| interval::range(w, bounds)))
            .collect()
    }

    /// Whether node `b` starts after node `a` has ended, by a chain of edges with
    /// non-negative offsets from `a`'s last point to `b`'s first.
    fn ordered(&self, a: usize, b: usize, bounds: &[Interval]) -> bool {
        let (Some(&a_end), Some(&b_start)) = (
            self.declared.controls[a].points.last(),
            self.declared.controls[b].points.first(),
        ) else {
            return false;
        };
        let mut at = b_start;
        let mut lo = 0.0;
        for _ in 0..=self.lowered.points.len() {
            if at == a_end {
                return lo >= 0.0;
            }
            let Some(e) = self.lowered.points[at].incoming else {
                return false;
            };
            let edge = &self.lowered.edges[e];
            lo += edge
                .m0
                .as_ref()
                .map_or(0.0, |x| interval::range(x, bounds).lo);
            at = edge.from;
        }
        false
    }
}

/// The checked loops for the compiled graph.
pub(super) fn lowered_loops(loops: &[LoopInfo]) -> Vec<graph::Loop> {
    loops
        .iter()
        .map(|l| graph::Loop {
            head: l.head,
            back_edge: l.edge,
            max_laps: l.max_laps,
            exits: l.exits.clone(),
        })
        .collect()
}

/// Every checked loop's bound, in source order.
pub(super) fn loop_bounds(loops: &[LoopInfo]) -> Vec<LoopBound> {
    loops.iter().filter_map(|l| l.bound.clone()).collect()
}

fn span_text(i: Interval) -> String {
    format!("{}..{}", fmt_num(i.lo), fmt_num(i.hi))
}

fn ref_name(p: &ast::PointRef) -> String {
    match &p.point {
        Some(m) => format!("{}.{}", p.node.name, m.name),
        None => p.node.name.clone(),
    }
}
