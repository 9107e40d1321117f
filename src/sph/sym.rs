//! Symmetric 3x3 tensors as six components, for the hot neighbour loops.
//!
//! The stress of Eq. 2 and the strain rate `D = L + L^T` are symmetric, so
//! the pair terms of Eq. 15 only need the upper triangle: six loads and six
//! additions per pair instead of nine, and no `Matrix3` temporaries.

use nalgebra::{Matrix3, Vector3};

/// A symmetric tensor `T` by its upper triangle.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sym3 {
    /// `T_xx`.
    pub xx: f64,
    /// `T_yy`.
    pub yy: f64,
    /// `T_zz`.
    pub zz: f64,
    /// `T_xy = T_yx`.
    pub xy: f64,
    /// `T_xz = T_zx`.
    pub xz: f64,
    /// `T_yz = T_zy`.
    pub yz: f64,
}

impl Sym3 {
    /// The upper triangle of `m` (the lower one is ignored: `m` is taken to
    /// be symmetric).
    #[inline(always)]
    pub fn from_upper(m: &Matrix3<f64>) -> Self {
        Self {
            xx: m[(0, 0)],
            yy: m[(1, 1)],
            zz: m[(2, 2)],
            xy: m[(0, 1)],
            xz: m[(0, 2)],
            yz: m[(1, 2)],
        }
    }

    /// The full matrix.
    #[inline]
    pub fn to_matrix(&self) -> Matrix3<f64> {
        Matrix3::new(
            self.xx, self.xy, self.xz, self.xy, self.yy, self.yz, self.xz, self.yz, self.zz,
        )
    }

    /// `s T`, component by component.
    #[inline(always)]
    pub fn scale(&self, s: f64) -> Self {
        Self {
            xx: self.xx * s,
            yy: self.yy * s,
            zz: self.zz * s,
            xy: self.xy * s,
            xz: self.xz * s,
            yz: self.yz * s,
        }
    }

    /// `T / s`, component by component (six divisions: the same numbers as
    /// `Matrix3 / s`).
    #[inline(always)]
    pub fn div(&self, s: f64) -> Self {
        Self {
            xx: self.xx / s,
            yy: self.yy / s,
            zz: self.zz / s,
            xy: self.xy / s,
            xz: self.xz / s,
            yz: self.yz / s,
        }
    }

    /// `T + U`, component by component (so `T + U == U + T` exactly).
    #[inline(always)]
    pub fn add(&self, u: &Self) -> Self {
        Self {
            xx: self.xx + u.xx,
            yy: self.yy + u.yy,
            zz: self.zz + u.zz,
            xy: self.xy + u.xy,
            xz: self.xz + u.xz,
            yz: self.yz + u.yz,
        }
    }

    /// `a T + b U`, component by component.
    #[inline(always)]
    pub fn blend(&self, a: f64, u: &Self, b: f64) -> Self {
        Self {
            xx: self.xx * a + u.xx * b,
            yy: self.yy * a + u.yy * b,
            zz: self.zz * a + u.zz * b,
            xy: self.xy * a + u.xy * b,
            xz: self.xz * a + u.xz * b,
            yz: self.yz * a + u.yz * b,
        }
    }

    /// `(T - d I) . g`, i.e. `(T g)_i - d g_i` with `(T g)_i = T_ix g_x +
    /// T_iy g_y + T_iz g_z` (summed in that order). Linear in `g`, so
    /// `(T - d I) . (-g) == -((T - d I) . g)` exactly.
    #[inline(always)]
    pub fn shifted_dot(&self, d: f64, g: &Vector3<f64>) -> Vector3<f64> {
        let (xx, yy, zz) = (self.xx - d, self.yy - d, self.zz - d);
        Vector3::new(
            xx * g.x + self.xy * g.y + self.xz * g.z,
            self.xy * g.x + yy * g.y + self.yz * g.z,
            self.xz * g.x + self.yz * g.y + zz * g.z,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Matrix3<f64> {
        let m = Matrix3::new(0.3, -1.2, 0.7, 2.0, -0.1, 0.4, -0.9, 1.5, 0.2);
        m + m.transpose()
    }

    #[test]
    fn round_trip_and_product_match_matrix3() {
        // Same products in the same order as nalgebra's T * g for the
        // symmetric part: equal to 1 ulp of the terms.
        let m = sample();
        let s = Sym3::from_upper(&m);
        assert_eq!(s.to_matrix(), m);
        let g = Vector3::new(0.25, -3.0, 1.5);
        let full = (m - Matrix3::from_diagonal_element(0.7)) * g;
        let sym = s.shifted_dot(0.7, &g);
        assert!((full - sym).norm() <= 1e-15 * m.norm() * g.norm());
        assert_eq!(s.shifted_dot(0.7, &-g), -sym);
        assert_eq!(s.add(&s.scale(2.0)).to_matrix(), m * 3.0);
        assert_eq!(s.div(1550.0 * 1550.0).to_matrix(), m / (1550.0 * 1550.0));
        assert_eq!(s.blend(0.5, &s, 0.5), s);
    }
}
