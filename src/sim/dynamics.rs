//! Kinematics, forward dynamics (articulated-body algorithm and the unit vector method)
//! and inverse dynamics (RNEA) of the free-floating chain L0-J1-L1-J2-L2-J3-L3 (thesis E.2).
//!
//! Everything is in world-frame spatial vectors about the world origin, as in the thesis
//! (E.2-E.18). The base's generalised velocity is L0's spatial velocity `ξ_0 = [v_o; ω_0]`
//! and its generalised acceleration is `ξ̇_0`; both forward-dynamics paths and the
//! inverse dynamics use these same coordinates, so their results compare directly.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::aba::{self, Algebra, Chain};
use super::spatial::{
    SpatialMatrix, SpatialVector, angular, cross_force, cross_motion, join, linear, solve_spd,
    spatial_inertia,
};
use super::world::{N_JOINTS, N_LINKS, Robot};

/// Degrees of freedom of the chain: 6 for the free-floating base, one per joint.
pub const N_DOF: usize = 6 + N_JOINTS;

/// A generalised (base + joint) vector: `[base spatial part (6); joints (3)]`.
pub type GeneralisedVector = SVector<f64, N_DOF>;

/// The robot's mass properties, precomputed once from [`Robot`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model {
    pub mass: [f64; N_LINKS],
    pub length: [f64; N_LINKS],
    pub diameter: [f64; N_LINKS],
    /// Principal moments about the centre of mass in the link frame, z along the axis
    /// (eq. E.1).
    pub principal_inertia: [Vector3<f64>; N_LINKS],
    /// Armature μ_j of J1..J3 (eq. E.11).
    pub armature: [f64; N_JOINTS],
}

impl Model {
    pub fn new(robot: &Robot) -> Model {
        let mut principal_inertia = [Vector3::zeros(); N_LINKS];
        for (inertia, link) in principal_inertia.iter_mut().zip(&robot.links) {
            let (m, l, d) = (link.mass, link.length, link.diameter);
            // eq. E.1
            let across = m * (0.75 * d * d + l * l) / 12.0;
            *inertia = Vector3::new(across, across, m * d * d / 8.0);
        }
        Model {
            mass: robot.links.map(|l| l.mass),
            length: robot.links.map(|l| l.length),
            diameter: robot.links.map(|l| l.diameter),
            principal_inertia,
            armature: robot.joints.map(|j| j.armature),
        }
    }

    /// Total mass of the robot.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }
}

/// Configuration and velocity of the chain in the coordinates the state vector uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainState {
    /// L0's centre of mass, world frame.
    pub base_position: Vector3<f64>,
    /// L0's rotation matrix (link frame -> world).
    pub base_rotation: Matrix3<f64>,
    /// Joint angles q_1..q_3.
    pub q: [f64; N_JOINTS],
    /// L0's centre-of-mass velocity, world frame.
    pub base_velocity: Vector3<f64>,
    /// L0's angular velocity, world frame.
    pub base_omega: Vector3<f64>,
    /// Joint rates.
    pub dq: [f64; N_JOINTS],
}

/// Everything about one configuration that the dynamics and the observation need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics {
    /// Rotation matrix of each link (link frame -> world).
    pub rot: [Matrix3<f64>; N_LINKS],
    /// Centre of mass of each link.
    pub com: [Vector3<f64>; N_LINKS],
    /// Upper (+z in the link frame) and lower end of each link's axis.
    pub top: [Vector3<f64>; N_LINKS],
    pub bottom: [Vector3<f64>; N_LINKS],
    /// Joint motion subspace s_j = [p_j × a_j; a_j] of J1..J3 (eq. E.4).
    pub s: [SpatialVector; N_JOINTS],
    /// Spatial velocity ξ_k of each link (eq. E.2).
    pub xi: [SpatialVector; N_LINKS],
    /// Spatial inertia I^S_k of each link about the origin (eq. E.7).
    pub inertia: [SpatialMatrix; N_LINKS],
    /// Rotational inertia about the centre of mass, world axes: R Ī Rᵀ.
    pub inertia_com: [Matrix3<f64>; N_LINKS],
}

impl Kinematics {
    #[inline]
    pub fn new(model: &Model, cs: &ChainState) -> Kinematics {
        Self::compute(model, cs, true)
    }

    /// Poses and velocities only: `inertia` and `inertia_com` are left zero (for the
    /// observation, which needs no mass properties).
    #[inline]
    pub fn geometry(model: &Model, cs: &ChainState) -> Kinematics {
        Self::compute(model, cs, false)
    }

    #[inline]
    fn compute(model: &Model, cs: &ChainState, with_inertia: bool) -> Kinematics {
        let mut k = Kinematics {
            rot: [Matrix3::identity(); N_LINKS],
            com: [Vector3::zeros(); N_LINKS],
            top: [Vector3::zeros(); N_LINKS],
            bottom: [Vector3::zeros(); N_LINKS],
            s: [SpatialVector::zeros(); N_JOINTS],
            xi: [SpatialVector::zeros(); N_LINKS],
            inertia: [SpatialMatrix::zeros(); N_LINKS],
            inertia_com: [Matrix3::zeros(); N_LINKS],
        };
        let r0 = cs.base_rotation;
        let half = r0.column(2) * (0.5 * model.length[0]);
        k.rot[0] = r0;
        k.com[0] = cs.base_position;
        k.top[0] = cs.base_position + half;
        k.bottom[0] = cs.base_position - half;
        let w0 = cs.base_omega;
        // v_o: velocity of the body point at the origin.
        k.xi[0] = join(&(cs.base_velocity - w0.cross(&cs.base_position)), &w0);
        for j in 1..N_LINKS {
            // J_j sits at the bottom of L_{j-1}, its axis is L_{j-1}'s y axis.
            let p = k.bottom[j - 1];
            let a: Vector3<f64> = k.rot[j - 1].column(1).into();
            let (sn, cn) = cs.q[j - 1].sin_cos();
            // R_j = R_{j-1} R_y(q_j), written out to skip a full matrix product.
            let prev = k.rot[j - 1];
            let c0 = prev.column(0) * cn - prev.column(2) * sn;
            let c2 = prev.column(0) * sn + prev.column(2) * cn;
            let mut r = prev;
            r.set_column(0, &c0);
            r.set_column(2, &c2);
            k.rot[j] = r;
            let axis_len = c2 * model.length[j];
            k.top[j] = p;
            k.bottom[j] = p - axis_len;
            k.com[j] = p - axis_len * 0.5;
            let s = join(&p.cross(&a), &a);
            k.s[j - 1] = s;
            k.xi[j] = k.xi[j - 1] + s * cs.dq[j - 1];
        }
        if !with_inertia {
            return k;
        }
        for i in 0..N_LINKS {
            // R Ī Rᵀ = Σ_a Ī_a r_a r_aᵀ over the columns r_a of R.
            let r = &k.rot[i];
            let pi = &model.principal_inertia[i];
            let mut ic = Matrix3::zeros();
            for a in 0..3 {
                let col = r.column(a);
                ic += (col * col.transpose()) * pi[a];
            }
            k.inertia_com[i] = ic;
            k.inertia[i] = spatial_inertia(model.mass[i], &k.com[i], &ic);
        }
        k
    }

    /// Velocity of the material point of link `k` at world position `r`.
    #[inline]
    pub fn point_velocity(&self, k: usize, r: &Vector3<f64>) -> Vector3<f64> {
        linear(&self.xi[k]) + angular(&self.xi[k]).cross(r)
    }

    /// Centre-of-mass velocity of link `k`.
    #[inline]
    pub fn com_velocity(&self, k: usize) -> Vector3<f64> {
        self.point_velocity(k, &self.com[k])
    }
}

/// Result of forward dynamics: L0's spatial acceleration ξ̇_0 and the joint accelerations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Acceleration {
    pub base: SpatialVector,
    pub qdd: [f64; N_JOINTS],
}

impl Acceleration {
    /// As one generalised vector `[ξ̇_0; q̈]`.
    pub fn to_generalised(&self) -> GeneralisedVector {
        let mut x = GeneralisedVector::zeros();
        x.fixed_rows_mut::<6>(0).copy_from(&self.base);
        for j in 0..N_JOINTS {
            x[6 + j] = self.qdd[j];
        }
        x
    }
}

/// Featherstone's articulated-body algorithm, extended with one external spatial force per
/// link (`f_ext`, about the origin) and the joint armature (eqs. E.13-E.18). O(N).
///
/// `tau` are the total joint torques. Returns `None` only if the base's articulated
/// inertia is not positive definite (non-finite input).
#[inline]
pub fn articulated_body(
    model: &Model,
    kin: &Kinematics,
    dq: &[f64; N_JOINTS],
    tau: &[f64; N_JOINTS],
    f_ext: &[SpatialVector; N_LINKS],
) -> Option<Acceleration> {
    let chain = Chain::<Space> {
        xi: &kin.xi,
        inertia: &kin.inertia,
        s: &kin.s,
        armature: &model.armature,
    };
    let (base, qdd) = aba::articulated_body(chain, dq, tau, f_ext)?;
    Some(Acceleration { base, qdd })
}

/// The 6-D spatial algebra of E.2-E.18.
struct Space;

impl Algebra for Space {
    type Vector = SpatialVector;
    type Inertia = SpatialMatrix;

    #[inline]
    fn zero() -> SpatialVector {
        SpatialVector::zeros()
    }
    #[inline]
    fn dot(a: &SpatialVector, b: &SpatialVector) -> f64 {
        a.dot(b)
    }
    #[inline]
    fn cross_motion(xi: &SpatialVector, m: &SpatialVector) -> SpatialVector {
        cross_motion(xi, m)
    }
    #[inline]
    fn cross_force(xi: &SpatialVector, f: &SpatialVector) -> SpatialVector {
        cross_force(xi, f)
    }
    #[inline]
    fn apply(i: &SpatialMatrix, v: &SpatialVector) -> SpatialVector {
        i * v
    }
    #[inline]
    fn minus_outer(i: &SpatialMatrix, u: &SpatialVector, k: f64) -> SpatialMatrix {
        i - (u * u.transpose()) * k
    }
    #[inline]
    fn add_assign(i: &mut SpatialMatrix, other: &SpatialMatrix) {
        *i += other;
    }
    #[inline]
    fn solve(i: &SpatialMatrix, b: &SpatialVector) -> Option<SpatialVector> {
        solve_spd(i, b)
    }
}

/// Recursive Newton-Euler inverse dynamics (eqs. E.6, E.9, E.11): the generalised force
/// `[F_0; u]` that produces the accelerations `base_acc`, `qdd`: F_0 is the spatial force
/// the free base would need from outside (zero for a physical motion), u the joint torques.
///
/// With `velocity_terms = false` the velocity products and `f_ext` are left out, which is
/// what the unit vector method needs for the columns of the mass matrix.
#[inline]
pub fn inverse_dynamics(
    model: &Model,
    kin: &Kinematics,
    dq: &[f64; N_JOINTS],
    base_acc: &SpatialVector,
    qdd: &[f64; N_JOINTS],
    f_ext: &[SpatialVector; N_LINKS],
    velocity_terms: bool,
) -> GeneralisedVector {
    let mut f = [SpatialVector::zeros(); N_LINKS];
    let mut a = *base_acc;
    for k in 0..N_LINKS {
        if k > 0 {
            let s = &kin.s[k - 1];
            if velocity_terms {
                a += cross_motion(&kin.xi[k], s) * dq[k - 1];
            }
            a += s * qdd[k - 1];
        }
        f[k] = kin.inertia[k] * a;
        if velocity_terms {
            f[k] += cross_force(&kin.xi[k], &(kin.inertia[k] * kin.xi[k])) - f_ext[k];
        }
    }
    let mut out = GeneralisedVector::zeros();
    for k in (1..N_LINKS).rev() {
        // eq. E.11: u_j = s_jᵀ F_j + μ_j q̈_j, F_j carrying everything below J_j.
        out[6 + k - 1] = kin.s[k - 1].dot(&f[k]) + model.armature[k - 1] * qdd[k - 1];
        let fk = f[k];
        f[k - 1] += fk;
    }
    out.fixed_rows_mut::<6>(0).copy_from(&f[0]);
    out
}

/// The joint-space mass matrix H (N_DOF x N_DOF), column by column from inverse dynamics
/// with unit accelerations (the unit vector method).
pub fn mass_matrix(model: &Model, kin: &Kinematics) -> SMatrix<f64, N_DOF, N_DOF> {
    let zero_f = [SpatialVector::zeros(); N_LINKS];
    let zero_dq = [0.0; N_JOINTS];
    let mut h = SMatrix::<f64, N_DOF, N_DOF>::zeros();
    for i in 0..N_DOF {
        let mut base = SpatialVector::zeros();
        let mut qdd = [0.0; N_JOINTS];
        if i < 6 {
            base[i] = 1.0;
        } else {
            qdd[i - 6] = 1.0;
        }
        let col = inverse_dynamics(model, kin, &zero_dq, &base, &qdd, &zero_f, false);
        h.set_column(i, &col);
    }
    h
}

/// Forward dynamics by the unit vector method: H from [`mass_matrix`], the bias from
/// inverse dynamics at zero acceleration, then a Cholesky solve of H ẍ = [0; u] - C.
/// O(N^3); it exists to check [`articulated_body`].
pub fn unit_vector(
    model: &Model,
    kin: &Kinematics,
    dq: &[f64; N_JOINTS],
    tau: &[f64; N_JOINTS],
    f_ext: &[SpatialVector; N_LINKS],
) -> Option<Acceleration> {
    let bias = inverse_dynamics(
        model,
        kin,
        dq,
        &SpatialVector::zeros(),
        &[0.0; N_JOINTS],
        f_ext,
        true,
    );
    let mut rhs = -bias;
    for j in 0..N_JOINTS {
        rhs[6 + j] += tau[j];
    }
    let x = mass_matrix(model, kin).cholesky()?.solve(&rhs);
    let base: SpatialVector = x.fixed_rows::<6>(0).into();
    Some(Acceleration {
        base,
        qdd: [x[6], x[7], x[8]],
    })
}
