//! The waiting set and the opening of nodes: which control points may occur next,
//! which events are monitored, and the C-nodes an event opens (E-Node.Open, Algorithm
//! 11; C-Node.Open, Algorithm 14), lap by lap in a graph with loops.

use egc_graph::{ControlId, PointId, PointOwner};

use super::Dispatcher;

impl Dispatcher<'_> {
    /// Put a control point into the waiting set if it may occur next: the reference of
    /// its incoming delay edge, if any, has occurred, and it comes next in its node (the
    /// point before it has occurred; a first point: it is the Starting Point of an opened
    /// node, or its reference has occurred, or the to-point of its lead has).
    pub(super) fn try_wait(&mut self, p: PointId) {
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

    pub(super) fn monitor(&mut self, p: PointId) {
        if self.occurred[p] || self.monitored_events.contains(p) {
            return;
        }
        self.monitored_at[p] = self.now;
        self.monitored_events.insert(p);
    }

    pub(super) fn remove_waiting(&mut self, p: PointId) {
        if self.graph.event_of(p).is_some() {
            self.monitored_events.remove(p);
        } else {
            self.waiting_points.remove(p);
        }
    }

    /// E-Node.Open (Algorithm 11) and C-Node.Open (Algorithm 14): the C-nodes hanging
    /// from an event that has become monitored (or the start node) are opened, their
    /// Starting Points wait, and so on along the edges to further C-nodes.
    pub(super) fn open_event(&mut self, p: PointId) {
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
    pub(super) fn lap_may_begin(&self, l: usize) -> bool {
        let lp = &self.graph.loops[l];
        !self.exited[l] && lp.max_laps.is_none_or(|n| self.laps[l] < n)
    }

    /// A new lap reaches event point `p`, which occurred in the last one: it waits to
    /// occur again, and the C-nodes hanging from it are opened afresh.
    pub(super) fn rearm_event(&mut self, p: PointId) {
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
    pub(super) fn rearm_nodes_now(&mut self, nodes: &[ControlId]) {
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
}
