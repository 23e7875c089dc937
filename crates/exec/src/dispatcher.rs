//! The dispatcher: EventGraph.Run and EventGraph.StepBy (thesis Algorithm 1, appendix C).
//!
//! Three sets drive a step (thesis 4.3): the *waiting points* (monitored events and
//! control points that may occur next), the *active C-nodes* (whose primitive writes
//! its port input) and the *active edges* (EE edges whose to-event is predicted). A step
//! touches only the members of these sets and what an occurrence or an accepted
//! re-prediction propagates to; nothing loops over the whole graph.

use egc_graph::{
    ControlId, EdgeId, EventGraph, EventId, Expr, PointId, Recorded, State, WithAggregates,
};

use super::estimates::Estimates;
use super::index_set::IndexSet;
use super::report::{RuntimeDiagnostic, edge_name, width_name};
use super::structure;
use crate::problems::{NanEstMetric, NanLeadMetric, NanWidthEstimate, UnanchoredNode};

// What a step does, in child modules so that they see the dispatcher's state: its
// reports, the occurrences, the waiting set and the opening of nodes, re-timing, and
// the output.
mod diagnostics;
mod occur;
mod open;
mod output;
mod retime;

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
            d.report(graph.controls[c].name.clone(), UnanchoredNode {});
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
                    self.report(edge_name(self.graph, e), NanEstMetric { value: v });
                    None
                }
                other => other,
            };
            if edge.is_lead && !self.r0[e].is_finite() {
                let value = self.r0[e];
                self.report(edge_name(self.graph, e), NanLeadMetric { value });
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
                    self.report(width_name(self.graph, c, j), NanWidthEstimate { value: v });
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

    /// The value of an optional metric part (m0 or m); 0 where there is none.
    fn value<S: State + ?Sized>(&self, x: &Option<Expr>, state: &S) -> f64 {
        x.as_ref().map_or(0.0, |x| x.eval(&self.params, state))
    }
}
