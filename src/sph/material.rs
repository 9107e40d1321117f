//! A granular material: EOS, friction law, cohesion and regulariser bundled
//! so that a particle's pressure, friction and stress (Eqs. 2, 4, 11) come
//! from one call.

use nalgebra::Matrix3;

use super::eos::GranularEos;
use super::error::{require_non_negative, ParamError};
use super::friction::FrictionLaw;
use super::strain::StrainRate;
use super::stress::granular_stress;

/// Constitutive parameters of a granular material (or of a wall, see
/// [`Material::for_wall`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    eos: GranularEos,
    friction: FrictionLaw,
    cohesion: f64,
    eps: f64,
}

/// What [`Material::evaluate`] gives for one particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaterialState {
    /// Pressure, Eq. 4 (Pa).
    pub pressure: f64,
    /// Friction coefficient, Eq. 11 (or the wall law).
    pub mu: f64,
    /// Cauchy stress, Eq. 2 with `|D| + eps` (Pa).
    pub stress: Matrix3<f64>,
    /// Sound speed with the floor at `rho0` (m/s).
    pub sound_speed: f64,
}

impl Material {
    /// A material with cohesion `c >= 0` (Pa) and regulariser `eps >= 0`
    /// (1/s; default [`super::stress::default_epsilon`]).
    pub fn new(
        eos: GranularEos,
        friction: FrictionLaw,
        cohesion: f64,
        eps: f64,
    ) -> Result<Self, ParamError> {
        Ok(Self {
            eos,
            friction,
            cohesion: require_non_negative("cohesion c", cohesion)?,
            eps: require_non_negative("stress regulariser eps", eps)?,
        })
    }

    /// The material that wall particles present to the interior (section
    /// 3.4): the interior EOS with `rho0` scaled by `rho0_factor` (about
    /// [`super::eos::DEFAULT_WALL_RHO0_FACTOR`]), the wall friction law
    /// `mu_b` in place of Eq. 11, the same cohesion and `eps`.
    pub fn for_wall(
        interior: &Material,
        wall_friction: FrictionLaw,
        rho0_factor: f64,
    ) -> Result<Self, ParamError> {
        Self::new(
            interior.eos.with_rho0_scaled(rho0_factor)?,
            wall_friction,
            interior.cohesion,
            interior.eps,
        )
    }

    /// The equation of state.
    pub fn eos(&self) -> &GranularEos {
        &self.eos
    }

    /// The friction law.
    pub fn friction(&self) -> &FrictionLaw {
        &self.friction
    }

    /// Cohesion `c` (Pa).
    pub fn cohesion(&self) -> f64 {
        self.cohesion
    }

    /// Regulariser `eps` added to `|D|` (1/s).
    pub fn eps(&self) -> f64 {
        self.eps
    }

    /// Pressure (Eq. 4) from `rho`, friction (Eq. 11) from the strain rate,
    /// and the stress of Eq. 2.
    #[inline]
    pub fn evaluate(&self, rho: f64, strain: &StrainRate) -> MaterialState {
        let pressure = self.eos.pressure(rho);
        let mu = self.friction.mu(strain.trace, strain.norm);
        MaterialState {
            pressure,
            mu,
            stress: granular_stress(
                pressure,
                mu,
                self.cohesion,
                &strain.tensor,
                strain.norm,
                self.eps,
            ),
            sound_speed: self.eos.sound_speed(rho),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::eos::DEFAULT_WALL_RHO0_FACTOR;
    use crate::sph::friction::DEFAULT_ETA;

    fn ex1() -> Material {
        let eos = GranularEos::new(1e5, 1550.0, 1.5).unwrap();
        let f = FrictionLaw::new(0.268, 0.557, Some(15.0), DEFAULT_ETA, true).unwrap();
        Material::new(eos, f, 0.0, 1.44e-6).unwrap()
    }

    #[test]
    fn rejects_negative_cohesion_or_eps() {
        let m = ex1();
        assert!(Material::new(*m.eos(), *m.friction(), -1.0, 1e-6).is_err());
        assert!(Material::new(*m.eos(), *m.friction(), 0.0, f64::NAN).is_err());
    }

    #[test]
    fn evaluate_simple_shear() {
        // rho = 1.21^(2/3) rho0 gives p = 21000 Pa; shear rate 15 1/s gives
        // mu = mu_ss(D*) = 0.4125 (tr D = 0, so beta = 0) and
        // sigma_xz = mu p * 15/(15 + eps).
        let m = ex1();
        let rho = 1550.0 * 1.21f64.powf(2.0 / 3.0);
        let mut l = Matrix3::zeros();
        l[(0, 2)] = 15.0;
        let s = m.evaluate(rho, &StrainRate::from_velocity_gradient(&l));
        assert!((s.pressure - 21000.0).abs() < 1e-8);
        assert!((s.mu - 0.4125).abs() < 1e-15);
        let tau = 0.4125 * s.pressure * 15.0 / (15.0 + 1.44e-6);
        assert!((s.stress[(0, 2)] - tau).abs() < 1e-12 * tau);
        assert_eq!(s.stress[(1, 1)], -s.pressure);
        assert!((s.sound_speed - m.eos().sound_speed(rho)).abs() == 0.0);
    }

    #[test]
    fn wall_material() {
        // Same kappa, gamma, c, eps; rho0 1 % lower; wall friction law.
        let m = ex1();
        let w = Material::for_wall(
            &m,
            FrictionLaw::constant(0.18).unwrap(),
            DEFAULT_WALL_RHO0_FACTOR,
        )
        .unwrap();
        assert!((w.eos().rho0() - 1534.5).abs() < 1e-9);
        assert_eq!(w.friction().mu_s(), 0.18);
        assert_eq!((w.cohesion(), w.eps()), (m.cohesion(), m.eps()));
    }
}
