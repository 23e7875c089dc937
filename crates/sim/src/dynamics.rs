//! Kinematics, forward dynamics (articulated-body algorithm and the unit vector method)
//! and inverse dynamics (RNEA) of a tree of links on a floating or a fixed base (thesis E.2).
//!
//! Everything is in world-frame spatial vectors about the world origin, as in the thesis
//! (E.2-E.18). A floating base's generalised velocity is the root link's spatial velocity
//! `ξ_0 = [v_o; ω_0]` and its generalised acceleration is `ξ̇_0`; both forward-dynamics
//! paths and the inverse dynamics use these same coordinates, so their results compare
//! directly. A fixed base has no generalised coordinates: generalised vectors are then
//! the joints' alone.

use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, Vector3};

pub use super::aba::articulated_body;
use super::aba::{Algebra, Shape, ShapeVisitor, TreeKinematics, Workspace};
use super::model::{Axis, Model, Motion};
use super::robot::Robot;
use super::spatial::{
    SpatialMatrix, SpatialVector, angular, cross_force, cross_motion, join, linear, solve_spd,
    spatial_inertia,
};

/// Configuration and velocity of the tree in the coordinates the state vector uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TreeState<'a> {
    /// The root link's frame origin, world frame.
    pub base_position: Vector3<f64>,
    /// The root link's rotation matrix (link frame -> world).
    pub base_rotation: Matrix3<f64>,
    /// Joint positions, per degree of freedom.
    pub q: &'a [f64],
    /// The root frame origin's velocity, world frame (zero for a fixed base).
    pub base_velocity: Vector3<f64>,
    /// The root's angular velocity, world frame.
    pub base_omega: Vector3<f64>,
    /// Joint rates.
    pub dq: &'a [f64],
}

/// Everything about one configuration that the dynamics and the observation need, per
/// link `k` (and for the joint above it, `k >= 1`).
#[derive(Clone, Debug, PartialEq)]
pub struct Kinematics {
    /// Rotation matrix (link frame -> world).
    pub rot: Vec<Matrix3<f64>>,
    /// The link frame's origin.
    pub origin: Vec<Vector3<f64>>,
    /// Centre of mass.
    pub com: Vec<Vector3<f64>>,
    /// Joint motion subspace: s = [p × a; a] for a turning joint at p with axis a
    /// (eq. E.4), [a; 0] for a sliding one, zero for a weld (and for the root).
    pub s: Vec<SpatialVector>,
    /// Spatial velocity ξ_k (eq. E.2).
    pub xi: Vec<SpatialVector>,
    /// Spatial inertia I^S_k about the origin (eq. E.7).
    pub inertia: Vec<SpatialMatrix>,
    /// Rotational inertia about the centre of mass, world axes: R Ī Rᵀ.
    pub inertia_com: Vec<Matrix3<f64>>,
    /// Per cylinder of the model (`Model::segments`): its axis' two ends.
    pub ends: Vec<(Vector3<f64>, Vector3<f64>)>,
}

impl Kinematics {
    /// Storage for `model`, all zero.
    pub fn new(model: &Model) -> Kinematics {
        let n = model.n_links();
        Kinematics {
            rot: vec![Matrix3::identity(); n],
            origin: vec![Vector3::zeros(); n],
            com: vec![Vector3::zeros(); n],
            s: vec![SpatialVector::zeros(); n],
            xi: vec![SpatialVector::zeros(); n],
            inertia: vec![SpatialMatrix::zeros(); n],
            inertia_com: vec![Matrix3::zeros(); n],
            ends: vec![(Vector3::zeros(), Vector3::zeros()); model.segments.len()],
        }
    }

    /// The kinematics of `cs`, with the mass properties.
    pub fn of(model: &Model, cs: &TreeState<'_>) -> Kinematics {
        let mut k = Kinematics::new(model);
        k.update(model, cs, true);
        k
    }

    /// Recomputes everything for `cs`; with `with_inertia = false` the poses and
    /// velocities only (`inertia` and `inertia_com` keep what they held).
    #[inline]
    pub fn update(&mut self, model: &Model, cs: &TreeState<'_>, with_inertia: bool) {
        let k = self;
        let r0 = cs.base_rotation;
        k.rot[0] = r0;
        k.origin[0] = cs.base_position;
        k.com[0] = model.com[0].place(&cs.base_position, &r0);
        let w0 = cs.base_omega;
        // v_o: velocity of the body point at the origin.
        k.xi[0] = join(&(cs.base_velocity - w0.cross(&cs.base_position)), &w0);
        for j in 1..model.n_links() {
            let joint = &model.joints[j];
            let p_link = joint.parent;
            let prev = match &joint.rotation {
                None => k.rot[p_link],
                Some(r) => k.rot[p_link] * r,
            };
            let mut p = joint.translation.place(&k.origin[p_link], &k.rot[p_link]);
            let q = joint.dof.map_or(0.0, |d| cs.q[d]);
            let (r, a) = match (joint.motion, joint.axis) {
                (Motion::Turn, Axis::Y) => {
                    let (sn, cn) = q.sin_cos();
                    // R_j = R_prev R_y(q_j), written out to skip a full matrix product.
                    let c0 = prev.column(0) * cn - prev.column(2) * sn;
                    let c2 = prev.column(0) * sn + prev.column(2) * cn;
                    let mut r = prev;
                    r.set_column(0, &c0);
                    r.set_column(2, &c2);
                    (r, prev.column(1).into())
                }
                (Motion::Turn, Axis::General(axis)) => {
                    let rq = nalgebra::Rotation3::from_axis_angle(
                        &nalgebra::Unit::new_unchecked(axis),
                        q,
                    );
                    (prev * rq.matrix(), prev * axis)
                }
                (Motion::Slide, axis) => {
                    let a = match axis {
                        Axis::Y => prev.column(1).into(),
                        Axis::General(axis) => prev * axis,
                    };
                    p += a * q;
                    (prev, a)
                }
                (Motion::Weld, _) => (prev, Vector3::zeros()),
            };
            k.rot[j] = r;
            k.origin[j] = p;
            k.com[j] = model.com[j].place(&p, &r);
            k.xi[j] = k.xi[p_link];
            match (joint.motion, joint.dof) {
                (Motion::Turn, Some(d)) => {
                    let s = join(&p.cross(&a), &a);
                    k.s[j] = s;
                    k.xi[j] = k.xi[p_link] + s * cs.dq[d];
                }
                (Motion::Slide, Some(d)) => {
                    let s = join(&a, &Vector3::zeros());
                    k.s[j] = s;
                    k.xi[j] = k.xi[p_link] + s * cs.dq[d];
                }
                _ => k.s[j] = SpatialVector::zeros(),
            }
        }
        for (ends, seg) in k.ends.iter_mut().zip(&model.segments) {
            let (o, r) = (&k.origin[seg.link], &k.rot[seg.link]);
            *ends = (seg.end_a.place(o, r), seg.end_b.place(o, r));
        }
        if !with_inertia {
            return;
        }
        for i in 0..model.n_links() {
            let ic = model.inertia[i].rotated(&k.rot[i]);
            k.inertia_com[i] = ic;
            k.inertia[i] = spatial_inertia(model.mass[i], &k.com[i], &ic);
        }
    }

    /// Velocity of the material point of link `k` at world position `r`.
    #[inline]
    pub(crate) fn point_velocity(&self, k: usize, r: &Vector3<f64>) -> Vector3<f64> {
        linear(&self.xi[k]) + angular(&self.xi[k]).cross(r)
    }

    /// Centre-of-mass velocity of link `k`.
    #[inline]
    pub(crate) fn com_velocity(&self, k: usize) -> Vector3<f64> {
        self.point_velocity(k, &self.com[k])
    }
}

/// The storage forward dynamics needs, sized once for a model.
pub(crate) type AbaWorkspace = Workspace<Space>;

/// A workspace for `model`.
pub fn workspace(model: &Model) -> AbaWorkspace {
    Workspace::new(model.n_links())
}

impl TreeKinematics for Kinematics {
    type Algebra = Space;
    #[inline]
    fn links(&self) -> (&[SpatialVector], &[SpatialMatrix], &[SpatialVector]) {
        (&self.xi, &self.inertia, &self.s)
    }
}

/// The 6-D spatial algebra of E.2-E.18.
#[derive(Clone, Copy, Debug)]
pub struct Space;

impl Algebra for Space {
    type Vector = SpatialVector;
    type Inertia = SpatialMatrix;

    #[inline]
    fn zero_inertia() -> SpatialMatrix {
        SpatialMatrix::zeros()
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
/// `[F_0; u]` (`u` alone for a fixed base) that produces the accelerations `base_acc`,
/// `qdd`: F_0 is the spatial force the free base would need from outside (zero for a
/// physical motion), u the joint torques. A fixed base's `base_acc` is ignored.
///
/// With `velocity_terms = false` the velocity products and `f_ext` are left out, which is
/// what the unit vector method needs for the columns of the mass matrix.
pub fn inverse_dynamics(
    model: &Model,
    kin: &Kinematics,
    dq: &[f64],
    base_acc: &SpatialVector,
    qdd: &[f64],
    f_ext: &[SpatialVector],
    velocity_terms: bool,
) -> DVector<f64> {
    let mut out = DVector::zeros(model.n_base_dofs() + model.n_joint_dofs());
    let mut work = Rnea::new(model);
    let terms = velocity_terms.then_some(VelocityTerms { dq, f_ext });
    work.run(model, kin, terms, base_acc, qdd, out.as_mut_slice());
    out
}

/// The velocity products and external forces of [`inverse_dynamics`].
#[derive(Clone, Copy)]
struct VelocityTerms<'a> {
    dq: &'a [f64],
    f_ext: &'a [SpatialVector],
}

/// One [`Rnea::run`]: its storage and arguments, for the tree's shape to visit.
struct Run<'r, 'k, 't> {
    work: &'r mut Rnea,
    model: &'k Model,
    kin: &'k Kinematics,
    terms: Option<VelocityTerms<'t>>,
    base_acc: &'k SpatialVector,
    qdd: &'k [f64],
    out: &'k mut [f64],
}

/// The link accelerations and forces of one inverse-dynamics pass, allocated once for
/// all the columns of the mass matrix.
struct Rnea {
    /// The accelerations, then the forces: one allocation.
    a_f: Vec<SpatialVector>,
}

impl Rnea {
    fn new(model: &Model) -> Rnea {
        Rnea {
            a_f: vec![SpatialVector::zeros(); 2 * model.n_links()],
        }
    }

    /// [`inverse_dynamics`] into `out` (`[F_0; u]`, every entry written).
    fn run(
        &mut self,
        model: &Model,
        kin: &Kinematics,
        terms: Option<VelocityTerms<'_>>,
        base_acc: &SpatialVector,
        qdd: &[f64],
        out: &mut [f64],
    ) {
        // On the tree's shape, as the ABA: a short chain's loops unroll (the unit vector
        // method runs this once per column of H).
        model.topology().visit(Run {
            work: self,
            model,
            kin,
            terms,
            base_acc,
            qdd,
            out,
        });
    }
}

impl ShapeVisitor for Run<'_, '_, '_> {
    type Output = ();
    /// [`Rnea::run`] on a tree of shape `shape`.
    #[inline]
    fn visit<S: Shape>(self, shape: S) {
        let (model, kin, terms, qdd, out) = (self.model, self.kin, self.terms, self.qdd, self.out);
        let n = shape.n_links();
        let nb = model.n_base_dofs();
        let (a, f) = self.work.a_f.split_at_mut(n);
        let (s_all, xi, inertia) = (&kin.s[..n], &kin.xi[..n], &kin.inertia[..n]);
        a[0] = if model.floating {
            *self.base_acc
        } else {
            SpatialVector::zeros()
        };
        for k in 0..n {
            // Each link's acceleration and force are summed in locals, then stored once:
            // summed in place, the unit vector method took 771 ns against 707 ns.
            let ak = if k == 0 {
                a[0]
            } else {
                let mut ak = a[shape.parent(k)];
                if let Some(d) = shape.dof(k) {
                    let s = &s_all[k];
                    if let Some(t) = terms {
                        ak += cross_motion(&xi[k], s) * t.dq[d];
                    }
                    ak += s * qdd[d];
                }
                a[k] = ak;
                ak
            };
            let mut fk = inertia[k] * ak;
            if let Some(t) = terms {
                fk += cross_force(&xi[k], &(inertia[k] * xi[k])) - t.f_ext[k];
            }
            f[k] = fk;
        }
        // Every entry of `out` is written below (each degree of freedom belongs to one
        // joint), so it is not cleared first: with a `memset` call per column of H the
        // unit vector method took 803 ns against 770 ns (`benches/sim.rs`).
        for k in (1..n).rev() {
            if let Some(d) = shape.dof(k) {
                // eq. E.11: u_j = s_jᵀ F_j + μ_j q̈_j, F_j carrying everything below J_j.
                out[nb + d] = s_all[k].dot(&f[k]) + model.armature[d] * qdd[d];
            }
            let fk = f[k];
            f[shape.parent(k)] += fk;
        }
        if model.floating {
            out[..6].copy_from_slice(f[0].as_slice());
        }
    }
}

/// The joint-space mass matrix H, column by column from inverse dynamics with unit
/// accelerations (the unit vector method).
pub fn mass_matrix(model: &Model, kin: &Kinematics) -> DMatrix<f64> {
    let size = model.n_base_dofs() + model.n_joint_dofs();
    let mut h = DMatrix::zeros(size, size);
    let mut qdd = vec![0.0; model.n_joint_dofs()];
    mass_matrix_into(
        model,
        kin,
        &mut Rnea::new(model),
        &mut qdd,
        h.as_mut_slice(),
    );
    h
}

/// [`mass_matrix`] into `h`, column by column (column-major, as nalgebra stores
/// matrices), with the caller's storage; `qdd` (one per joint degree of freedom) must be
/// zero, and is zero again on return.
fn mass_matrix_into(
    model: &Model,
    kin: &Kinematics,
    work: &mut Rnea,
    qdd: &mut [f64],
    h: &mut [f64],
) {
    let nb = model.n_base_dofs();
    let size = nb + model.n_joint_dofs();
    if size == 0 {
        return;
    }
    for (i, column) in h.chunks_exact_mut(size).enumerate() {
        let mut base = SpatialVector::zeros();
        if i < nb {
            base[i] = 1.0;
        } else {
            qdd[i - nb] = 1.0;
        }
        work.run(model, kin, None, &base, qdd, column);
        if i >= nb {
            qdd[i - nb] = 0.0;
        }
    }
}

/// Forward dynamics by the unit vector method: H from [`mass_matrix`], the bias from
/// inverse dynamics at zero acceleration, then a Cholesky solve of H ẍ = [0; u] - C.
/// O(N^3); it exists to check [`articulated_body`]. Returns the generalised acceleration
/// `[ξ̇_0; q̈]` (`q̈` alone for a fixed base).
pub fn unit_vector(
    model: &Model,
    kin: &Kinematics,
    dq: &[f64],
    tau: &[f64],
    f_ext: &[SpatialVector],
) -> Option<DVector<f64>> {
    let (nb, nj) = (model.n_base_dofs(), model.n_joint_dofs());
    let mut rhs = DVector::zeros(nb + nj);
    let terms = VelocityTerms { dq, f_ext };
    // One inverse-dynamics workspace and one zero acceleration for the bias and every
    // column of H: a third of this function's time went to allocating them apiece.
    let mut work = Rnea::new(model);
    let mut qdd = vec![0.0; nj];
    work.run(
        model,
        kin,
        Some(terms),
        &SpatialVector::zeros(),
        &qdd,
        rhs.as_mut_slice(),
    );
    rhs.neg_mut();
    for j in 0..nj {
        rhs[nb + j] += tau[j];
    }
    /// H and its Cholesky solve in fixed-size matrices, on the stack: with the hopper's
    /// 9 x 9 this function took 842 ns against 911 ns with dynamic ones (`benches/sim.rs`,
    /// `unit_vector`, best of three).
    fn fixed<const N: usize>(
        model: &Model,
        kin: &Kinematics,
        work: &mut Rnea,
        qdd: &mut [f64],
        rhs: &mut [f64],
    ) -> Option<()> {
        let mut h = SMatrix::<f64, N, N>::zeros();
        mass_matrix_into(model, kin, work, qdd, h.as_mut_slice());
        let mut b = SVector::<f64, N>::from_column_slice(rhs);
        h.cholesky()?.solve_mut(&mut b);
        rhs.copy_from_slice(b.as_slice());
        Some(())
    }
    let (w, q, b) = (&mut work, &mut qdd[..], rhs.as_mut_slice());
    match nb + nj {
        // A floating base with up to six joints (the hopper is 9).
        6 => fixed::<6>(model, kin, w, q, b)?,
        7 => fixed::<7>(model, kin, w, q, b)?,
        8 => fixed::<8>(model, kin, w, q, b)?,
        9 => fixed::<9>(model, kin, w, q, b)?,
        10 => fixed::<10>(model, kin, w, q, b)?,
        11 => fixed::<11>(model, kin, w, q, b)?,
        12 => fixed::<12>(model, kin, w, q, b)?,
        size => {
            let mut h = DMatrix::zeros(size, size);
            mass_matrix_into(model, kin, w, q, h.as_mut_slice());
            h.cholesky()?.solve_mut(&mut rhs);
        }
    }
    Some(rhs)
}

/// The kinematics of `robot` (whose model is `model`) at rest in its initial pose: the
/// root at the origin, unturned, and the joints at [`Joint::initial_position`], the pose
/// [`joint_inertias`] are taken in.
///
/// [`Joint::initial_position`]: crate::robot::Joint::initial_position
pub fn initial_kinematics(model: &Model, robot: &Robot) -> Kinematics {
    let q: Vec<f64> = model
        .dof_joint
        .iter()
        .map(|&j| robot.joints[j].initial_position())
        .collect();
    let dq = vec![0.0; q.len()];
    let cs = TreeState {
        base_position: Vector3::zeros(),
        base_rotation: Matrix3::identity(),
        q: &q,
        base_velocity: Vector3::zeros(),
        base_omega: Vector3::zeros(),
        dq: &dq,
    };
    Kinematics::of(model, &cs)
}

/// Per joint of `robot`, the inertia its coordinate moves at the initial pose (joints at
/// [`Joint::initial_position`]): the diagonal H_jj of the joint-space mass matrix, the
/// links beyond the joint as one rigid body about its axis (their mass along a sliding
/// joint), with the armature. It does not depend on the base or on how the base is held,
/// so a robot block can be given it before its world is known. 0 for a fixed joint.
///
/// The composite rigid body of each link's subtree, in O(N): the spatial inertias are
/// all about the world origin, so a subtree's is the sum of its links', and
/// H_jj = s_jᵀ I^c_j s_j (not the whole of [`mass_matrix`], O(N²) in memory).
///
/// [`Joint::initial_position`]: crate::robot::Joint::initial_position
pub fn joint_inertias(robot: &Robot) -> Vec<f64> {
    let model = Model::new(robot);
    let kin = initial_kinematics(&model, robot);
    // Children come after their parents: summed from the leaves up.
    let mut composite = kin.inertia.clone();
    for k in (1..model.n_links()).rev() {
        let child = composite[k];
        composite[model.parent[k]] += child;
    }
    let mut out = vec![0.0; robot.joints.len()];
    for ((dof, s), body) in model.dof.iter().zip(&kin.s).zip(&composite).skip(1) {
        if let Some(d) = *dof {
            out[model.dof_joint[d]] = s.dot(&(body * s)) + model.armature[d];
        }
    }
    out
}
