//! Featherstone's articulated-body algorithm (thesis eqs. E.13-E.18) on a tree, written
//! once for the two algebras the simulator runs it in: 6-D spatial vectors
//! ([`super::dynamics`]) and the three planar components `[x, z, θ_y]` of the planar fast
//! path ([`super::planar`]). Each algebra supplies its vector and inertia types and the
//! few products the algorithm needs; the recursion itself, and so the order of every
//! floating-point operation in it, is the same for both.
//!
//! The tree is given by parent indices in topological order (link `k >= 1` hangs from
//! joint `k - 1`, see [`super::robot`]), so the inward pass runs over `(1..n).rev()` and
//! the outward pass over `1..n`; a joint without a degree of freedom passes its child's
//! articulated inertia and bias on unchanged.

use std::ops::{Add, AddAssign, Mul, Neg, Sub};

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
    fn zero_inertia() -> Self::Inertia;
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

/// What the algorithm reads of a tree's kinematics: each link's spatial velocity and
/// inertia about the origin, and each joint's motion subspace (indexed by its child link).
pub struct Tree<'a, A: Algebra> {
    /// `parent[k]` for `k >= 1` (`parent[0]` is unused).
    pub parent: &'a [usize],
    /// The degree of freedom of the joint above link `k >= 1`, `None` for a fixed joint.
    pub dof: &'a [Option<usize>],
    /// Whether the root link moves freely (else it is bolted to the world).
    pub floating: bool,
    pub xi: &'a [A::Vector],
    pub inertia: &'a [A::Inertia],
    /// `s[k]`: the motion subspace of the joint above link `k >= 1`.
    pub s: &'a [A::Vector],
    /// Per degree of freedom (eq. E.11).
    pub armature: &'a [f64],
}

/// The algorithm's storage, sized once for a tree of `n` links.
#[derive(Clone, Debug)]
pub struct Workspace<A: Algebra> {
    ia: Vec<A::Inertia>,
    pa: Vec<A::Vector>,
    u: Vec<A::Vector>,
    c: Vec<A::Vector>,
    a: Vec<A::Vector>,
    d_inv: Vec<f64>,
    u_res: Vec<f64>,
}

impl<A: Algebra> Workspace<A> {
    pub fn new(n: usize) -> Workspace<A> {
        Workspace {
            ia: vec![A::zero_inertia(); n],
            pa: vec![A::zero(); n],
            u: vec![A::zero(); n],
            c: vec![A::zero(); n],
            a: vec![A::zero(); n],
            d_inv: vec![0.0; n],
            u_res: vec![0.0; n],
        }
    }
}

/// The articulated-body algorithm with one external force per link (`f_ext`, about the
/// origin) and the joint armature: writes the joint accelerations for the total joint
/// torques `tau` (both per degree of freedom) to `qdd` and returns the root's
/// acceleration (zero for a fixed base), or `None` if the root's articulated inertia is
/// not positive definite (non-finite input). O(N).
#[inline]
pub fn articulated_body<A: Algebra>(
    tree: Tree<'_, A>,
    ws: &mut Workspace<A>,
    dq: &[f64],
    tau: &[f64],
    f_ext: &[A::Vector],
    qdd: &mut [f64],
) -> Option<A::Vector> {
    let n = tree.xi.len();
    let Workspace {
        ia,
        pa,
        u: u_vec,
        c,
        a,
        d_inv,
        u_res,
    } = ws;
    ia[..n].copy_from_slice(&tree.inertia[..n]);
    // Bias forces, eq. E.17: ξ ×* I^S ξ - F^E.
    for k in 0..n {
        pa[k] = A::cross_force(&tree.xi[k], &A::apply(&tree.inertia[k], &tree.xi[k])) - f_ext[k];
    }
    for j in (1..n).rev() {
        let p = tree.parent[j];
        let Some(d) = tree.dof[j] else {
            // A weld: the child's articulated body is part of the parent's.
            let (ia_j, pa_j) = (ia[j], pa[j]);
            A::add_assign(&mut ia[p], &ia_j);
            pa[p] += pa_j;
            continue;
        };
        let s = &tree.s[j];
        // ṡ_j q̇_j, eq. E.5 (ξ_j × s_j = ξ_parent × s_j).
        let cj = A::cross_motion(&tree.xi[j], s) * dq[d];
        let u = A::apply(&ia[j], s);
        let dinv = 1.0 / (A::dot(s, &u) + tree.armature[d]);
        let res = tau[d] - A::dot(s, &pa[j]);
        // eqs. E.13, E.14
        let ia_j = A::minus_outer(&ia[j], &u, dinv);
        let pa_j = pa[j] + A::apply(&ia_j, &cj) + u * (res * dinv);
        A::add_assign(&mut ia[p], &ia_j);
        pa[p] += pa_j;
        u_vec[j] = u;
        d_inv[j] = dinv;
        u_res[j] = res;
        c[j] = cj;
    }
    // eq. E.18: a free base has F_0 = 0; a fixed one does not accelerate.
    let base = if tree.floating {
        -A::solve(&ia[0], &pa[0])?
    } else {
        A::zero()
    };
    a[0] = base;
    for j in 1..n {
        let ap = a[tree.parent[j]];
        let Some(d) = tree.dof[j] else {
            a[j] = ap;
            continue;
        };
        let a_pre = ap + c[j];
        // eq. E.15
        qdd[d] = (u_res[j] - A::dot(&u_vec[j], &a_pre)) * d_inv[j];
        // eq. E.6
        a[j] = a_pre + tree.s[j] * qdd[d];
    }
    Some(base)
}
