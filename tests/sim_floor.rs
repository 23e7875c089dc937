//! `ground = floor`: bodies dropped on the floor come to rest on it without visible
//! sinking, friction holds a resting body and brakes a sliding one at μ g, and the
//! planar path agrees with the 3-D one.

use std::sync::Arc;

use egc::sim::robot::{Base, Geometry, Joint, JointKind, Link, Pose, Robot, Shape};
use egc::sim::{Floor, Ground, Simulator, World};
use nalgebra::Vector3;

const G: f64 = 9.8;

fn link(name: &str, mass: f64, geometry: Geometry, at: Pose) -> Link {
    Link {
        name: name.into(),
        role: None,
        mass,
        com: at.translation,
        inertia: geometry.solid_inertia(mass),
        shapes: vec![Shape { pose: at, geometry }],
    }
}

/// A revolute joint about y, damped everywhere so that the robot settles (lightly: the
/// sphere's inertia about its hinge is 3e-4 kg m^2, and RK4 needs friction dt / I < 2).
fn hinge(name: &str, parent: usize, origin: Pose, q0: f64) -> Joint {
    Joint {
        name: name.into(),
        role: None,
        kind: JointKind::Revolute,
        parent,
        origin,
        axis: Vector3::y(),
        range: (-1.5, 1.5),
        stiffness: 5.0,
        damping: 0.1,
        armature: 0.0,
        friction: 0.05,
        q0: Some(q0),
    }
}

fn world(links: Vec<Link>, joints: Vec<Joint>, base_z: f64, duration: f64) -> World {
    World {
        robot: Arc::new(Robot {
            name: "test".into(),
            base: Base::Floating,
            links,
            joints,
        }),
        ground: Ground::Floor(Floor::default()),
        gravity: G,
        base_position: [0.0, 0.0, base_z],
        dt: 0.001,
        duration,
        mujoco: None,
    }
}

fn sphere(z: f64) -> World {
    let ball = Geometry::Sphere { radius: 0.1 };
    world(
        vec![link("ball", 1.0, ball, Pose::IDENTITY)],
        vec![],
        z,
        4.0,
    )
}

/// A box base (2 kg), a capsule leg hinged under one end (0.5 kg) and a sphere on its
/// far end (0.3 kg).
fn three_links(z: f64) -> World {
    let base = Geometry::Box {
        size: Vector3::new(0.4, 0.2, 0.1),
    };
    let leg = Geometry::Capsule {
        radius: 0.03,
        length: 0.2,
    };
    let ball = Geometry::Sphere { radius: 0.05 };
    world(
        vec![
            link("base", 2.0, base, Pose::IDENTITY),
            link("leg", 0.5, leg, Pose::at(0.0, 0.0, -0.1)),
            link("ball", 0.3, ball, Pose::IDENTITY),
        ],
        vec![
            hinge("hip", 0, Pose::at(0.2, 0.0, 0.0), 0.7),
            hinge("knee", 1, Pose::at(0.0, 0.0, -0.2), -0.9),
        ],
        z,
        4.0,
    )
}

fn cube(size: f64, z: f64) -> World {
    let geometry = Geometry::Box {
        size: Vector3::new(size, size, size),
    };
    world(
        vec![link("box", 1.0, geometry, Pose::IDENTITY)],
        vec![],
        z,
        4.0,
    )
}

fn run_for(sim: &mut Simulator, seconds: f64) {
    let torques = vec![0.0; sim.world().robot.joints.len()];
    let steps = (seconds / sim.world().dt).round() as usize;
    for _ in 0..steps {
        sim.step(&torques).unwrap();
    }
}

fn fastest_link(sim: &Simulator) -> f64 {
    sim.observation()
        .links
        .iter()
        .map(|l| Vector3::from(l.vel).norm())
        .fold(0.0, f64::max)
}

#[test]
fn a_dropped_sphere_comes_to_rest_on_the_floor() {
    let mut sim = Simulator::new(&sphere(0.5)).unwrap();
    assert!(!sim.observation().contact[0]);
    run_for(&mut sim, 4.0);
    let obs = sim.observation();
    let speed = fastest_link(&sim);
    let sinking = 0.1 - obs.links[0].pos[2];
    eprintln!("sphere after 4 s: speed {speed:.3e} m/s, sinking {sinking:.3e} m");
    assert!(speed < 0.02, "{speed}");
    assert!(sinking.abs() < 0.01, "{sinking}");
    // At rest the spring carries the weight: d = m g / k.
    let k = Floor::default().stiffness;
    assert!(
        (sinking - G / k).abs() < 1e-3 * G / k,
        "{sinking} vs {}",
        G / k
    );
    assert!(obs.contact[0]);
    // It fell straight: no sideways motion.
    assert!(obs.links[0].pos[0].abs() < 1e-12 && obs.links[0].pos[1].abs() < 1e-12);
}

#[test]
fn a_dropped_robot_of_boxes_capsules_and_spheres_comes_to_rest() {
    // In the x-z plane (the planar path) and tilted out of it (the 3-D path).
    for tilt in [0.0, 0.3_f64] {
        let mut sim = Simulator::new(&three_links(0.5)).unwrap();
        let mut state = sim.state();
        let half = tilt / 2.0;
        state.base_orientation = [half.cos(), half.sin(), 0.0, 0.0];
        state.base_angular_velocity = [0.0, 0.0, 1.0];
        sim.set_state(&state).unwrap();
        run_for(&mut sim, 4.0);
        let obs = sim.observation();
        let speed = fastest_link(&sim);
        let lowest_box_corner = obs.links[0].pos[2];
        eprintln!(
            "robot (tilt {tilt}) after 4 s: fastest link {speed:.3e} m/s, base centre at z {lowest_box_corner:.4} m, contact {:?}",
            obs.contact
        );
        assert!(speed < 0.02, "tilt {tilt}: {speed}");
        assert!(obs.contact.iter().any(|&c| c));
        // Every link stays above the floor but for the penalty's small penetration.
        for l in &obs.links {
            assert!(l.pos[2] > 0.0, "{:?}", l.pos);
        }
    }
}

#[test]
fn the_planar_path_agrees_with_the_3d_one_through_landing() {
    let mut planar = Simulator::new(&three_links(0.3)).unwrap();
    let mut spatial = planar.clone();
    spatial.set_planar_path(false);
    for _ in 0..6 {
        run_for(&mut planar, 0.1);
        run_for(&mut spatial, 0.1);
        let (a, b) = (planar.observation(), spatial.observation());
        assert_eq!(a.contact, b.contact, "at {} s", a.t);
        for (la, lb) in a.links.iter().zip(&b.links) {
            for i in 0..3 {
                assert!(
                    (la.pos[i] - lb.pos[i]).abs() < 1e-9 && (la.vel[i] - lb.vel[i]).abs() < 1e-7,
                    "at {} s: {la:?} vs {lb:?}",
                    a.t
                );
            }
        }
    }
    assert!(planar.observation().contact.iter().any(|&c| c));
}

#[test]
fn friction_holds_a_box_that_has_come_to_rest() {
    // Dropped flat while moving sideways: it lands, friction stops it, and then it
    // stays where it stopped.
    let mut sim = Simulator::new(&cube(0.2, 0.12)).unwrap();
    let mut state = sim.state();
    state.base_velocity = [0.3, 0.2, 0.0];
    sim.set_state(&state).unwrap();
    run_for(&mut sim, 1.0);
    let stopped = sim.observation().links[0].pos;
    run_for(&mut sim, 3.0);
    let now = sim.observation().links[0].pos;
    let drift = ((now[0] - stopped[0]).powi(2) + (now[1] - stopped[1]).powi(2)).sqrt();
    eprintln!("box drift over 3 s at rest: {drift:.3e} m");
    assert!(drift < 1e-5, "{drift}");
    assert!(fastest_link(&sim) < 1e-4);
}

#[test]
fn a_sliding_box_decelerates_at_mu_g() {
    let mu = Floor::default().friction;
    // Along x (the planar path) and along a diagonal (the 3-D path).
    for direction in [[1.0, 0.0], [0.6, 0.8]] {
        let mut sim = Simulator::new(&cube(0.2, 0.1 - G / 4.0 / 1.0e5)).unwrap();
        run_for(&mut sim, 0.2); // settle on the floor
        let mut state = sim.state();
        state.base_velocity = [2.0 * direction[0], 2.0 * direction[1], 0.0];
        sim.set_state(&state).unwrap();
        run_for(&mut sim, 0.05);
        let speed = |sim: &Simulator| {
            let v = sim.observation().links[0].vel;
            (v[0] * v[0] + v[1] * v[1]).sqrt()
        };
        let (t0, v0) = (sim.time(), speed(&sim));
        run_for(&mut sim, 0.15);
        let (t1, v1) = (sim.time(), speed(&sim));
        let deceleration = (v0 - v1) / (t1 - t0);
        let ratio = deceleration / (mu * G);
        eprintln!(
            "box sliding along {direction:?}: deceleration {deceleration:.4} m/s^2 = {ratio:.4} mu g"
        );
        assert!((ratio - 1.0).abs() < 0.02, "{ratio}");
        // It slides along its velocity: no sideways deviation.
        let v = sim.observation().links[0].vel;
        assert!(
            (v[0] * direction[1] - v[1] * direction[0]).abs() < 1e-6,
            "{v:?}"
        );
        run_for(&mut sim, 0.3);
        assert!(speed(&sim) < 0.02, "stopped: {}", speed(&sim));
    }
}

#[test]
fn floor_parameters_are_checked() {
    let mut w = sphere(0.5);
    w.ground = Ground::Floor(Floor {
        slip_speed: 0.0,
        ..Floor::default()
    });
    let e = Simulator::new(&w).unwrap_err().to_string();
    assert!(e.contains("floor.slip_speed"), "{e}");
    w.ground = Ground::Floor(Floor {
        stiffness: -1.0,
        ..Floor::default()
    });
    let e = Simulator::new(&w).unwrap_err().to_string();
    assert!(e.contains("floor.stiffness"), "{e}");
}

#[test]
fn the_hopper_dropped_on_the_floor_lands_without_sinking() {
    // The thesis' robot of cylinders (rim points only), limp, its top end from 2.5 m (its foot about 0.4 m up).
    let mut w = egc::sim::HopperWorld {
        drop_height: 2.5,
        ..Default::default()
    }
    .world();
    w.ground = Ground::Floor(Floor::default());
    let mut sim = Simulator::new(&w).unwrap();
    run_for(&mut sim, 4.0);
    let obs = sim.observation();
    let speed = fastest_link(&sim);
    eprintln!(
        "hopper after 4 s: fastest link {speed:.3e} m/s, lowest axis point {:.4} m, contact {:?}",
        obs.height, obs.contact
    );
    assert!(speed < 0.02, "{speed}");
    assert!(obs.contact.iter().any(|&c| c));
    // Cylinders of diameter 0.1 m or more lying on the floor: no axis below 5 cm less a mm.
    assert!(obs.height > 0.049, "{}", obs.height);
}
