//! Occurrences: an event point occurs (E-Node.Call, Algorithm 10) and its edges are
//! called, an EE edge predicts its to-event (Edge.Call, Algorithm 6) and re-predicts it
//! while active (Edge.CalcRest, Algorithm 8), a control point occurs (C-Node.Call,
//! Algorithm 12), and Constraint 7 is held at run time.

use egc_graph::{EdgeId, EventGraph, EventKind, PointId, PointOwner, Recorded, State};

use crate::predict::{passes_update_condition, predict_event_time};
use crate::problems::{NanPrediction, NanPredictionKept, NanValue, NanWidth};
use crate::report::{before_previous_event, edge_name, width_name};

use super::Dispatcher;

impl Dispatcher<'_> {
    /// E-Node.Call (Algorithm 10) with Point.Call (Algorithm 3) for an event point.
    pub(super) fn occur_event<S: State + ?Sized>(&mut self, p: PointId, state: &S) {
        let g = self.graph;
        let now = self.now;
        self.remove_waiting(p);
        self.occurred[p] = true;
        self.time[p] = Some(now);
        if let Some(e) = g.event_of(p) {
            // `X@E`: what the state is now, before anything of E reads it.
            for s in &g.samples {
                if s.event == e {
                    self.params[s.index] = match s.recorded {
                        Recorded::Value(signal) => state.signal(signal),
                        Recorded::Count => self.params[s.index] + 1.0,
                    };
                }
            }
            self.occurred_events.push((e, now));
            if g.events[e].kind == EventKind::End {
                self.end_reached = true;
            }
            // `until EVENT`: no lap of the loop begins from now on.
            for (l, lp) in g.loops.iter().enumerate() {
                if lp.exits.contains(&e) {
                    self.exited[l] = true;
                }
            }
        }
        // The edge that predicted this event stops predicting.
        if let Some(e) = self.armed_by[p].or(g.points[p].incoming) {
            self.active_edges.remove(e);
        }
        // m0 of every edge leaving the event is evaluated now (eq. A.1).
        for &e in &g.points[p].outgoing {
            let edge = &g.edges[e];
            if edge.is_lead {
                continue;
            }
            let r0 = self.start_metric(e, state);
            if edge.is_ee {
                let mut r = self.value(&edge.m, state);
                if !r.is_finite() {
                    // Fall back to the est-metric for the whole metric r0 + r.
                    let fallback = self.est_metric[e].unwrap_or(0.0) - r0;
                    let name = edge_name(self.graph, e);
                    self.report(name, NanPrediction { value: r });
                    r = fallback;
                }
                self.r_at_call[e] = r;
                if edge.m0.is_some() || edge.m.is_some() {
                    self.seen_metric[e] = Some(r0 + r);
                }
                if let Some(h) = &edge.hold_off {
                    // EG154 keeps it at least 0 over its bounds; a NaN holds nothing.
                    let v = h.eval(&self.params, state);
                    self.hold[e] = if v.is_finite() { v.max(0.0) } else { 0.0 };
                }
            } else {
                self.seen_metric[e] = Some(r0);
            }
        }
        // Occurrences re-time exactly: every control point computed from this event.
        self.retime_stack.push(p);
        self.propagate();
        for &e in &g.points[p].outgoing {
            let edge = &g.edges[e];
            if edge.is_ee {
                self.ee_edge_call(e);
            } else if !edge.is_lead {
                self.try_wait(edge.to);
            }
        }
    }

    /// Edge.Call for an EE edge whose reference just occurred (Algorithm 6 with the
    /// enforced flag of Algorithm 10): the prediction t1 + r0 + r replaces the estimate
    /// unconditionally, the edge becomes active and its to-event is monitored and opened.
    fn ee_edge_call(&mut self, e: EdgeId) {
        let g = self.graph;
        let edge = &g.edges[e];
        let t1 = self.now;
        let to = edge.to;
        if let Some(l) = self.loop_of_edge.get(e).copied().flatten()
            && !self.lap_may_begin(l)
        {
            return;
        }
        if self.occurred[to] {
            if g.loops.is_empty() {
                return;
            }
            // A new lap reaches the event: it is re-armed, with what hangs from it.
            self.rearm_event(to);
        }
        if let Some(ev) = g.event_of(to)
            && let Some(l) = self.loop_of_head.get(ev).copied().flatten()
        {
            self.laps[l] += 1;
        }
        self.armed_by[to] = Some(e);
        self.armed_at[to] = t1;
        self.watch_from[to] = if edge.hold_off.is_some() {
            t1 + self.hold[e]
        } else {
            f64::NEG_INFINITY
        };
        let predicted = if edge.m0.is_none() && edge.m.is_none() {
            // Unpredicted: no estimate until it occurs.
            None
        } else {
            let metric = self.r0[e] + self.r_at_call[e];
            if metric.is_finite() && metric > 0.0 {
                Some(t1 + metric)
            } else {
                self.report_bad_prediction(e, metric);
                self.fallback_prediction(e, t1)
            }
        };
        self.set_time(to, predicted);
        self.propagate();
        self.active_edges.insert(e);
        self.monitor(to);
        self.open_event(to);
    }

    /// Edge.CalcRest (Algorithm 8): re-predict with m now (eq. A.9) and re-time the
    /// to-event only if the change passes eq. 4.5.
    pub(super) fn calc_rest<S: State + ?Sized>(&mut self, e: EdgeId, state: &S) {
        let g = self.graph;
        let edge = &g.edges[e];
        let Some(m) = edge.m.as_ref() else {
            // t2 = t1 + r0 does not change with time.
            return;
        };
        let from = edge.from;
        let to = edge.to;
        let (Some(t1), false) = (self.time[from], self.occurred[to]) else {
            return;
        };
        let r = m.eval(&self.params, state);
        if !r.is_finite() {
            // Reported once per edge and execution, like a non-positive prediction.
            if !self.prediction_reported[e] {
                self.prediction_reported[e] = true;
                let name = edge_name(self.graph, e);
                self.report(name, NanPredictionKept { value: r });
            }
            return;
        }
        let r0 = edge.m0.as_ref().map(|_| self.r0[e]);
        let t2 = predict_event_time(self.now, t1, r0, Some(r));
        if !t2.is_finite() || t2 - t1 <= 0.0 {
            self.report_bad_prediction(e, t2 - t1);
            return;
        }
        let accept = match self.time[to] {
            Some(old) => passes_update_condition(old, t2),
            None => true,
        };
        if accept {
            self.set_time(to, Some(t2));
            self.propagate();
        }
    }

    /// Point.Call (Algorithm 3) with C-Node.Call (Algorithm 12) for a control point.
    pub(super) fn occur_control<S: State + ?Sized>(&mut self, p: PointId, state: &S) {
        let g = self.graph;
        let now = self.now;
        let scheduled = self.time[p];
        self.remove_waiting(p);
        self.check_constraint7(p, scheduled);
        self.occurred[p] = true;
        self.time[p] = Some(now);
        self.occurred_points.push((p, now));

        let PointOwner::Control { node: c, index: i } = g.points[p].owner else {
            return;
        };
        let node = &g.controls[c];
        if i == 0 {
            // Starting output: the primitive's parameters are determined now.
            self.active_nodes.insert(c);
            for (j, w) in node.primitive.widths.iter().enumerate() {
                let (v, old) = (w.eval(&self.params, state), self.widths[c][j]);
                let v = self.finite_or(
                    v,
                    old,
                    |g| width_name(g, c, j),
                    || NanWidth {
                        value: v,
                        estimate: old,
                    },
                );
                self.widths[c][j] = v;
                self.seen_widths[c][j] = Some(v);
            }
            for (j, x) in node.primitive.values.iter().enumerate() {
                let v = x.eval(&self.params, state);
                let arg = |g: &EventGraph| {
                    let node = &g.controls[c];
                    format!("{}.{}", node.name, node.primitive.kind.value_names()[j])
                };
                self.values[c][j] = self.finite_or(v, 0.0, arg, || NanValue { value: v });
            }
        }
        for &e in &g.points[p].outgoing {
            let edge = &g.edges[e];
            if edge.is_lead {
                continue;
            }
            let r0 = self.start_metric(e, state);
            self.seen_metric[e] = Some(r0);
        }
        // Re-time the node (Algorithm 13, this point is now an anchor) and everything
        // computed from this point, exactly.
        self.retime_stack.push(p);
        self.propagate();

        if let Some(&next) = node.points.get(i + 1) {
            self.try_wait(next);
        } else {
            // Finishing output.
            self.active_nodes.remove(c);
            if self.rearm_pending[c] {
                // The next lap reached this node while it was active: its turn now.
                self.rearm_pending[c] = false;
                self.rearm_nodes_now(&[c]);
            }
        }
        for &e in &g.points[p].outgoing {
            if !g.edges[e].is_lead {
                self.try_wait(g.edges[e].to);
            }
        }
        // The to-point of a lead edge occurred: its reference may now wait (Algorithm 3).
        if let Some(e) = g.points[p].incoming {
            let edge = &g.edges[e];
            if edge.is_lead && g.event_of(edge.from).is_none() {
                self.lead_ready[edge.from] = true;
                self.try_wait(edge.from);
            }
        }
    }

    /// Constraint 7 at run time: a point mapped before the previous event of the event
    /// it hangs from. Reported; the point occurs at once all the same.
    fn check_constraint7(&mut self, p: PointId, scheduled: Option<f64>) {
        // In a loop, an active node's later points come after its start, which was held
        // against the previous event of its own lap; by the time they occur, the next lap
        // may have begun and made that event another lap's.
        if !self.graph.loops.is_empty()
            && let PointOwner::Control { node, index } = self.graph.points[p].owner
            && index > 0
            && self.active_nodes.contains(node)
        {
            return;
        }
        // In a loop, the previous event is the one that armed the root in this lap.
        let root = self
            .root_event
            .get(p)
            .copied()
            .flatten()
            .map(|ev| self.graph.events[ev].point);
        let armed = root.and_then(|r| self.armed_by[r].map(|e| (r, e)));
        let lap_previous = armed.map(|(_, e)| self.graph.edges[e].from);
        let Some(prev) = lap_previous.or(self.root_previous[p]) else {
            return;
        };
        let occurred_at = match armed {
            _ if self.occurred[prev] => self.time[prev],
            // The previous event occurred when it armed the root, and has been re-armed
            // by a later lap since: this lap's occurrence is the one that counts.
            Some((r, _)) => Some(self.armed_at[r]),
            None => None,
        };
        let g = self.graph;
        if let Some(problem) = before_previous_event(g, p, prev, scheduled, occurred_at) {
            self.report(g.points[p].name.clone(), problem);
        }
    }
}
