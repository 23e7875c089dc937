//! Lowering: the compiled graph matches what the file says.

use super::*;
use egc_graph::{AggKind, BinOp, Func, ParamSite};
use egc_sim::{JointQuantity, LinkQuantity, Signal};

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
    assert!(p.world.trampoline().is_none());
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

/// A file around one edge metric, one condition and one objective.
fn with(condition: &str, metric: &str, objective: &str) -> Checked {
    check_source(&format!(
        "port u1 -> J1;\nstart Es;\nevent E1 when {condition};\nend Ee when L0.vz <= 0;\n\
         Es -> E1 by 0.3;\nE1 -> Ee by 0.2;\n\
         control C1 on u1 = bell(width_b: 0.05, width_f: 0.05, peak: 1);\n\
         E1 -> C1.start by {metric};\nmaximize at Ee: {objective};\n"
    ))
}

fn codes_of(c: &Checked) -> Vec<&'static str> {
    c.diagnostics.iter().map(|d| d.code).collect()
}

#[test]
fn aggregates_lower_with_their_types_and_slots() {
    let c = with(
        "ever(contact(L3)) && always(L0.z > 0.5)",
        "0.01 + abs(max_ever(J1.q))",
        "max_ever(L0.z - min_ever(L0.z)) - max_ever(J1.q)",
    );
    assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics);
    let g = c.program.expect("program").graph;
    let kinds: Vec<AggKind> = g.aggregates.iter().map(|a| a.kind).collect();
    // Conditions, then edges, then the objective; `max_ever(J1.q)` is kept once.
    assert_eq!(
        kinds,
        [
            AggKind::Ever,
            AggKind::Always,
            AggKind::MaxEver,
            AggKind::MinEver,
            AggKind::MaxEver
        ]
    );
    assert_eq!(g.aggregates[0].arg, Expr::Contact(Some(3)));
    let Some(Expr::Bin(BinOp::Sub, outer, shared)) = g.objective.as_ref().map(|o| &o.expr) else {
        panic!("{:?}", g.objective)
    };
    assert!(matches!(
        **shared,
        Expr::Aggregate {
            kind: AggKind::MaxEver,
            slot: 2,
            ..
        }
    ));
    let Expr::Aggregate { slot: 4, arg, .. } = &**outer else {
        panic!("{outer:?}")
    };
    // The nested `min_ever` has a lower slot than the `max_ever` that reads it.
    let Expr::Bin(BinOp::Sub, _, inner) = &**arg else {
        panic!("{arg:?}")
    };
    assert!(matches!(
        **inner,
        Expr::Aggregate {
            kind: AggKind::MinEver,
            slot: 3,
            ..
        }
    ));
    assert_eq!(g.aggregates[4].arg, **arg);
}

#[test]
fn aggregates_read_the_state() {
    // A lead may not read them (EG004), even of a constant; settings neither (EG115).
    let c = with("contact(L3)", "-0.05 - max_ever(abs(J1.q))", "height");
    assert_eq!(codes_of(&c), ["EG004"]);
    let c = with("contact(L3)", "min_ever(-0.05)", "height");
    assert_eq!(codes_of(&c), ["EG004"]);
    let c = check_source("world hopper { duration = max_ever(4); }\n");
    assert!(codes_of(&c).contains(&"EG115"), "{:?}", c.diagnostics);
    // A delay may, when its sign is proved from the argument's range.
    let c = with("contact(L3)", "max_ever(J1.q)", "height");
    assert_eq!(codes_of(&c), ["EG008"]);
    let c = with("contact(L3)", "0.01 + max_ever(J1.q^2)", "height");
    assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics);
}

#[test]
fn aggregate_types_and_arities() {
    let c = with("ever(1.5)", "0.01", "max_ever(contact(L0))");
    assert_eq!(codes_of(&c), ["EG110", "EG110"]);
    // The result has the argument's type.
    let c = with("max_ever(L0.z)", "0.01", "ever(contact(L0))");
    assert_eq!(codes_of(&c), ["EG110", "EG110"]);
    let c = with("always()", "0.01", "max_ever(J1.q, J2.q)");
    assert_eq!(codes_of(&c), ["EG112", "EG112"]);
    // A misspelt aggregate is suggested.
    let c = with("evr(contact(L3))", "0.01", "height");
    assert_eq!(codes_of(&c), ["EG111"]);
    assert_eq!(
        c.diagnostics[0].help.as_deref(),
        Some("did you mean `ever`?")
    );
}

#[test]
fn learn_in_an_aggregate_follows_its_place() {
    let c = with(
        "contact(L3)",
        "max_ever(learn 0.1 in [0.01, 0.2] + abs(J1.q))",
        "height",
    );
    assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics);
    let p = c.program.expect("program");
    assert_eq!(p.graph.params.len(), 1);
    assert_eq!(p.graph.params[0].name, "E1->C1.start");
    let c = with("ever(L0.z > learn 1 in [0, 2])", "0.01", "height");
    assert_eq!(codes_of(&c), ["EG116"]);
}

#[test]
fn the_checker_reads_an_aggregate_as_its_argument_at_the_initial_state() {
    // EG007's timing reads the prediction at t = 0: `max_ever(0.5)` is 0.5 there, so
    // this lead of 0.6 s before an event predicted 0.5 s ahead is reported.
    let plain = check_source(
        "port u1 -> J1;\nstart Es;\nevent E1 when contact(L3);\nend Ee when L0.vz <= 0;\n\
         Es -> E1 predict 0.5;\nE1 -> Ee by 0.2;\n\
         control C1 on u1 = bell(width_b: 0.05, width_f: 0.05, peak: 1);\n\
         E1 -> C1.peak by -0.6;\n",
    );
    let aggregated = check_source(
        "port u1 -> J1;\nstart Es;\nevent E1 when contact(L3);\nend Ee when L0.vz <= 0;\n\
         Es -> E1 predict max_ever(0.5);\nE1 -> Ee by 0.2;\n\
         control C1 on u1 = bell(width_b: 0.05, width_f: 0.05, peak: 1);\n\
         E1 -> C1.peak by -0.6;\n",
    );
    assert!(
        codes_of(&plain).contains(&"EG007"),
        "{:?}",
        plain.diagnostics
    );
    let messages = |c: &Checked| -> Vec<String> {
        c.diagnostics
            .iter()
            .map(|d| format!("{}: {}", d.code, d.message))
            .collect()
    };
    assert_eq!(messages(&plain), messages(&aggregated));
}

#[test]
fn a_bell_longer_than_the_run_is_warned_and_a_servo_window_is_not() {
    // EG206 is the mark of milliseconds in a bell; a servo's window longer than the run
    // says "to the end of the run" (the Hopper-v5 balance servos).
    let file = |control: &str| {
        check_source(&format!(
            "world hopper {{ duration = 2; }}\nport u1 -> J1;\nstart Es;\n\
             end Ee when t > 1.5;\nEs -> Ee;\n{control}\nEs -> C1.start by 0.1;\n"
        ))
    };
    let bell = file("control C1 on u1 = bell(width_b: 50, width_f: 0.05, peak: 1);");
    assert!(codes_of(&bell).contains(&"EG206"), "{:?}", bell.diagnostics);
    let servo = file(
        "control C1 on u1 = servo(width: 9, target: 0, kp: 10, kd: 1, limit: 5, \
         state: J1.q, rate: J1.dq);",
    );
    assert!(servo.diagnostics.is_empty(), "{:?}", servo.diagnostics);
}

#[test]
fn a_world_key_names_the_robots_joints_and_a_bad_word_what_was_written() {
    let file = |world: &str| {
        check_source(&format!(
            "robot legbot {{\n    link torso (mass: 3, shape: box(0.3, 0.2, 0.1));\n    \
             joint hip: torso -> leg (origin: [0, 0, -0.05], range: [-1, 1]);\n    \
             link leg (mass: 0.5, shape: capsule(0.03, 0.4) at [0, 0, -0.25]);\n}}\n\
             world legbot {{ torso.z0 = 1; {world} }}\nport u -> hip;\nstart Es;\n\
             end Ee when t > 0.5;\nEs -> Ee;\n"
        ))
    };
    let knee = file("knee.q0 = 0.3;");
    let d = &knee.diagnostics[0];
    assert_eq!(d.code, "EG118");
    assert_eq!(d.message, "unknown joint `knee` in `knee.q0`");
    assert_eq!(d.help.as_deref(), Some("robot `legbot`'s joints are `hip`"));
    let near = file("hipp.q0 = 0.3;");
    assert!(
        near.diagnostics[0]
            .help
            .as_deref()
            .is_some_and(|h| h.starts_with("did you mean `hip.q0`?")),
        "{:?}",
        near.diagnostics
    );
    let ice = file("ground = ice;");
    assert!(
        ice.diagnostics[0].message.ends_with("not `ice`"),
        "{:?}",
        ice.diagnostics
    );
}

#[test]
fn the_hoppers_numbered_names_on_another_robot_point_to_its_own() {
    let file = |objective: &str| {
        check_source(&format!(
            "robot legbot {{\n    link torso (mass: 3, shape: box(0.3, 0.2, 0.1));\n    \
             joint hip: torso -> leg (origin: [0, 0, -0.05], range: [-1, 1]);\n    \
             link leg (mass: 0.5, shape: capsule(0.03, 0.4) at [0, 0, -0.25]);\n}}\n\
             world legbot {{ torso.z0 = 1; }}\nport u -> hip;\nstart Es;\n\
             end Ee when t > 0.5;\nEs -> Ee;\nmaximize at Ee: {objective};\n"
        ))
    };
    let help = |c: &Checked| {
        c.diagnostics
            .iter()
            .find(|d| d.code == "EG109")
            .and_then(|d| d.help.clone())
            .unwrap_or_default()
    };
    assert_eq!(
        help(&file("L0.z")),
        "`L0` is the hopper's name for its link 0; robot `legbot`'s link 0 is `torso`: write `torso.z`"
    );
    assert!(help(&file("J1.q")).ends_with("write `hip.q`"));
    assert!(help(&file("J3.q")).contains("names its joints by their own names"));
}

/// Imports come through [`crate::Files`] and nothing else: a robot file served from
/// memory, under a path that does not exist, is imported as if it were on disk; the
/// same file read from the disk says it is not there.
#[test]
fn imports_are_read_through_the_files_given() {
    struct Memory;
    impl crate::Files for Memory {
        fn read(&self, path: &std::path::Path) -> Result<String, String> {
            if path.ends_with("nowhere/leg.urdf") {
                Ok(r#"<robot name="leg">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="hip" type="revolute"><parent link="base"/><child link="leg"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="leg"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>"#
                    .to_string())
            } else {
                Err("not in memory".to_string())
            }
        }
    }
    let source = "robot leg from \"nowhere/leg.urdf\";\nworld leg { ground = none; }\n\
                  port u -> hip;\nstart Es;\nend Ee when t > 1;\nEs -> Ee;\n";
    let file = egc_syntax::parse(source);
    let served = crate::check_file_with(&file, None, std::sync::Arc::new(Memory));
    assert!(
        !served.diagnostics.iter().any(|d| d.is_error()),
        "{:?}",
        served.diagnostics
    );
    let program = served.program.expect("the file lowers");
    assert_eq!(program.world.robot.joints[0].name, "hip");
    let on_disk = crate::check_file(&file, None);
    assert!(
        on_disk
            .diagnostics
            .iter()
            .any(|d| d.code == egc_diag::codes::ROBOT_IMPORT),
        "{:?}",
        on_disk.diagnostics
    );
}
