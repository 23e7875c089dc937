//! Property: any graph that passes `check` runs in the real world without panicking,
//! with finite torques, events in order and every occurred point inside the run.

use egc::check::check_source;
use egc::exec::episode::{EpisodeOptions, StopReason, run_episode};
use proptest::prelude::*;

const CONDITIONS: [&str; 5] = [
    "contact(L3)",
    "!contact()",
    "L0.vz <= 0",
    "t >= 0.3 && height < 1.5",
    "abs(J2.q) > 0.5 || tramp.z < -0.05",
];

#[derive(Clone, Debug)]
enum Hook {
    /// `E -> C.start by delay`
    Delay(usize, f64),
    /// `E -> C.peak by -lead` (E > 0, so its previous event exists)
    Lead(usize, f64),
    /// `C(prev).end -> C.start by delay`
    Chain(f64),
}

#[derive(Clone, Debug)]
struct Node {
    port: usize,
    width_b: f64,
    width_f: f64,
    peak: f64,
    learn: bool,
    hook: Hook,
}

fn node(n_events: usize) -> impl Strategy<Value = Node> {
    let hook = prop_oneof![
        (0..=n_events, 0.0..0.3f64).prop_map(|(e, d)| Hook::Delay(e, d)),
        (1..=n_events, 0.01..0.1f64).prop_map(|(e, d)| Hook::Lead(e, d)),
        (0.0..0.2f64).prop_map(Hook::Chain),
    ];
    (
        1..=3usize,
        0.01..0.2f64,
        0.01..0.2f64,
        -40.0..40.0f64,
        any::<bool>(),
        hook,
    )
        .prop_map(|(port, width_b, width_f, peak, learn, hook)| Node {
            port,
            width_b,
            width_f,
            peak,
            learn,
            hook,
        })
}

fn source(conds: &[usize], predict_first: bool, nodes: &[Node]) -> String {
    let mut s = String::from("world hopper { duration = 1.2; }\n");
    for j in 1..=3 {
        if nodes.iter().any(|n| n.port == j) {
            s += &format!("port u{j} -> J{j};\n");
        }
    }
    s += "start E0;\n";
    for (i, c) in conds.iter().enumerate() {
        s += &format!("event E{} when {};\n", i + 1, CONDITIONS[*c]);
    }
    s += "end Ee when L0.vz <= 0 || t > 1.0;\n";
    let n = conds.len();
    for i in 1..=n {
        if i == 1 && predict_first {
            s += "E0 -> E1 predict (sqrt(2 * g * clearance + L0.vz^2) + L0.vz) / g;\n";
        } else {
            s += &format!("E{} -> E{i} by 0.3;\n", i - 1);
        }
    }
    s += &format!("E{n} -> Ee;\n");
    for (k, nd) in nodes.iter().enumerate() {
        let v = |x: f64, lo: f64, hi: f64| {
            if nd.learn {
                format!("learn {x} in [{lo}, {hi}]")
            } else {
                format!("{x}")
            }
        };
        s += &format!(
            "control C{k} on u{} = bell(width_b: {}, width_f: {}, peak: {});\n",
            nd.port,
            v(nd.width_b, 0.01, 0.2),
            v(nd.width_f, 0.01, 0.2),
            v(nd.peak, -40.0, 40.0)
        );
        s += &match nd.hook {
            Hook::Delay(e, d) => format!("E{e} -> C{k}.start by {};\n", v(d, 0.0, 0.3)),
            Hook::Lead(e, d) => format!("E{e} -> C{k}.peak by {};\n", v(-d, -0.1, -0.01)),
            Hook::Chain(d) if k > 0 => {
                format!("C{}.end -> C{k}.start by {};\n", k - 1, v(d, 0.0, 0.2))
            }
            Hook::Chain(d) => format!("E0 -> C{k}.start by {};\n", v(d, 0.0, 0.2)),
        };
    }
    s += "maximize at Ee: height + L0.R33;\n";
    s
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, .. ProptestConfig::default() })]

    #[test]
    fn checked_graphs_simulate_without_panicking(
        conds in prop::collection::vec(0..CONDITIONS.len(), 1..4),
        predict_first in any::<bool>(),
        nodes in (1..4usize).prop_flat_map(|n| prop::collection::vec(node(n), 0..8)),
        unit in prop::collection::vec(0.0..1.0f64, 24),
    ) {
        let src = source(&conds, predict_first, &nodes);
        let checked = check_source(&src);
        // Random graphs that the checker rejects (an event index beyond the chain, a
        // lead the previous event cannot accommodate) are not this property's concern.
        prop_assume!(!checked.has_errors());
        let program = checked.program.expect("no errors, so a program");
        // Some parameter vector inside the bounds, not only the initial one.
        let params: Vec<f64> = program.graph.params.iter().zip(unit.iter().cycle())
            .map(|(p, u)| p.lo + u * (p.hi - p.lo)).collect();
        for x in [program.graph.initial_params(), params] {
            let ep = run_episode(&program, &x, EpisodeOptions { record: true, stop_at_objective: false })
                .expect("the default world is valid");
            let duration = program.world.duration;
            if !matches!(ep.stop, StopReason::Diverged(_)) {
                for s in &ep.trajectory {
                    prop_assert!(s.ports.iter().all(|v| v.is_finite()), "finite torques at {}", s.obs.t);
                }
            }
            prop_assert!(ep.events.windows(2).all(|w| w[0].1 <= w[1].1), "events in order");
            prop_assert!(ep.points.iter().all(|&(_, t)| (0.0..=duration + 1e-9).contains(&t)));
        }
    }
}
