//! Building the compiled graph from what the passes resolved and lowered; only called
//! when no pass found an error, so every part it needs is there.

use egc_graph::{
    ControlNode, Edge, EventGraph, EventKind, EventNode, Expr, OutputPort, Param, Primitive,
    PrimitiveKind, Program,
};

use super::Checker;

impl Checker {
    /// Lowering: the compiled graph (only called without errors).
    pub(super) fn build(&mut self) -> Program {
        let edges: Vec<Edge> = self
            .edges
            .iter_mut()
            .map(|e| Edge {
                from: e.from,
                to: e.to,
                m0: e.m0.take(),
                m: e.m.take(),
                is_ee: e.is_ee,
                is_lead: e.is_lead,
                hold_off: e.hold_off.take(),
                is_back: e.is_back,
            })
            .collect();
        let events = self
            .events
            .iter()
            .map(|e| EventNode {
                name: e.name.clone(),
                label: e.label.clone(),
                kind: e.kind,
                point: e.point,
                condition: if e.kind == EventKind::Start {
                    None
                } else {
                    e.condition.clone()
                },
            })
            .collect();
        // Without an error every argument lowered; the default is never used.
        let lowered = |xs: &[Option<Expr>]| -> Vec<Expr> {
            xs.iter()
                .map(|x| x.clone().unwrap_or(Expr::Const(0.0)))
                .collect()
        };
        let controls = self
            .controls
            .iter()
            .map(|c| ControlNode {
                name: c.name.clone(),
                label: c.label.clone(),
                port: c.port.unwrap_or(0),
                primitive: Primitive {
                    kind: c.kind.unwrap_or(PrimitiveKind::Bell),
                    widths: lowered(&c.widths),
                    values: lowered(&c.values),
                    signals: lowered(&c.signals),
                },
                points: c.points.clone(),
            })
            .collect();
        let ports = self
            .ports
            .iter()
            .map(|p| OutputPort {
                name: p.name.clone(),
                joint: p.joint.unwrap_or(1),
            })
            .collect();
        let params = self
            .params
            .iter()
            .map(|p| Param {
                name: p.name.clone(),
                init: p.init,
                lo: p.lo,
                hi: p.hi,
                site: p.site,
            })
            .collect();
        let mut graph = EventGraph {
            points: std::mem::take(&mut self.points),
            edges,
            events,
            controls,
            ports,
            start: self.start.unwrap_or(0),
            end: self.end.unwrap_or(0),
            params,
            objective: self.objective.clone(),
            aggregates: Vec::new(),
            loops: self.lowered_loops(),
            stop: self.stop.clone(),
            samples: self
                .samples
                .iter()
                .map(|&(recorded, event)| crate::graph::Sample {
                    recorded,
                    event,
                    index: 0,
                })
                .collect(),
        };
        graph.number_samples();
        // Lowering leaves every aggregate at slot 0; the slots are the graph's.
        graph.number_aggregates();
        Program {
            graph,
            world: self.world.clone(),
            variation: self.variation.clone(),
            learn: self.learn.clone(),
        }
    }
}
