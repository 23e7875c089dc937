//! The planar fast path against the 3-D algorithm it restricts: kinematics, the
//! articulated-body algorithm and the trampoline's reaction on random planar states, then
//! whole simulations on both paths.

mod sim_common;

use egc::sim::{HopperWorld, Observation, Simulator, Trampoline, World, WorldState};
use egc_sim::dynamics::{Kinematics, TreeState, articulated_body, workspace};
use egc_sim::model::Model;
use egc_sim::planar::{self, PlanarKinematics, PlanarState, PlanarVector};
use egc_sim::spatial::SpatialVector;
use egc_sim::trampoline;
use nalgebra::{Matrix3, Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim_common::uniform;

const CASES: usize = 1_000;

/// The plane's three components {0, 2, 4} of a 3-D spatial vector.
fn in_plane(v: &SpatialVector) -> PlanarVector {
    PlanarVector::new(v[0], v[2], v[4])
}

/// A planar spatial vector as a 3-D one.
fn to_space(v: &PlanarVector) -> SpatialVector {
    SpatialVector::new(v[0], 0.0, v[1], 0.0, v[2], 0.0)
}

fn point(p: &Vector2<f64>) -> Vector3<f64> {
    Vector3::new(p.x, 0.0, p.y)
}

/// A hopper state in the plane's coordinates (owned; `planar()` and `tree()` borrow it).
#[derive(Clone, Copy)]
struct Chain {
    base_position: Vector2<f64>,
    base_pitch: (f64, f64),
    q: [f64; 3],
    base_velocity: Vector2<f64>,
    base_omega: f64,
    dq: [f64; 3],
}

impl Chain {
    fn planar(&self) -> PlanarState<'_> {
        PlanarState {
            base_position: self.base_position,
            base_pitch: self.base_pitch,
            q: &self.q,
            base_velocity: self.base_velocity,
            base_omega: self.base_omega,
            dq: &self.dq,
        }
    }

    /// The same state in 3-D.
    fn tree(&self) -> TreeState<'_> {
        let (c, s) = self.base_pitch;
        TreeState {
            base_position: point(&self.base_position),
            // R_y(θ)
            base_rotation: Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
            q: &self.q,
            base_velocity: point(&self.base_velocity),
            base_omega: Vector3::new(0.0, self.base_omega, 0.0),
            dq: &self.dq,
        }
    }
}

fn planar_kinematics(model: &Model, ps: &PlanarState<'_>) -> PlanarKinematics {
    let mut pk = PlanarKinematics::new(model);
    pk.update(model, ps);
    pk
}

/// A random planar chain state.
fn random_state(rng: &mut ChaCha8Rng) -> (Chain, Chain) {
    let pitch = uniform(rng, 3.0);
    let ps = Chain {
        base_position: Vector2::new(uniform(rng, 3.0), uniform(rng, 3.0)),
        base_pitch: (pitch.cos(), pitch.sin()),
        q: [uniform(rng, 3.0), uniform(rng, 3.0), uniform(rng, 3.0)],
        base_velocity: Vector2::new(uniform(rng, 3.0), uniform(rng, 3.0)),
        base_omega: uniform(rng, 5.0),
        dq: [uniform(rng, 8.0), uniform(rng, 8.0), uniform(rng, 8.0)],
    };
    (ps, ps)
}

fn model() -> Model {
    Model::new(&HopperWorld::default().robot.robot())
}

#[test]
fn planar_kinematics_are_the_plane_of_the_spatial_ones() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let model = model();
    let mut worst = 0.0_f64;
    for _ in 0..CASES {
        let (ps, cs) = random_state(&mut rng);
        let pk = planar_kinematics(&model, &ps.planar());
        let k = Kinematics::of(&model, &cs.tree());
        for i in 0..4 {
            for (a, b) in [(pk.com[i], k.com[i]), (pk.ends[i].0, k.ends[i].0)] {
                worst = worst.max((point(&a) - b).norm());
            }
            worst = worst.max((point(&pk.ends[i].1) - k.ends[i].1).norm());
            worst = worst.max((to_space(&pk.xi[i]) - k.xi[i]).norm());
            let full = k.inertia[i];
            let rows = [0, 2, 4];
            let plane = pk.inertia[i].to_matrix();
            for (r, &fr) in rows.iter().enumerate() {
                for (c, &fc) in rows.iter().enumerate() {
                    worst = worst.max((plane[(r, c)] - full[(fr, fc)]).abs());
                }
            }
            let (c, s) = pk.pitch[i];
            worst = worst.max((c - k.rot[i][(0, 0)]).abs() + (s - k.rot[i][(0, 2)]).abs());
        }
        for j in 1..4 {
            worst = worst.max((to_space(&pk.s[j]) - k.s[j]).norm());
        }
    }
    eprintln!("largest difference {worst:e}");
    assert!(worst < 1e-12, "largest difference {worst:e}");
}

#[test]
fn angle_addition_agrees_with_sin_cos() {
    // `near` takes the joints' sines from a nearby state; up to the reach of its series
    // and beyond (where it falls back to sin_cos).
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let model = model();
    let mut worst = 0.0_f64;
    for _ in 0..CASES {
        let (ps, _) = random_state(&mut rng);
        let base = planar_kinematics(&model, &ps.planar());
        let mut moved = ps;
        let reach = if rng.random_bool(0.8) { 0.05 } else { 0.5 };
        for q in &mut moved.q {
            *q += uniform(&mut rng, reach);
        }
        let mut near = PlanarKinematics::new(&model);
        near.near(&model, &moved.planar(), &base);
        let direct = planar_kinematics(&model, &moved.planar());
        for j in 0..3 {
            let (a, b) = (near.joint_sin_cos[j], direct.joint_sin_cos[j]);
            worst = worst.max((a.0 - b.0).abs()).max((a.1 - b.1).abs());
        }
        for i in 0..4 {
            worst = worst.max((near.com[i] - direct.com[i]).norm());
        }
    }
    eprintln!("largest difference {worst:e}");
    assert!(worst < 1e-14, "largest difference {worst:e}");
}

#[test]
fn planar_articulated_body_is_the_plane_of_the_spatial_one() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let model = model();
    let mut worst = 0.0_f64;
    for _ in 0..CASES {
        let (ps, cs) = random_state(&mut rng);
        let tau = [
            uniform(&mut rng, 50.0),
            uniform(&mut rng, 50.0),
            uniform(&mut rng, 50.0),
        ];
        let mut pf = [PlanarVector::zeros(); 4];
        for f in &mut pf {
            *f = PlanarVector::new(
                uniform(&mut rng, 50.0),
                uniform(&mut rng, 50.0),
                uniform(&mut rng, 20.0),
            );
        }
        let sf = pf.map(|f| to_space(&f));
        let pk = planar_kinematics(&model, &ps.planar());
        let k = Kinematics::of(&model, &cs.tree());
        let (mut qdd, mut full_qdd) = ([0.0; 3], [0.0; 3]);
        let mut pws = planar::workspace(&model);
        let base =
            planar::articulated_body(&model, &pk, &mut pws, &ps.dq, &tau, &pf, &mut qdd).unwrap();
        let mut ws = workspace(&model);
        let full_base =
            articulated_body(&model, &k, &mut ws, &cs.dq, &tau, &sf, &mut full_qdd).unwrap();
        let scale = 1.0 + full_base.norm();
        worst = worst.max((to_space(&base) - full_base).norm() / scale);
        for (a, b) in qdd.iter().zip(&full_qdd) {
            worst = worst.max((a - b).abs() / (1.0 + b.abs()));
        }
    }
    eprintln!("largest relative difference {worst:e}");
    assert!(worst < 1e-10, "largest relative difference {worst:e}");
}

#[test]
fn planar_reaction_is_the_plane_of_the_spatial_one() {
    // Random links across the surface, fully under it and above it, moving every way, so
    // that all four cases of E.41 come up.
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let tramp = Trampoline::default();
    let mut worst = 0.0_f64;
    let mut some = 0;
    for _ in 0..CASES {
        let a = Vector2::new(uniform(&mut rng, 0.5), uniform(&mut rng, 0.4));
        let b = Vector2::new(uniform(&mut rng, 0.5), uniform(&mut rng, 0.4));
        let xi = PlanarVector::new(
            uniform(&mut rng, 3.0),
            uniform(&mut rng, 3.0),
            uniform(&mut rng, 5.0),
        );
        let (zs, vzs) = (uniform(&mut rng, 0.1), uniform(&mut rng, 1.0));
        let d = rng.random_range(0.02..0.3);
        let flat = planar::reaction(&tramp, d, &a, &b, &xi, zs, vzs);
        let full = trampoline::reaction(&tramp, d, &point(&a), &point(&b), &to_space(&xi), zs, vzs);
        assert_eq!(flat.is_some(), full.is_some());
        if let (Some(f), Some(g)) = (flat, full) {
            some += 1;
            worst = worst.max((f - in_plane(&g)).norm() / (1.0 + g.norm()));
            // Nothing leaves the plane in 3-D either.
            assert!(g[1].abs() + g[3].abs() + g[5].abs() < 1e-12 * (1.0 + g.norm()));
        }
    }
    assert!(some > CASES / 3, "only {some} immersed cases");
    eprintln!("largest relative difference {worst:e}");
    assert!(worst < 1e-12, "largest relative difference {worst:e}");
}

fn run(planar_path: bool, start: Option<WorldState>, steps: usize) -> Vec<Observation> {
    let mut sim = Simulator::new(&World::default()).unwrap();
    sim.set_planar_path(planar_path);
    if let Some(state) = start {
        sim.set_state(&state).unwrap();
    }
    let mut out = Vec::new();
    for i in 0..steps {
        let t = i as f64 * 1e-3;
        // Bell-like pulses on every joint, strong enough to fold and push.
        let torques = [
            -30.0 * (6.0 * t).sin(),
            40.0 * (4.0 * t).cos(),
            -20.0 * (9.0 * t).sin(),
        ];
        sim.step(&torques).unwrap();
        out.push(sim.observation().clone());
    }
    out
}

fn max_difference(a: &[Observation], b: &[Observation]) -> f64 {
    let mut worst = 0.0_f64;
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.t, y.t);
        for k in 0..4 {
            for i in 0..3 {
                worst = worst.max((x.links[k].pos[i] - y.links[k].pos[i]).abs());
                worst = worst.max((x.links[k].vel[i] - y.links[k].vel[i]).abs());
                worst = worst.max((x.links[k].omega[i] - y.links[k].omega[i]).abs());
            }
        }
        for j in 0..3 {
            worst = worst.max((x.joints[j].q - y.joints[j].q).abs());
        }
        worst = worst.max((x.tramp_z - y.tramp_z).abs());
    }
    worst
}

#[test]
fn both_paths_simulate_the_same_drop() {
    // 1.5 s: the fall, the landing and the robot folding in the trampoline under torque.
    let planar = run(true, None, 1_500);
    let spatial = run(false, None, 1_500);
    let most = planar
        .iter()
        .map(|o| o.contact.iter().filter(|&&c| c).count())
        .max();
    assert!(
        most >= Some(2),
        "at most {most:?} links touched the trampoline"
    );
    let worst = max_difference(&planar, &spatial);
    eprintln!("paths differ by {worst:e}");
    assert!(worst < 1e-8, "paths differ by {worst:e}");
    // The planar path stays exactly in the plane.
    for o in &planar {
        for l in &o.links {
            assert_eq!(
                (l.pos[1], l.vel[1], l.omega[0], l.omega[2]),
                (0.0, 0.0, 0.0, 0.0)
            );
        }
    }
}

#[test]
fn a_state_out_of_the_plane_takes_the_spatial_path() {
    // With a little sideways spin the motion leaves the plane; both simulators then run
    // the 3-D path and agree exactly.
    let sim = Simulator::new(&World::default()).unwrap();
    let mut state = sim.state();
    state.base_angular_velocity = [0.3, 0.0, 0.1];
    let a = run(true, Some(state.clone()), 800);
    let b = run(false, Some(state), 800);
    assert_eq!(max_difference(&a, &b), 0.0);
    assert!(a.last().unwrap().links[3].pos[1].abs() > 1e-6);
}
