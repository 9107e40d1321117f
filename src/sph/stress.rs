//! The regularised viscoplastic stress, Eq. 2.

use nalgebra::Matrix3;

use super::sym::Sym3;

/// `eps = EPS_FACTOR h^2` by default (section 3.3). The units do not match
/// (`eps` is added to `|D|`, 1/s); it is the paper's numerical value and
/// stays a settable parameter.
pub const DEFAULT_EPS_FACTOR: f64 = 0.01;

/// The default regulariser `eps = 0.01 h^2`, numerically (h in metres).
#[inline]
pub fn default_epsilon(h: f64) -> f64 {
    DEFAULT_EPS_FACTOR * h * h
}

/// Eq. 2 with the regularised denominator of section 2.2:
/// `sigma = -p I + (mu p + c) D / (|D| + eps)`.
///
/// `d` is `D = L + L^T`, `norm_d = |D|`. If `|D| + eps` is zero (only with
/// `eps = 0` and `D = 0`) the shear part is zero, its limit along `D = 0`.
#[inline]
pub fn granular_stress(
    p: f64,
    mu: f64,
    cohesion: f64,
    d: &Matrix3<f64>,
    norm_d: f64,
    eps: f64,
) -> Matrix3<f64> {
    let denom = norm_d + eps;
    let iso = Matrix3::from_diagonal_element(-p);
    if denom > 0.0 {
        iso + d * ((mu * p + cohesion) / denom)
    } else {
        iso
    }
}

/// [`granular_stress`] on the six components of a symmetric `D`: the same
/// operations, so the same numbers as the upper triangle of the `Matrix3`
/// result.
#[inline]
pub fn granular_stress_sym(
    p: f64,
    mu: f64,
    cohesion: f64,
    d: &Sym3,
    norm_d: f64,
    eps: f64,
) -> Sym3 {
    let denom = norm_d + eps;
    let k = if denom > 0.0 {
        (mu * p + cohesion) / denom
    } else {
        return Sym3 {
            xx: -p,
            yy: -p,
            zz: -p,
            ..Sym3::default()
        };
    };
    Sym3 {
        xx: -p + d.xx * k,
        yy: -p + d.yy * k,
        zz: -p + d.zz * k,
        xy: 0.0 + d.xy * k,
        xz: 0.0 + d.xz * k,
        yz: 0.0 + d.yz * k,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::strain::StrainRate;

    #[test]
    fn simple_shear_values() {
        // v_x = g z: sigma_xz = (mu p + c) g/(g + eps), normal stresses -p.
        let (p, mu, c, g) = (2000.0, 0.3, 50.0, 4.0);
        let eps = default_epsilon(0.012);
        assert!((eps - 1.44e-6).abs() < 1e-20);
        let mut l = Matrix3::zeros();
        l[(0, 2)] = g;
        let s = StrainRate::from_velocity_gradient(&l);
        let sigma = granular_stress(p, mu, c, &s.tensor, s.norm, eps);
        let tau = (mu * p + c) * g / (g + eps);
        assert!((sigma[(0, 2)] - tau).abs() < 1e-12 * tau);
        assert_eq!(sigma[(0, 2)], sigma[(2, 0)]);
        for i in 0..3 {
            assert_eq!(sigma[(i, i)], -p);
        }
        assert_eq!(sigma[(0, 1)], 0.0);
    }

    #[test]
    fn symmetric_form_is_the_same_numbers() {
        let l = Matrix3::new(0.3, -1.2, 0.7, 2.0, -0.1, 0.4, -0.9, 1.5, 0.2);
        let s = StrainRate::from_velocity_gradient(&l);
        for (p, eps) in [(100.0, 1e-6), (0.0, 1e-6), (100.0, 0.0)] {
            let full = granular_stress(p, 0.5, 1.0, &s.tensor, s.norm, eps);
            let sym = granular_stress_sym(p, 0.5, 1.0, &Sym3::from_upper(&s.tensor), s.norm, eps);
            assert_eq!(sym.to_matrix(), full);
        }
        let zero = Sym3::default();
        assert_eq!(
            granular_stress_sym(7.0, 0.5, 1.0, &zero, 0.0, 0.0).to_matrix(),
            granular_stress(7.0, 0.5, 1.0, &Matrix3::zeros(), 0.0, 0.0)
        );
    }

    #[test]
    fn stress_is_symmetric_for_any_velocity_gradient() {
        // sigma inherits the symmetry of D = L + L^T exactly (same products).
        let l = Matrix3::new(0.3, -1.2, 0.7, 2.0, -0.1, 0.4, -0.9, 1.5, 0.2);
        let s = StrainRate::from_velocity_gradient(&l);
        let sigma = granular_stress(100.0, 0.5, 1.0, &s.tensor, s.norm, 1e-6);
        assert_eq!(sigma, sigma.transpose());
    }

    #[test]
    fn shear_part_bounded_by_yield_value() {
        // |tau| = sqrt(tau:tau/2) = (mu p + c) |D|/(|D| + eps) < mu p + c.
        let l = Matrix3::new(0.3, -1.2, 0.7, 2.0, -0.1, 0.4, -0.9, 1.5, 0.2);
        let s = StrainRate::from_velocity_gradient(&l);
        let (p, mu, c, eps) = (100.0, 0.5, 1.0, 1e-3);
        let tau = granular_stress(p, mu, c, &s.tensor, s.norm, eps) + Matrix3::identity() * p;
        let tau_norm = (0.5 * tau.norm_squared()).sqrt();
        let expect = (mu * p + c) * s.norm / (s.norm + eps);
        assert!((tau_norm - expect).abs() < 1e-12 * expect);
    }

    #[test]
    fn at_rest_is_isotropic_and_finite() {
        // D = 0: sigma = -p I, also with eps = 0 (no 0/0).
        let z = Matrix3::zeros();
        assert_eq!(
            granular_stress(5.0, 0.3, 1.0, &z, 0.0, 1e-6),
            Matrix3::identity() * -5.0
        );
        assert_eq!(
            granular_stress(5.0, 0.3, 1.0, &z, 0.0, 0.0),
            Matrix3::identity() * -5.0
        );
    }
}
