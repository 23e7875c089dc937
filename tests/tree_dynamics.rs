//! Forward dynamics on random robot trees: the articulated-body algorithm against the
//! unit vector method (mass matrix H and RNEA bias, Cholesky solve) and against inverse
//! dynamics, for floating and fixed bases with fixed and prismatic joints; chains on
//! their compile-time path against the general one, bit for bit; and the simulator's
//! conservation of momentum and energy on such trees.

mod sim_common;

use std::sync::Arc;

use egc::sim::robot::{Base, Geometry, Joint, JointKind, Link, Pose, Robot, Shape};
use egc::sim::{Ground, Simulator, World};
use egc_sim::dynamics::{
    Kinematics, TreeState, articulated_body, initial_kinematics, inverse_dynamics, mass_matrix,
    unit_vector, workspace,
};
use egc_sim::model::Model;
use egc_sim::spatial::SpatialVector;
use nalgebra::{DVector, Matrix3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim_common::{uniform, vec3};

fn rotation(rng: &mut ChaCha8Rng) -> Matrix3<f64> {
    UnitQuaternion::from_scaled_axis(vec3(rng, 3.0))
        .to_rotation_matrix()
        .into_inner()
}

/// A random tree of `n` links: random parents, unit axes, origin poses, offset centres of
/// mass and physical inertias; about one joint in six fixed and one in six prismatic; every
/// moving joint unlimited and undamped.
fn random_robot(rng: &mut ChaCha8Rng, n: usize, base: Base) -> Robot {
    let links = (0..n)
        .map(|k| {
            let r = rotation(rng);
            // The principal moments of a body: sums of two of three second moments
            // (Ixx = Syy + Szz, ...), so that each is at most the sum of the other two.
            let second = Vector3::new(
                rng.random_range(0.005..0.15),
                rng.random_range(0.005..0.15),
                rng.random_range(0.005..0.15),
            );
            let principal = Vector3::new(
                second.y + second.z,
                second.x + second.z,
                second.x + second.y,
            );
            Link {
                name: format!("B{k}"),
                role: None,
                mass: rng.random_range(0.2..5.0),
                com: vec3(rng, 0.3),
                inertia: r * Matrix3::from_diagonal(&principal) * r.transpose(),
                shapes: vec![Shape {
                    pose: Pose::IDENTITY,
                    geometry: Geometry::Sphere { radius: 0.05 },
                }],
            }
        })
        .collect();
    let joints = (1..n)
        .map(|k| {
            let kind = match rng.random_range(0..6) {
                0 => JointKind::Fixed,
                1 => JointKind::Prismatic,
                _ => JointKind::Continuous,
            };
            Joint {
                name: format!("Q{k}"),
                role: None,
                kind,
                parent: rng.random_range(0..k),
                origin: Pose {
                    translation: vec3(rng, 0.5),
                    rotation: rotation(rng),
                },
                axis: vec3(rng, 1.0).normalize(),
                range: (f64::NEG_INFINITY, f64::INFINITY),
                stiffness: 0.0,
                damping: 0.0,
                armature: rng.random_range(0.0..0.01),
                friction: 0.0,
                q0: Some(uniform(rng, 1.0)),
            }
        })
        .collect();
    let robot = Robot {
        name: "random".into(),
        base,
        links,
        joints,
    };
    robot.validate().expect("a well-formed tree");
    robot
}

/// Joint positions, rates and torques and one external force per link, at random.
struct Inputs {
    q: Vec<f64>,
    dq: Vec<f64>,
    tau: Vec<f64>,
    f_ext: Vec<SpatialVector>,
}

fn random_inputs(rng: &mut ChaCha8Rng, n_links: usize, n_dofs: usize) -> Inputs {
    Inputs {
        q: (0..n_dofs).map(|_| uniform(rng, 3.0)).collect(),
        dq: (0..n_dofs).map(|_| uniform(rng, 5.0)).collect(),
        tau: (0..n_dofs).map(|_| uniform(rng, 20.0)).collect(),
        f_ext: (0..n_links)
            .map(|_| SpatialVector::from_fn(|_, _| uniform(rng, 30.0)))
            .collect(),
    }
}

fn relative(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).norm() / b.norm().max(1.0)
}

#[test]
fn articulated_body_agrees_with_mass_matrix_and_bias_on_random_trees() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x7eee_0001);
    let mut worst = 0.0_f64;
    for case in 0..400 {
        let base = if case % 2 == 0 {
            Base::Floating
        } else {
            Base::Fixed
        };
        let n = rng.random_range(1..9);
        let model = Model::new(&random_robot(&mut rng, n, base));
        let nj = model.n_joint_dofs();
        let Inputs { q, dq, tau, f_ext } = random_inputs(&mut rng, n, nj);
        let cs = TreeState {
            base_position: vec3(&mut rng, 2.0),
            base_rotation: rotation(&mut rng),
            q: &q,
            base_velocity: if base == Base::Floating {
                vec3(&mut rng, 3.0)
            } else {
                Vector3::zeros()
            },
            base_omega: if base == Base::Floating {
                vec3(&mut rng, 4.0)
            } else {
                Vector3::zeros()
            },
            dq: &dq,
        };
        let kin = Kinematics::of(&model, &cs);
        let mut ws = workspace(&model);
        let mut qdd = vec![0.0; nj];
        let acc = articulated_body(&model, &kin, &mut ws, &dq, &tau, &f_ext, &mut qdd)
            .expect("positive-definite root inertia");
        let mut aba = DVector::zeros(model.n_base_dofs() + nj);
        if base == Base::Floating {
            aba.rows_mut(0, 6).copy_from(&acc);
        }
        aba.rows_mut(model.n_base_dofs(), nj).copy_from_slice(&qdd);
        let h = mass_matrix(&model, &kin);
        assert!(
            (&h - h.transpose()).amax() <= 1e-12 * h.amax(),
            "H is symmetric"
        );
        let uvm = unit_vector(&model, &kin, &dq, &tau, &f_ext).expect("H positive definite");
        let d = relative(&aba, &uvm);
        worst = worst.max(d);
        assert!(d < 1e-9, "case {case}: ABA {aba} vs unit vector {uvm}");
        // Inverse dynamics of the ABA's accelerations gives back [0; tau].
        let back = inverse_dynamics(&model, &kin, &dq, &acc, &qdd, &f_ext, true);
        let mut expected = DVector::zeros(back.len());
        expected
            .rows_mut(model.n_base_dofs(), nj)
            .copy_from_slice(&tau);
        assert!(
            relative(&back, &expected) < 1e-9,
            "case {case}: {back} vs {expected}"
        );
    }
    eprintln!("worst relative difference ABA vs unit vector: {worst:.2e}");
}

fn free_world(robot: Robot) -> World {
    World {
        robot: Arc::new(robot),
        ground: Ground::None,
        gravity: 0.0,
        base_position: [0.1, -0.2, 1.0],
        dt: 1e-3,
        duration: 2.0,
        mujoco: None,
    }
}

#[test]
fn a_free_floating_tree_conserves_momentum_and_energy() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x7eee_0002);
    for case in 0..3 {
        let world = free_world(random_robot(&mut rng, 6, Base::Floating));
        let mut sim = Simulator::new(&world).unwrap();
        let mut state = sim.state();
        state.base_velocity = vec3(&mut rng, 1.0).into();
        state.base_angular_velocity = vec3(&mut rng, 1.0).into();
        for v in &mut state.dq {
            *v = uniform(&mut rng, 1.0);
        }
        sim.set_state(&state).unwrap();
        let n = state.dq.len();
        let (p0, l0, e0) = (
            Vector3::from(sim.linear_momentum()),
            Vector3::from(sim.angular_momentum_about_com()),
            sim.energy(),
        );
        // Internal torques change neither momentum; with them the energy is not kept.
        let torques: Vec<f64> = (0..n).map(|_| uniform(&mut rng, 0.5)).collect();
        for _ in 0..2000 {
            sim.step(&torques).unwrap();
        }
        let p = Vector3::from(sim.linear_momentum());
        let l = Vector3::from(sim.angular_momentum_about_com());
        assert!(
            (p - p0).norm() < 1e-9 * (1.0 + p0.norm()),
            "case {case}: {p} vs {p0}"
        );
        assert!(
            (l - l0).norm() < 1e-6 * (1.0 + l0.norm()),
            "case {case}: {l} vs {l0}"
        );
        // Without torques, the energy too.
        sim.set_state(&state).unwrap();
        for _ in 0..2000 {
            sim.step(&vec![0.0; n]).unwrap();
        }
        let e = sim.energy();
        assert!(
            (e - e0).abs() < 1e-6 * e0.abs().max(1.0),
            "case {case}: {e} vs {e0}"
        );
    }
}

#[test]
fn a_fixed_base_tree_under_gravity_conserves_energy() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x7eee_0003);
    let mut world = free_world(random_robot(&mut rng, 5, Base::Fixed));
    world.gravity = 9.8;
    let mut sim = Simulator::new(&world).unwrap();
    let n = sim.state().dq.len();
    let e0 = sim.energy();
    for _ in 0..2000 {
        sim.step(&vec![0.0; n]).unwrap();
    }
    let e = sim.energy();
    assert!((e - e0).abs() < 1e-6 * e0.abs().max(1.0), "{e} vs {e0}");
}

/// Every observation of `steps` steps of `sim` under [`trace_of_one`]'s torques, as bits.
fn trace_of(sim: &mut Simulator, steps: usize) -> Vec<u64> {
    (0..steps).flat_map(|_| trace_of_one(sim)).collect()
}

#[test]
fn simulators_stepped_in_turn_on_one_thread_agree_bit_for_bit_with_each_alone() {
    // A step's working memory is per thread and per robot shape, and a thread keeps a
    // few shapes at a time: more robots than that, of different sizes and bases, plus
    // the hopper (the planar path), stepped in turn must not disturb one another.
    let mut rng = ChaCha8Rng::seed_from_u64(0x7eee_0004);
    let mut worlds: Vec<World> = (2..8)
        .map(|n| {
            let base = if n % 2 == 0 {
                Base::Floating
            } else {
                Base::Fixed
            };
            let mut world = free_world(random_robot(&mut rng, n, base));
            world.gravity = 9.8;
            world
        })
        .collect();
    worlds.push(egc::sim::HopperWorld::default().world());
    let steps = 300;
    // Each alone, on a thread of its own.
    let alone: Vec<Vec<u64>> = worlds
        .iter()
        .map(|w| {
            let w = w.clone();
            std::thread::spawn(move || trace_of(&mut Simulator::new(&w).unwrap(), steps))
                .join()
                .unwrap()
        })
        .collect();
    // All in turn, one step each, on this thread.
    let mut sims: Vec<Simulator> = worlds.iter().map(|w| Simulator::new(w).unwrap()).collect();
    let mut traces = vec![Vec::new(); sims.len()];
    for _ in 0..steps {
        for (sim, trace) in sims.iter_mut().zip(&mut traces) {
            // A clone steps as the original does: clones share nothing a step changes.
            let mut clone = sim.clone();
            let step = trace_of_one(sim);
            assert!(trace_of_one(&mut clone) == step);
            trace.extend(step);
        }
    }
    for (k, (a, b)) in alone.iter().zip(&traces).enumerate() {
        assert_eq!(a.len(), b.len(), "robot {k}");
        assert!(
            a == b,
            "robot {k}: stepped in turn differs from stepped alone"
        );
    }
}

/// One step of `sim` with torques that depend on the step number and the joint, and
/// its observation's positions, velocities and joint angles, as bits.
fn trace_of_one(sim: &mut Simulator) -> Vec<u64> {
    let n = sim.state().dq.len();
    let i = (sim.time() / sim.world().dt).round() as usize;
    let torques: Vec<f64> = (0..n).map(|j| ((i + j) as f64 * 0.1).sin()).collect();
    sim.step(&torques).unwrap();
    let obs = sim.observation();
    let mut bits = Vec::new();
    for link in &obs.links {
        bits.extend(link.pos.iter().chain(&link.vel).map(|v| v.to_bits()));
    }
    bits.extend(obs.joints.iter().map(|j| j.q.to_bits()));
    bits
}

/// The recursions run a plain chain of up to six links on a shape known at compile time
/// (unrolled, its working arrays on the stack) and any other tree on its parent list:
/// the two must give the same bits. Random chains of 2-8 links (beyond six they take the
/// general path either way), each also run with its chain flag cleared; and the
/// hopper's planar ABA likewise.
#[test]
fn chains_give_the_same_bits_on_the_chain_path_and_the_general_one() {
    use egc_sim::planar;
    let mut rng = ChaCha8Rng::seed_from_u64(0x7eee_0004);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for case in 0..140 {
        let base = if case % 2 == 0 {
            Base::Floating
        } else {
            Base::Fixed
        };
        let n = 2 + case % 7;
        let mut robot = random_robot(&mut rng, n, base);
        for (k, joint) in robot.joints.iter_mut().enumerate() {
            joint.parent = k;
            if joint.kind == JointKind::Fixed {
                joint.kind = JointKind::Continuous;
            }
        }
        robot.validate().expect("a chain");
        let chain = Model::new(&robot);
        assert!(chain.chain, "case {case}: a chain of {n} links");
        let mut general = chain.clone();
        general.chain = false;
        let nj = chain.n_joint_dofs();
        let Inputs { q, dq, tau, f_ext } = random_inputs(&mut rng, n, nj);
        let cs = TreeState {
            base_position: vec3(&mut rng, 2.0),
            base_rotation: rotation(&mut rng),
            q: &q,
            base_velocity: vec3(&mut rng, 3.0),
            base_omega: vec3(&mut rng, 4.0),
            dq: &dq,
        };
        let kin = Kinematics::of(&chain, &cs);
        assert_eq!(
            kin,
            Kinematics::of(&general, &cs),
            "case {case}: kinematics"
        );
        let run = |model: &Model| {
            let mut qdd = vec![0.0; nj];
            let acc = articulated_body(
                model,
                &kin,
                &mut workspace(model),
                &dq,
                &tau,
                &f_ext,
                &mut qdd,
            )
            .expect("positive-definite root inertia");
            let uvm = unit_vector(model, &kin, &dq, &tau, &f_ext).expect("H positive definite");
            (bits(acc.as_slice()), bits(&qdd), bits(uvm.as_slice()))
        };
        assert_eq!(
            run(&chain),
            run(&general),
            "case {case}: {n} links, {base:?}"
        );
    }

    let chain = Model::new(&egc::sim::Hopper::default().robot());
    assert!(chain.chain && planar::keeps_plane(&chain));
    let mut general = chain.clone();
    general.chain = false;
    let (q, dq, tau) = ([-0.4, 0.9, -0.7], [2.0, -3.0, 4.0], [1.0, -2.0, 0.5]);
    let ps = planar::PlanarState {
        base_position: nalgebra::Vector2::new(0.1, 1.5),
        base_pitch: (0.3f64.cos(), 0.3f64.sin()),
        q: &q,
        base_velocity: nalgebra::Vector2::new(0.8, 3.0),
        base_omega: -2.0,
        dq: &dq,
    };
    let f_ext = [
        planar::PlanarVector::new(1.0, 30.0, 0.1),
        planar::PlanarVector::new(-4.0, 2.0, 0.3),
        planar::PlanarVector::new(0.5, -1.0, -0.2),
        planar::PlanarVector::new(2.0, 7.0, 0.0),
    ];
    let run = |model: &Model| {
        let mut kin = planar::PlanarKinematics::new(model);
        kin.update(model, &ps);
        let mut qdd = [0.0; 3];
        let acc = planar::articulated_body(
            model,
            &kin,
            &mut planar::workspace(model),
            &dq,
            &tau,
            &f_ext,
            &mut qdd,
        )
        .expect("positive-definite root inertia");
        (bits(acc.as_slice()), bits(&qdd))
    };
    assert_eq!(run(&chain), run(&general), "the hopper's planar ABA");
}

/// The inertia a joint's stop is tuned to, against the parallel-axis theorem: a
/// two-link chain whose second joint turns a link of mass m about y, its centre r below
/// the joint, with I_yy about the centre; the first joint turns both links.
#[test]
fn joint_inertias_are_the_parallel_axis_inertias_of_what_each_joint_moves() {
    let link = |name: &str, mass: f64, iyy: f64, r: f64| Link {
        name: name.into(),
        role: None,
        mass,
        com: Vector3::new(0.0, 0.0, -r),
        inertia: Matrix3::from_diagonal(&Vector3::new(iyy, iyy, 0.01)),
        shapes: Vec::new(),
    };
    let joint = |name: &str, parent: usize, z: f64, armature: f64| Joint {
        name: name.into(),
        role: None,
        kind: JointKind::Revolute,
        parent,
        origin: Pose::at(0.0, 0.0, z),
        axis: Vector3::y(),
        range: (-1.0, 1.0),
        stiffness: 0.0,
        damping: 0.0,
        armature,
        friction: 0.0,
        q0: Some(0.0),
    };
    for base in [Base::Fixed, Base::Floating] {
        let robot = Robot {
            name: "chain".into(),
            base,
            links: vec![
                link("root", 5.0, 0.2, 0.0),
                link("upper", 2.0, 0.05, 0.3),
                link("lower", 1.0, 0.02, 0.25),
            ],
            joints: vec![joint("hip", 0, 0.0, 0.0), joint("knee", 1, -0.6, 0.004)],
        };
        let got = egc_sim::dynamics::joint_inertias(&robot);
        let knee = 0.02 + 1.0 * 0.25_f64.powi(2) + 0.004;
        let hip = 0.05 + 2.0 * 0.3_f64.powi(2) + 0.02 + 1.0 * (0.6_f64 + 0.25).powi(2);
        assert!(
            (got[1] - knee).abs() < 1e-12,
            "{base:?}: knee {} vs {knee}",
            got[1]
        );
        assert!(
            (got[0] - hip).abs() < 1e-12,
            "{base:?}: hip {} vs {hip}",
            got[0]
        );
    }
}

/// The composite-body inertias against the whole mass matrix's diagonal (the unit
/// vector method) on random trees at their initial poses.
#[test]
fn joint_inertias_are_the_mass_matrix_diagonal_on_random_trees() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x7eee_0002);
    for case in 0..100 {
        let base = if case % 2 == 0 {
            Base::Floating
        } else {
            Base::Fixed
        };
        let n = rng.random_range(2..9);
        let robot = random_robot(&mut rng, n, base);
        let model = Model::new(&robot);
        let h = mass_matrix(&model, &initial_kinematics(&model, &robot));
        let got = egc_sim::dynamics::joint_inertias(&robot);
        for (d, &j) in model.dof_joint.iter().enumerate() {
            let expected = h[(model.n_base_dofs() + d, model.n_base_dofs() + d)];
            assert!(
                (got[j] - expected).abs() <= 1e-12 * expected.max(1.0),
                "case {case}, joint {j}: {} vs {expected}",
                got[j]
            );
        }
    }
}
