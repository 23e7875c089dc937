//! Lowering: the compiled graph matches what the file says.

use super::*;
use crate::graph::{BinOp, Func};
use crate::sim::{JointQuantity, LinkQuantity, Signal};

const SOURCE: &str = r#"
world hopper {
    dt = 0.002;
    duration = 3;
    gravity = 10;
    J1.range = [-pi/2, pi/2];
    trampoline = off;
}
port u1 -> J1;
port u3 -> J3;
start Es;
event E1 "landing" when contact(L3) && L0.vz < 0;
end Ee when L0.vz <= 0;
Es -> E1 predict sqrt(2 * g * clearance) / g;
E1 -> Ee by 0.2;
control C1 "bend" on u3 = bell(width_b: learn 0.1 in [0.01, 0.15], width_f: 0.05, peak: learn 0 in [-30, 30]);
control C2 on u1 = bell(width_b: 0.05, width_f: 0.05 + abs(J1.dq), peak: 2 * learn 1 in [0, 5]);
E1 -> C1.peak by learn -0.1 in [-0.2, -0.001];
C1.end -> C2.start;
maximize at Ee: height;
learn { population = 30; optimizer = sep-cmaes; mutation = 0.05; seed = 7; }
"#;

fn program() -> (Program, Vec<ParamSpans>) {
    let c = check_source(SOURCE);
    assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics);
    (c.program.expect("program"), c.param_spans)
}

#[test]
fn world_and_learn_settings() {
    let (p, _) = program();
    assert_eq!(p.world.dt, 0.002);
    assert_eq!(p.world.duration, 3.0);
    assert_eq!(p.world.gravity, 10.0);
    assert!(p.world.trampoline.is_none());
    assert_eq!(
        p.world.robot.joints[0].range,
        (-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2)
    );
    assert_eq!(p.learn.population, Some(30));
    assert_eq!(p.learn.optimizer.as_deref(), Some("sep-cmaes"));
    assert_eq!(p.learn.mutation, Some(0.05));
    assert_eq!(p.learn.seed, Some(7));
}

#[test]
fn graph_structure() {
    let (p, _) = program();
    let g = &p.graph;
    assert_eq!(g.events.len(), 3);
    assert_eq!(g.events[g.start].name, "Es");
    assert_eq!(g.events[g.end].name, "Ee");
    assert!(g.events[g.start].condition.is_none());
    assert_eq!(g.events[1].label.as_deref(), Some("landing"));
    assert_eq!(g.controls.len(), 2);
    assert_eq!(g.ports[g.controls[0].port].joint, 3);
    assert_eq!(g.points.len(), 3 + 6);
    // Every edge is registered at both ends, and the incoming edge is unique.
    for (i, e) in g.edges.iter().enumerate() {
        assert_eq!(g.points[e.to].incoming, Some(i));
        assert!(g.points[e.from].outgoing.contains(&i));
    }
    let lead = g
        .edges
        .iter()
        .find(|e| g.points[e.to].name == "C1.peak")
        .expect("lead edge");
    assert!(lead.is_lead && !lead.is_ee);
    let ee: Vec<_> = g.edges.iter().filter(|e| e.is_ee).collect();
    assert_eq!(ee.len(), 2);
    assert!(ee.iter().all(|e| !e.is_lead));
    assert_eq!(
        g.incoming_ee(1).map(|e| g.edges[e].from),
        Some(g.events[0].point)
    );
    // `g` is folded to the world's gravity: sqrt(2 * 10 * clearance) / 10.
    let m = ee[0].m.as_ref().expect("prediction");
    let Expr::Bin(BinOp::Div, num, den) = m else {
        panic!("{m:?}")
    };
    assert_eq!(**den, Expr::Const(10.0));
    let Expr::Call(Func::Sqrt, args) = &**num else {
        panic!("{num:?}")
    };
    assert_eq!(
        args[0],
        Expr::Bin(
            BinOp::Mul,
            Box::new(Expr::Const(20.0)),
            Box::new(Expr::Signal(Signal::Clearance))
        )
    );
    // The condition keeps its state reads.
    let cond = g.events[1].condition.as_ref().expect("condition");
    let Expr::Bin(BinOp::And, a, b) = cond else {
        panic!("{cond:?}")
    };
    assert_eq!(**a, Expr::Contact(Some(3)));
    assert_eq!(
        **b,
        Expr::Bin(
            BinOp::Lt,
            Box::new(Expr::Signal(Signal::Link(0, LinkQuantity::Vz))),
            Box::new(Expr::Const(0.0))
        )
    );
    let w = &g.controls[1].primitive.widths[1];
    assert!(!w.is_state_free());
    assert!(
        matches!(w, Expr::Bin(BinOp::Add, _, b) if **b == Expr::Call(Func::Abs, vec![Expr::Signal(Signal::Joint(1, JointQuantity::Dq))]))
    );
}

#[test]
fn parameters_in_source_order_with_sites_and_spans() {
    let (p, spans) = program();
    let names: Vec<&str> = p.graph.params.iter().map(|x| x.name.as_str()).collect();
    assert_eq!(names, ["C1.width_b", "C1.peak", "C2.peak", "E1->C1.peak"]);
    let lead = &p.graph.params[3];
    assert_eq!((lead.init, lead.lo, lead.hi), (-0.1, -0.2, -0.001));
    let edge = p
        .graph
        .edges
        .iter()
        .position(|e| p.graph.points[e.to].name == "C1.peak");
    assert_eq!(lead.site, ParamSite::EdgeMetric(edge.expect("edge")));
    assert_eq!(
        p.graph.params[0].site,
        ParamSite::PrimitiveArg { node: 0, arg: 0 }
    );
    assert_eq!(
        p.graph.params[2].site,
        ParamSite::PrimitiveArg { node: 1, arg: 2 }
    );
    // `2 * learn 1 in [0, 5]` keeps the parameter inside the expression.
    assert_eq!(
        p.graph.controls[1].primitive.values[0],
        Expr::Bin(
            BinOp::Mul,
            Box::new(Expr::Const(2.0)),
            Box::new(Expr::Param(2))
        )
    );
    for (param, s) in p.graph.params.iter().zip(&spans) {
        let learn = &SOURCE[s.learn.start..s.learn.end];
        assert!(
            learn.starts_with("learn ") && learn.ends_with(']'),
            "{learn}"
        );
        assert_eq!(
            SOURCE[s.init.start..s.init.end].parse::<f64>().ok(),
            Some(param.init)
        );
    }
}

#[test]
fn errors_give_no_program_and_are_sorted() {
    let c = check_source("port u1 -> J9;\nstart Es;\nEs -> Ex;\n");
    assert!(c.program.is_none());
    assert!(c.param_spans.is_empty());
    let starts: Vec<usize> = c
        .diagnostics
        .iter()
        .map(|d| d.primary_span().start)
        .collect();
    let mut sorted = starts.clone();
    sorted.sort();
    assert_eq!(starts, sorted);
    let codes: Vec<&str> = c.diagnostics.iter().map(|d| d.code).collect();
    for want in ["EG122", "EG101", "EG125"] {
        assert!(codes.contains(&want), "{codes:?}");
    }
}
