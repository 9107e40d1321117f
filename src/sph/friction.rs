//! The rate- and dilatancy-dependent friction law, Eqs. 9-11.

use super::error::{require_non_negative, require_positive, ParamError};

/// Default dilatancy decay rate `eta` (1/s), section 2.2.
pub const DEFAULT_ETA: f64 = 0.35;

/// Eq. 9, steady-state friction `mu_ss = mu_s + (mu_p - mu_s)/(D*/|D| + 1)`.
///
/// Evaluated as printed, which has the right IEEE limits with no branch:
/// `|D| = 0` gives `D*/0 = inf` and `mu_s`; `|D| = inf` gives `mu_p`.
/// `d_star = None` is the rate-independent law `mu_ss = mu_s` (a "–" in the
/// paper's tables).
#[inline]
pub fn steady_friction(mu_s: f64, mu_p: f64, d_star: Option<f64>, norm_d: f64) -> f64 {
    match d_star {
        Some(d_star) => mu_s + (mu_p - mu_s) / (d_star / norm_d + 1.0),
        None => mu_s,
    }
}

/// Eq. 10, dilatancy `beta = (tr(D)/2 / |D|) (|D|/eta) exp(1 - |D|/eta)`,
/// clamped to `0 <= beta <= mu_ss` (section 2.2).
///
/// The two `|D|` cancel, so it is evaluated as
/// `tr(D)/(2 eta) exp(1 - |D|/eta)`, which is finite at `|D| = 0` (there
/// `D = 0`, so `tr(D) = 0` and `beta = 0`: `|tr D| <= sqrt(6) |D|` makes
/// this the limit along every path). A NaN argument yields 0.
#[inline]
pub fn dilatancy(tr_d: f64, norm_d: f64, eta: f64, mu_ss: f64) -> f64 {
    let beta = 0.5 * tr_d / eta * (1.0 - norm_d / eta).exp();
    beta.max(0.0).min(mu_ss)
}

/// The friction law of a material (or of a wall): Eq. 11,
/// `mu = mu_ss + beta` with dilatancy, `mu = mu_ss` without.
///
/// The paper's tables call `mu_s` "mu_l" and `mu_p` "mu_h".
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionLaw {
    mu_s: f64,
    mu_p: f64,
    d_star: Option<f64>,
    eta: f64,
    dilatancy: bool,
}

impl FrictionLaw {
    /// A friction law. `mu_s`, `mu_p >= 0`; `d_star` (1/s) `> 0` when given;
    /// without `d_star` the law is rate independent and `mu_p` must equal
    /// `mu_s` (otherwise `mu_p` would be silently ignored); `eta > 0` (1/s).
    pub fn new(
        mu_s: f64,
        mu_p: f64,
        d_star: Option<f64>,
        eta: f64,
        dilatancy: bool,
    ) -> Result<Self, ParamError> {
        let mu_s = require_non_negative("friction mu_s", mu_s)?;
        let mu_p = require_non_negative("friction mu_p", mu_p)?;
        let d_star = match d_star {
            Some(d) => Some(require_positive("friction D*", d)?),
            None if mu_p != mu_s => {
                return Err(ParamError::new(format!(
                    "friction mu_p = {mu_p} differs from mu_s = {mu_s} but no D* is given; \
                     a rate-independent law has a single coefficient"
                )))
            }
            None => None,
        };
        let eta = require_positive("dilatancy eta", eta)?;
        Ok(Self {
            mu_s,
            mu_p,
            d_star,
            eta,
            dilatancy,
        })
    }

    /// A constant friction coefficient (rate independent, no dilatancy).
    pub fn constant(mu: f64) -> Result<Self, ParamError> {
        Self::new(mu, mu, None, DEFAULT_ETA, false)
    }

    /// Static (low-rate) friction `mu_s`.
    pub fn mu_s(&self) -> f64 {
        self.mu_s
    }

    /// Peak (high-rate) friction `mu_p`.
    pub fn mu_p(&self) -> f64 {
        self.mu_p
    }

    /// Rate-strengthening scale `D*` (1/s), `None` when rate independent.
    pub fn d_star(&self) -> Option<f64> {
        self.d_star
    }

    /// Dilatancy decay rate `eta` (1/s).
    pub fn eta(&self) -> f64 {
        self.eta
    }

    /// Whether `beta` is added (Eq. 11).
    pub fn dilatancy_enabled(&self) -> bool {
        self.dilatancy
    }

    /// Eq. 9 at strain-rate norm `|D|`.
    #[inline]
    pub fn mu_ss(&self, norm_d: f64) -> f64 {
        steady_friction(self.mu_s, self.mu_p, self.d_star, norm_d)
    }

    /// Eq. 10 (clamped) at `tr(D)`, `|D|`; computed whether or not the
    /// dilatancy switch is on.
    #[inline]
    pub fn beta(&self, tr_d: f64, norm_d: f64) -> f64 {
        dilatancy(tr_d, norm_d, self.eta, self.mu_ss(norm_d))
    }

    /// `(mu, beta)`: Eq. 11 and the clamped Eq. 10 from one evaluation of
    /// Eqs. 9 and 10 (the same numbers as [`FrictionLaw::mu`] and
    /// [`FrictionLaw::beta`]).
    #[inline]
    pub fn mu_and_beta(&self, tr_d: f64, norm_d: f64) -> (f64, f64) {
        let mu_ss = self.mu_ss(norm_d);
        let beta = dilatancy(tr_d, norm_d, self.eta, mu_ss);
        (if self.dilatancy { mu_ss + beta } else { mu_ss }, beta)
    }

    /// Eq. 11: `mu_ss + beta` if dilatancy is on, else `mu_ss`.
    #[inline]
    pub fn mu(&self, tr_d: f64, norm_d: f64) -> f64 {
        let mu_ss = self.mu_ss(norm_d);
        if self.dilatancy {
            mu_ss + dilatancy(tr_d, norm_d, self.eta, mu_ss)
        } else {
            mu_ss
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ex1(dilatancy: bool) -> FrictionLaw {
        // Example 1: mu_s = 0.268, mu_p = 0.557, D* = 15 1/s.
        FrictionLaw::new(0.268, 0.557, Some(15.0), DEFAULT_ETA, dilatancy).unwrap()
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(FrictionLaw::new(-0.1, 0.5, Some(1.0), 0.35, false).is_err());
        assert!(FrictionLaw::new(0.3, 0.5, Some(0.0), 0.35, false).is_err());
        assert!(FrictionLaw::new(0.3, 0.5, None, 0.35, false).is_err());
        assert!(FrictionLaw::new(0.3, 0.3, None, 0.0, true).is_err());
        assert!(FrictionLaw::constant(0.335).is_ok());
    }

    #[test]
    fn mu_ss_limits_and_midpoint() {
        // |D| = 0 -> mu_s exactly; |D| = inf -> mu_p exactly; |D| = D* ->
        // (mu_s + mu_p)/2 (one rounding); |D| = 1e6 D* -> mu_p - 1e-6 (mu_p - mu_s).
        let f = ex1(false);
        assert_eq!(f.mu_ss(0.0), 0.268);
        assert_eq!(f.mu_ss(f64::INFINITY), 0.557);
        assert!((f.mu_ss(15.0) - 0.4125).abs() < 1e-15);
        let far = f.mu_ss(15e6);
        assert!((far - (0.557 - 0.289e-6)).abs() < 1e-12);
        assert!(!f.mu_ss(1e-300).is_nan());
    }

    #[test]
    fn rate_independent_law_is_constant() {
        let f = FrictionLaw::constant(0.74).unwrap();
        for d in [0.0, 1e-3, 1.0, 1e6, f64::INFINITY] {
            assert_eq!(f.mu_ss(d), 0.74);
            assert_eq!(f.mu(0.5, d), 0.74);
        }
    }

    #[test]
    fn beta_value_and_clamps() {
        let f = ex1(true);
        // Unclamped hand value: tr D = 0.1, |D| = eta = 0.35:
        // beta = 0.05/0.35 * e^0 = 0.142857..., below mu_ss(0.35) = 0.27459.
        assert!((f.beta(0.1, 0.35) - 0.05 / 0.35).abs() < 1e-15);
        // Compaction (tr D < 0) is clamped to 0.
        assert_eq!(f.beta(-0.1, 0.35), 0.0);
        // Strong dilation is clamped to mu_ss: tr D = 2, |D| = 0.35 gives
        // 2.857 > mu_ss.
        assert_eq!(f.beta(2.0, 0.35), f.mu_ss(0.35));
        // |D| = 0 (hence D = 0): no NaN, zero.
        assert_eq!(f.beta(0.0, 0.0), 0.0);
        // NaN input falls to the lower clamp instead of spreading.
        assert_eq!(f.beta(f64::NAN, 0.35), 0.0);
        // Fast flow: the exp(1 - |D|/eta) factor kills beta.
        assert!(f.beta(10.0, 100.0) < 1e-120);
    }

    #[test]
    fn mu_and_beta_agree_with_separate_calls() {
        for law in [ex1(true), ex1(false)] {
            for (tr, d) in [(0.1, 0.35), (-0.2, 3.0), (0.0, 0.0), (2.0, 0.35)] {
                assert_eq!(law.mu_and_beta(tr, d), (law.mu(tr, d), law.beta(tr, d)));
            }
        }
    }

    #[test]
    fn eq11_switch() {
        // mu = mu_ss + beta with dilatancy, mu_ss without.
        let (on, off) = (ex1(true), ex1(false));
        let (tr, d) = (0.1, 0.35);
        assert_eq!(off.mu(tr, d), off.mu_ss(d));
        assert!((on.mu(tr, d) - (on.mu_ss(d) + 0.05 / 0.35)).abs() < 1e-15);
        // At steady state (tr D = 0) both agree.
        assert_eq!(on.mu(0.0, d), off.mu(0.0, d));
    }
}
