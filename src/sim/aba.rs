//! Featherstone's articulated-body algorithm (thesis eqs. E.13-E.18), written once for
//! the two algebras the simulator runs it in: 6-D spatial vectors ([`super::dynamics`])
//! and the three planar components `[x, z, θ_y]` of the planar fast path
//! ([`super::planar`]). Each algebra supplies its vector and inertia types and the few
//! products the algorithm needs; the recursion itself, and so the order of every
//! floating-point operation in it, is the same for both.

use std::ops::{Add, AddAssign, Mul, Neg, Sub};

use super::world::{N_JOINTS, N_LINKS};

/// A spatial algebra: motion and force vectors share one type (as in the thesis' E.2
/// layout), and an inertia maps motions to forces.
pub trait Algebra {
    type Vector: Copy
        + Add<Output = Self::Vector>
        + Sub<Output = Self::Vector>
        + Neg<Output = Self::Vector>
        + Mul<f64, Output = Self::Vector>
        + AddAssign;
    type Inertia: Copy;

    fn zero() -> Self::Vector;
    fn dot(a: &Self::Vector, b: &Self::Vector) -> f64;
    /// `ξ × m` (eq. E.5).
    fn cross_motion(xi: &Self::Vector, m: &Self::Vector) -> Self::Vector;
    /// `ξ ×* f` (eq. E.10).
    fn cross_force(xi: &Self::Vector, f: &Self::Vector) -> Self::Vector;
    /// `i v`.
    fn apply(i: &Self::Inertia, v: &Self::Vector) -> Self::Vector;
    /// `i - k u uᵀ` (eq. E.13).
    fn minus_outer(i: &Self::Inertia, u: &Self::Vector, k: f64) -> Self::Inertia;
    fn add_assign(i: &mut Self::Inertia, other: &Self::Inertia);
    /// Solves `i x = b`; `None` unless `i` is positive definite.
    fn solve(i: &Self::Inertia, b: &Self::Vector) -> Option<Self::Vector>;
}

/// What the algorithm reads of a chain's kinematics: each link's spatial velocity and
/// inertia about the origin, and each joint's motion subspace.
pub struct Chain<'a, A: Algebra> {
    pub xi: &'a [A::Vector; N_LINKS],
    pub inertia: &'a [A::Inertia; N_LINKS],
    pub s: &'a [A::Vector; N_JOINTS],
    pub armature: &'a [f64; N_JOINTS],
}

/// The articulated-body algorithm with one external force per link (`f_ext`, about the
/// origin) and the joint armature: the base's acceleration and the joint accelerations
/// for the total joint torques `tau`, or `None` if the base's articulated inertia is not
/// positive definite (non-finite input). O(N).
#[inline]
pub fn articulated_body<A: Algebra>(
    chain: Chain<'_, A>,
    dq: &[f64; N_JOINTS],
    tau: &[f64; N_JOINTS],
    f_ext: &[A::Vector; N_LINKS],
) -> Option<(A::Vector, [f64; N_JOINTS])> {
    let mut ia = *chain.inertia;
    // Bias forces, eq. E.17: ξ ×* I^S ξ - F^E.
    let mut pa = [A::zero(); N_LINKS];
    for k in 0..N_LINKS {
        pa[k] = A::cross_force(&chain.xi[k], &A::apply(&chain.inertia[k], &chain.xi[k])) - f_ext[k];
    }
    let mut u_vec = [A::zero(); N_JOINTS];
    let mut d_inv = [0.0; N_JOINTS];
    let mut u_res = [0.0; N_JOINTS];
    let mut c = [A::zero(); N_JOINTS];
    for j in (1..N_LINKS).rev() {
        let s = &chain.s[j - 1];
        // ṡ_j q̇_j, eq. E.5 (ξ_j × s_j = ξ_{j-1} × s_j).
        let cj = A::cross_motion(&chain.xi[j], s) * dq[j - 1];
        let u = A::apply(&ia[j], s);
        let dinv = 1.0 / (A::dot(s, &u) + chain.armature[j - 1]);
        let res = tau[j - 1] - A::dot(s, &pa[j]);
        // eqs. E.13, E.14
        let ia_j = A::minus_outer(&ia[j], &u, dinv);
        let pa_j = pa[j] + A::apply(&ia_j, &cj) + u * (res * dinv);
        A::add_assign(&mut ia[j - 1], &ia_j);
        pa[j - 1] += pa_j;
        u_vec[j - 1] = u;
        d_inv[j - 1] = dinv;
        u_res[j - 1] = res;
        c[j - 1] = cj;
    }
    // eq. E.18: the base is free, F_0 = 0.
    let base = -A::solve(&ia[0], &pa[0])?;
    let mut a = base;
    let mut qdd = [0.0; N_JOINTS];
    for j in 0..N_JOINTS {
        let a_pre = a + c[j];
        // eq. E.15
        qdd[j] = (u_res[j] - A::dot(&u_vec[j], &a_pre)) * d_inv[j];
        // eq. E.6
        a = a_pre + chain.s[j] * qdd[j];
    }
    Some((base, qdd))
}
