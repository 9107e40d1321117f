//! Monaghan artificial viscosity, Eq. 17.

use nalgebra::Vector3;

use super::error::{require_non_negative, require_positive, ParamError};

/// Default `alpha` of Eq. 17 (section 3.3).
pub const DEFAULT_ALPHA: f64 = 0.004;

/// `0.01 h^2` added to `r^2` in Eq. 17 so that close pairs stay finite.
pub const PAIR_REGULARISER: f64 = 0.01;

/// Eq. 17 with the usual practice: `Pi_ab = -alpha h cbar rhobar^-1
/// (v_ab . r_ab)/(r^2 + 0.01 h^2)` for approaching pairs (`v_ab . r_ab < 0`),
/// zero otherwise; `v_ab = v_a - v_b`, `r_ab = x_a - x_b`, bars are
/// arithmetic means. So `Pi_ab >= 0`: it acts as an extra pressure and enters
/// Eq. 15 as `- Pi_ab I` ([`super::momentum::momentum_pair_term`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArtificialViscosity {
    alpha: f64,
    h: f64,
}

impl ArtificialViscosity {
    /// Viscosity with `alpha >= 0` and smoothing length `h > 0`.
    pub fn new(alpha: f64, h: f64) -> Result<Self, ParamError> {
        Ok(Self {
            alpha: require_non_negative("artificial viscosity alpha", alpha)?,
            h: require_positive("artificial viscosity h", h)?,
        })
    }

    /// The viscosity of a pair of types with coefficients `alpha_a`,
    /// `alpha_b`: their mean, `0.5 (alpha_a + alpha_b)` (symmetric, so
    /// `Pi_ab = Pi_ba`). Unchecked: for coefficients already validated by
    /// [`ArtificialViscosity::new`].
    #[inline(always)]
    pub fn from_mean_alpha(alpha_a: f64, alpha_b: f64, h: f64) -> Self {
        Self {
            alpha: 0.5 * (alpha_a + alpha_b),
            h,
        }
    }

    /// The coefficient `alpha`.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// `Pi_ab` of Eq. 17 (units of `p/rho^2`), symmetric in `a` and `b`.
    #[inline]
    pub fn pi_ab(
        &self,
        c_a: f64,
        c_b: f64,
        rho_a: f64,
        rho_b: f64,
        v_ab: &Vector3<f64>,
        r_ab: &Vector3<f64>,
    ) -> f64 {
        let vr = v_ab.dot(r_ab);
        if vr >= 0.0 {
            return 0.0;
        }
        let cbar = 0.5 * (c_a + c_b);
        let rhobar = 0.5 * (rho_a + rho_b);
        let r2 = r_ab.norm_squared() + PAIR_REGULARISER * self.h * self.h;
        -self.alpha * self.h * cbar * vr / (rhobar * r2)
    }

    /// [`ArtificialViscosity::pi_ab`] for the neighbour loop, from
    /// `vr = v_ab . r_ab` and `r2 = |r_ab|^2` (which the loop has already)
    /// and without a branch, as the sign of `vr` is unpredictable: the
    /// quotient is always formed (its denominator is positive) and `0.0`
    /// selected instead for receding or sliding pairs. The same number as
    /// `pi_ab` in every case (a NaN `vr` included).
    #[inline(always)]
    pub fn pi_branchless(
        &self,
        c_a: f64,
        c_b: f64,
        rho_a: f64,
        rho_b: f64,
        vr: f64,
        r2: f64,
    ) -> f64 {
        let cbar = 0.5 * (c_a + c_b);
        let rhobar = 0.5 * (rho_a + rho_b);
        let r2 = r2 + PAIR_REGULARISER * self.h * self.h;
        let q = -self.alpha * self.h * cbar * vr / (rhobar * r2);
        // q * 1 + 0 = q; q * 0 + 0 = +0.0 (q < 0 would give -0.0 alone).
        // A multiplication, not a select: a select would be compiled into a
        // branch around the division, mispredicted for half of the pairs.
        q * f64::from(u8::from(vr < 0.0 || vr.is_nan())) + 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_parameters() {
        assert!(ArtificialViscosity::new(-0.1, 0.01).is_err());
        assert!(ArtificialViscosity::new(0.004, 0.0).is_err());
    }

    #[test]
    fn approaching_pair_value() {
        // Hand value: alpha 0.004, h 0.012, c 10 and 12 (cbar 11), rho 1500
        // and 1600 (rhobar 1550), r_ab = (0.01, 0, 0), v_ab = (-1, 0, 0):
        // Pi = 0.004 * 0.012 * 11 * 0.01 / (1550 * (1e-4 + 1.44e-6)).
        let av = ArtificialViscosity::new(DEFAULT_ALPHA, 0.012).unwrap();
        let r = Vector3::new(0.01, 0.0, 0.0);
        let v = Vector3::new(-1.0, 0.0, 0.0);
        let pi = av.pi_ab(10.0, 12.0, 1500.0, 1600.0, &v, &r);
        let expect = 0.004 * 0.012 * 11.0 * 0.01 / (1550.0 * (1e-4 + 1.44e-6));
        assert!((pi - expect).abs() < 1e-14 * expect);
        assert!(pi > 0.0);
        // Symmetric: swapping a and b flips both v_ab and r_ab.
        assert_eq!(av.pi_ab(12.0, 10.0, 1600.0, 1500.0, &-v, &-r), pi);
    }

    #[test]
    fn zero_for_receding_or_sliding_pairs() {
        let av = ArtificialViscosity::new(DEFAULT_ALPHA, 0.012).unwrap();
        let r = Vector3::new(0.01, 0.0, 0.0);
        assert_eq!(
            av.pi_ab(10.0, 10.0, 1550.0, 1550.0, &Vector3::new(1.0, 0.0, 0.0), &r),
            0.0
        );
        assert_eq!(
            av.pi_ab(10.0, 10.0, 1550.0, 1550.0, &Vector3::new(0.0, 3.0, 0.0), &r),
            0.0
        );
    }

    #[test]
    fn branchless_form_is_the_same_numbers() {
        // Same operations for approaching pairs (bit for bit); zero (of
        // either sign) for receding or sliding ones; symmetric under the
        // mean of two alphas.
        let av = ArtificialViscosity::new(DEFAULT_ALPHA, 0.012).unwrap();
        let r = Vector3::new(0.01, -0.002, 0.003);
        for v in [
            Vector3::new(-1.0, 0.2, 0.1),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 3.0, 2.0),
        ] {
            let full = av.pi_ab(10.0, 12.0, 1500.0, 1600.0, &v, &r);
            let fast = av.pi_branchless(10.0, 12.0, 1500.0, 1600.0, v.dot(&r), r.norm_squared());
            assert_eq!(fast.to_bits(), full.to_bits());
        }
        let ab = ArtificialViscosity::from_mean_alpha(0.004, 0.01, 0.012);
        let ba = ArtificialViscosity::from_mean_alpha(0.01, 0.004, 0.012);
        assert_eq!(ab, ba);
        assert_eq!(
            ab,
            ArtificialViscosity::new(0.5 * (0.004 + 0.01), 0.012).unwrap()
        );
    }

    #[test]
    fn finite_at_zero_separation() {
        // r = 0 with any v gives v . r = 0, hence zero; the 0.01 h^2 term
        // keeps nearly coincident approaching pairs finite.
        let av = ArtificialViscosity::new(DEFAULT_ALPHA, 0.012).unwrap();
        let tiny = Vector3::new(1e-12, 0.0, 0.0);
        let pi = av.pi_ab(
            10.0,
            10.0,
            1550.0,
            1550.0,
            &Vector3::new(-1.0, 0.0, 0.0),
            &tiny,
        );
        assert!(pi.is_finite() && pi > 0.0);
    }
}
