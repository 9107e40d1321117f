//! Hourglass control: a viscous pair force on the part of the relative
//! velocity that the velocity gradient of Eq. 16 does not explain
//! (`docs/theory.md`, "Hourglass control"). Optional (`pair_coeff ...
//! hourglass A`, default 0); not in the paper.
//!
//! On a lattice the centred sum of Eq. 16 does not see a velocity that
//! alternates particle layer by particle layer (the odd-even mode): neither
//! the stress of Eq. 2 nor an elastic stress resists it. The residual
//! `e_ab = v_ab - (L_a + L_b)/2 r_ab` is what a linear field leaves out;
//! the Morris-type viscous term on `e_ab` damps that mode and is zero for
//! any linear velocity field (uniform motion, rigid rotation, simple shear).

use nalgebra::{Matrix3, Vector3};

use super::error::{require_non_negative, ParamError};
use super::viscosity::PAIR_REGULARISER;

/// Checks a coefficient `A >= 0` of `hourglass A`.
pub fn hourglass_coefficient(a: f64) -> Result<f64, ParamError> {
    require_non_negative("hourglass coefficient", a)
}

/// The residual relative velocity `e_ab = v_ab - (L_a + L_b)/2 r_ab`
/// (`v_ab = v_a - v_b`, `r_ab = x_a - x_b`, `L_ij = dv_i/dx_j`).
/// Antisymmetric: `e_ba = -e_ab`.
#[inline]
pub fn residual_velocity(
    v_ab: &Vector3<f64>,
    l_a: &Matrix3<f64>,
    l_b: &Matrix3<f64>,
    r_ab: &Vector3<f64>,
) -> Vector3<f64> {
    v_ab - (l_a + l_b) * r_ab * 0.5
}

/// Acceleration of `a` from `b`: the Morris viscous term with kinematic
/// viscosity `nu = A h cbar` acting on the residual,
/// `m_b nu (rho_a + rho_b)/(rho_a rho_b) (r_ab . grad_a W_ab)/(r^2 + 0.01 h^2) e_ab`.
/// `dwdr_over_r` is `(dW/dr)/r` (so `grad_a W_ab = dwdr_over_r r_ab` and
/// `r_ab . grad_a W_ab = dwdr_over_r r^2 <= 0`: the force pulls `v_a`
/// towards the linear prediction). `nu` comes from [`hourglass_viscosity`].
/// Antisymmetric pair by pair, so momentum is conserved.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn hourglass_pair_term(
    m_b: f64,
    nu: f64,
    rho_a: f64,
    rho_b: f64,
    dwdr_over_r: f64,
    r2: f64,
    h: f64,
    e_ab: &Vector3<f64>,
) -> Vector3<f64> {
    let s = m_b * nu * (rho_a + rho_b) / (rho_a * rho_b) * dwdr_over_r * r2
        / (r2 + PAIR_REGULARISER * h * h);
    e_ab * s
}

/// `nu = A h cbar`, `A` the mean of the two types' coefficients and `cbar`
/// the mean sound speed (the scaling of Eq. 17).
#[inline]
pub fn hourglass_viscosity(a_a: f64, a_b: f64, h: f64, c_a: f64, c_b: f64) -> f64 {
    0.25 * (a_a + a_b) * h * (c_a + c_b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::{CubicSpline, Dimension, Kernel};

    fn dwdr_over_r(r: &Vector3<f64>) -> f64 {
        let k = CubicSpline::new(0.012, Dimension::Three).unwrap();
        k.dw_dr(r.norm()) / r.norm()
    }

    #[test]
    fn zero_for_a_linear_field() {
        // v = A x (shear plus rotation plus expansion): both particles'
        // gradient is A, the residual vanishes to round-off.
        let a = Matrix3::new(0.1, 0.0, 10.0, 0.5, -0.2, 0.0, -3.0, 0.0, 0.3);
        let (xa, xb) = (
            Vector3::new(0.001, 0.002, 0.0),
            Vector3::new(0.011, -0.003, 0.009),
        );
        let v_ab = a * xa - a * xb;
        let e = residual_velocity(&v_ab, &a, &a, &(xa - xb));
        assert!(e.norm() < 1e-16, "{e}");
    }

    #[test]
    fn antisymmetric_and_damping() {
        let (la, lb) = (
            Matrix3::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            Matrix3::new(0.0, 0.0, -2.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0),
        );
        let r = Vector3::new(0.002, 0.001, 0.01);
        let v = Vector3::new(0.05, -0.01, 0.002);
        let e_ab = residual_velocity(&v, &la, &lb, &r);
        let e_ba = residual_velocity(&-v, &lb, &la, &-r);
        assert_eq!(e_ab, -e_ba);
        let nu = hourglass_viscosity(0.02, 0.04, 0.012, 9.8, 10.0);
        assert!((nu - 0.03 * 0.012 * 9.9).abs() < 1e-15);
        let (ma, mb) = (1.5e-3, 1.6e-3);
        let f = dwdr_over_r(&r);
        let a_ab = hourglass_pair_term(mb, nu, 1550.0, 1560.0, f, r.norm_squared(), 0.012, &e_ab);
        let a_ba = hourglass_pair_term(ma, nu, 1560.0, 1550.0, f, r.norm_squared(), 0.012, &e_ba);
        // Equal and opposite forces, up to the rounding of the products.
        assert!((a_ab * ma + a_ba * mb).norm() < 1e-15 * (a_ab * ma).norm());
        // It opposes the residual: a_a . e_ab < 0.
        assert!(a_ab.dot(&e_ab) < 0.0);
    }

    #[test]
    fn odd_even_mode_is_seen() {
        // Layers alternating v_x = +u, -u along z: Eq. 16 gives L = 0 for
        // every particle, the residual of a pair one layer apart is 2u.
        let u = 0.01;
        let r = Vector3::new(0.0, 0.0, 0.01);
        let e = residual_velocity(
            &Vector3::new(2.0 * u, 0.0, 0.0),
            &Matrix3::zeros(),
            &Matrix3::zeros(),
            &r,
        );
        assert_eq!(e, Vector3::new(2.0 * u, 0.0, 0.0));
        let acc = hourglass_pair_term(
            1.55e-3,
            0.003,
            1550.0,
            1550.0,
            dwdr_over_r(&r),
            1e-4,
            0.012,
            &e,
        );
        assert!(acc.x < 0.0 && acc.y == 0.0 && acc.z == 0.0);
    }

    #[test]
    fn coefficient_checked() {
        assert_eq!(hourglass_coefficient(0.02).unwrap(), 0.02);
        assert!(hourglass_coefficient(-1.0).is_err());
        assert!(hourglass_coefficient(f64::NAN).is_err());
    }
}
