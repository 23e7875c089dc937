//! Building the compiled graph from what the stages resolved and lowered; only called
//! when no stage found an error, so every part it needs is there.

use egc_graph::{
    ControlNode, Edge, EventGraph, EventKind, EventNode, Expr, LearnSettings, OutputPort, Param,
    Primitive, PrimitiveKind, Program,
};

use super::cycles::{self, LoopInfo};
use super::declare::Declared;
use super::lower::Lowered;
use super::metric_sign::Signs;
use super::setting::Setting;

/// What the program takes besides the declarations and the lowered graph: the signs
/// and the loops that checked clean, known only once the analyses ran, and the
/// `learn` block's settings.
pub(super) struct Analysed {
    pub signs: Signs,
    /// The loops that checked clean.
    pub loops: Vec<LoopInfo>,
    pub learn: LearnSettings,
}

/// The compiled graph (only called without errors).
pub(super) fn build(
    setting: &Setting,
    declared: &Declared,
    lowered: Lowered,
    analysed: Analysed,
) -> Program {
    let Lowered {
        params,
        points,
        edges,
        conditions,
        controls: args,
        objective,
        stop,
        samples,
        ..
    } = lowered;
    let edges: Vec<Edge> = edges
        .into_iter()
        .zip(&analysed.signs.lead)
        .map(|(e, &is_lead)| Edge {
            from: e.from,
            to: e.to,
            m0: e.m0,
            m: e.m,
            is_ee: e.is_ee,
            is_lead,
            hold_off: e.hold_off,
            is_back: e.is_back,
        })
        .collect();
    let events = declared
        .events
        .iter()
        .zip(conditions)
        .map(|(e, condition)| EventNode {
            name: e.name.clone(),
            label: e.label.clone(),
            kind: e.kind,
            point: e.point,
            condition: if e.kind == EventKind::Start {
                None
            } else {
                condition
            },
        })
        .collect();
    // Without an error every argument lowered; the default is never used.
    let lowered = |xs: &[Option<Expr>]| -> Vec<Expr> {
        xs.iter()
            .map(|x| x.clone().unwrap_or(Expr::Const(0.0)))
            .collect()
    };
    let controls = declared
        .controls
        .iter()
        .zip(&args)
        .map(|(c, a)| ControlNode {
            name: c.name.clone(),
            label: c.label.clone(),
            port: a.port.unwrap_or(0),
            primitive: Primitive {
                kind: c.kind.unwrap_or(PrimitiveKind::Bell),
                widths: lowered(&a.widths),
                values: lowered(&a.values),
                signals: lowered(&a.signals),
            },
            points: c.points.clone(),
        })
        .collect();
    let ports = declared
        .ports
        .iter()
        .map(|p| OutputPort {
            name: p.name.clone(),
            joint: p.joint.unwrap_or(1),
        })
        .collect();
    let params = params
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
        points,
        edges,
        events,
        controls,
        ports,
        start: declared.start.unwrap_or(0),
        end: declared.end.unwrap_or(0),
        params,
        objective,
        aggregates: Vec::new(),
        loops: cycles::lowered_loops(&analysed.loops),
        stop,
        samples: samples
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
        world: setting.world.clone(),
        variation: setting.variation.clone(),
        learn: analysed.learn,
    }
}
