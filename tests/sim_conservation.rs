//! Invariants of free flight: energy conservation, 4th-order convergence of RK4, and
//! conservation of linear and angular momentum under internal torques.

use egc::sim::{HopperWorld, SimError, Simulator, World, WorldState};

/// Free flight: no trampoline, joint limits switched off (no spring, no damper).
fn free_flight(gravity: f64, dt: f64) -> World {
    let mut w = HopperWorld {
        trampoline: None,
        gravity,
        dt,
        ..HopperWorld::default()
    };
    for j in &mut w.robot.joints {
        j.stiffness = 0.0;
        j.damping = 0.0;
    }
    w.world()
}

/// A tumbling start: every velocity nonzero, the chain bent out of its plane.
fn tumbling(sim: &mut Simulator) -> Result<(), SimError> {
    let s = sim.state();
    sim.set_state(&WorldState {
        base_orientation: [0.9, 0.2, -0.3, 0.1],
        q: vec![-0.4, 0.9, -0.7],
        base_velocity: [0.8, -0.3, 3.0],
        base_angular_velocity: [1.5, -2.0, 0.7],
        dq: vec![2.0, -3.0, 4.0],
        ..s
    })
}

fn run(sim: &mut Simulator, seconds: f64, torque: impl Fn(f64) -> [f64; 3]) {
    let n = (seconds / sim.world().dt).round() as usize;
    for _ in 0..n {
        let u = torque(sim.time());
        sim.step(&u).expect("free flight does not diverge");
    }
}

#[test]
fn energy_is_conserved_in_free_flight() {
    let mut sim = Simulator::new(&free_flight(9.8, 1e-3)).unwrap();
    tumbling(&mut sim).unwrap();
    let e0 = sim.energy();
    let mut worst = 0.0_f64;
    for _ in 0..2000 {
        sim.step(&[0.0; 3]).unwrap();
        worst = worst.max((sim.energy() - e0).abs());
    }
    assert!(worst <= 1e-8 * e0.abs(), "drift {worst:e} of {e0}");
}

fn link_positions(sim: &Simulator) -> Vec<f64> {
    sim.observation().links.iter().flat_map(|l| l.pos).collect()
}

#[test]
fn rk4_is_fourth_order() {
    // Error at t = 1 s against a dt/8 reference: halving dt must cut it 16x (14-18x).
    let dt = 0.01;
    let positions = |h: f64| {
        let mut sim = Simulator::new(&free_flight(9.8, h)).unwrap();
        tumbling(&mut sim).unwrap();
        // Constant torques: a time-varying one would be sampled differently per dt.
        run(&mut sim, 1.0, |_| [3.0, -2.0, 1.5]);
        link_positions(&sim)
    };
    let reference = positions(dt / 8.0);
    let error = |p: Vec<f64>| {
        p.iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let coarse = error(positions(dt));
    let fine = error(positions(dt / 2.0));
    let ratio = coarse / fine;
    assert!(
        (14.0..=18.0).contains(&ratio),
        "ratio {ratio} ({coarse:e} / {fine:e})"
    );
}

#[test]
fn momentum_is_conserved_under_internal_torques() {
    // Limits off: their damper switches on at the bound, a kink RK4 steps across at
    // first order, which would hide the conservation we check here.
    let mut sim = Simulator::new(&free_flight(0.0, 1e-3)).unwrap();
    tumbling(&mut sim).unwrap();
    let p0 = sim.linear_momentum();
    let l0 = sim.angular_momentum_about_com();
    let norm = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let diff = |a: [f64; 3], b: [f64; 3]| norm([a[0] - b[0], a[1] - b[1], a[2] - b[2]]);
    let (mut dp, mut dl) = (0.0_f64, 0.0_f64);
    for _ in 0..2000 {
        let t = sim.time();
        sim.step(&[0.5 * (3.0 * t).sin(), -0.4 * (2.0 * t).cos(), 0.3])
            .unwrap();
        dp = dp.max(diff(sim.linear_momentum(), p0));
        dl = dl.max(diff(sim.angular_momentum_about_com(), l0));
    }
    assert!(dp <= 1e-9 * norm(p0), "linear momentum drift {dp:e}");
    assert!(dl <= 1e-9 * norm(l0), "angular momentum drift {dl:e}");
}

#[test]
fn whole_body_names_agree_with_the_spatial_momentum() {
    // `com.*` and `mom.*` are summed from the observed links; the simulator's own
    // momenta come from the spatial kinematics of the state. A tumbling 3-D flight
    // with gravity and torques visits states far from the plane.
    let mut sim = Simulator::new(&free_flight(9.8, 1e-3)).unwrap();
    tumbling(&mut sim).unwrap();
    let mass: f64 = sim.world().robot.links.iter().map(|l| l.mass).sum();
    let mut worst = 0.0_f64;
    for k in 0..500 {
        let t = sim.time();
        sim.step(&[2.0 * (3.0 * t).sin(), -1.5, 1.0]).unwrap();
        if k % 50 != 0 {
            continue;
        }
        let o = sim.observation();
        let (c, p, h) = (
            sim.centre_of_mass(),
            sim.linear_momentum(),
            sim.angular_momentum_about_com(),
        );
        for i in 0..3 {
            worst = worst
                .max((o.com[i] - c[i]).abs())
                .max((o.com_vel[i] * mass - p[i]).abs())
                .max((o.momentum[i] - h[i]).abs());
        }
    }
    assert!(worst <= 1e-12, "whole-body names differ by {worst:e}");
}

#[test]
fn in_flight_the_centre_of_mass_falls_at_g_and_the_momentum_holds() {
    let mut sim = Simulator::new(&free_flight(9.8, 1e-3)).unwrap();
    tumbling(&mut sim).unwrap();
    let (vz0, h0) = (sim.observation().com_vel[2], sim.observation().momentum);
    run(&mut sim, 0.5, |t| [3.0 * (5.0 * t).sin(), -2.0, 1.0]);
    let o = sim.observation();
    assert!(
        (o.com_vel[2] - (vz0 - 9.8 * 0.5)).abs() < 1e-9,
        "{}",
        o.com_vel[2]
    );
    for i in 0..3 {
        assert!(
            (o.momentum[i] - h0[i]).abs() < 1e-8,
            "{:?} vs {h0:?}",
            o.momentum
        );
    }
}
