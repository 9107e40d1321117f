//! SPH velocity gradient, Eq. 16.

use nalgebra::{Matrix3, Vector3};

/// One neighbour's contribution to Eq. 16,
/// `grad v_a += (m_b/rho_b) (v_b - v_a) (x) grad_a W_ab`,
/// giving `L_ij = dv_i/dx_j`. For a wall neighbour, `v_b` is the Eq. 18
/// velocity seen by `a` ([`super::wall::Wall::velocity_seen`]).
#[inline]
pub fn velocity_gradient_term(
    m_b: f64,
    rho_b: f64,
    v_a: &Vector3<f64>,
    v_b: &Vector3<f64>,
    grad_w_ab: &Vector3<f64>,
) -> Matrix3<f64> {
    (v_b - v_a) * grad_w_ab.transpose() * (m_b / rho_b)
}

/// Eq. 16 term added into `l` for the neighbour loop, with
/// `V_b = m_b/rho_b` precomputed and `dv = v_b - v_a`: the operations of
/// [`velocity_gradient_term`] (`(dv_i g_j) V_b`) added in place, so the
/// same numbers, without a `Matrix3` temporary.
#[inline(always)]
pub fn add_velocity_gradient_term(
    l: &mut Matrix3<f64>,
    vol_b: f64,
    dv: &Vector3<f64>,
    grad_w_ab: &Vector3<f64>,
) {
    for j in 0..3 {
        for i in 0..3 {
            l[(i, j)] += dv[i] * grad_w_ab[j] * vol_b;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::cubic_spline::CubicSpline;
    use crate::sph::kernel::test_support::lattice_offsets;
    use crate::sph::kernel::{Dimension, Kernel};
    use crate::sph::strain::StrainRate;

    /// Eq. 16 summed at a lattice node for the velocity field `v(x) = A x`,
    /// uniform density (`m_b/rho_b = dx^3`).
    fn lattice_gradient(a: &Matrix3<f64>) -> Matrix3<f64> {
        let h = 0.012;
        let dx = h / 1.2;
        let k = CubicSpline::new(h, Dimension::Three).unwrap();
        let x_a = Vector3::zeros();
        lattice_offsets(&k, Dimension::Three, dx, x_a)
            .iter()
            .map(|r_ab| {
                let x_b = x_a - r_ab;
                velocity_gradient_term(
                    dx.powi(3) * 1550.0,
                    1550.0,
                    &(a * x_a),
                    &(a * x_b),
                    &k.grad_w(r_ab, r_ab.norm()),
                )
            })
            .sum()
    }

    #[test]
    fn linear_field_is_reproduced() {
        // sum_b V_b r_ab (x) grad W_ab = -(1 + d) I on a cubic lattice (cubic
        // symmetry makes it isotropic to round-off), so Eq. 16 returns
        // (1 + d) A for every A. d is the lattice aliasing error of the first
        // gradient moment, measured -1.83e-2 at h/dx = 1.2 (+1.0e-2 at 1.5,
        // -2.2e-4 at 3): tolerance 2.5 % on the factor, 1e-12 on
        // proportionality (round-off).
        let a = Matrix3::new(0.3, -1.2, 0.7, 2.0, -0.1, 0.4, -0.9, 1.5, 0.2);
        let l = lattice_gradient(&a);
        let factor = l[(0, 0)] / a[(0, 0)];
        assert!((factor - 1.0).abs() < 2.5e-2, "{factor}");
        assert!((l - a * factor).norm() < 1e-12 * a.norm());
    }

    #[test]
    fn simple_shear_rate_from_particles() {
        // v_x = g z: |D| from Eq. 16 equals g times the same lattice factor
        // (within 2.5 %, see above), and the flow is isochoric to round-off.
        let g = 5.0;
        let mut a = Matrix3::zeros();
        a[(0, 2)] = g;
        let s = StrainRate::from_velocity_gradient(&lattice_gradient(&a));
        assert!((s.norm / g - 1.0).abs() < 2.5e-2);
        assert!(s.trace.abs() < 1e-12 * g);
    }

    #[test]
    fn accumulated_form_matches_term() {
        let (va, vb) = (Vector3::new(0.3, -1.0, 2.0), Vector3::new(-0.7, 0.4, 1.1));
        let g = Vector3::new(4.0, -5.0, 6.5);
        let term = velocity_gradient_term(1.2e-3, 1530.0, &va, &vb, &g);
        let mut l = Matrix3::zeros();
        add_velocity_gradient_term(&mut l, 1.2e-3 / 1530.0, &(vb - va), &g);
        assert_eq!(l, term);
    }

    #[test]
    fn uniform_velocity_gives_zero() {
        let v = Vector3::new(1.0, -2.0, 3.0);
        let t = velocity_gradient_term(1.0, 1000.0, &v, &v, &Vector3::new(4.0, 5.0, 6.0));
        assert_eq!(t, Matrix3::zeros());
    }
}
