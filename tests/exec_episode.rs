//! One execution in the real world: the loop of observe -> dispatch -> torque -> step.

mod exec_common;

use egc::exec::episode::{EpisodeOptions, StopReason, run_episode};
use egc::graph::{EventId, Expr, LearnSettings, Program};
use egc::sim::{Signal, World, initial_observation};
use egc_exec::testing::GraphBuilder;
use exec_common::KNEE_PULSE;

fn program(graph: egc::graph::EventGraph) -> Program {
    Program {
        graph,
        world: World::default(),
        variation: Default::default(),
        learn: LearnSettings::default(),
    }
}

/// Es -> E1 (the foot touches) -> Ee (at once true), maximizing the time: read at Ee
/// when `at_the_end`, else with no event named.
fn time_of_the_landing(at_the_end: bool) -> (Program, EventId, EventId) {
    let mut b = GraphBuilder::new();
    let es = b.start();
    let e1 = b.event("E1", Expr::Contact(Some(3)));
    let ee = b.end("Ee", Expr::Const(1.0));
    b.ee(es, e1, None, None);
    b.ee(e1, ee, None, None);
    let mut g = b.build();
    g.objective = Some(egc::graph::Objective {
        expr: Expr::Signal(Signal::Time),
        at: at_the_end.then_some(ee),
        at_stop: false,
    });
    (program(g), e1, ee)
}

/// When event `e` occurred in `ep` (`what` says why it should have).
fn occurrence(ep: &egc::exec::episode::Episode, e: EventId, what: &str) -> f64 {
    let found = ep.events.iter().find(|&&(x, _)| x == e);
    found.expect(what).1
}

#[test]
fn bell_pulse_appears_on_its_port_between_start_and_end_only() {
    let mut b = GraphBuilder::new();
    let u2 = b.port("u2", 2);
    let c = b.const_bell("C1", u2, 0.05, 0.08, 5.0);
    let es = b.start();
    let (from, to) = (b.ev(es), b.cp(c, 0));
    b.edge(from, to, 0.1);
    let end = b.end("Ee", Expr::Const(0.0));
    b.ee(es, end, None, None);
    let mut p = program(b.build());
    p.world.duration = 0.4;
    let ep = run_episode(
        &p,
        &[],
        EpisodeOptions {
            record: true,
            stop_at_objective: false,
        },
    )
    .expect("the default world is valid");
    let (t1, t2, t3, peak) = (0.1, 0.15, 0.23, 5.0);
    let dt = p.world.dt;
    let mut inside = 0;
    for (k, s) in ep.trajectory.iter().enumerate() {
        let t = s.obs.t;
        // eq. 5.5, computed here independently of the primitive's code.
        let sigma: f64 = if t < t2 { t2 - t1 } else { t3 - t2 };
        let expected = peak * (-(t - t2).powi(2) / (2.0 * sigma * sigma)).exp();
        if t > t1 + dt / 2.0 && t < t3 - dt / 2.0 {
            inside += 1;
            assert!(
                (s.ports[0] - expected).abs() < 1e-9,
                "t = {t}: {} vs {expected}",
                s.ports[0]
            );
        } else if t < t1 - dt / 2.0 || t > t3 + dt / 2.0 {
            assert_eq!(
                s.ports[0], 0.0,
                "no output outside the node's interval (t = {t})"
            );
        }
        // The torque computed at a row is the one the next row reports as applied.
        if let Some(next) = ep.trajectory.get(k + 1) {
            assert_eq!(next.obs.joints[1].u, s.ports[0]);
            assert_eq!(next.obs.joints[0].u, 0.0);
        }
    }
    assert!(
        inside >= 125,
        "the pulse spans about 130 steps, saw {inside}"
    );
}

#[test]
fn landing_event_and_objective_in_free_fall() {
    // Es -> E1 (foot touches), E1 -> Ee (immediately true): objective read at Ee.
    let (p, e1, ee) = time_of_the_landing(true);
    let ep = run_episode(
        &p,
        &[],
        EpisodeOptions {
            record: false,
            stop_at_objective: true,
        },
    )
    .expect("valid world");
    let h = initial_observation(&p.world).clearance;
    let t_fall = (2.0 * h / p.world.gravity).sqrt();
    let dt = p.world.dt;
    let landing = occurrence(&ep, e1, "the robot lands");
    // The event occurs at the first instant at which the foot is below the surface.
    assert!(
        landing >= t_fall - 1e-9 && landing <= t_fall + dt + 1e-9,
        "{landing} vs {t_fall}"
    );
    // Ee is monitored from E1's instant and occurs at the next one.
    let apex = occurrence(&ep, ee, "end occurs");
    assert!((apex - landing - dt).abs() < 1e-9);
    assert_eq!(ep.stop, StopReason::Objective);
    assert!(ep.objective_event_occurred);
    assert!((ep.objective.unwrap() - apex).abs() < 1e-12);
}

#[test]
fn objective_without_event_is_read_when_the_end_node_occurs() {
    let (p, _, ee) = time_of_the_landing(false);
    let ep = run_episode(
        &p,
        &[],
        EpisodeOptions {
            record: false,
            stop_at_objective: false,
        },
    )
    .expect("valid world");
    let end = occurrence(&ep, ee, "end occurs");
    assert!(ep.objective_event_occurred);
    assert_eq!(ep.objective, Some(end));
}

/// A knee pulse far beyond what the hopper's limit springs hold, in a world with the given
/// extra settings.
fn knee_pulse(world: &str) -> Program {
    let world = format!("duration = 1.0; {world}");
    let src = KNEE_PULSE.replace("duration = 1.0;", &world) + "maximize at Ee: height;\n";
    let checked = egc::check::check_source(&src);
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    checked.program.unwrap()
}

#[test]
fn a_joint_far_past_its_range_is_reported_once_when_it_gets_there() {
    let options = EpisodeOptions {
        record: true,
        stop_at_objective: false,
    };
    let soft = knee_pulse("");
    let ep = run_episode(&soft, &[], options).unwrap();
    let found: Vec<_> = ep
        .diagnostics
        .iter()
        .filter(|d| d.code == "EX006")
        .collect();
    // The first recorded instant at which the knee is more than π/2 past its upper end.
    let hi = soft.world.robot.joints[1].range.1;
    let first = ep
        .trajectory
        .iter()
        .find(|s| s.obs.joints[1].q > hi + std::f64::consts::FRAC_PI_2)
        .expect("60 Nm for 0.4 s turns the knee through its soft limit");
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].subject, "J2");
    assert_eq!(found[0].time, first.obs.t);
    assert!(
        found[0].message.contains("0.02 Nm/rad"),
        "{}",
        found[0].message
    );
    // A limit spring that holds: no report. The knee arrives at its limit fast and
    // overshoots it (about 0.5 rad at 1000 Nm/rad), but stays within a quarter turn.
    let stiff = knee_pulse("J2.stiffness = 1000;");
    let ep = run_episode(&stiff, &[], options).unwrap();
    assert!(ep.diagnostics.iter().all(|d| d.code != "EX006"));
    let most = ep
        .trajectory
        .iter()
        .map(|s| s.obs.joints[1].q)
        .fold(f64::MIN, f64::max);
    assert!(most < hi + 0.6, "knee reached {most}");
}

/// The shipped learned hop with its objective read at the apex, as learning runs it.
fn learned_hop(objective: &str) -> Program {
    let src = std::fs::read_to_string("examples/hop.learned.egraph").unwrap();
    let start = src.find("maximize").expect("the file has an objective");
    let end = start + src[start..].find(';').unwrap() + 1;
    let src = format!("{}{objective}{}", &src[..start], &src[end..]);
    let checked = egc::check::check_source(&src);
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    checked.program.unwrap()
}

/// A run that hands its steps to nobody computes the whole body's quantities only for
/// a graph that reads them: the episode must be the same either way, and a graph that
/// reads `com.z` and `com.vx` must get the values the watched run shows at the apex.
#[test]
fn an_unwatched_run_gives_the_episode_of_a_watched_one() {
    let options = EpisodeOptions {
        record: false,
        stop_at_objective: true,
    };
    for objective in ["maximize at Ee: height;", "maximize at Ee: com.z + com.vx;"] {
        let p = learned_hop(objective);
        let params = p.graph.initial_params();
        let unwatched = run_episode(&p, &params, options).unwrap();
        let mut last = (f64::NAN, f64::NAN);
        let watched = egc::exec::episode::run_episode_with(&p, &params, options, &mut |obs, _| {
            last = (obs.com[2], obs.com_vel[0]);
        })
        .unwrap();
        assert_eq!(unwatched.events, watched.events, "{objective}");
        assert_eq!(unwatched.final_time, watched.final_time, "{objective}");
        let value = unwatched.objective.expect("the apex occurs");
        assert_eq!(Some(value), watched.objective, "{objective}");
        assert!(last.0.is_finite() && last.1.is_finite());
        if objective.contains("com") {
            // The objective is read at the last step handed out, the apex.
            assert_eq!(value, last.0 + last.1);
            assert!(
                value > 0.5,
                "the centre of mass is above the surface: {value}"
            );
        }
    }
}
