//! Invariants of the dispatcher on randomly tuned hopper-like graphs and random scripts:
//! it never panics, points of a node occur in order, delay edges never fire before
//! their reference, occurrences fall on instants, outputs are finite and zero when no
//! node is active.

use egc::exec::Dispatcher;
use egc::graph::{EventGraph, Expr, PointOwner};
use egc::sim::Signal;
use egc_exec::testing::{GraphBuilder, ScriptedPlant, drive};
use proptest::prelude::*;

#[derive(Clone, Debug)]
struct Tuning {
    leads: [f64; 3],
    braces: [f64; 3],
    chains: [f64; 3],
    widths: [(f64, f64); 12],
    peaks: [f64; 12],
}

fn tuning() -> impl Strategy<Value = Tuning> {
    (
        prop::array::uniform3(-0.4f64..-0.001),
        prop::array::uniform3(0.0f64..0.2),
        prop::array::uniform3(0.0f64..0.3),
        prop::array::uniform12((0.01f64..0.4, 0.01f64..0.4)),
        prop::array::uniform12(-60.0f64..60.0),
    )
        .prop_map(|(leads, braces, chains, widths, peaks)| Tuning {
            leads,
            braces,
            chains,
            widths,
            peaks,
        })
}

fn graph(tu: &Tuning) -> EventGraph {
    let mut b = GraphBuilder::new();
    let ports: Vec<_> = (1..=3).map(|j| b.port(&format!("u{j}"), j)).collect();
    let e1 = b.event("E1", Expr::Contact(Some(3)));
    let e2 = b.event("E2", Expr::Not(Box::new(Expr::Contact(None))));
    let ee = b.end(
        "Ee",
        Expr::Bin(
            egc::graph::BinOp::Le,
            Box::new(Expr::Signal(Signal::Link(0, egc::sim::LinkQuantity::Vz))),
            Box::new(Expr::Const(0.0)),
        ),
    );
    b.ee(b.start(), e1, None, Some(Expr::Signal(Signal::Clearance)));
    b.ee(e1, e2, Some(Expr::Const(0.2)), None);
    b.ee(e2, ee, None, None);
    let c = Expr::Const;
    for (j, &u) in ports.iter().enumerate() {
        let w = |k: usize| (c(tu.widths[4 * j + k].0), c(tu.widths[4 * j + k].1));
        let p = |k: usize| c(tu.peaks[4 * j + k]);
        let (wb, wf) = w(0);
        let lead = b.bell(&format!("C{}1", j + 1), u, wb, wf, p(0));
        b.edge(b.ev(e1), b.cp(lead, 1), tu.leads[j]);
        let (wb, wf) = w(1);
        let brace = b.bell(&format!("C{}2", j + 1), u, wb, wf, p(1));
        b.edge(b.ev(e1), b.cp(brace, 0), tu.braces[j]);
        let (wb, wf) = w(2);
        let push = b.bell(&format!("C{}3", j + 1), u, wb, wf, p(2));
        b.edge(b.cp(brace, 2), b.cp(push, 0), tu.chains[j]);
        let (wb, wf) = w(3);
        let balance = b.bell(&format!("C{}4", j + 1), u, wb, wf, p(3));
        b.edge(b.ev(e2), b.cp(balance, 0), 0.05);
    }
    b.build()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn dispatcher_invariants(
        tu in tuning(),
        landing in 0.05f64..0.8,
        stay in 0.05f64..0.5,
        guess in 0.1f64..1.0,
        dt in prop::sample::select(vec![0.001, 0.004, 0.01]),
    ) {
        let g = graph(&tu);
        let take_off = landing + stay;
        let apex = take_off + 0.3;
        let mut plant = ScriptedPlant::new()
            .contact_between(3, landing, take_off)
            .signal(Signal::Clearance, move |t| (guess - t).max(-0.05))
            .signal(Signal::Link(0, egc::sim::LinkQuantity::Vz), move |t| {
                if t < apex { 1.0 } else { -1.0 }
            });
        let mut d = Dispatcher::new(&g, &[], &plant);
        let mut bad_output = None;
        drive(&mut d, &mut plant, dt, 3.5, |d| {
            let none_active = d.set_sizes().1 == 0;
            for &u in d.port_outputs() {
                if !u.is_finite() || (none_active && u != 0.0) {
                    bad_output = Some((d.now(), u));
                }
            }
        });
        prop_assert!(bad_output.is_none(), "{bad_output:?}");
        let times: Vec<f64> = d.occurred_points().iter().map(|x| x.1).collect();
        prop_assert!(times.windows(2).all(|w| w[0] <= w[1]));
        for &(p, t) in d.occurred_points() {
            // On an instant.
            let k = (t / dt).round();
            prop_assert!((k * dt - t).abs() < 1e-9);
            let PointOwner::Control { node, index } = g.points[p].owner else {
                prop_assert!(false, "an event among the points");
                continue;
            };
            if index > 0 {
                let prev = g.controls[node].points[index - 1];
                prop_assert!(d.has_occurred(prev));
                prop_assert!(d.point_time(prev).unwrap_or(f64::NAN) <= t);
            }
            if let Some(e) = g.points[p].incoming {
                let edge = &g.edges[e];
                if !edge.is_lead {
                    prop_assert!(d.has_occurred(edge.from));
                    let tr = d.point_time(edge.from).unwrap_or(f64::NAN);
                    prop_assert!(tr <= t + 1e-12, "{} before its reference", g.points[p].name);
                }
            }
        }
        let events: Vec<_> = d.occurred_events().iter().map(|x| x.0).collect();
        prop_assert_eq!(&events[..], &[0, 1, 2, 3][..events.len()]);
        prop_assert!(d.end_reached());
        prop_assert!(d.is_over(), "{}", egc_exec::testing::trace(&d));
    }
}
