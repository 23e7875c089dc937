//! est-metrics and estimated widths kept over executions of one graph (thesis C.1).

use egc_graph::{ControlId, EdgeId, EventGraph};

/// A running mean.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Tally {
    pub sum: f64,
    pub count: u32,
}

impl Tally {
    /// The mean of the values seen, if any.
    pub fn mean(&self) -> Option<f64> {
        (self.count > 0).then(|| self.sum / f64::from(self.count))
    }

    fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.sum += v;
            self.count += 1;
        }
    }
}

/// What earlier executions of the same graph have seen: per edge the metric values, per
/// C-node the widths of its primitive (thesis C.1: the estimate is the mean).
///
/// Before any execution every tally is empty and the dispatcher falls back to the
/// expression evaluated on the state at start (thesis C.1).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Estimates {
    edge_metrics: Vec<Tally>,
    widths: Vec<Vec<Tally>>,
    executions: usize,
}

impl Estimates {
    /// Empty estimates shaped for `graph`.
    pub fn new(graph: &EventGraph) -> Self {
        Estimates {
            edge_metrics: vec![Tally::default(); graph.edges.len()],
            widths: graph
                .controls
                .iter()
                .map(|c| vec![Tally::default(); c.primitive.widths.len()])
                .collect(),
            executions: 0,
        }
    }

    /// True when these estimates were made for a graph of `graph`'s shape.
    pub fn fits(&self, graph: &EventGraph) -> bool {
        self.edge_metrics.len() == graph.edges.len()
            && self.widths.len() == graph.controls.len()
            && self
                .widths
                .iter()
                .zip(&graph.controls)
                .all(|(w, c)| w.len() == c.primitive.widths.len())
    }

    /// How many executions have been merged in.
    pub fn executions(&self) -> usize {
        self.executions
    }

    /// The mean metric of edge `e` over earlier executions.
    pub fn edge_metric(&self, e: EdgeId) -> Option<f64> {
        self.edge_metrics.get(e).and_then(Tally::mean)
    }

    /// The mean width `j` of C-node `c` over earlier executions.
    pub fn width(&self, c: ControlId, j: usize) -> Option<f64> {
        self.widths
            .get(c)
            .and_then(|w| w.get(j))
            .and_then(Tally::mean)
    }

    /// Merge one execution's values (`None`: not seen in that execution).
    pub(crate) fn merge(&mut self, edge_metrics: &[Option<f64>], widths: &[Vec<Option<f64>>]) {
        for (tally, v) in self.edge_metrics.iter_mut().zip(edge_metrics) {
            if let Some(v) = v {
                tally.add(*v);
            }
        }
        for (tallies, ws) in self.widths.iter_mut().zip(widths) {
            for (tally, v) in tallies.iter_mut().zip(ws) {
                if let Some(v) = v {
                    tally.add(*v);
                }
            }
        }
        self.executions += 1;
    }
}
