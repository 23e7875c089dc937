//! The integration: one classical fourth-order Runge-Kutta step of the ODE
//! ([`super::ode`]) with the torques held over it, the base's quaternion brought back
//! to unit length after it, and the per-thread storage the step works in.

use super::ode::Buffers;
use super::planar::PlanarKinematics;
use super::plant::{Plant, quat_norm};

/// Storage a step works in and keeps nothing in: the derivative's buffers, RK4's
/// stage derivatives and stage state. Every entry is written before it is read, so one
/// set per thread serves every simulator of the same shape ([`with_scratch`]): a
/// simulator is only its state, a clone copies that alone, and the step's working
/// memory stays in cache whichever simulator the thread steps.
#[derive(Debug)]
pub(crate) struct Scratch {
    pub(crate) buf: Buffers,
    k: [Vec<f64>; 4],
    stage: Vec<f64>,
    stage_kin: PlanarKinematics,
}

impl Scratch {
    fn new(plant: &Plant) -> Scratch {
        let model = &plant.model;
        let len = plant.layout.len;
        Scratch {
            buf: Buffers::new(model, plant.layout.n),
            k: std::array::from_fn(|_| vec![0.0; len]),
            stage: vec![0.0; len],
            stage_kin: PlanarKinematics::new(model),
        }
    }

    /// Whether this scratch has `plant`'s sizes (every buffer's follows from these).
    fn fits(&self, plant: &Plant) -> bool {
        self.buf.fits(&plant.model, plant.layout.n) && self.stage.len() == plant.layout.len
    }
}

/// Robot shapes whose scratch a thread keeps at a time.
const SCRATCH_SHAPES: usize = 4;

/// Runs `f` with this thread's scratch for `plant`'s shape, made on first use; a thread
/// keeps up to [`SCRATCH_SHAPES`] of them (the oldest goes first).
pub(crate) fn with_scratch<R>(plant: &Plant, f: impl FnOnce(&mut Scratch) -> R) -> R {
    use std::cell::RefCell;
    thread_local! {
        static SCRATCH: RefCell<Vec<Scratch>> = const { RefCell::new(Vec::new()) };
    }
    SCRATCH.with_borrow_mut(|all| {
        let i = match all.iter().position(|s| s.fits(plant)) {
            Some(i) => i,
            None => {
                if all.len() == SCRATCH_SHAPES {
                    all.remove(0);
                }
                all.push(Scratch::new(plant));
                all.len() - 1
            }
        };
        f(&mut all[i])
    })
}

impl Plant {
    /// One RK4 step of `h` from `x` into `next`, the joint `torques` held over it; the
    /// quaternion of a floating base is normalised after the step. `x_planar` says `x`
    /// lies in the x-z plane, with planar kinematics `x_kin`: then every stage takes
    /// the planar path.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn rk4(
        &self,
        scratch: &mut Scratch,
        x: &[f64],
        x_kin: &PlanarKinematics,
        x_planar: bool,
        torques: &[f64],
        h: f64,
        next: &mut [f64],
    ) {
        let Scratch {
            buf,
            k,
            stage,
            stage_kin,
        } = scratch;
        let [k1, k2, k3, k4] = k;
        if x_planar {
            // x is planar, so every stage is: the planar derivatives' out-of-plane
            // parts are exactly zero. The stages start from x's kinematics.
            self.planar_derivative_at(buf, x, x_kin, torques, k1);
            stages(
                x,
                h,
                k1,
                [&mut *k2, &mut *k3, &mut *k4],
                stage,
                |stage, kk| {
                    stage_kin.near(&self.model, &self.planar_state(stage), x_kin);
                    self.planar_derivative_at(buf, stage, stage_kin, torques, kk);
                },
            );
        } else {
            self.spatial_derivative(buf, x, torques, k1);
            stages(
                x,
                h,
                k1,
                [&mut *k2, &mut *k3, &mut *k4],
                stage,
                |stage, kk| {
                    self.spatial_derivative(buf, stage, torques, kk);
                },
            );
        }
        let h6 = h / 6.0;
        let k23 = k2.iter().zip(k3.iter());
        for ((((n, x), a), (b, c)), d) in next
            .iter_mut()
            .zip(x.iter())
            .zip(k1.iter())
            .zip(k23)
            .zip(k4.iter())
        {
            *n = x + (a + (b + c) * 2.0 + d) * h6;
        }
        if let Some((_, quat, _, _)) = self.layout.base {
            let n = quat_norm(next, quat);
            for v in &mut next[quat..quat + 4] {
                *v /= n;
            }
        }
    }
}

/// RK4's stages after the first: `k2`, `k3` and `k4` by `derivative` at x + k h/2,
/// x + k h/2 and x + k h, each from the stage before (`k1` the first's).
#[inline(always)]
fn stages(
    x: &[f64],
    h: f64,
    k1: &[f64],
    rest: [&mut Vec<f64>; 3],
    stage: &mut [f64],
    mut derivative: impl FnMut(&[f64], &mut [f64]),
) {
    let offsets = [(h / 2.0), (h / 2.0), h];
    let mut previous: &[f64] = k1;
    for (kk, &dt) in rest.into_iter().zip(&offsets) {
        for ((s, xi), ki) in stage.iter_mut().zip(x.iter()).zip(previous.iter()) {
            *s = xi + ki * dt;
        }
        derivative(stage, kk);
        previous = kk;
    }
}
