//! Re-timing: a point's new time propagates along the edges to the points it places
//! (Edge.Update, C-Node.Update, Algorithm 13).

use egc_graph::{ControlId, PointId, PointOwner};

use crate::placement::{self, Slot};
use crate::problems::TimingCycle;

use super::Dispatcher;

impl Dispatcher<'_> {
    /// Point.UpdateF with the enforced flag: set the time of a point that has not
    /// occurred and queue it for propagation if it changed.
    pub(super) fn set_time(&mut self, p: PointId, t: Option<f64>) {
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
    pub(super) fn propagate(&mut self) {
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
                self.report(name, TimingCycle {});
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
}
