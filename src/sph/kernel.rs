//! The smoothing-kernel trait shared by all SPH kernels (paper section 3.1).
//!
//! Implementations live in their own files ([`super::cubic_spline`],
//! [`super::lucy`]). Hot loops take the kernel as a generic type parameter
//! (`fn pass<K: Kernel>(k: &K, ..)`) so that every call is statically
//! dispatched and inlined.

use nalgebra::Vector3;

use super::error::ParamError;

/// Spatial dimension of a run. It only changes the kernel normalisation:
/// 2D runs keep all vectors in 3D with zero z components (as LAMMPS does).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dimension {
    /// One dimension (x only).
    One,
    /// Two dimensions (x, y; z components zero).
    Two,
    /// Three dimensions.
    Three,
}

impl Dimension {
    /// The dimension from its number (1, 2 or 3), as in a `dimension` command.
    pub fn from_number(d: u32) -> Result<Self, ParamError> {
        match d {
            1 => Ok(Self::One),
            2 => Ok(Self::Two),
            3 => Ok(Self::Three),
            _ => Err(ParamError::new(format!(
                "dimension must be 1, 2 or 3, got {d}"
            ))),
        }
    }

    /// The dimension as a number (1, 2 or 3).
    pub fn number(self) -> u32 {
        match self {
            Self::One => 1,
            Self::Two => 2,
            Self::Three => 3,
        }
    }
}

/// A radially symmetric SPH smoothing kernel `W(r)` with compact support.
///
/// `W` integrates to one over space of the kernel's [`Dimension`]. The
/// gradient convention used throughout `sph` is
/// `grad_a W_ab = dW/dr(r) * r_ab / r` with `r_ab = x_a - x_b`, so that
/// `grad_a W_ab` points from `a` towards `b` (`dW/dr <= 0`).
pub trait Kernel: Copy + Send + Sync {
    /// The smoothing length `h` used by formulas outside the kernel
    /// (artificial viscosity, `eps`, time step). Each kernel documents how
    /// it relates to the support radius.
    fn smoothing_length(&self) -> f64;

    /// Radius beyond which `W` and its derivative are exactly zero.
    fn support_radius(&self) -> f64;

    /// Kernel value `W(r)` for a distance `r >= 0`.
    fn w(&self, r: f64) -> f64;

    /// Radial derivative `dW/dr` at distance `r >= 0` (zero at `r = 0`).
    fn dw_dr(&self, r: f64) -> f64;

    /// Gradient `grad_a W_ab = dW/dr * r_ab / r` for `r_ab = x_a - x_b` and
    /// `r = |r_ab|` (passed in because the neighbour loop has it already).
    /// Zero at `r = 0`, where the derivative of a smooth radial kernel vanishes.
    #[inline]
    fn grad_w(&self, r_ab: &Vector3<f64>, r: f64) -> Vector3<f64> {
        if r > 0.0 {
            r_ab * (self.dw_dr(r) / r)
        } else {
            Vector3::zeros()
        }
    }
}

/// Lattice and quadrature helpers shared by the kernel tests.
#[cfg(test)]
pub(crate) mod test_support {
    use super::{Dimension, Kernel};
    use nalgebra::Vector3;

    /// Offsets `r_ab = centre - x_b` to all nodes `x_b = dx (i, j, k)` of a
    /// lattice within the kernel support of `centre`; components beyond the
    /// dimension are zero (the centre's are dropped).
    pub fn lattice_offsets<K: Kernel>(
        k: &K,
        dim: Dimension,
        dx: f64,
        centre: Vector3<f64>,
    ) -> Vec<Vector3<f64>> {
        let n = (k.support_radius() / dx).ceil() as i64 + 1;
        let mut centre = centre;
        for c in (dim.number() as usize)..3 {
            centre[c] = 0.0;
        }
        let span = |on: bool| if on { -n..=n } else { 0..=0 };
        let mut out = Vec::new();
        for i in -n..=n {
            for j in span(dim != Dimension::One) {
                for l in span(dim == Dimension::Three) {
                    let r_ab = centre - Vector3::new(i as f64, j as f64, l as f64) * dx;
                    if r_ab.norm() < k.support_radius() {
                        out.push(r_ab);
                    }
                }
            }
        }
        out
    }

    /// `sum_b (m_b/rho_b) W_ab = dx^d sum_b W_ab` over lattice nodes.
    pub fn lattice_sum_w<K: Kernel>(k: &K, dim: Dimension, dx: f64, centre: Vector3<f64>) -> f64 {
        let vol = dx.powi(dim.number() as i32);
        lattice_offsets(k, dim, dx, centre)
            .iter()
            .map(|r| vol * k.w(r.norm()))
            .sum()
    }

    /// Integral of `W` over space by composite Simpson in `r` with the
    /// surface factor of the dimension (2 r^0, 2 pi r, 4 pi r^2).
    pub fn radial_integral<K: Kernel>(k: &K, dim: Dimension) -> f64 {
        let n = 20_000;
        let dr = k.support_radius() / n as f64;
        let shell = |r: f64| match dim {
            Dimension::One => 2.0,
            Dimension::Two => 2.0 * std::f64::consts::PI * r,
            Dimension::Three => 4.0 * std::f64::consts::PI * r * r,
        };
        let f = |i: usize| {
            let r = i as f64 * dr;
            shell(r) * k.w(r)
        };
        let inner: f64 = (1..n)
            .map(|i| if i % 2 == 1 { 4.0 * f(i) } else { 2.0 * f(i) })
            .sum();
        (f(0) + inner + f(n)) * dr / 3.0
    }

    /// Largest relative gap between `dW/dr` and a central finite difference
    /// of `W`, over a grid of radii avoiding the exact knots.
    pub fn max_fd_error<K: Kernel>(k: &K) -> f64 {
        let step = 1e-6 * k.support_radius();
        let scale = (1..1000)
            .map(|i| k.dw_dr(i as f64 * k.support_radius() / 1000.0).abs())
            .fold(0.0, f64::max);
        (1..997)
            .map(|i| {
                let r = (i as f64 + 0.37) * k.support_radius() / 1000.0;
                let fd = (k.w(r + step) - k.w(r - step)) / (2.0 * step);
                (fd - k.dw_dr(r)).abs() / scale
            })
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dimension_round_trip() {
        for d in 1..=3 {
            assert_eq!(Dimension::from_number(d).map(Dimension::number), Ok(d));
        }
        assert!(Dimension::from_number(0).is_err());
        assert!(Dimension::from_number(4).is_err());
    }
}
