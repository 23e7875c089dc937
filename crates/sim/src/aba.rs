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

use nalgebra::SVector;

use super::model::Model;

/// A spatial algebra: motion and force vectors share one type (as in the thesis' E.2
/// layout), and an inertia maps motions to forces.
pub trait Algebra {
    type Vector: Coordinates
        + Add<Output = Self::Vector>
        + Sub<Output = Self::Vector>
        + Neg<Output = Self::Vector>
        + Mul<f64, Output = Self::Vector>
        + AddAssign;
    type Inertia: Copy;

    fn zero_inertia() -> Self::Inertia;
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

/// An algebra's vectors: both algebras' are nalgebra's fixed-size columns, whose zero and
/// dot product serve them alike.
pub trait Coordinates: Copy {
    fn zero() -> Self;
    fn dot(&self, other: &Self) -> f64;
}

impl<const D: usize> Coordinates for SVector<f64, D> {
    #[inline]
    fn zero() -> Self {
        Self::zeros()
    }
    #[inline]
    fn dot(&self, other: &Self) -> f64 {
        nalgebra::Matrix::dot(self, other)
    }
}

/// A tree's kinematics in one algebra, as the algorithm reads them: per link `k`, its
/// spatial velocity and its spatial inertia about the origin, and the motion subspace of
/// the joint above it (zero for the root).
pub trait TreeKinematics {
    type Algebra: Algebra;
    fn links(&self) -> LinkArrays<'_, Self>;
}

/// The vectors of a [`TreeKinematics`]' algebra.
pub type Vector<K> = <<K as TreeKinematics>::Algebra as Algebra>::Vector;
type Inertia<K> = <<K as TreeKinematics>::Algebra as Algebra>::Inertia;
/// `(ξ, I, s)` of [`TreeKinematics::links`], each per link.
pub type LinkArrays<'a, K> = (&'a [Vector<K>], &'a [Inertia<K>], &'a [Vector<K>]);

/// What the algorithm reads of a model and its kinematics: each link's spatial velocity
/// and inertia about the origin, and each joint's motion subspace (indexed by its child
/// link).
struct Tree<'a, A: Algebra> {
    topology: Topology<'a>,
    /// Whether the root link moves freely (else it is bolted to the world).
    floating: bool,
    xi: &'a [A::Vector],
    inertia: &'a [A::Inertia],
    /// `s[k]`: the motion subspace of the joint above link `k >= 1`.
    s: &'a [A::Vector],
    /// Per degree of freedom (eq. E.11).
    armature: &'a [f64],
}

/// How a robot's links hang together, as the recursions walk them.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Topology<'a> {
    /// `parent[k]` for `k >= 1` (`parent[0]` is unused).
    pub parent: &'a [usize],
    /// The degree of freedom of the joint above link `k >= 1`, `None` for a fixed joint.
    pub dof: &'a [Option<usize>],
    /// Degrees of freedom of the joints.
    pub n_dofs: usize,
    /// Whether the tree is a plain chain ([`is_chain`]).
    pub chain: bool,
}

/// Whether `parent[k] = k - 1` and `dof[k] = Some(k - 1)` for every link `k >= 1`.
pub fn is_chain(parent: &[usize], dof: &[Option<usize>]) -> bool {
    (1..parent.len()).all(|k| parent[k] == k - 1 && dof[k] == Some(k - 1))
}

impl Topology<'_> {
    /// Runs `f` on the links' shape: a [`Chain`] of a length known at compile time for
    /// the short chains (the hopper's four links among them), whose loops the compiler
    /// unrolls without bounds checks or branches, else the [`Links`] as given.
    #[inline]
    pub fn visit<R>(self, f: impl ShapeVisitor<Output = R>) -> R {
        if self.chain {
            match self.parent.len() {
                2 => return f.visit_chain::<2>(),
                3 => return f.visit_chain::<3>(),
                4 => return f.visit_chain::<4>(),
                5 => return f.visit_chain::<5>(),
                6 => return f.visit_chain::<6>(),
                _ => {}
            }
        }
        f.visit(Links {
            parent: self.parent,
            dof: self.dof,
            n_dofs: self.n_dofs,
        })
    }
}

/// The parent and degree of freedom of each link `k >= 1`: one iteration of the
/// recursions for every shape of tree.
pub trait Shape: Copy {
    fn n_links(&self) -> usize;
    fn n_dofs(&self) -> usize;
    fn parent(&self, k: usize) -> usize;
    fn dof(&self, k: usize) -> Option<usize>;
    /// Calls `f.step(k)` for `k` in `1..n_links()`, in order.
    #[inline(always)]
    fn outward(&self, f: &mut impl LinkStep) {
        for k in 1..self.n_links() {
            f.step(k);
        }
    }
    /// Calls `f.step(k)` for `k` in `(1..n_links()).rev()`.
    #[inline(always)]
    fn inward(&self, f: &mut impl LinkStep) {
        for k in (1..self.n_links()).rev() {
            f.step(k);
        }
    }
}

/// A chain of `N` links joined by `N - 1` moving joints: link `k` hangs from `k - 1` by
/// degree of freedom `k - 1`.
#[derive(Clone, Copy, Debug)]
pub struct Chain<const N: usize>;

impl<const N: usize> Shape for Chain<N> {
    #[inline(always)]
    fn n_links(&self) -> usize {
        N
    }
    #[inline(always)]
    fn n_dofs(&self) -> usize {
        N - 1
    }
    #[inline(always)]
    fn parent(&self, k: usize) -> usize {
        k - 1
    }
    #[inline(always)]
    fn dof(&self, k: usize) -> Option<usize> {
        Some(k - 1)
    }
    /// Unrolled by hand: LLVM keeps the ABA's inward pass a loop (its body is over the
    /// unroll threshold), and then its working arrays stay in memory. Unrolled, with the
    /// arrays on the stack ([`ShapeVisitor::visit_chain`]), the hopper's planar ABA
    /// took 72 ns against 91 ns rolled (`benches/sim.rs`, `planar_aba`); either change
    /// alone gained nothing (98 ns unrolled on a workspace's arrays).
    #[inline(always)]
    fn outward(&self, f: &mut impl LinkStep) {
        if N > 7 {
            (1..N).for_each(|k| f.step(k));
            return;
        }
        for_consts!(f, N, 1 2 3 4 5 6);
    }
    #[inline(always)]
    fn inward(&self, f: &mut impl LinkStep) {
        if N > 7 {
            (1..N).rev().for_each(|k| f.step(k));
            return;
        }
        for_consts!(f, N, 6 5 4 3 2 1);
    }
}

/// One link's work in a pass over the tree ([`Shape::inward`], [`Shape::outward`]).
/// A trait rather than a closure so that it can be `#[inline(always)]`.
pub(crate) trait LinkStep {
    fn step(&mut self, k: usize);
}

/// `f.step(k)` for each listed constant `k < n`, each call inlined on its own.
macro_rules! for_consts {
    ($f:ident, $n:ident, $($k:literal)*) => {
        $(if $k < $n { $f.step($k); })*
    };
}
use for_consts;

/// Any tree, by its parent indices and degrees of freedom.
#[derive(Clone, Copy, Debug)]
pub struct Links<'a> {
    pub parent: &'a [usize],
    pub dof: &'a [Option<usize>],
    pub n_dofs: usize,
}

impl Shape for Links<'_> {
    #[inline(always)]
    fn n_links(&self) -> usize {
        self.parent.len()
    }
    #[inline(always)]
    fn n_dofs(&self) -> usize {
        self.n_dofs
    }
    #[inline(always)]
    fn parent(&self, k: usize) -> usize {
        self.parent[k]
    }
    #[inline(always)]
    fn dof(&self, k: usize) -> Option<usize> {
        self.dof[k]
    }
}

/// A computation generic over the [`Shape`] of the tree (a closure cannot be).
pub(crate) trait ShapeVisitor: Sized {
    type Output;
    fn visit<S: Shape>(self, shape: S) -> Self::Output;
    /// [`Self::visit`] on a [`Chain`] of `N` links, for a visitor that sizes its own
    /// working arrays by `N`.
    #[inline]
    fn visit_chain<const N: usize>(self) -> Self::Output {
        self.visit(Chain::<N>)
    }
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

/// The algorithm's working arrays, borrowed from a [`Workspace`] or, for a [`Chain`],
/// from arrays on the stack: those the compiler keeps in registers, where a workspace's
/// must go through memory between the iterations of a pass.
struct Storage<'a, A: Algebra> {
    ia: &'a mut [A::Inertia],
    pa: &'a mut [A::Vector],
    u: &'a mut [A::Vector],
    c: &'a mut [A::Vector],
    a: &'a mut [A::Vector],
    d_inv: &'a mut [f64],
    u_res: &'a mut [f64],
}

impl<A: Algebra> Workspace<A> {
    #[inline]
    fn storage(&mut self) -> Storage<'_, A> {
        Storage {
            ia: &mut self.ia,
            pa: &mut self.pa,
            u: &mut self.u,
            c: &mut self.c,
            a: &mut self.a,
            d_inv: &mut self.d_inv,
            u_res: &mut self.u_res,
        }
    }

    pub fn new(n: usize) -> Workspace<A> {
        Workspace {
            ia: vec![A::zero_inertia(); n],
            pa: vec![A::Vector::zero(); n],
            u: vec![A::Vector::zero(); n],
            c: vec![A::Vector::zero(); n],
            a: vec![A::Vector::zero(); n],
            d_inv: vec![0.0; n],
            u_res: vec![0.0; n],
        }
    }
}

/// Featherstone's articulated-body algorithm (eqs. E.13-E.18) on `model` at the
/// kinematics `kin`, in their algebra, with one external force per link (`f_ext`, about
/// the origin) and the joint armature. O(N).
///
/// `tau` are the total joint torques (per degree of freedom); the joint accelerations go
/// to `qdd`. Returns the root's acceleration (zero for a fixed base): the spatial ξ̇_0 in
/// 3-D, `[v̇_ox, v̇_oz, ω̇_y]` in the plane; or `None` only if the root's articulated
/// inertia is not positive definite (non-finite input).
#[inline]
pub fn articulated_body<K: TreeKinematics>(
    model: &Model,
    kin: &K,
    ws: &mut Workspace<K::Algebra>,
    dq: &[f64],
    tau: &[f64],
    f_ext: &[Vector<K>],
    qdd: &mut [f64],
) -> Option<Vector<K>> {
    struct Run<'t, 'w, A: Algebra> {
        tree: Tree<'t, A>,
        ws: &'w mut Workspace<A>,
        dq: &'w [f64],
        tau: &'w [f64],
        f_ext: &'w [A::Vector],
        qdd: &'w mut [f64],
    }
    impl<A: Algebra> ShapeVisitor for Run<'_, '_, A> {
        type Output = Option<A::Vector>;
        #[inline]
        fn visit<S: Shape>(self, shape: S) -> Option<A::Vector> {
            let ws = self.ws.storage();
            recursion(
                shape, self.tree, ws, self.dq, self.tau, self.f_ext, self.qdd,
            )
        }
        #[inline]
        fn visit_chain<const N: usize>(self) -> Option<A::Vector> {
            let mut ia = [A::zero_inertia(); N];
            let (mut pa, mut u, mut c, mut a) = (
                [A::Vector::zero(); N],
                [A::Vector::zero(); N],
                [A::Vector::zero(); N],
                [A::Vector::zero(); N],
            );
            let (mut d_inv, mut u_res) = ([0.0; N], [0.0; N]);
            let ws = Storage {
                ia: &mut ia,
                pa: &mut pa,
                u: &mut u,
                c: &mut c,
                a: &mut a,
                d_inv: &mut d_inv,
                u_res: &mut u_res,
            };
            recursion(
                Chain::<N>, self.tree, ws, self.dq, self.tau, self.f_ext, self.qdd,
            )
        }
    }
    let (xi, inertia, s) = kin.links();
    let tree = Tree::<K::Algebra> {
        topology: model.topology(),
        floating: model.floating,
        xi,
        inertia,
        s,
        armature: &model.armature,
    };
    tree.topology.visit(Run {
        tree,
        ws,
        dq,
        tau,
        f_ext,
        qdd,
    })
}

/// [`articulated_body`] on a tree of shape `shape`. Every slice is cut to the tree's
/// size first, so that for a [`Chain`] the indices are constants the compiler checks once.
#[inline]
fn recursion<A: Algebra, S: Shape>(
    shape: S,
    tree: Tree<'_, A>,
    ws: Storage<'_, A>,
    dq: &[f64],
    tau: &[f64],
    f_ext: &[A::Vector],
    qdd: &mut [f64],
) -> Option<A::Vector> {
    let n = shape.n_links();
    let (xi, inertia, s_all) = (&tree.xi[..n], &tree.inertia[..n], &tree.s[..n]);
    let f_ext = &f_ext[..n];
    let nd = shape.n_dofs();
    let (dq, tau, armature, qdd) = (&dq[..nd], &tau[..nd], &tree.armature[..nd], &mut qdd[..nd]);
    let Storage {
        ia,
        pa,
        u: u_vec,
        c,
        a,
        d_inv,
        u_res,
    } = ws;
    let (ia, pa, u_vec, c, a) = (
        &mut ia[..n],
        &mut pa[..n],
        &mut u_vec[..n],
        &mut c[..n],
        &mut a[..n],
    );
    let (d_inv, u_res) = (&mut d_inv[..n], &mut u_res[..n]);
    ia.copy_from_slice(inertia);
    // Bias forces, eq. E.17: ξ ×* I^S ξ - F^E.
    for (((pa, xi), i), f) in pa.iter_mut().zip(xi).zip(inertia).zip(f_ext) {
        *pa = A::cross_force(xi, &A::apply(i, xi)) - *f;
    }
    shape.inward(&mut Inward::<A, S> {
        shape,
        xi,
        s_all,
        dq,
        tau,
        armature,
        ia,
        pa,
        u: u_vec,
        c,
        d_inv,
        u_res,
    });
    // eq. E.18: a free base has F_0 = 0; a fixed one does not accelerate.
    let base = if tree.floating {
        -A::solve(&ia[0], &pa[0])?
    } else {
        A::Vector::zero()
    };
    a[0] = base;
    shape.outward(&mut Outward::<A, S> {
        shape,
        s_all,
        u: u_vec,
        c,
        d_inv,
        u_res,
        a,
        qdd,
    });
    Some(base)
}

/// The inward pass (eqs. E.13, E.14), one link at a time: its inputs, and the
/// articulated inertias and biases it sums into each parent.
struct Inward<'a, A: Algebra, S> {
    shape: S,
    xi: &'a [A::Vector],
    s_all: &'a [A::Vector],
    dq: &'a [f64],
    tau: &'a [f64],
    armature: &'a [f64],
    ia: &'a mut [A::Inertia],
    pa: &'a mut [A::Vector],
    u: &'a mut [A::Vector],
    c: &'a mut [A::Vector],
    d_inv: &'a mut [f64],
    u_res: &'a mut [f64],
}

impl<A: Algebra, S: Shape> LinkStep for Inward<'_, A, S> {
    #[inline(always)]
    fn step(&mut self, j: usize) {
        let p = self.shape.parent(j);
        let (ia, pa) = (&mut *self.ia, &mut *self.pa);
        let Some(d) = self.shape.dof(j) else {
            // A weld: the child's articulated body is part of the parent's.
            let (ia_j, pa_j) = (ia[j], pa[j]);
            A::add_assign(&mut ia[p], &ia_j);
            pa[p] += pa_j;
            return;
        };
        let s = &self.s_all[j];
        // ṡ_j q̇_j, eq. E.5 (ξ_j × s_j = ξ_parent × s_j).
        let cj = A::cross_motion(&self.xi[j], s) * self.dq[d];
        let u = A::apply(&ia[j], s);
        let dinv = 1.0 / (s.dot(&u) + self.armature[d]);
        let res = self.tau[d] - s.dot(&pa[j]);
        // eqs. E.13, E.14
        let ia_j = A::minus_outer(&ia[j], &u, dinv);
        let pa_j = pa[j] + A::apply(&ia_j, &cj) + u * (res * dinv);
        A::add_assign(&mut ia[p], &ia_j);
        pa[p] += pa_j;
        self.u[j] = u;
        self.d_inv[j] = dinv;
        self.u_res[j] = res;
        self.c[j] = cj;
    }
}

/// The outward pass (eqs. E.15, E.6), one link at a time: the inward pass' results,
/// and the link and joint accelerations it writes.
struct Outward<'a, A: Algebra, S> {
    shape: S,
    s_all: &'a [A::Vector],
    u: &'a [A::Vector],
    c: &'a [A::Vector],
    d_inv: &'a [f64],
    u_res: &'a [f64],
    a: &'a mut [A::Vector],
    qdd: &'a mut [f64],
}

impl<A: Algebra, S: Shape> LinkStep for Outward<'_, A, S> {
    #[inline(always)]
    fn step(&mut self, j: usize) {
        let ap = self.a[self.shape.parent(j)];
        let Some(d) = self.shape.dof(j) else {
            self.a[j] = ap;
            return;
        };
        let a_pre = ap + self.c[j];
        // eq. E.15
        let qdd = (self.u_res[j] - self.u[j].dot(&a_pre)) * self.d_inv[j];
        self.qdd[d] = qdd;
        // eq. E.6
        self.a[j] = a_pre + self.s_all[j] * qdd;
    }
}
