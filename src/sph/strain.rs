//! Strain-rate tensor and its invariant (section 2.2, below Eq. 2).

use nalgebra::Matrix3;

/// The strain rate of a particle: `D = L + L^T` (no factor 1/2, as in the
/// paper), its norm `|D| = sqrt(D:D / 2)` and its trace `tr D = 2 div v`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrainRate {
    /// `D = L + L^T`.
    pub tensor: Matrix3<f64>,
    /// `|D| = sqrt(D:D / 2)` (1/s).
    pub norm: f64,
    /// `tr D` (1/s).
    pub trace: f64,
}

impl StrainRate {
    /// From the velocity gradient `L_ij = dv_i/dx_j` (Eq. 16). Only the
    /// symmetric part matters, so the transposed convention gives the same.
    #[inline]
    pub fn from_velocity_gradient(l: &Matrix3<f64>) -> Self {
        let tensor = strain_rate(l);
        Self {
            norm: strain_rate_norm(&tensor),
            trace: tensor.trace(),
            tensor,
        }
    }
}

/// `D = L + L^T` (section 2.2).
#[inline]
pub fn strain_rate(l: &Matrix3<f64>) -> Matrix3<f64> {
    l + l.transpose()
}

/// `|D| = sqrt(D:D / 2)` with `D:D = sum_ij D_ij^2`.
#[inline]
pub fn strain_rate_norm(d: &Matrix3<f64>) -> f64 {
    (0.5 * d.norm_squared()).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simple_shear() {
        // v_x = g z: L_xz = g, D_xz = D_zx = g, D:D = 2 g^2, |D| = |g|, tr D = 0.
        for g in [3.0, -0.25] {
            let mut l = Matrix3::zeros();
            l[(0, 2)] = g;
            let s = StrainRate::from_velocity_gradient(&l);
            assert_eq!(s.tensor[(0, 2)], g);
            assert_eq!(s.tensor[(2, 0)], g);
            assert_eq!(s.tensor[(0, 0)], 0.0);
            assert_eq!(s.norm, g.abs());
            assert_eq!(s.trace, 0.0);
        }
    }

    #[test]
    fn rotation_has_no_strain_rate() {
        // Rigid rotation: L antisymmetric, so D = 0 and |D| = 0 exactly.
        let l = Matrix3::new(0.0, -2.0, 1.0, 2.0, 0.0, -3.0, -1.0, 3.0, 0.0);
        let s = StrainRate::from_velocity_gradient(&l);
        assert_eq!(s.tensor, Matrix3::zeros());
        assert_eq!(s.norm, 0.0);
    }

    #[test]
    fn uniform_expansion() {
        // v = a x: L = a I, D = 2a I, |D| = sqrt(12 a^2 / 2) = sqrt(6) |a|,
        // tr D = 6a = 2 div v.
        let a = 0.5;
        let s = StrainRate::from_velocity_gradient(&(Matrix3::identity() * a));
        assert!((s.norm - 6f64.sqrt() * a).abs() < 1e-15);
        assert_eq!(s.trace, 6.0 * a);
    }
}
