//! The trampoline's reaction on one link (thesis E.3.2; docs/robot.md, "Trampoline").
//!
//! Each link is a thin cylinder along its axis segment. The reaction has a restoring
//! ("buoyancy") term (eqs. E.20-E.28) and a viscous term (eqs. E.29-E.41), both returned
//! as one world-frame spatial force about the origin.

use std::f64::consts::PI;

use std::ops::Add;

use nalgebra::{SVector, Vector3};

use super::spatial::{SpatialVector, angular, join, linear};
use super::world::Trampoline;

/// The reaction of the surface (height `zs`, speed `vzs`) on a link of diameter `d` whose
/// axis runs between `end_a` and `end_b` and whose spatial velocity is `xi`; `None` while
/// no part of the axis is below the surface.
#[inline]
pub fn reaction(
    tramp: &Trampoline,
    d: f64,
    end_a: &Vector3<f64>,
    end_b: &Vector3<f64>,
    xi: &SpatialVector,
    zs: f64,
    vzs: f64,
) -> Option<SpatialVector> {
    let Immersion { p1, px, r, len } = immersion(end_a, end_b, zs)?;
    let u_hat = r / len;
    let ez = Vector3::z();

    // Restoring term. eq. E.24 with the effective area max(d d_xy, π d²/4) (docs/robot.md, "The reaction on a link").
    let d_xy = (r.x * r.x + r.y * r.y).sqrt(); // eq. E.22
    let area = (d * d_xy).max(PI * d * d / 4.0);
    let kda = tramp.depth_stiffness * area;
    let f_k = kda * (zs - 0.5 * px.z - 0.5 * p1.z);
    // eq. E.27
    let t_k = (px.cross(&ez) * (zs / 2.0 - px.z / 3.0 - p1.z / 6.0)
        + p1.cross(&ez) * (zs / 2.0 - px.z / 6.0 - p1.z / 3.0))
        * kda;

    // Viscous term. v_r at both ends of the immersed part (eqs. E.31, E.32).
    let (vo, w) = (linear(xi), angular(xi));
    let v_tr = Vector3::new(0.0, 0.0, vzs);
    let v1 = vo + w.cross(&p1) - v_tr;
    let vx = vo + w.cross(&px) - v_tr;
    // γ from the unmodified velocities in every case (eqs. E.35, E.36).
    let g1 = sin_to_axis(&v1, &u_hat);
    let gx = sin_to_axis(&vx, &u_hat);
    let seg = Segment {
        p1,
        dr: r,
        g1,
        dg: gx - g1,
    };
    let flat = |v: &Vector3<f64>| Vector3::new(v.x, v.y, 0.0);
    let (f_d, t_d) = four_cases(v1.z, vx.z, &v1, &vx, flat, |ta, tb, a, b| {
        seg.integrate(ta, tb, a, b)
    });
    let scale = tramp.depth_damping * d * len;
    // eqs. E.42, E.43
    let force = ez * f_k - f_d * scale;
    let moment = t_k - t_d * scale;
    Some(join(&force, &moment))
}

/// The immersed part of a link's axis: `p1` the lower end, `px` where the axis crosses
/// the surface (`p2` itself when fully submerged), `r = px - p1` and its length. Written
/// once for the 3-D points and the planar `(x, z)` ones: the last component is the height.
pub(super) struct Immersion<const D: usize> {
    pub p1: SVector<f64, D>,
    pub px: SVector<f64, D>,
    pub r: SVector<f64, D>,
    pub len: f64,
}

/// The immersed part of the axis between `end_a` and `end_b` under a surface at `zs`;
/// `None` while no part of it (of positive length) is below the surface.
#[inline]
pub(super) fn immersion<const D: usize>(
    end_a: &SVector<f64, D>,
    end_b: &SVector<f64, D>,
    zs: f64,
) -> Option<Immersion<D>> {
    let h = D - 1;
    // p1 is whichever end is lower now.
    let (p1, p2) = if end_a[h] <= end_b[h] {
        (*end_a, *end_b)
    } else {
        (*end_b, *end_a)
    };
    let immersed = p1[h] < zs;
    if !immersed {
        return None;
    }
    let px = if p2[h] <= zs {
        p2
    } else {
        p1 + (p2 - p1) * ((zs - p1[h]) / (p2[h] - p1[h]))
    };
    let r = px - p1;
    let len = r.norm();
    let has_length = len > 0.0;
    if !has_length {
        return None;
    }
    Some(Immersion { p1, px, r, len })
}

/// The four cases of E.41: where v_r's vertical component (`v1z` at p1, `vxz` at p_x) is
/// positive, that part of the axis gets no vertical viscous force. v_r is linear along
/// the axis, so it changes sign at t0 = v1z / (v1z - vxz) (χ0 / |p_x - p1|); `integrate`
/// is E.37/E.39 over `[ta, tb]`, `flat` drops a velocity's vertical component.
#[inline]
pub(super) fn four_cases<V, F, M>(
    v1z: f64,
    vxz: f64,
    v1: &V,
    vx: &V,
    flat: impl Fn(&V) -> V,
    integrate: impl Fn(f64, f64, &V, &V) -> (F, M),
) -> (F, M)
where
    F: Add<Output = F>,
    M: Add<Output = M>,
{
    match (v1z > 0.0, vxz > 0.0) {
        (false, false) => integrate(0.0, 1.0, v1, vx),
        (true, true) => integrate(0.0, 1.0, &flat(v1), &flat(vx)),
        (true, false) => {
            let t0 = v1z / (v1z - vxz);
            let (fa, ta) = integrate(0.0, t0, &flat(v1), &flat(vx));
            let (fb, tb) = integrate(t0, 1.0, v1, vx);
            (fa + fb, ta + tb)
        }
        (false, true) => {
            let t0 = v1z / (v1z - vxz);
            let (fa, ta) = integrate(0.0, t0, v1, vx);
            let (fb, tb) = integrate(t0, 1.0, &flat(v1), &flat(vx));
            (fa + fb, ta + tb)
        }
    }
}

/// sin θ between v_r and the axis: |v × û| / |v| (E.33 with its missing square), 0 for v = 0.
#[inline]
fn sin_to_axis(v: &Vector3<f64>, u_hat: &Vector3<f64>) -> f64 {
    let n = v.norm();
    if n > 0.0 {
        v.cross(u_hat).norm() / n
    } else {
        0.0
    }
}

/// The immersed part of the axis, parametrised by t = χ / |p_x - p1| in [0, 1]; the
/// planar path integrates its `Segment<2>` in its own components.
pub(super) struct Segment<const D: usize> {
    pub p1: SVector<f64, D>,
    /// p_x - p1.
    pub dr: SVector<f64, D>,
    pub g1: f64,
    /// γ_x - γ_1 (eq. E.34).
    pub dg: f64,
}

impl Segment<3> {
    /// ∫ v(t) sinθ(t) dt and ∫ r(t) × v(t) sinθ(t) dt over [ta, tb], with v linear from
    /// `v1` (t = 0) to `vx` (t = 1): eqs. E.37 and E.39 in closed form, without the factor
    /// D_d d |p_x - p1|.
    #[inline]
    fn integrate(
        &self,
        ta: f64,
        tb: f64,
        v1: &Vector3<f64>,
        vx: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let m = |n: i32| (tb.powi(n) - ta.powi(n)) / n as f64;
        let (m0, m1, m2, m3) = (m(1), m(2), m(3), m(4));
        let dv = vx - v1;
        let (g1, dg) = (self.g1, self.dg);
        let force = v1 * (g1 * m0) + (v1 * dg + dv * g1) * m1 + dv * (dg * m2);
        let c0 = self.p1.cross(v1);
        let c1 = self.p1.cross(&dv) + self.dr.cross(v1);
        let c2 = self.dr.cross(&dv);
        let moment =
            c0 * (g1 * m0) + (c1 * g1 + c0 * dg) * m1 + (c2 * g1 + c1 * dg) * m2 + c2 * (dg * m3);
        (force, moment)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tramp() -> Trampoline {
        Trampoline::default()
    }

    #[test]
    fn full_interval_matches_printed_closed_forms() {
        // E.38 and E.40 as printed, against the general sub-interval integral.
        let seg = Segment {
            p1: Vector3::new(0.1, 0.2, -0.3),
            dr: Vector3::new(0.4, -0.1, 0.25),
            g1: 0.3,
            dg: 0.5,
        };
        let v1 = Vector3::new(0.5, -0.2, -1.0);
        let vx = Vector3::new(-0.3, 0.6, -0.4);
        let (f, t) = seg.integrate(0.0, 1.0, &v1, &vx);
        let (g1, gx) = (seg.g1, seg.g1 + seg.dg);
        let px = seg.p1 + seg.dr;
        let f38 = (v1 * 2.0 + vx) * (g1 / 6.0) + (v1 + vx * 2.0) * (gx / 6.0);
        let t40 = (seg.p1.cross(&v1) * (3.0 * g1 + gx)
            + seg.p1.cross(&vx) * (g1 + gx)
            + px.cross(&v1) * (g1 + gx)
            + px.cross(&vx) * (g1 + 3.0 * gx))
            / 12.0;
        assert!((f - f38).norm() < 1e-15, "{f} {f38}");
        assert!((t - t40).norm() < 1e-15, "{t} {t40}");
    }

    #[test]
    fn split_interval_adds_up() {
        let seg = Segment {
            p1: Vector3::new(0.1, 0.2, -0.3),
            dr: Vector3::new(0.4, -0.1, 0.25),
            g1: 0.3,
            dg: -0.2,
        };
        let v1 = Vector3::new(0.5, -0.2, 1.0);
        let vx = Vector3::new(-0.3, 0.6, -0.4);
        let (f, t) = seg.integrate(0.0, 1.0, &v1, &vx);
        let (fa, ta) = seg.integrate(0.0, 0.37, &v1, &vx);
        let (fb, tb) = seg.integrate(0.37, 1.0, &v1, &vx);
        assert!((f - fa - fb).norm() < 1e-15);
        assert!((t - ta - tb).norm() < 1e-15);
    }

    #[test]
    fn resting_horizontal_link_is_pushed_straight_up_through_its_middle() {
        // A horizontal link at rest, 0.1 below the surface: F_K = K_d d l depth, the
        // moment that of F_K through the centre; no viscous force at rest.
        let t = tramp();
        let (a, b) = (Vector3::new(-0.3, 0.0, -0.1), Vector3::new(0.4, 0.0, -0.1));
        let f = reaction(&t, 0.1, &a, &b, &SpatialVector::zeros(), 0.0, 0.0).unwrap();
        let fk = t.depth_stiffness * 0.1 * 0.7 * 0.1;
        let centre = (a + b) / 2.0;
        let expected = join(
            &Vector3::new(0.0, 0.0, fk),
            &centre.cross(&Vector3::new(0.0, 0.0, fk)),
        );
        assert!((f - expected).norm() < 1e-9 * fk, "{f} {expected}");
    }

    #[test]
    fn no_reaction_above_the_surface() {
        let (a, b) = (Vector3::new(0.0, 0.0, 0.01), Vector3::new(0.0, 0.0, 0.5));
        assert!(reaction(&tramp(), 0.1, &a, &b, &SpatialVector::zeros(), 0.0, 0.0).is_none());
    }

    #[test]
    fn rising_link_gets_no_vertical_viscous_force() {
        // Moving straight up at rest depth: the vertical force is F_K alone.
        let t = tramp();
        let (a, b) = (Vector3::new(0.0, 0.0, -0.2), Vector3::new(0.0, 0.0, 0.3));
        let xi = join(&Vector3::new(0.0, 0.0, 2.0), &Vector3::zeros());
        let up = reaction(&t, 0.1, &a, &b, &xi, 0.0, 0.0).unwrap();
        let rest = reaction(&t, 0.1, &a, &b, &SpatialVector::zeros(), 0.0, 0.0).unwrap();
        assert!((up - rest).norm() < 1e-12);
        // Moving down along its own axis: sin θ = 0, still no viscous force.
        let down = join(&Vector3::new(0.0, 0.0, -2.0), &Vector3::zeros());
        let f = reaction(&t, 0.1, &a, &b, &down, 0.0, 0.0).unwrap();
        assert!((f - rest).norm() < 1e-12);
    }
}
