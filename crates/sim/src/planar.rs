//! The simulator's planar fast path: the same dynamics on the x-z plane's three spatial
//! components.
//!
//! When every joint of a robot turns about its frame's y axis and every link's mass and
//! cylinders lie in its frame's x-z plane ([`keeps_plane`]; the hopper's case), gravity
//! is along -z and the trampoline pushes in the x-z plane, so a state in that plane stays
//! there (docs/robot.md, "Frames and geometry"). While it does, every spatial vector of the 3-D algorithm has
//! only three non-zero components: `[v_ox, v_oz, ω_y]` for a motion, `[f_x, f_z, n_y]`
//! for a force, and a 6x6 inertia acts on them through its rows and columns {0, 2, 4}.
//! This module is the 3-D algorithm (eqs. E.2-E.18 and E.20-E.43) written on those three
//! components, which is about a quarter of the arithmetic. [`super::Simulator`] takes it
//! while the state is exactly planar and the 3-D path otherwise; tests compare the two.
//!
//! Points in the plane are `Vector2` holding `(x, z)`.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector2, Vector3};

pub use super::aba::articulated_body;
use super::aba::{Algebra, Shape, ShapeVisitor, TreeKinematics, Workspace};
use super::model::{Axis, Model, Motion, Offset};
use super::trampoline::{Immersion, Segment, four_cases, immersion};
use super::world::Trampoline;

/// A planar spatial motion `[v_ox, v_oz, ω_y]` or force `[f_x, f_z, n_y]` (about the
/// world origin, like the 3-D ones).
pub type PlanarVector = Vector3<f64>;
/// A planar spatial inertia: rows and columns {0, 2, 4} of the 3-D one. Inertias and
/// articulated inertias are symmetric, so only the upper triangle is kept, and the few
/// operations the algorithm needs are written out in [`Plane`] (nalgebra's general 3x3
/// products cost about twice as much here).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarMatrix {
    /// Row-major upper triangle: (0,0), (0,1), (0,2), (1,1), (1,2), (2,2).
    pub upper: [f64; 6],
}

impl PlanarMatrix {
    /// The full matrix.
    pub fn to_matrix(&self) -> Matrix3<f64> {
        let [a, b, c, d, e, f] = self.upper;
        Matrix3::new(a, b, c, b, d, e, c, e, f)
    }
}

/// The y component of `a × b` for two vectors of the x-z plane.
#[inline]
fn cross_y(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    a.y * b.x - a.x * b.y
}

/// A pure force `f` through the point `p`, about the origin.
#[inline]
pub(crate) fn force_at(f: &Vector2<f64>, p: &Vector2<f64>) -> PlanarVector {
    PlanarVector::new(f.x, f.y, cross_y(p, f))
}

/// eq. E.7 restricted to the plane: mass `m`, centre of mass `c`, moment of inertia
/// `iyy` about the y axis through `c`.
#[inline]
fn spatial_inertia(m: f64, c: &Vector2<f64>, iyy: f64) -> PlanarMatrix {
    let (x, z) = (m * c.x, m * c.y);
    PlanarMatrix {
        upper: [m, 0.0, z, m, -x, iyy + m * c.norm_squared()],
    }
}

/// Configuration and velocity of a planar tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarState<'a> {
    /// The root frame's origin `(x, z)`.
    pub base_position: Vector2<f64>,
    /// `(cos θ, sin θ)` of the root's pitch θ: its rotation is R_y(θ).
    pub base_pitch: (f64, f64),
    pub q: &'a [f64],
    /// The root frame origin's velocity `(v_x, v_z)`.
    pub base_velocity: Vector2<f64>,
    /// The root's angular velocity about y.
    pub base_omega: f64,
    pub dq: &'a [f64],
}

/// Whether `model` keeps a motion in the x-z plane in the plane: every joint turns about
/// its child's y axis (or is a weld) and sits in the parent's x-z plane without turning
/// it, every centre of mass and cylinder lies in its link's x-z plane, and no inertia
/// couples y rotations to the others. (A sliding joint, a joint axis of -y or an origin
/// that pitches also would; they take the 3-D path for now.)
pub fn keeps_plane(model: &Model) -> bool {
    let in_plane = |o: &Offset| match o {
        Offset::Zero | Offset::Z(_) => true,
        Offset::General(v) => v.y == 0.0,
    };
    let joints = model.joints[1..].iter().all(|j| {
        in_plane(&j.translation)
            && j.rotation.is_none()
            && match j.motion {
                Motion::Turn => j.axis == Axis::Y,
                Motion::Weld => true,
                Motion::Slide => false,
            }
    });
    let links = model.com.iter().all(in_plane)
        && model.inertia.iter().all(|i| {
            let m = i.matrix();
            m[(0, 1)] == 0.0 && m[(1, 2)] == 0.0 && m[(1, 0)] == 0.0 && m[(2, 1)] == 0.0
        });
    let segments = model
        .segments
        .iter()
        .all(|s| in_plane(&s.end_a) && in_plane(&s.end_b));
    joints && links && segments
}

/// `origin + R v` in the plane, for a frame of pitch `(c, s)`: R's columns 0 and 2 are
/// `(c, -s)` and `(s, c)` in `(x, z)`.
#[inline]
fn place(o: &Offset, origin: &Vector2<f64>, (c, s): (f64, f64)) -> Vector2<f64> {
    match o {
        Offset::Zero => *origin,
        Offset::Z(z) => origin + Vector2::new(s, c) * *z,
        Offset::General(v) => origin + Vector2::new(c, -s) * v.x + Vector2::new(s, c) * v.z,
    }
}

/// The planar counterpart of [`super::dynamics::Kinematics`].
#[derive(Clone, Debug, PartialEq)]
pub struct PlanarKinematics {
    /// `(cos θ_k, sin θ_k)` of each link's pitch.
    pub pitch: Vec<(f64, f64)>,
    /// Each link frame's origin.
    pub origin: Vec<Vector2<f64>>,
    pub com: Vec<Vector2<f64>>,
    /// Joint motion subspaces (eq. E.4), by child link.
    pub s: Vec<PlanarVector>,
    /// Spatial velocity of each link (eq. E.2).
    pub xi: Vec<PlanarVector>,
    /// Spatial inertia of each link about the origin (eq. E.7).
    pub inertia: Vec<PlanarMatrix>,
    /// Per cylinder of the model: its axis' two ends.
    pub ends: Vec<(Vector2<f64>, Vector2<f64>)>,
    /// The joint positions and their `(sin, cos)`, for [`PlanarKinematics::near`].
    pub q: Vec<f64>,
    pub joint_sin_cos: Vec<(f64, f64)>,
}

impl PlanarKinematics {
    /// Storage for `model`.
    pub fn new(model: &Model) -> PlanarKinematics {
        let n = model.n_links();
        let nj = model.n_joint_dofs();
        PlanarKinematics {
            pitch: vec![(1.0, 0.0); n],
            origin: vec![Vector2::zeros(); n],
            com: vec![Vector2::zeros(); n],
            s: vec![PlanarVector::zeros(); n],
            xi: vec![PlanarVector::zeros(); n],
            inertia: vec![PlanarMatrix { upper: [0.0; 6] }; n],
            ends: vec![(Vector2::zeros(), Vector2::zeros()); model.segments.len()],
            q: vec![0.0; nj],
            joint_sin_cos: vec![(0.0, 0.0); nj],
        }
    }

    /// The kinematics of `cs`.
    #[inline]
    pub fn update(&mut self, model: &Model, cs: &PlanarState<'_>) {
        for (sc, q) in self.joint_sin_cos.iter_mut().zip(cs.q) {
            *sc = q.sin_cos();
        }
        self.compute(model, cs);
    }

    /// The kinematics of `cs`, a state close to the one `base` was computed for: the
    /// joints' sines and cosines come from `base`'s by the angle-addition formulas when
    /// the angles moved by less than [`NEAR`] (as in the stages of one RK4 step), which
    /// keeps the slow `sin_cos` off the step's critical path. Agrees with
    /// [`Self::update`] to a few ulps.
    #[inline]
    pub fn near(&mut self, model: &Model, cs: &PlanarState<'_>, base: &PlanarKinematics) {
        let nj = self.joint_sin_cos.len();
        let (q, base_q, base_sc) = (&cs.q[..nj], &base.q[..nj], &base.joint_sin_cos[..nj]);
        for (((sc_j, &q), &q_base), &(s, c)) in self
            .joint_sin_cos
            .iter_mut()
            .zip(q)
            .zip(base_q)
            .zip(base_sc)
        {
            let delta = q - q_base;
            *sc_j = if delta.abs() < NEAR {
                let (sd, cd) = small_sin_cos(delta);
                (s * cd + c * sd, c * cd - s * sd)
            } else {
                q.sin_cos()
            };
        }
        self.compute(model, cs);
    }

    #[inline]
    fn compute(&mut self, model: &Model, cs: &PlanarState<'_>) {
        struct Compute<'k, 'm, 's> {
            kin: &'k mut PlanarKinematics,
            model: &'m Model,
            cs: &'k PlanarState<'s>,
        }
        impl ShapeVisitor for Compute<'_, '_, '_> {
            type Output = ();
            #[inline]
            fn visit<S: Shape>(self, shape: S) {
                self.kin.compute_shaped(shape, self.model, self.cs);
            }
        }
        model.topology().visit(Compute {
            kin: self,
            model,
            cs,
        });
    }

    /// [`Self::compute`] on a tree of shape `shape`, every slice cut to its size first
    /// (see [`super::aba`]'s recursion).
    #[inline]
    fn compute_shaped<S: Shape>(&mut self, shape: S, model: &Model, cs: &PlanarState<'_>) {
        let (n, nd) = (shape.n_links(), shape.n_dofs());
        let k = self;
        let (pitch, origin, com, s_all, xi) = (
            &mut k.pitch[..n],
            &mut k.origin[..n],
            &mut k.com[..n],
            &mut k.s[..n],
            &mut k.xi[..n],
        );
        let (joints, model_com) = (&model.joints[..n], &model.com[..n]);
        let (sin_cos, dq) = (&k.joint_sin_cos[..nd], &cs.dq[..nd]);
        k.q[..nd].copy_from_slice(&cs.q[..nd]);
        let (c0, s0) = cs.base_pitch;
        let p0 = cs.base_position;
        pitch[0] = (c0, s0);
        origin[0] = p0;
        com[0] = place(&model_com[0], &p0, (c0, s0));
        let w0 = cs.base_omega;
        // v_o = v - ω × p (E.2).
        xi[0] = PlanarVector::new(
            cs.base_velocity.x - w0 * p0.y,
            cs.base_velocity.y + w0 * p0.x,
            w0,
        );
        for j in 1..n {
            let joint = &joints[j];
            let parent = shape.parent(j);
            let p = place(&joint.translation, &origin[parent], pitch[parent]);
            let (c, s) = pitch[parent];
            origin[j] = p;
            match shape.dof(j) {
                Some(d) => {
                    let (sn, cn) = sin_cos[d];
                    // R_j = R_parent R_y(q_j): pitches add.
                    pitch[j] = (c * cn - s * sn, c * sn + s * cn);
                    // s_j = [p × a; a] with a = y (eq. E.4).
                    let sj = PlanarVector::new(-p.y, p.x, 1.0);
                    s_all[j] = sj;
                    xi[j] = xi[parent] + sj * dq[d];
                }
                None => {
                    pitch[j] = (c, s);
                    s_all[j] = PlanarVector::zeros();
                    xi[j] = xi[parent];
                }
            }
            com[j] = place(&model_com[j], &p, pitch[j]);
        }
        for (ends, seg) in k.ends.iter_mut().zip(&model.segments) {
            let (o, pitch) = (&origin[seg.link], pitch[seg.link]);
            *ends = (place(&seg.end_a, o, pitch), place(&seg.end_b, o, pitch));
        }
        for (((inertia, i), &m), c) in k.inertia[..n]
            .iter_mut()
            .zip(&model.inertia[..n])
            .zip(&model.mass[..n])
            .zip(&*com)
        {
            // A rotation about y leaves the y moment as it is (no product of inertia
            // with y, `keeps_plane`).
            let iyy = i.matrix()[(1, 1)];
            *inertia = spatial_inertia(m, c, iyy);
        }
    }
}

/// How far (rad) [`PlanarKinematics::near`] reaches by angle addition: at 0.05 the
/// Taylor series of [`small_sin_cos`] are exact to below 1e-17.
const NEAR: f64 = 0.05;

/// `(sin d, cos d)` for |d| < [`NEAR`] by their Taylor series: the first omitted terms,
/// d⁹/9! and d¹⁰/10!, are below 6e-18 and 3e-20 there.
#[inline]
fn small_sin_cos(d: f64) -> (f64, f64) {
    let d2 = d * d;
    let sin = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)));
    let cos = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)));
    (sin, cos)
}

/// The storage the planar ABA needs.
pub(crate) type PlanarWorkspace = Workspace<Plane>;

/// A workspace for `model`.
pub fn workspace(model: &Model) -> PlanarWorkspace {
    Workspace::new(model.n_links())
}

impl TreeKinematics for PlanarKinematics {
    type Algebra = Plane;
    #[inline]
    fn links(&self) -> (&[PlanarVector], &[PlanarMatrix], &[PlanarVector]) {
        (&self.xi, &self.inertia, &self.s)
    }
}

/// The planar algebra: the x-z plane's three spatial components.
#[derive(Clone, Copy, Debug)]
pub struct Plane;

impl Algebra for Plane {
    type Vector = PlanarVector;
    type Inertia = PlanarMatrix;

    #[inline]
    fn zero_inertia() -> PlanarMatrix {
        PlanarMatrix { upper: [0.0; 6] }
    }
    /// The angular part of two y rotations' product is zero.
    #[inline]
    fn cross_motion(xi: &PlanarVector, m: &PlanarVector) -> PlanarVector {
        PlanarVector::new(
            xi[2] * m[1] - xi[1] * m[2],
            xi[0] * m[2] - xi[2] * m[0],
            0.0,
        )
    }
    #[inline]
    fn cross_force(xi: &PlanarVector, f: &PlanarVector) -> PlanarVector {
        PlanarVector::new(xi[2] * f[1], -xi[2] * f[0], xi[1] * f[0] - xi[0] * f[1])
    }
    #[inline]
    fn apply(i: &PlanarMatrix, v: &PlanarVector) -> PlanarVector {
        let [a, b, c, d, e, f] = i.upper;
        PlanarVector::new(
            a * v[0] + b * v[1] + c * v[2],
            b * v[0] + d * v[1] + e * v[2],
            c * v[0] + e * v[1] + f * v[2],
        )
    }
    #[inline]
    fn minus_outer(i: &PlanarMatrix, u: &PlanarVector, k: f64) -> PlanarMatrix {
        let [a, b, c, d, e, f] = i.upper;
        let (ku0, ku1, ku2) = (k * u[0], k * u[1], k * u[2]);
        PlanarMatrix {
            upper: [
                a - ku0 * u[0],
                b - ku0 * u[1],
                c - ku0 * u[2],
                d - ku1 * u[1],
                e - ku1 * u[2],
                f - ku2 * u[2],
            ],
        }
    }
    #[inline]
    fn add_assign(i: &mut PlanarMatrix, other: &PlanarMatrix) {
        for (x, y) in i.upper.iter_mut().zip(&other.upper) {
            *x += y;
        }
    }
    #[inline]
    fn solve(i: &PlanarMatrix, b: &PlanarVector) -> Option<PlanarVector> {
        solve_spd3(i, b)
    }
}

/// Solves `a x = b` for a symmetric 3x3 `a` by its adjugate (one division); `None`
/// unless `a` is positive definite (Sylvester's criterion on its leading minors).
#[inline]
fn solve_spd3(a: &PlanarMatrix, b: &PlanarVector) -> Option<PlanarVector> {
    let [a00, a01, a02, a11, a12, a22] = a.upper;
    // Cofactors of the first row, then the rest of the (symmetric) adjugate.
    let c00 = a11 * a22 - a12 * a12;
    let c01 = a02 * a12 - a01 * a22;
    let c02 = a01 * a12 - a02 * a11;
    let det = a00 * c00 + a01 * c01 + a02 * c02;
    let minor2 = a00 * a11 - a01 * a01;
    if !(a00 > 0.0 && minor2 > 0.0 && det > 0.0) {
        return None;
    }
    let c11 = a00 * a22 - a02 * a02;
    let c12 = a01 * a02 - a00 * a12;
    let inv_det = 1.0 / det;
    Some(PlanarVector::new(
        (c00 * b[0] + c01 * b[1] + c02 * b[2]) * inv_det,
        (c01 * b[0] + c11 * b[1] + c12 * b[2]) * inv_det,
        (c02 * b[0] + c12 * b[1] + minor2 * b[2]) * inv_det,
    ))
}

/// The trampoline's reaction on one link in the plane: [`super::trampoline::reaction`]
/// on the three planar components (eqs. E.20-E.43), `[f_x, f_z, n_y]` about the origin.
#[inline]
pub fn reaction(
    tramp: &Trampoline,
    d: f64,
    end_a: &Vector2<f64>,
    end_b: &Vector2<f64>,
    xi: &PlanarVector,
    zs: f64,
    vzs: f64,
) -> Option<PlanarVector> {
    let Immersion { p1, px, r, len } = immersion(end_a, end_b, zs)?;
    let u_hat = r * (1.0 / len);

    // Restoring term, eq. E.24 with the effective area of docs/robot.md; d_xy = |r_x| (E.22).
    let area = (d * r.x.abs()).max(PI * d * d / 4.0);
    let kda = tramp.depth_stiffness * area;
    let f_k = kda * (zs - 0.5 * px.y - 0.5 * p1.y);
    // eq. E.27: (p × e_z)_y = -p_x.
    let t_k = (-px.x * (zs / 2.0 - px.y / 3.0 - p1.y / 6.0)
        - p1.x * (zs / 2.0 - px.y / 6.0 - p1.y / 3.0))
        * kda;

    // Viscous term: v_r at both ends of the immersed part (eqs. E.31, E.32).
    let (vo, w) = (Vector2::new(xi[0], xi[1]), xi[2]);
    let at = |p: &Vector2<f64>| Vector2::new(vo.x + w * p.y, vo.y - w * p.x - vzs);
    let v1 = at(&p1);
    let vx = at(&px);
    let (g1, gx) = sines_to_axis(&v1, &vx, &u_hat);
    let seg = Segment {
        p1,
        dr: r,
        g1,
        dg: gx - g1,
    };
    let flat = |v: &Vector2<f64>| Vector2::new(v.x, 0.0);
    let (f_d, t_d) = four_cases(v1.y, vx.y, &v1, &vx, flat, |ta, tb, a, b| {
        seg.integrate(ta, tb, a, b)
    });
    let scale = tramp.depth_damping * d * len;
    // eqs. E.42, E.43
    Some(PlanarVector::new(
        -f_d.x * scale,
        f_k - f_d.y * scale,
        t_k - t_d * scale,
    ))
}

/// sin θ between the axis and each of `v1`, `vx` (E.33), 0 for a zero velocity; one
/// division for both.
#[inline]
fn sines_to_axis(v1: &Vector2<f64>, vx: &Vector2<f64>, u_hat: &Vector2<f64>) -> (f64, f64) {
    let (n1, nx) = (v1.norm(), vx.norm());
    let (c1, cx) = (cross_y(v1, u_hat).abs(), cross_y(vx, u_hat).abs());
    let product = n1 * nx;
    if product > 0.0 && product.is_finite() {
        let inv = 1.0 / product;
        (c1 * nx * inv, cx * n1 * inv)
    } else {
        let sine = |c: f64, n: f64| if n > 0.0 { c / n } else { 0.0 };
        (sine(c1, n1), sine(cx, nx))
    }
}

impl Segment<2> {
    /// eqs. E.37 and E.39 over [ta, tb] (see the 3-D `Segment::integrate`).
    #[inline]
    fn integrate(
        &self,
        ta: f64,
        tb: f64,
        v1: &Vector2<f64>,
        vx: &Vector2<f64>,
    ) -> (Vector2<f64>, f64) {
        // ∫ t^k dt over [ta, tb] for k = 0..3; [0, 1], the common case, in closed form.
        let (m0, m1, m2, m3) = if ta == 0.0 && tb == 1.0 {
            (1.0, 0.5, 1.0 / 3.0, 0.25)
        } else {
            let (a2, b2) = (ta * ta, tb * tb);
            (
                tb - ta,
                (b2 - a2) * 0.5,
                (b2 * tb - a2 * ta) * (1.0 / 3.0),
                (b2 * b2 - a2 * a2) * 0.25,
            )
        };
        let dv = vx - v1;
        let (g1, dg) = (self.g1, self.dg);
        let force = v1 * (g1 * m0) + (v1 * dg + dv * g1) * m1 + dv * (dg * m2);
        let c0 = cross_y(&self.p1, v1);
        let c1 = cross_y(&self.p1, &dv) + cross_y(&self.dr, v1);
        let c2 = cross_y(&self.dr, &dv);
        let moment =
            c0 * (g1 * m0) + (c1 * g1 + c0 * dg) * m1 + (c2 * g1 + c1 * dg) * m2 + c2 * (dg * m3);
        (force, moment)
    }
}
