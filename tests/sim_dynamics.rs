//! Forward dynamics cross-checks: the articulated-body algorithm against the unit vector
//! method, and against inverse dynamics, on random states, torques and external forces.

mod sim_common;

use egc::sim::Hopper;
use egc_sim::dynamics::{
    Kinematics, TreeState, articulated_body, inverse_dynamics, unit_vector, workspace,
};
use egc_sim::model::Model;
use egc_sim::spatial::SpatialVector;
use nalgebra::{DVector, Matrix3, SVector};
use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim_common::{uniform, vec3};

const CASES: usize = 1_000;

/// A hopper configuration (the thesis' chain, through the generic tree code).
struct ChainState {
    base_position: Vector3<f64>,
    base_rotation: Matrix3<f64>,
    q: [f64; 3],
    base_velocity: Vector3<f64>,
    base_omega: Vector3<f64>,
    dq: [f64; 3],
}

impl ChainState {
    fn tree(&self) -> TreeState<'_> {
        TreeState {
            base_position: self.base_position,
            base_rotation: self.base_rotation,
            q: &self.q,
            base_velocity: self.base_velocity,
            base_omega: self.base_omega,
            dq: &self.dq,
        }
    }
}

struct Case {
    model: Model,
    cs: ChainState,
    tau: [f64; 3],
    f_ext: [SpatialVector; 4],
}

/// The ABA's generalised acceleration `[ξ̇_0; q̈]` and its root acceleration and q̈.
fn aba(c: &Case, kin: &Kinematics) -> (SVector<f64, 9>, SpatialVector, Vec<f64>) {
    let mut ws = workspace(&c.model);
    let mut qdd = vec![0.0; 3];
    let base = articulated_body(&c.model, kin, &mut ws, &c.cs.dq, &c.tau, &c.f_ext, &mut qdd)
        .expect("positive-definite base inertia");
    let mut x = SVector::<f64, 9>::zeros();
    x.fixed_rows_mut::<6>(0).copy_from(&base);
    for j in 0..3 {
        x[6 + j] = qdd[j];
    }
    (x, base, qdd)
}

fn random_case(rng: &mut ChaCha8Rng) -> Case {
    // Half the cases use the thesis' robot, half a random one (other masses, lengths,
    // armatures), so that nothing depends on the default numbers.
    let mut hopper = Hopper::default();
    if rng.random_bool(0.5) {
        for link in &mut hopper.links {
            link.mass = rng.random_range(0.2..5.0);
            link.length = rng.random_range(0.1..1.0);
            link.diameter = rng.random_range(0.02..0.3);
        }
        for joint in &mut hopper.joints {
            joint.armature = rng.random_range(0.0..0.01);
        }
    }
    let axis = vec3(rng, 1.0);
    let rot = UnitQuaternion::from_scaled_axis(axis * 3.0);
    let cs = ChainState {
        base_position: vec3(rng, 3.0),
        base_rotation: rot.to_rotation_matrix().into_inner(),
        q: [uniform(rng, 3.0), uniform(rng, 3.0), uniform(rng, 3.0)],
        base_velocity: vec3(rng, 3.0),
        base_omega: vec3(rng, 5.0),
        dq: [uniform(rng, 8.0), uniform(rng, 8.0), uniform(rng, 8.0)],
    };
    let mut f_ext = [SpatialVector::zeros(); 4];
    for f in &mut f_ext {
        for i in 0..6 {
            f[i] = uniform(rng, 50.0);
        }
    }
    Case {
        model: Model::new(&hopper.robot()),
        cs,
        tau: [uniform(rng, 30.0), uniform(rng, 30.0), uniform(rng, 30.0)],
        f_ext,
    }
}

#[test]
fn articulated_body_agrees_with_unit_vector_method() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0001);
    let mut worst = 0.0_f64;
    for _ in 0..CASES {
        let c = random_case(&mut rng);
        let kin = Kinematics::of(&c.model, &c.cs.tree());
        let aba = DVector::from_column_slice(aba(&c, &kin).0.as_slice());
        let uvm = unit_vector(&c.model, &kin, &c.cs.dq, &c.tau, &c.f_ext)
            .expect("positive-definite mass matrix");
        let rel = (aba - &uvm).norm() / uvm.norm().max(1.0);
        worst = worst.max(rel);
    }
    assert!(worst <= 1e-11, "worst relative difference {worst:e}");
}

#[test]
fn inverse_dynamics_of_forward_dynamics_returns_the_torques() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0002);
    let mut worst = 0.0_f64;
    for _ in 0..CASES {
        let c = random_case(&mut rng);
        let kin = Kinematics::of(&c.model, &c.cs.tree());
        let (_, base, qdd) = aba(&c, &kin);
        let gen_force = inverse_dynamics(&c.model, &kin, &c.cs.dq, &base, &qdd, &c.f_ext, true);
        // Free base: no force from outside; joints: the torques we put in.
        // The residual is a difference of terms as large as the applied torques and forces.
        let scale = c
            .f_ext
            .iter()
            .flat_map(|f| f.iter())
            .chain(c.tau.iter())
            .fold(1.0_f64, |m, v| m.max(v.abs()));
        for i in 0..6 {
            worst = worst.max(gen_force[i].abs() / scale);
        }
        for j in 0..3 {
            worst = worst.max((gen_force[6 + j] - c.tau[j]).abs() / scale);
        }
    }
    assert!(worst <= 1e-11, "worst relative residual {worst:e}");
}

#[test]
fn mass_matrix_is_symmetric_and_holds_the_total_mass() {
    // Independent of both algorithms: the base's linear block is (total mass) * 1.
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0003);
    for _ in 0..50 {
        let c = random_case(&mut rng);
        let kin = Kinematics::of(&c.model, &c.cs.tree());
        let h = egc_sim::dynamics::mass_matrix(&c.model, &kin);
        assert!((&h - h.transpose()).norm() <= 1e-12 * h.norm());
        let m = c.model.total_mass();
        for i in 0..3 {
            for j in 0..3 {
                let expected = if i == j { m } else { 0.0 };
                assert!((h[(i, j)] - expected).abs() <= 1e-12 * m);
            }
        }
    }
}
