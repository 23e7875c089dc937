//! ẋ = f(x, u), the ODE the RK4 step integrates (docs/robot.md, "Dynamics"): the forces
//! ([`super::forces`]) through the articulated-body algorithm into the state vector's
//! derivative, on the 3-D path or, for a state in the x-z plane, the planar one.

use nalgebra::{Vector2, Vector3};

use super::aba::articulated_body;
use super::dynamics::{self, AbaWorkspace, Kinematics, Space};
use super::model::Model;
use super::planar::{self, PlanarKinematics, PlanarVector, PlanarWorkspace, Plane};
use super::plant::Plant;
use super::spatial::SpatialVector;
use super::state::Layout;

/// The derivative's buffers.
#[derive(Debug)]
pub(crate) struct Buffers {
    pub(crate) kin: Kinematics,
    ws: AbaWorkspace,
    planar_ws: PlanarWorkspace,
    f_ext: Vec<SpatialVector>,
    planar_f_ext: Vec<PlanarVector>,
    tau: Vec<f64>,
    qdd: Vec<f64>,
}

impl Buffers {
    /// Buffers for `model` with `n` degrees of freedom.
    pub(crate) fn new(model: &Model, n: usize) -> Buffers {
        let links = model.n_links();
        Buffers {
            kin: Kinematics::new(model),
            ws: dynamics::workspace(model),
            planar_ws: planar::workspace(model),
            f_ext: vec![SpatialVector::zeros(); links],
            planar_f_ext: vec![PlanarVector::zeros(); links],
            tau: vec![0.0; n],
            qdd: vec![0.0; n],
        }
    }

    /// Whether these buffers have `model`'s sizes with `n` degrees of freedom.
    pub(crate) fn fits(&self, model: &Model, n: usize) -> bool {
        self.f_ext.len() == model.n_links()
            && self.kin.ends.len() == model.segments.len()
            && self.tau.len() == n
    }
}

impl Plant {
    /// ẋ = f(x, u) for a state in the x-z plane whose kinematics are `kin`: the same
    /// equations as [`Self::spatial_derivative`] on the plane's components (`planar`).
    /// The out-of-plane derivatives are exactly zero, so RK4 keeps a planar state planar.
    #[inline]
    pub(crate) fn planar_derivative_at(
        &self,
        buf: &mut Buffers,
        x: &[f64],
        kin: &PlanarKinematics,
        torques: &[f64],
        dx: &mut [f64],
    ) {
        let l = &self.layout;
        let f_ext = &mut buf.planar_f_ext;
        let vzs = x[l.tramp_vz];
        let tramp_acc = self.external_forces::<Plane>(kin, x[l.tramp_z], vzs, f_ext);
        let (q, dq) = (&x[l.q..l.q + l.n], &x[l.dq..l.dq + l.n]);
        self.joint_torques(torques, q, dq, &mut buf.tau);
        let (ws, tau, qdd) = (&mut buf.planar_ws, &buf.tau, &mut buf.qdd);
        let Some(base) = articulated_body(&self.model, kin, ws, dq, tau, f_ext, qdd) else {
            return not_a_number(dx);
        };
        if let Some((pos, quat, vel, omega)) = l.base {
            let (position, velocity, w) = (
                kin.origin[0],
                Vector2::new(x[vel], x[vel + 2]),
                x[omega + 1],
            );
            let dw = base[2];
            // a = v̇_o + ω̇ × p + ω × v in the plane, for the root frame's origin p.
            dx[vel] = base[0] + dw * position.y + w * velocity.y;
            dx[vel + 2] = base[1] - dw * position.x - w * velocity.x;
            dx[omega + 1] = dw;
            // q̇ = ½ (0, ω) ⊗ q (ω × q_v = 0 for two y vectors).
            dx[quat] = -0.5 * w * x[quat + 2];
            dx[quat + 2] = 0.5 * w * x[quat];
            dx[pos] = velocity.x;
            dx[pos + 2] = velocity.y;
            // The out-of-plane parts, and with them every entry of dx, written without a
            // `memset` call per derivative.
            for i in [pos + 1, quat + 1, quat + 3, vel + 1, omega, omega + 2] {
                dx[i] = 0.0;
            }
        }
        joints_and_surface(l, dq, &buf.qdd, vzs, tramp_acc, dx);
    }

    /// ẋ = f(x, u) in full 3-D: the ODE the RK4 step integrates when the state is not
    /// planar (or the planar path is off).
    #[inline]
    pub(crate) fn spatial_derivative(
        &self,
        buf: &mut Buffers,
        x: &[f64],
        torques: &[f64],
        dx: &mut [f64],
    ) {
        let l = &self.layout;
        let model = &self.model;
        let cs = self.tree_state(x);
        buf.kin.update(model, &cs, true);
        let kin = &buf.kin;
        let f_ext = &mut buf.f_ext;
        let vzs = x[l.tramp_vz];
        let tramp_acc = self.external_forces::<Space>(kin, x[l.tramp_z], vzs, f_ext);
        self.joint_torques(torques, cs.q, cs.dq, &mut buf.tau);
        dx.fill(0.0);
        let (ws, tau, qdd) = (&mut buf.ws, &buf.tau, &mut buf.qdd);
        let Some(acc) = articulated_body(model, kin, ws, cs.dq, tau, f_ext, qdd) else {
            return not_a_number(dx);
        };
        if let Some((pos, quat, vel, omega)) = l.base {
            let w = cs.base_omega;
            let dw = super::spatial::angular(&acc);
            let dvo = super::spatial::linear(&acc);
            // Classical acceleration of the root frame's origin from the spatial one.
            let a_c = dvo + dw.cross(&cs.base_position) + w.cross(&cs.base_velocity);
            // q̇ = ½ (0, ω) ⊗ q with ω in world axes.
            let (qw, qv) = (x[quat], Vector3::new(x[quat + 1], x[quat + 2], x[quat + 3]));
            let dqv = (w * qw + w.cross(&qv)) * 0.5;
            dx[pos..pos + 3].copy_from_slice(cs.base_velocity.as_slice());
            dx[quat] = -0.5 * w.dot(&qv);
            dx[quat + 1..quat + 4].copy_from_slice(dqv.as_slice());
            dx[vel..vel + 3].copy_from_slice(a_c.as_slice());
            dx[omega..omega + 3].copy_from_slice(dw.as_slice());
        }
        joints_and_surface(l, cs.dq, &buf.qdd, vzs, tramp_acc, dx);
    }
}

/// The derivative of a state the dynamics cannot be solved in (non-finite input): all
/// NaN, so that the step fails rather than goes on.
#[cold]
fn not_a_number(dx: &mut [f64]) {
    dx.fill(f64::NAN);
}

/// The derivative's joint part (q̇ = dq, q̈ from the dynamics) and the trampoline
/// surface's (ż_s, z̈_s), into `dx`.
#[inline]
fn joints_and_surface(
    l: &Layout,
    dq: &[f64],
    qdd: &[f64],
    vzs: f64,
    tramp_acc: f64,
    dx: &mut [f64],
) {
    let n = l.n;
    for (d, &v) in dx[l.q..l.q + n].iter_mut().zip(&dq[..n]) {
        *d = v;
    }
    for (d, &v) in dx[l.dq..l.dq + n].iter_mut().zip(&qdd[..n]) {
        *d = v;
    }
    dx[l.tramp_z] = vzs;
    dx[l.tramp_vz] = tramp_acc;
}
