//! The dispatcher: EventGraph.Run and EventGraph.StepBy (thesis Algorithm 1, appendix C).
//!
//! Three sets drive a step (thesis 4.3): the *waiting points* (monitored events and
//! control points that may occur next), the *active C-nodes* (whose primitive writes
//! its port input) and the *active edges* (EE edges whose to-event is predicted). A step
//! touches only the members of these sets and what an occurrence or an accepted
//! re-prediction propagates to; nothing loops over the whole graph.

use egc_diag::codes;
use egc_graph::{
    ControlId, EdgeId, EventGraph, EventId, EventKind, Expr, PointId, PointOwner, Recorded, State,
    WithAggregates,
};

use super::estimates::Estimates;
use super::index_set::IndexSet;
use super::placement::{self, Slot};
use super::predict::{passes_update_condition, predict_event_time};
use super::report::{RuntimeDiagnostic, before_previous_event, edge_name, width_name};
use super::structure;

// The dispatcher's reports: a child module, so that it sees the dispatcher's state.
mod diagnostics;

/// Tolerance of "a point scheduled at t occurs at the first instant k*dt >= t".
pub(super) const INSTANT_TOLERANCE: f64 = 1e-9;

/// Executes one EventGraph: borrows the graph, owns its run state.
#[derive(Clone, Debug)]
pub struct Dispatcher<'g> {
    graph: &'g EventGraph,
    params: Vec<f64>,
    now: f64,

    // Per point.
    /// Scheduled time, or actual time once occurred; `None` while it cannot be placed.
    time: Vec<Option<f64>>,
    occurred: Vec<bool>,
    /// Event points: the instant at which monitoring began.
    monitored_at: Vec<f64>,
    /// First control points: the to-point of an outgoing lead edge has occurred.
    lead_ready: Vec<bool>,
    /// First control points that wait as soon as their node is opened.
    starting_point: Vec<bool>,
    /// The point of the previous event of the event each control point hangs from
    /// (Constraint 7); `None` for points rooted at the start node or unrooted ones.
    root_previous: Vec<Option<PointId>>,

    // Per edge.
    /// The metric value fixed when the reference occurred (lead edges: at the start).
    /// For EE edges: m0's value r0.
    r0: Vec<f64>,
    /// EE edges: m's value at the reference's occurrence (0 when absent).
    r_at_call: Vec<f64>,
    est_metric: Vec<Option<f64>>,
    prediction_reported: Vec<bool>,
    seen_metric: Vec<Option<f64>>,

    // Per C-node.
    opened_node: Vec<bool>,
    /// The widths in use: the estimates until the node starts, then the values
    /// determined at its start ("Primitive を初期化", Algorithm 12).
    widths: Vec<Vec<f64>>,
    values: Vec<Vec<f64>>,
    seen_widths: Vec<Vec<Option<f64>>>,

    // Per event.
    opened_event: Vec<bool>,

    // Loops (none in a one-shot graph, where none of this is touched).
    /// Event points: the edge that last made the event monitored (its entry, or the
    /// `repeat` edge of a loop), whose from-point is its previous event in this lap.
    armed_by: Vec<Option<EdgeId>>,
    /// Event points: when `armed_by` was called, the instant its from-point occurred. In
    /// a loop that event may be re-armed before the points hanging from this one are
    /// placed; Constraint 7 holds them against this occurrence, the one of their lap.
    armed_at: Vec<f64>,
    /// Event points: the condition is not checked before this time (a hold-off).
    watch_from: Vec<f64>,
    /// EE edges: the hold-off's value, fixed when the reference occurred.
    hold: Vec<f64>,
    /// Per loop: the laps begun, and whether an exit event has occurred.
    laps: Vec<u64>,
    exited: Vec<bool>,
    /// Per edge: the loop whose `repeat` edge it is.
    loop_of_edge: Vec<Option<usize>>,
    /// Per event: the loop it heads.
    loop_of_head: Vec<Option<usize>>,
    /// Per control point: the event it hangs from (Constraint 7 per lap).
    root_event: Vec<Option<EventId>>,
    /// C-nodes reached by the next lap while still active: re-armed when they finish.
    rearm_pending: Vec<bool>,
    /// Per C-node: the loop whose lap it belongs to, and the lap it was last opened in.
    loop_of_node: Vec<Option<usize>>,
    opened_lap: Vec<u64>,
    /// Scratch for opening: C-nodes visited in this call.
    open_mark: Vec<bool>,
    opened_list: Vec<ControlId>,

    /// Per aggregate slot (`graph.aggregates`): its value over the run so far, folded
    /// at every instant before anything else of the instant is evaluated.
    aggregate_values: Vec<f64>,
    /// Per aggregate slot: its argument at the last instant, and that instant's time.
    aggregate_last: Vec<f64>,
    aggregate_time: f64,

    // The three sets.
    /// Waiting control points, and monitored events (the events' part of the waiting set).
    waiting_points: IndexSet,
    monitored_events: IndexSet,
    active_nodes: IndexSet,
    active_edges: IndexSet,

    // Reused buffers (no allocation per step in the common case).
    retime_stack: Vec<PointId>,
    open_stack: Vec<ControlId>,
    fired: Vec<PointId>,
    times_buf: Vec<f64>,
    signals_buf: Vec<f64>,
    placed: Vec<(usize, Option<f64>)>,

    // Results.
    port_outputs: Vec<f64>,
    occurred_events: Vec<(EventId, f64)>,
    occurred_points: Vec<(PointId, f64)>,
    diagnostics: Vec<RuntimeDiagnostic>,
    end_reached: bool,
    estimates: Estimates,
    work: usize,
}

impl<'g> Dispatcher<'g> {
    /// EventGraph.Run() (Algorithm 16) with fresh estimates: reset the three sets and
    /// all point times, clock to 0, the start node occurs, every reachable point gets
    /// its estimated time from the est-metrics.
    ///
    /// `params` = the parameter vector (`graph.params` order); a missing entry is taken
    /// at its initial value (and reported). `state` = Q at t = 0.
    pub fn new(graph: &'g EventGraph, params: &[f64], state: &impl State) -> Self {
        Self::with_estimates(graph, params, state, Estimates::new(graph))
    }

    /// EventGraph.Run() with the estimates of earlier executions of the same graph
    /// (thesis C.1); give them back with [`Dispatcher::into_estimates`]. Estimates made
    /// for another graph's shape are discarded.
    pub fn with_estimates(
        graph: &'g EventGraph,
        params: &[f64],
        state: &impl State,
        estimates: Estimates,
    ) -> Self {
        let n_points = graph.points.len();
        let n_edges = graph.edges.len();
        let n_controls = graph.controls.len();
        let estimates = if estimates.fits(graph) {
            estimates
        } else {
            Estimates::new(graph)
        };
        let (mut full_params, wrong_length) = structure::parameter_vector(graph, params);
        // The sampled values `X@E` live after the parameters: before E occurs, the
        // value at the start (as the checker's initial state reads them).
        for s in &graph.samples {
            if full_params.len() <= s.index {
                full_params.resize(s.index + 1, 0.0);
            }
            full_params[s.index] = match s.recorded {
                Recorded::Value(signal) => state.signal(signal),
                Recorded::Count => 0.0,
            };
        }
        let diagnostics = Vec::from_iter(wrong_length);

        let mut d = Dispatcher {
            graph,
            params: full_params,
            now: 0.0,
            time: vec![None; n_points],
            occurred: vec![false; n_points],
            monitored_at: vec![f64::NAN; n_points],
            lead_ready: vec![false; n_points],
            starting_point: structure::starting_points(graph),
            root_previous: structure::root_previous(graph),
            r0: vec![0.0; n_edges],
            r_at_call: vec![0.0; n_edges],
            est_metric: vec![None; n_edges],
            prediction_reported: vec![false; n_edges],
            seen_metric: vec![None; n_edges],
            opened_node: vec![false; n_controls],
            widths: structure::per_node(graph, |p| p.widths.len(), 0.0),
            values: structure::per_node(graph, |p| p.values.len(), 0.0),
            seen_widths: structure::per_node(graph, |p| p.widths.len(), None),
            opened_event: vec![false; graph.events.len()],
            armed_by: vec![None; n_points],
            armed_at: vec![f64::NAN; n_points],
            watch_from: vec![f64::NEG_INFINITY; n_points],
            hold: vec![0.0; n_edges],
            laps: vec![0; graph.loops.len()],
            exited: vec![false; graph.loops.len()],
            loop_of_edge: structure::loop_of_edge(graph),
            loop_of_head: structure::loop_of_head(graph),
            root_event: if graph.loops.is_empty() {
                Vec::new()
            } else {
                structure::root_events(graph)
            },
            rearm_pending: vec![false; n_controls],
            loop_of_node: structure::loop_of_node(graph),
            opened_lap: vec![0; n_controls],
            open_mark: vec![false; n_controls],
            opened_list: Vec::new(),
            aggregate_values: vec![0.0; graph.aggregates.len()],
            aggregate_last: vec![f64::NAN; graph.aggregates.len()],
            aggregate_time: 0.0,
            waiting_points: IndexSet::new(n_points),
            monitored_events: IndexSet::new(n_points),
            active_nodes: IndexSet::new(n_controls),
            active_edges: IndexSet::new(n_edges),
            retime_stack: Vec::with_capacity(64),
            open_stack: Vec::with_capacity(16),
            fired: Vec::with_capacity(8),
            times_buf: Vec::with_capacity(4),
            signals_buf: Vec::with_capacity(2),
            placed: Vec::with_capacity(4),
            port_outputs: vec![0.0; graph.ports.len()],
            occurred_events: Vec::with_capacity(graph.events.len()),
            occurred_points: Vec::with_capacity(n_points),
            diagnostics,
            end_reached: false,
            estimates,
            work: 0,
        };
        for c in structure::unanchored_nodes(graph) {
            d.report(
                codes::UNANCHORED_NODE,
                graph.controls[c].name.clone(),
                "no point of this node has an incoming edge; it can never be placed on the \
                 time axis"
                    .to_string(),
            );
        }
        // Without aggregates the state is read directly, as in `step`.
        if graph.aggregates.is_empty() {
            d.initial_estimates(state);
            d.run(state);
            return d;
        }
        // t = 0: every aggregate starts at its argument's value at the initial state,
        // and the estimates and the start node's metrics see those values.
        d.update_aggregates(state, true);
        d.with_aggregates(state, |d, view| {
            d.initial_estimates(view);
            d.run(view);
        });
        d
    }

    /// One sampling instant at time `t` (t = k*dt, increasing): events first, then the
    /// active edges' re-predictions, then waiting control points, then outputs
    /// (the order inside one instant of the module docs; Algorithm 17).
    ///
    /// First of all, every running aggregate takes in this instant's state, so that the
    /// conditions, predictions, metrics and primitive arguments of the instant (and the
    /// objective, through [`Dispatcher::evaluate`]) all read the same values.
    pub fn step(&mut self, t: f64, state: &impl State) {
        self.now = t;
        self.work = 0;
        if self.graph.aggregates.is_empty() {
            // Nothing to keep: the state alone. Every expression read through the
            // wrapper costs a little more (measured: about 20 instructions per step
            // of the shipped example), so a graph without aggregates does not pay it.
            self.step_with(t, state);
            return;
        }
        self.update_aggregates(state, false);
        self.with_aggregates(state, |d, view| d.step_with(t, view));
    }

    /// Run `f` against `state` together with the aggregates' running values, which are
    /// lent out for the call (no allocation): `f` needs `&mut self`.
    fn with_aggregates<S: State + ?Sized>(
        &mut self,
        state: &S,
        f: impl FnOnce(&mut Self, &WithAggregates<'_, S>),
    ) {
        let values = std::mem::take(&mut self.aggregate_values);
        f(
            self,
            &WithAggregates {
                state,
                values: &values,
            },
        );
        self.aggregate_values = values;
    }

    /// The instant proper, against the state and the aggregates' values.
    fn step_with<S: State + ?Sized>(&mut self, t: f64, state: &S) {
        let g = self.graph;

        // Events: every monitored event whose condition holds occurs. One monitored
        // at this very instant waits for the next one.
        let mut fired = std::mem::take(&mut self.fired);
        fired.clear();
        for &p in self.monitored_events.items() {
            self.work += 1;
            if self.monitored_at[p] >= t - INSTANT_TOLERANCE
                || self.watch_from[p] > t + INSTANT_TOLERANCE
            {
                continue;
            }
            let Some(e) = g.event_of(p) else { continue };
            let holds = g.events[e]
                .condition
                .as_ref()
                .is_some_and(|c| c.holds(&self.params, state));
            if holds {
                fired.push(p);
            }
        }
        // Deterministic order whatever the set's internal order.
        fired.sort_unstable();
        for &p in &fired {
            self.occur_event(p, state);
        }
        self.fired = fired;

        // Edge.CalcRest for every active edge. Done before the control points so that
        // a point re-timed into the past by a prediction at this instant occurs at this
        // instant ("including points re-timed ... during this same instant").
        for i in 0..self.active_edges.len() {
            let e = self.active_edges.items()[i];
            self.work += 1;
            self.calc_rest(e, state);
        }

        // Waiting control points with t <= now occur, earliest first, including those
        // re-timed or made waiting by earlier occurrences at this instant.
        loop {
            let mut best: Option<(f64, PointId)> = None;
            for &p in self.waiting_points.items() {
                self.work += 1;
                if let Some(tp) = self.time[p]
                    && tp <= t + INSTANT_TOLERANCE
                    && best.is_none_or(|(bt, bp)| tp < bt || (tp == bt && p < bp))
                {
                    best = Some((tp, p));
                }
            }
            match best {
                Some((_, p)) => self.occur_control(p, state),
                None => break,
            }
        }

        self.calc_outputs(state);
    }

    /// Fold the state of this instant into every aggregate (`first`: start from it), in
    /// the graph's order, so an aggregate nested in another's argument is up to date
    /// when the outer one reads it. Nothing at all for a graph without aggregates.
    fn update_aggregates<S: State + ?Sized>(&mut self, state: &S, first: bool) {
        // An integral holds the last instant's argument over the time since then.
        let held = if first {
            0.0
        } else {
            self.now - self.aggregate_time
        };
        self.aggregate_time = self.now;
        for (i, a) in self.graph.aggregates.iter().enumerate() {
            let v = a.arg.eval(
                &self.params,
                &WithAggregates {
                    state,
                    values: &self.aggregate_values,
                },
            );
            let acc = &mut self.aggregate_values[i];
            let prev = &mut self.aggregate_last[i];
            *acc = if first {
                a.kind.initial(v)
            } else {
                a.kind.fold_over(*acc, v, *prev, held)
            };
            *prev = v;
        }
    }

    /// Evaluate `expr` (of this graph) on `state`, the state of the last step, with the
    /// running aggregates as of that step: how the objective is read.
    pub fn evaluate(&self, expr: &Expr, state: &impl State) -> f64 {
        expr.eval(
            &self.params,
            &WithAggregates {
                state,
                values: &self.aggregate_values,
            },
        )
    }

    /// The running values of the graph's aggregates as of the last step, by slot.
    pub fn aggregate_values(&self) -> &[f64] {
        &self.aggregate_values
    }

    /// Port outputs computed at the last step (`graph.ports` order): the torques to hold
    /// over [t, t + dt).
    pub fn port_outputs(&self) -> &[f64] {
        &self.port_outputs
    }

    /// Nothing waits, is active or predicts (Algorithm 17's return value, negated).
    pub fn is_over(&self) -> bool {
        self.waiting_points.is_empty()
            && self.monitored_events.is_empty()
            && self.active_nodes.is_empty()
            && self.active_edges.is_empty()
    }

    /// The end node has occurred.
    pub fn end_reached(&self) -> bool {
        self.end_reached
    }

    /// Events that occurred, in order: (event id, time). The start node comes first.
    pub fn occurred_events(&self) -> &[(EventId, f64)] {
        &self.occurred_events
    }

    /// Control points that occurred, in order: (point id, time).
    pub fn occurred_points(&self) -> &[(PointId, f64)] {
        &self.occurred_points
    }

    /// Runtime diagnostics so far.
    pub fn diagnostics(&self) -> &[RuntimeDiagnostic] {
        &self.diagnostics
    }

    /// Current (scheduled or actual) time of a point, if known.
    pub fn point_time(&self, p: PointId) -> Option<f64> {
        self.time.get(p).copied().flatten()
    }

    /// Whether point `p` has occurred.
    pub fn has_occurred(&self, p: PointId) -> bool {
        self.occurred.get(p).copied().unwrap_or(false)
    }

    /// The time of the last step (0 before the first).
    pub fn now(&self) -> f64 {
        self.now
    }

    /// The graph being executed.
    pub fn graph(&self) -> &'g EventGraph {
        self.graph
    }

    /// The est-metric edge `e` uses in this execution (`None`: no estimate, an
    /// unpredicted EE edge).
    pub fn est_metric(&self, e: EdgeId) -> Option<f64> {
        self.est_metric.get(e).copied().flatten()
    }

    /// The widths C-node `c` uses now: its estimates until it starts, then the values
    /// determined at its start.
    pub fn widths(&self, c: ControlId) -> &[f64] {
        self.widths.get(c).map_or(&[], Vec::as_slice)
    }

    /// Sizes of the three sets: (waiting points incl. monitored events, active C-nodes,
    /// active edges).
    pub fn set_sizes(&self) -> (usize, usize, usize) {
        (
            self.waiting_points.len() + self.monitored_events.len(),
            self.active_nodes.len(),
            self.active_edges.len(),
        )
    }

    /// How many set members and re-timed points the last step examined: a debug
    /// counter for the "cost proportional to the waiting/active elements" property.
    pub fn last_step_work(&self) -> usize {
        self.work
    }

    /// Give back the estimates with this execution's metric values and widths merged in
    /// (thesis C.1: the next execution's est-metric is the mean over executions).
    pub fn into_estimates(self) -> Estimates {
        let mut estimates = self.estimates;
        estimates.merge(&self.seen_metric, &self.seen_widths);
        estimates
    }

    // ----- construction -----

    /// est-metrics and estimated widths: the mean of earlier executions, else the
    /// expression on the state at start (C.1). Lead metrics are fixed now (EG004).
    fn initial_estimates<S: State + ?Sized>(&mut self, state: &S) {
        let g = self.graph;
        for (e, edge) in g.edges.iter().enumerate() {
            // An EE edge's est-metric is r0 + r; an unpredicted one has none.
            let initial = match (edge.is_ee, edge.m0.is_some() || edge.m.is_some()) {
                (false, _) => Some(self.value(&edge.m0, state)),
                (true, true) => Some(self.value(&edge.m0, state) + self.value(&edge.m, state)),
                (true, false) => None,
            };
            if edge.is_lead {
                let fixed = initial.unwrap_or(0.0);
                self.r0[e] = fixed;
                self.seen_metric[e] = Some(fixed);
            }
            let est = self.estimates.edge_metric(e).or(initial);
            self.est_metric[e] = match est {
                Some(v) if !v.is_finite() => {
                    self.report(
                        codes::NAN_METRIC,
                        edge_name(self.graph, e),
                        format!(
                            "the est-metric is {}; the edge gives no estimate",
                            egc_sim::compact(v)
                        ),
                    );
                    None
                }
                other => other,
            };
            if edge.is_lead && !self.r0[e].is_finite() {
                self.report(
                    codes::NAN_METRIC,
                    edge_name(self.graph, e),
                    format!(
                        "the lead metric is {}; 0 is used",
                        egc_sim::compact(self.r0[e])
                    ),
                );
                self.r0[e] = 0.0;
            }
        }
        for (c, node) in g.controls.iter().enumerate() {
            for (j, w) in node.primitive.widths.iter().enumerate() {
                let v = self
                    .estimates
                    .width(c, j)
                    .unwrap_or_else(|| w.eval(&self.params, state));
                self.widths[c][j] = if v.is_finite() {
                    v
                } else {
                    self.report(
                        codes::NAN_WIDTH,
                        width_name(self.graph, c, j),
                        format!("the estimated width is {}; 0 is used", egc_sim::compact(v)),
                    );
                    0.0
                };
            }
        }
    }

    /// EventGraph.Run (Algorithm 16): estimated times for every reachable point, then
    /// the start node occurs (flag init) and is opened.
    fn run<S: State + ?Sized>(&mut self, state: &S) {
        let g = self.graph;
        let Some(start) = g.events.get(g.start).map(|e| e.point) else {
            return;
        };
        self.time[start] = Some(0.0);
        self.retime_stack.push(start);
        self.propagate();
        self.open_event(start);
        self.occur_event(start, state);
    }

    // ----- occurrences -----

    /// E-Node.Call (Algorithm 10) with Point.Call (Algorithm 3) for an event point.
    fn occur_event<S: State + ?Sized>(&mut self, p: PointId, state: &S) {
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
                    self.report(
                        codes::NAN_METRIC,
                        name,
                        format!(
                            "the prediction (m) is {}; the est-metric is used",
                            egc_sim::compact(r)
                        ),
                    );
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
    fn calc_rest<S: State + ?Sized>(&mut self, e: EdgeId, state: &S) {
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
                self.report(
                    codes::NAN_METRIC,
                    name,
                    format!(
                        "the prediction (m) is {}; the previous prediction is kept",
                        egc_sim::compact(r)
                    ),
                );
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
    fn occur_control<S: State + ?Sized>(&mut self, p: PointId, state: &S) {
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
                    codes::NAN_WIDTH,
                    |g| width_name(g, c, j),
                    || {
                        format!(
                            "the width is {}; its estimate {} is used",
                            egc_sim::compact(v),
                            egc_sim::compact(old)
                        )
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
                self.values[c][j] = self.finite_or(v, 0.0, codes::NAN_VALUE, arg, || {
                    format!(
                        "the value is {}; the node outputs nothing",
                        egc_sim::compact(v)
                    )
                });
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
        if let Some(message) = before_previous_event(g, p, prev, scheduled, occurred_at) {
            self.report(
                codes::BEFORE_PREVIOUS_EVENT,
                g.points[p].name.clone(),
                message,
            );
        }
    }

    // ----- the waiting set -----

    /// Put a control point into the waiting set if it may occur next: the reference of
    /// its incoming delay edge, if any, has occurred, and it comes next in its node (the
    /// point before it has occurred; a first point: it is the Starting Point of an opened
    /// node, or its reference has occurred, or the to-point of its lead has).
    fn try_wait(&mut self, p: PointId) {
        let g = self.graph;
        if self.occurred[p] || self.waiting_points.contains(p) {
            return;
        }
        let PointOwner::Control { node: c, index: i } = g.points[p].owner else {
            return;
        };
        let reference_occurred = match g.points[p].incoming {
            Some(e) if !g.edges[e].is_lead => Some(self.occurred[g.edges[e].from]),
            _ => None,
        };
        if reference_occurred == Some(false) {
            return;
        }
        let in_order = if i == 0 {
            (self.opened_node[c] && self.starting_point[p])
                || reference_occurred == Some(true)
                || self.lead_ready[p]
        } else {
            let prev = g.controls[c].points[i - 1];
            self.occurred[prev]
        };
        if in_order {
            self.waiting_points.insert(p);
        }
    }

    fn monitor(&mut self, p: PointId) {
        if self.occurred[p] || self.monitored_events.contains(p) {
            return;
        }
        self.monitored_at[p] = self.now;
        self.monitored_events.insert(p);
    }

    fn remove_waiting(&mut self, p: PointId) {
        if self.graph.event_of(p).is_some() {
            self.monitored_events.remove(p);
        } else {
            self.waiting_points.remove(p);
        }
    }

    /// E-Node.Open (Algorithm 11) and C-Node.Open (Algorithm 14): the C-nodes hanging
    /// from an event that has become monitored (or the start node) are opened, their
    /// Starting Points wait, and so on along the edges to further C-nodes.
    fn open_event(&mut self, p: PointId) {
        let g = self.graph;
        let Some(ev) = g.event_of(p) else { return };
        if self.opened_event[ev] {
            return;
        }
        self.opened_event[ev] = true;
        if !g.loops.is_empty() {
            self.open_event_in_lap(p);
            return;
        }
        let mut stack = std::mem::take(&mut self.open_stack);
        stack.clear();
        for &e in &g.points[p].outgoing {
            if let PointOwner::Control { node, .. } = g.points[g.edges[e].to].owner {
                stack.push(node);
            }
        }
        while let Some(c) = stack.pop() {
            self.work += 1;
            if self.opened_node[c] {
                continue;
            }
            self.opened_node[c] = true;
            if let Some(&first) = g.controls[c].points.first() {
                self.try_wait(first);
            }
            for &q in &g.controls[c].points {
                for &e in &g.points[q].outgoing {
                    if let PointOwner::Control { node, .. } = g.points[g.edges[e].to].owner
                        && !self.opened_node[node]
                    {
                        stack.push(node);
                    }
                }
            }
        }
        self.open_stack = stack;
    }

    // ----- laps -----

    /// Whether loop `l` may begin another lap: no exit event has occurred and its lap
    /// count is not reached.
    fn lap_may_begin(&self, l: usize) -> bool {
        let lp = &self.graph.loops[l];
        !self.exited[l] && lp.max_laps.is_none_or(|n| self.laps[l] < n)
    }

    /// A new lap reaches event point `p`, which occurred in the last one: it waits to
    /// occur again, and the C-nodes hanging from it are opened afresh.
    fn rearm_event(&mut self, p: PointId) {
        let g = self.graph;
        self.occurred[p] = false;
        self.time[p] = None;
        self.monitored_events.remove(p);
        if let Some(ev) = g.event_of(p) {
            self.opened_event[ev] = false;
        }
    }

    /// E-Node.Open and C-Node.Open in a graph with loops. A node already used by an
    /// earlier lap is re-armed: at once if it has finished (or never started), or when
    /// it finishes if it is still active, so that a node is active once per lap and a
    /// pulse is never cut short.
    fn open_event_in_lap(&mut self, p: PointId) {
        let g = self.graph;
        let mut stack = std::mem::take(&mut self.open_stack);
        let mut list = std::mem::take(&mut self.opened_list);
        stack.clear();
        list.clear();
        for &e in &g.points[p].outgoing {
            if let PointOwner::Control { node, .. } = g.points[g.edges[e].to].owner {
                stack.push(node);
            }
        }
        while let Some(c) = stack.pop() {
            self.work += 1;
            if self.open_mark[c] {
                continue;
            }
            self.open_mark[c] = true;
            list.push(c);
            for &q in &g.controls[c].points {
                for &e in &g.points[q].outgoing {
                    if let PointOwner::Control { node, .. } = g.points[g.edges[e].to].owner
                        && !self.open_mark[node]
                    {
                        stack.push(node);
                    }
                }
            }
        }
        let mut rearm = Vec::new();
        for &c in &list {
            self.open_mark[c] = false;
            let lap = self.loop_of_node[c].map(|l| self.laps[l]);
            if self.opened_node[c] && lap.is_none_or(|k| self.opened_lap[c] == k) {
                // Opened in this lap already (or outside every loop: once per run).
                continue;
            }
            self.opened_lap[c] = lap.unwrap_or(0);
            let pts = &g.controls[c].points;
            let started = pts.first().is_some_and(|&q| self.occurred[q]);
            let finished = pts.last().is_some_and(|&q| self.occurred[q]);
            if started && !finished {
                self.rearm_pending[c] = true;
            } else if started || self.opened_node[c] {
                rearm.push(c);
            } else {
                self.opened_node[c] = true;
                if let Some(&first) = pts.first() {
                    self.try_wait(first);
                }
            }
        }
        self.open_stack = stack;
        self.opened_list = list;
        self.rearm_nodes_now(&rearm);
    }

    /// Re-arm C-nodes for a new lap: every point back to not occurred, re-timed from its
    /// references as they stand, and the nodes opened.
    fn rearm_nodes_now(&mut self, nodes: &[ControlId]) {
        let g = self.graph;
        for &c in nodes {
            self.active_nodes.remove(c);
            for &q in &g.controls[c].points {
                self.occurred[q] = false;
                self.time[q] = None;
                self.lead_ready[q] = false;
                self.waiting_points.remove(q);
            }
        }
        for &c in nodes {
            for &q in &g.controls[c].points {
                if let Some(e) = g.points[q].incoming {
                    self.retime_stack.push(g.edges[e].from);
                }
            }
        }
        self.propagate();
        for &c in nodes {
            self.opened_node[c] = true;
            if let Some(&first) = g.controls[c].points.first() {
                self.try_wait(first);
            }
        }
    }

    // ----- re-timing -----

    /// Point.UpdateF with the enforced flag: set the time of a point that has not
    /// occurred and queue it for propagation if it changed.
    fn set_time(&mut self, p: PointId, t: Option<f64>) {
        if self.occurred[p] {
            // INVARIANT: occurred points are frozen.
            return;
        }
        let t = t.filter(|v| v.is_finite());
        if self.time[p] != t {
            self.time[p] = t;
            self.retime_stack.push(p);
        }
    }

    /// Edge.Update and C-Node.Update (Algorithm 13) until every queued change has
    /// reached its dependants. Changes are exact here: the hysteresis of eq. 4.5 has
    /// already been applied by the caller (only Edge.CalcRest applies it).
    fn propagate(&mut self) {
        let g = self.graph;
        // More updates than this can only come from a cycle of dependencies.
        let budget = 8 * g.points.len() + 64;
        let mut updates = 0usize;
        while let Some(p) = self.retime_stack.pop() {
            updates += 1;
            self.work += 1;
            if updates > budget {
                self.retime_stack.clear();
                let name = g.points[p].name.clone();
                self.report(
                    codes::TIMING_CYCLE,
                    name,
                    "the times of the points depend on each other in a cycle; \
                     re-timing stopped"
                        .to_string(),
                );
                return;
            }
            let point = &g.points[p];
            if let PointOwner::Control { node, .. } = point.owner {
                // Only an anchor's change moves the node's other points.
                if point.incoming.is_some() || self.occurred[p] {
                    self.node_update(node);
                }
            }
            for &e in &point.outgoing {
                let edge = &g.edges[e];
                let to = edge.to;
                if self.occurred[to] {
                    continue;
                }
                if edge.is_back {
                    // Predicted by Edge.Call when the lap ends, never estimated ahead.
                    continue;
                }
                let from_occurred = self.occurred[p];
                let new_t = if edge.is_ee {
                    if from_occurred {
                        // Predicted by Edge.Call / Edge.CalcRest, not from here.
                        continue;
                    }
                    self.time[p].zip(self.est_metric[e]).map(|(t, m)| t + m)
                } else if edge.is_lead || from_occurred {
                    self.time[p].map(|t| t + self.r0[e])
                } else {
                    self.time[p].zip(self.est_metric[e]).map(|(t, m)| t + m)
                };
                self.set_time(to, new_t);
            }
        }
    }

    /// C-Node.Update (Algorithm 13): place the node's points that have no incoming edge
    /// from its anchors ([`placement`]).
    fn node_update(&mut self, c: ControlId) {
        let g = self.graph;
        let pts = &g.controls[c].points;
        let mut placed = std::mem::take(&mut self.placed);
        placed.clear();
        let slot = |i: usize| {
            let p = pts[i];
            match (self.occurred[p], g.points[p].incoming, self.time[p]) {
                (true, _, t) => Slot::Anchor(t.unwrap_or(0.0)),
                (false, Some(_), Some(t)) => Slot::Anchor(t),
                (false, Some(_), None) => Slot::Waiting,
                (false, None, _) => Slot::Free,
            }
        };
        placement::place(pts.len(), slot, &self.widths[c], &mut placed);
        for &(i, t) in &placed {
            self.set_time(pts[i], t);
        }
        self.placed = placed;
    }

    // ----- output -----

    /// C-Node.CalcOutput (Algorithm 15) for every active node; each port sums its
    /// inputs (eq. 5.5).
    fn calc_outputs<S: State + ?Sized>(&mut self, state: &S) {
        let g = self.graph;
        for out in &mut self.port_outputs {
            *out = 0.0;
        }
        let mut times = std::mem::take(&mut self.times_buf);
        let mut signals = std::mem::take(&mut self.signals_buf);
        for &c in self.active_nodes.items() {
            self.work += 1;
            let node = &g.controls[c];
            times.clear();
            for (i, &p) in node.points.iter().enumerate() {
                // A point not placed yet (its end hangs on an unpredicted event) is
                // taken one width after the point before it.
                let t = self.time[p].unwrap_or_else(|| match i.checked_sub(1) {
                    Some(j) => times[j] + self.widths[c].get(j).copied().unwrap_or(0.0),
                    None => self.now,
                });
                times.push(t);
            }
            // A servo's state and rate, read now (a bell has none).
            signals.clear();
            for x in &node.primitive.signals {
                signals.push(x.eval(&self.params, state));
            }
            let f = node
                .primitive
                .kind
                .output(self.now, &times, &self.values[c], &signals);
            if let Some(out) = self.port_outputs.get_mut(node.port)
                && f.is_finite()
            {
                *out += f;
            }
        }
        self.times_buf = times;
        self.signals_buf = signals;
    }

    /// The value of an optional metric part (m0 or m); 0 where there is none.
    fn value<S: State + ?Sized>(&self, x: &Option<Expr>, state: &S) -> f64 {
        x.as_ref().map_or(0.0, |x| x.eval(&self.params, state))
    }
}
