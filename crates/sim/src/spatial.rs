//! Spatial (6-D) vector algebra in world coordinates about the world origin (thesis E.2).
//!
//! A motion vector is `[v_o; ω]` (E.2): the velocity of the body point that momentarily
//! sits at the world origin, then the angular velocity. A force vector is `[f; n]`: the
//! force, then the moment about the world origin. Fixed-size nalgebra types only, so
//! nothing here allocates.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// A spatial motion or force vector (see the module comment for the layout).
pub type SpatialVector = Vector6<f64>;
/// A spatial inertia (E.7) or articulated-body inertia (E.13).
pub(crate) type SpatialMatrix = Matrix6<f64>;

/// The linear part (elements 1-3).
#[inline]
pub fn linear(v: &SpatialVector) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// The angular part (elements 4-6).
#[inline]
pub fn angular(v: &SpatialVector) -> Vector3<f64> {
    Vector3::new(v[3], v[4], v[5])
}

/// `[lin; ang]`.
#[inline]
pub fn join(lin: &Vector3<f64>, ang: &Vector3<f64>) -> SpatialVector {
    SpatialVector::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
}

/// Motion cross product `ξ × m` (the operator of E.5): `[ω × v_m + v × ω_m; ω × ω_m]`.
#[inline]
pub(crate) fn cross_motion(xi: &SpatialVector, m: &SpatialVector) -> SpatialVector {
    let (v, w) = (linear(xi), angular(xi));
    let (mv, mw) = (linear(m), angular(m));
    join(&(w.cross(&mv) + v.cross(&mw)), &w.cross(&mw))
}

/// Force cross product `ξ ×* f` (the operator of E.10): `[ω × f; v × f + ω × n]`.
#[inline]
pub(crate) fn cross_force(xi: &SpatialVector, f: &SpatialVector) -> SpatialVector {
    let (v, w) = (linear(xi), angular(xi));
    let (ff, fn_) = (linear(f), angular(f));
    join(&w.cross(&ff), &(v.cross(&ff) + w.cross(&fn_)))
}

/// A pure force `f` acting through the point `p`, as a spatial force about the origin.
#[inline]
pub(crate) fn force_at(f: &Vector3<f64>, p: &Vector3<f64>) -> SpatialVector {
    join(f, &p.cross(f))
}

/// The skew-symmetric cross-product matrix `x̂` (thesis E.2 footnote).
#[inline]
pub fn skew(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -x.z, x.y, x.z, 0.0, -x.x, -x.y, x.x, 0.0)
}

/// The spatial inertia of a rigid body of mass `m`, centre of mass `c` and rotational
/// inertia `inertia` about `c` (world axes), about the world origin. eq. E.7
#[inline]
pub(crate) fn spatial_inertia(m: f64, c: &Vector3<f64>, inertia: &Matrix3<f64>) -> SpatialMatrix {
    // Blocks [m 1, -m ĉ; m ĉ, I - m ĉ ĉ], with -ĉ ĉ = |c|² 1 - c cᵀ, written out.
    let (x, y, z) = (m * c.x, m * c.y, m * c.z);
    let lr = inertia + (Matrix3::from_diagonal_element(c.norm_squared()) - c * c.transpose()) * m;
    #[rustfmt::skip]
    let out = SpatialMatrix::new(
        m,   0.0, 0.0, 0.0,       z,        -y,
        0.0, m,   0.0, -z,        0.0,      x,
        0.0, 0.0, m,   y,         -x,       0.0,
        0.0, -z,  y,   lr[(0, 0)], lr[(0, 1)], lr[(0, 2)],
        z,   0.0, -x,  lr[(1, 0)], lr[(1, 1)], lr[(1, 2)],
        -y,  x,   0.0, lr[(2, 0)], lr[(2, 1)], lr[(2, 2)],
    );
    out
}

/// Solves `a x = b` for a symmetric positive-definite 6x6 `a` by Cholesky factorisation,
/// written out for the fixed size (nalgebra's general one dominates the ABA's cost);
/// `None` if `a` is not positive definite.
#[inline]
pub(crate) fn solve_spd(a: &SpatialMatrix, b: &SpatialVector) -> Option<SpatialVector> {
    // Lower factor L (a = L Lᵀ), row by row; `inv_diag` holds 1 / L_ii.
    let mut l = [[0.0_f64; 6]; 6];
    let mut inv_diag = [0.0_f64; 6];
    for i in 0..6 {
        for j in 0..=i {
            let mut sum = a[(i, j)];
            for (lik, ljk) in l[i][..j].iter().zip(&l[j][..j]) {
                sum -= lik * ljk;
            }
            if i == j {
                if sum.is_nan() || sum <= 0.0 {
                    return None;
                }
                let d = sum.sqrt();
                l[i][i] = d;
                inv_diag[i] = 1.0 / d;
            } else {
                l[i][j] = sum * inv_diag[j];
            }
        }
    }
    let mut y = [0.0_f64; 6];
    for i in 0..6 {
        let mut sum = b[i];
        for k in 0..i {
            sum -= l[i][k] * y[k];
        }
        y[i] = sum * inv_diag[i];
    }
    let mut x = SpatialVector::zeros();
    for i in (0..6).rev() {
        let mut sum = y[i];
        for k in i + 1..6 {
            sum -= l[k][i] * x[k];
        }
        x[i] = sum * inv_diag[i];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spatial_momentum_matches_centre_of_mass_form() {
        // h = I^S ξ must be [m v_c; I ω + c × m v_c] with v_c = v_o + ω × c.
        let m = 1.7;
        let c = Vector3::new(0.3, -0.2, 1.1);
        let inertia = Matrix3::new(0.5, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.2);
        let xi = SpatialVector::new(0.4, -1.0, 0.2, 0.7, 0.1, -0.5);
        let h = spatial_inertia(m, &c, &inertia) * xi;
        let w = angular(&xi);
        let vc = linear(&xi) + w.cross(&c);
        let expected = join(&(vc * m), &(inertia * w + c.cross(&(vc * m))));
        assert!((h - expected).norm() < 1e-14);
    }

    #[test]
    fn spd_solve_matches_nalgebra() {
        let m = 1.7;
        let c = Vector3::new(0.3, -0.2, 1.1);
        let inertia = Matrix3::new(0.5, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.2);
        let a = spatial_inertia(m, &c, &inertia);
        let b = SpatialVector::new(0.4, -1.0, 0.2, 0.7, 0.1, -0.5);
        let ours = solve_spd(&a, &b).unwrap();
        let theirs = a.cholesky().unwrap().solve(&b);
        assert!((ours - theirs).norm() <= 1e-12 * theirs.norm());
        assert!((a * ours - b).norm() <= 1e-12 * b.norm());
        assert!(solve_spd(&(-a), &b).is_none());
    }

    #[test]
    fn force_cross_is_dual_of_motion_cross() {
        // (ξ × m) · f = -m · (ξ ×* f) for all motions m and forces f.
        let xi = SpatialVector::new(0.4, -1.0, 0.2, 0.7, 0.1, -0.5);
        let m = SpatialVector::new(-0.3, 0.8, 1.2, 0.2, -0.9, 0.4);
        let f = SpatialVector::new(1.5, 0.1, -0.6, 0.3, 0.2, -1.1);
        let lhs = cross_motion(&xi, &m).dot(&f);
        let rhs = -m.dot(&cross_force(&xi, &f));
        assert!((lhs - rhs).abs() < 1e-14);
    }
}
