//! The trampoline reaction against a direct numerical integration of the distributed
//! model (docs/robot.md, "Trampoline"), and the robot-surface coupling against Newton's third law.

use egc::sim::{HopperWorld, Simulator, Trampoline};
use egc_sim::spatial::{SpatialVector, angular, join, linear};
use egc_sim::trampoline::reaction;
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// A link of diameter `d` whose axis runs from `a` to `b`, moving at `xi`, over a surface
/// at height `zs` moving at `vzs`.
struct Link {
    d: f64,
    a: Vector3<f64>,
    b: Vector3<f64>,
    xi: SpatialVector,
    zs: f64,
    vzs: f64,
}

/// The reaction by midpoint quadrature of the per-length force densities along the
/// immersed axis: restoring K_d (A / |p_x - p1|) depth, upwards; viscous D_d d v_r sinθ with
/// sinθ interpolated linearly between its end values (E.34) and no vertical part where
/// v_r.z > 0. Moments of both about the origin.
fn quadrature(tramp: &Trampoline, link: &Link) -> Option<SpatialVector> {
    let &Link {
        d,
        a,
        b,
        ref xi,
        zs,
        vzs,
    } = link;
    let (p1, p2) = if a.z <= b.z { (a, b) } else { (b, a) };
    if p1.z >= zs {
        return None;
    }
    let px = if p2.z <= zs {
        p2
    } else {
        p1 + (p2 - p1) * ((zs - p1.z) / (p2.z - p1.z))
    };
    let len = (px - p1).norm();
    let u = (px - p1) / len;
    let d_xy = ((px.x - p1.x).powi(2) + (px.y - p1.y).powi(2)).sqrt();
    let area = (d * d_xy).max(PI * d * d / 4.0);
    let vel = |r: &Vector3<f64>| linear(xi) + angular(xi).cross(r) - Vector3::new(0.0, 0.0, vzs);
    let sin = |v: Vector3<f64>| {
        if v.norm() == 0.0 {
            0.0
        } else {
            v.cross(&u).norm() / v.norm()
        }
    };
    let (g1, gx) = (sin(vel(&p1)), sin(vel(&px)));
    let n = 20_000;
    let h = len / n as f64;
    let mut force = Vector3::zeros();
    let mut moment = Vector3::zeros();
    for i in 0..n {
        let chi = (i as f64 + 0.5) * h;
        let r = p1 + u * chi;
        let f_k = Vector3::new(0.0, 0.0, tramp.depth_stiffness * area / len * (zs - r.z));
        let mut v = vel(&r);
        v.z = v.z.min(0.0);
        let f_d = v * (tramp.depth_damping * d * (g1 + (gx - g1) * chi / len));
        let df = (f_k - f_d) * h;
        force += df;
        moment += r.cross(&df);
    }
    Some(join(&force, &moment))
}

#[test]
fn closed_form_reaction_matches_quadrature() {
    let tramp = Trampoline::default();
    let mut rng = ChaCha8Rng::seed_from_u64(0x7a3b_0001);
    let mut r = |s: f64| rng.random_range(-s..s);
    let mut checked = 0;
    for case in 0..400 {
        let centre = Vector3::new(r(0.5), r(0.5), r(0.4));
        // Every fourth link near-vertical, to exercise the footprint area π d²/4.
        let dir = if case % 4 == 0 {
            Vector3::new(r(0.02), r(0.02), 1.0).normalize()
        } else {
            Vector3::new(r(1.0), r(1.0), r(1.0)).normalize()
        };
        let half = 0.1 + r(0.3).abs();
        let (a, b) = (centre + dir * half, centre - dir * half);
        let d = 0.05 + r(0.2).abs();
        let xi = join(
            &Vector3::new(r(2.0), r(2.0), r(2.0)),
            &Vector3::new(r(4.0), r(4.0), r(4.0)),
        );
        let (zs, vzs) = (r(0.2), r(1.0));
        let exact = reaction(&tramp, d, &a, &b, &xi, zs, vzs);
        let numeric = quadrature(
            &tramp,
            &Link {
                d,
                a,
                b,
                xi,
                zs,
                vzs,
            },
        );
        match (exact, numeric) {
            (None, None) => {}
            (Some(e), Some(n)) => {
                checked += 1;
                let err = (e - n).norm() / n.norm().max(1.0);
                assert!(err <= 1e-7, "case {case}: {e} vs {n} ({err:e})");
            }
            (e, n) => panic!("case {case}: contact disagrees: {e:?} vs {n:?}"),
        }
    }
    assert!(checked > 100, "only {checked} immersed cases");
}

#[test]
fn surface_gets_the_reaction_the_robot_gets() {
    // Robot + surface: the total vertical momentum changes only by gravity on the robot
    // and the surface's spring and damper; the contact forces cancel. Checked over the
    // first landing with Simpson's rule on the step samples.
    let w = HopperWorld {
        dt: 2.5e-4,
        ..HopperWorld::default()
    };
    let tramp = w.trampoline.unwrap();
    let total_mass: f64 = w.robot.links.iter().map(|l| l.mass).sum();
    let mut sim = Simulator::new(&w.world()).unwrap();
    while !sim.observation().contact[3] {
        sim.step(&[0.0; 3]).unwrap();
    }
    let momentum = |s: &Simulator| s.linear_momentum()[2] + tramp.mass * s.observation().tramp_vz;
    let external = |s: &Simulator| {
        let o = s.observation();
        -total_mass * w.gravity - tramp.stiffness * o.tramp_z - tramp.damping * o.tramp_vz
    };
    let p0 = momentum(&sim);
    let mut samples = vec![external(&sim)];
    // 0.3 s of contact, an even number of intervals for Simpson's rule.
    for _ in 0..1200 {
        sim.step(&[2.0, -3.0, 1.0]).unwrap();
        samples.push(external(&sim));
    }
    let n = samples.len() - 1;
    let mut impulse = samples[0] + samples[n];
    for (i, f) in samples.iter().enumerate().take(n).skip(1) {
        impulse += if i % 2 == 1 { 4.0 * f } else { 2.0 * f };
    }
    impulse *= w.dt / 3.0;
    let dp = momentum(&sim) - p0;
    assert!(sim.observation().contact.iter().any(|&c| c));
    assert!(
        (dp - impulse).abs() <= 1e-4 * impulse.abs(),
        "{dp} vs {impulse}"
    );
}
