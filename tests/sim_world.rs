//! The simulator against the world's contract: initial state, world validation,
//! divergence, joint limits, free fall to the first contact and rest on the trampoline.

use egc::sim::{
    HopperWorld, Observation, SimError, Simulator, World, WorldState, initial_observation,
};
use egc_sim::limit_torque;

fn assert_obs_close(a: &Observation, b: &Observation, tol: f64) {
    let close = |x: f64, y: f64, what: &str| {
        assert!((x - y).abs() <= tol, "{what}: {x} vs {y}");
    };
    close(a.t, b.t, "t");
    for k in 0..4 {
        let (la, lb) = (&a.links[k], &b.links[k]);
        for i in 0..3 {
            close(la.pos[i], lb.pos[i], &format!("L{k}.pos[{i}]"));
            close(la.vel[i], lb.vel[i], &format!("L{k}.vel[{i}]"));
            close(la.omega[i], lb.omega[i], &format!("L{k}.omega[{i}]"));
            for j in 0..3 {
                close(la.rot[i][j], lb.rot[i][j], &format!("L{k}.rot[{i}][{j}]"));
            }
        }
    }
    for j in 0..3 {
        close(a.joints[j].q, b.joints[j].q, "q");
        close(a.joints[j].dq, b.joints[j].dq, "dq");
        close(a.joints[j].u, b.joints[j].u, "u");
    }
    close(a.tramp_z, b.tramp_z, "tramp_z");
    close(a.tramp_vz, b.tramp_vz, "tramp_vz");
    close(a.height, b.height, "height");
    close(a.top, b.top, "top");
    close(a.clearance, b.clearance, "clearance");
    assert_eq!(a.contact, b.contact, "contact");
}

#[test]
fn initial_observation_matches_closed_form_kinematics() {
    let mut worlds = vec![HopperWorld::default()];
    let mut w = HopperWorld::default();
    w.robot.joints[0].q0 = Some(-0.6);
    w.robot.joints[1].q0 = Some(1.2);
    w.robot.joints[2].q0 = Some(-0.9);
    worlds.push(w);
    for h in [0.5, 1.0, 4.0] {
        worlds.push(HopperWorld {
            drop_height: h,
            ..HopperWorld::default()
        });
    }
    let mut w = HopperWorld {
        trampoline: None,
        drop_height: 1.2,
        ..HopperWorld::default()
    };
    w.robot.links[2].length = 1.1;
    w.robot.joints[0].range = (-std::f64::consts::PI / 2.0, std::f64::consts::PI / 2.0);
    w.robot.joints[0].q0 = Some(0.8);
    worlds.push(w);
    for w in &worlds {
        let sim = Simulator::new(&w.world()).unwrap();
        assert_obs_close(sim.observation(), &initial_observation(&w.world()), 1e-12);
        assert_eq!(sim.time(), 0.0);
    }
}

#[test]
fn reset_returns_to_the_initial_state() {
    let w = HopperWorld::default();
    let mut sim = Simulator::new(&w.world()).unwrap();
    let start = sim.observation().clone();
    for _ in 0..500 {
        sim.step(&[1.0, -1.0, 0.5]).unwrap();
    }
    assert_ne!(sim.observation(), &start);
    sim.reset();
    assert_eq!(sim.observation(), &start);
    assert_eq!(sim.time(), 0.0);
}

#[test]
fn invalid_worlds_are_errors_naming_the_key() {
    let check = |w: HopperWorld, expected: &str| match Simulator::new(&w.world()) {
        Err(SimError::InvalidWorld(problem)) => assert_eq!(problem.to_string(), expected),
        other => panic!("expected an invalid world, got {other:?}"),
    };
    let mut w = HopperWorld::default();
    w.robot.links[1].mass = 0.0;
    check(w, "link `L1`: the mass must be > 0");
    let mut w = HopperWorld::default();
    w.robot.links[3].length = f64::NAN;
    check(w, "link `L3`: the centre of mass must be finite");
    let mut w = HopperWorld::default();
    w.robot.joints[1].damping = -1.0;
    check(w, "joint `J2`: the damping must be >= 0");
    let mut w = HopperWorld::default();
    w.robot.joints[0].range = (0.5, -0.5);
    check(w, "joint `J1`: the range must have lo <= hi");
    check(
        HopperWorld {
            dt: -1e-3,
            ..HopperWorld::default()
        },
        "`dt` must be > 0",
    );
    check(
        HopperWorld {
            drop_height: f64::INFINITY,
            ..HopperWorld::default()
        },
        "`ROOT.z0` must be finite",
    );
    let mut w = HopperWorld::default();
    if let Some(t) = &mut w.trampoline {
        t.mass = 0.0;
    }
    check(w, "`trampoline.mass` must be > 0");
}

#[test]
fn divergence_is_an_error_not_a_panic() {
    let mut sim = Simulator::new(&World::default()).unwrap();
    sim.step(&[0.0; 3]).unwrap();
    let before = sim.observation().clone();
    match sim.step(&[f64::NAN, 0.0, 0.0]) {
        Err(SimError::Diverged { time, quantity, .. }) => {
            assert!((time - 2e-3).abs() < 1e-15);
            assert!(!quantity.is_empty());
        }
        other => panic!("expected divergence, got {other:?}"),
    }
    // The failed step leaves the state alone.
    assert_eq!(sim.observation(), &before);

    // Absurd torques: speeds beyond any sane bound within a few steps.
    let mut sim = Simulator::new(&World::default()).unwrap();
    let mut result = Ok(());
    for _ in 0..100 {
        result = sim.step(&[1e9, -1e9, 1e9]);
        if result.is_err() {
            break;
        }
    }
    match result {
        Err(SimError::Diverged {
            quantity, value, ..
        }) => {
            assert!(
                !value.is_finite() || value.abs() > 1e3,
                "{quantity} = {value}"
            );
        }
        other => panic!("expected divergence, got {other:?}"),
    }
}

#[test]
fn joint_limits_act_only_outside_the_range() {
    // Zero gravity, no trampoline, at rest: only limit torques can move anything.
    let w = HopperWorld {
        trampoline: None,
        gravity: 0.0,
        ..HopperWorld::default()
    };
    let (lo, hi) = w.robot.joints[1].range;
    let mut sim = Simulator::new(&w.world()).unwrap();
    let rest = sim.state();

    // Inside the range (J2 at both ends and between; J1, J3 at their upper bound 0).
    for q2 in [lo, 0.5 * (lo + hi), hi] {
        sim.set_state(&WorldState {
            q: vec![0.0, q2, -0.3],
            ..rest.clone()
        })
        .unwrap();
        for _ in 0..10 {
            sim.step(&[0.0; 3]).unwrap();
        }
        for j in &sim.observation().joints {
            assert_eq!(j.dq, 0.0);
        }
    }

    // Past the lower end: J2 is pushed back into the range. With the limit's damper off,
    // the same push applied as a commanded torque with the limit switched off gives the
    // same motion (up to the spring's change over one step, ~1e-7 relative).
    let delta = 0.2;
    let past = WorldState {
        q: vec![0.0, lo - delta, 0.0],
        ..rest.clone()
    };
    sim.set_state(&past).unwrap();
    sim.step(&[0.0; 3]).unwrap();
    assert!(sim.observation().joints[1].dq > 0.0);

    let mut spring_only = w;
    spring_only.robot.joints[1].damping = 0.0;
    let mut sim = Simulator::new(&spring_only.world()).unwrap();
    sim.set_state(&past).unwrap();
    sim.step(&[0.0; 3]).unwrap();
    let pushed = sim.observation().joints[1].dq;
    let mut free = spring_only;
    free.robot.joints[1].stiffness = 0.0;
    let mut other = Simulator::new(&free.world()).unwrap();
    other.set_state(&past).unwrap();
    let k = w.robot.joints[1].stiffness;
    other.step(&[0.0, k * delta, 0.0]).unwrap();
    let commanded = other.observation().joints[1].dq;
    assert!(
        (pushed - commanded).abs() <= 1e-6 * commanded.abs(),
        "{pushed} vs {commanded}"
    );

    // And the torque itself: zero inside, spring + damper outside at either end.
    let j2 = &w.robot.robot().joints[1];
    assert_eq!(limit_torque(j2, 0.5 * (lo + hi), 3.0), 0.0);
    let above = limit_torque(j2, hi + 0.1, 0.0);
    assert!(above < 0.0);
    assert!((above + j2.stiffness * 0.1).abs() < 1e-15);
    assert!(limit_torque(j2, lo - 0.1, -1.0) > 0.0);
}

#[test]
fn free_fall_reaches_contact_at_the_ballistic_time() {
    let w = HopperWorld::default();
    let h = initial_observation(&w.world()).clearance;
    let t_expected = (2.0 * h / w.gravity).sqrt();
    let mut sim = Simulator::new(&w.world()).unwrap();
    while !sim.observation().contact[3] {
        assert!(
            !sim.observation().contact.iter().any(|&c| c),
            "another link touched first"
        );
        sim.step(&[0.0; 3]).unwrap();
        assert!(sim.time() < 2.0 * t_expected, "never touched down");
    }
    let t = sim.time();
    // First step at which the foot is below the surface: t - dt < t_expected <= t.
    assert!(
        t >= t_expected && t - w.dt < t_expected,
        "contact at {t}, ballistic {t_expected}"
    );
}

#[test]
fn passive_drop_comes_to_rest_on_the_spring() {
    let w = HopperWorld::default();
    let tramp = w.trampoline.unwrap();
    let mut sim = Simulator::new(&w.world()).unwrap();
    for _ in 0..8000 {
        sim.step(&[0.0; 3]).unwrap();
    }
    let total_mass: f64 = w.robot.links.iter().map(|l| l.mass).sum();
    let expected = -total_mass * w.gravity / tramp.stiffness;
    let obs = sim.observation();
    assert!(
        (obs.tramp_z - expected).abs() <= 0.01 * expected.abs(),
        "z_s {} vs {expected}",
        obs.tramp_z
    );
    assert!(obs.tramp_vz.abs() < 1e-6);
    for l in &obs.links {
        // Planar start: nothing leaves the x-z plane; and no sideways sliding at rest.
        assert!(l.pos[1].abs() < 1e-12 && l.vel[1].abs() < 1e-12);
        assert!(l.vel[0].abs() < 1e-6, "vx {}", l.vel[0]);
    }
}

/// The simulator refuses a world's number exactly where the settings table, which the
/// checker holds a file to, says it must not be: for each ground number, the least
/// value its need refuses (0 for a positive one, -1 for one >= 0) is an error naming the
/// key, and the least it allows runs.
#[test]
fn the_simulator_validates_by_the_settings_table() {
    use egc::sim::settings::{self, Need, WORLD};
    use egc::sim::{Floor, Ground, Trampoline};
    let set = |owner: &str, field: &str, v: f64| {
        let mut w = World::default();
        match owner {
            "floor" => {
                let mut f = Floor::default();
                *match field {
                    "stiffness" => &mut f.stiffness,
                    "damping" => &mut f.damping,
                    "friction" => &mut f.friction,
                    "slip_speed" => &mut f.slip_speed,
                    _ => panic!("floor.{field} is not mapped here"),
                } = v;
                w.ground = Ground::Floor(f);
            }
            _ => {
                let mut t = Trampoline::default();
                *match field {
                    "mass" => &mut t.mass,
                    "stiffness" => &mut t.stiffness,
                    "damping" => &mut t.damping,
                    "depth_stiffness" => &mut t.depth_stiffness,
                    "depth_damping" => &mut t.depth_damping,
                    _ => panic!("trampoline.{field} is not mapped here"),
                } = v;
                w.ground = Ground::Trampoline(t);
            }
        }
        Simulator::new(&w)
    };
    let mut checked = 0;
    for owner in ["floor", "trampoline"] {
        for s in settings::of(WORLD, Some(owner)) {
            let (refused, allowed) = match s.need.unwrap() {
                Need::Positive => (0.0, 1e-9),
                Need::NonNegative => (-1e-9, 0.0),
                Need::Finite => (f64::NAN, 0.0),
            };
            match set(owner, s.field(), refused) {
                Err(SimError::InvalidWorld(problem)) => {
                    let msg = problem.to_string();
                    assert!(msg.contains(s.key), "{msg}");
                }
                other => panic!("{} = {refused}: {:?}", s.key, other.map(|_| ())),
            }
            assert!(
                set(owner, s.field(), allowed).is_ok(),
                "{} = {allowed}",
                s.key
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 9);
}
