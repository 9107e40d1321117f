//! Axis of a cylinder or cone, and the meridian coordinates (axial position,
//! distance from the axis) that both styles work in.

use nalgebra::Vector3;

/// A coordinate axis (LAMMPS `dim` argument of `cylinder` and `cone`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// Along x; `c1, c2` are y, z.
    X,
    /// Along y; `c1, c2` are x, z.
    Y,
    /// Along z; `c1, c2` are x, y.
    Z,
}

impl Axis {
    /// Index of the axis (0, 1, 2).
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// Indices of the two other dimensions, in LAMMPS's `c1, c2` order.
    pub fn others(self) -> (usize, usize) {
        match self {
            Axis::X => (1, 2),
            Axis::Y => (0, 2),
            Axis::Z => (0, 1),
        }
    }

    /// The point on the axis at axial coordinate `a`, given `c1, c2`.
    pub(super) fn point(self, c1: f64, c2: f64, a: f64) -> Vector3<f64> {
        let (i1, i2) = self.others();
        let mut p = Vector3::zeros();
        p[self.index()] = a;
        p[i1] = c1;
        p[i2] = c2;
        p
    }
}

/// A point in the meridian half-plane of an axis through `(c1, c2)`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Meridian {
    /// Coordinate along the axis.
    pub axial: f64,
    /// Distance from the axis.
    pub rho: f64,
    /// Unit vector from the axis towards the point (`c1` direction when the
    /// point is on the axis).
    pub radial: Vector3<f64>,
    /// Unit vector along the axis.
    pub along: Vector3<f64>,
}

impl Meridian {
    /// Meridian coordinates of `x` about the axis `axis` through `(c1, c2)`.
    pub fn of(axis: Axis, c1: f64, c2: f64, x: &Vector3<f64>) -> Self {
        let (i1, i2) = axis.others();
        let mut offset = Vector3::zeros();
        offset[i1] = x[i1] - c1;
        offset[i2] = x[i2] - c2;
        let rho = offset.norm();
        let radial = if rho > 0.0 {
            offset / rho
        } else {
            let mut e = Vector3::zeros();
            e[i1] = 1.0;
            e
        };
        let mut along = Vector3::zeros();
        along[axis.index()] = 1.0;
        Meridian {
            axial: x[axis.index()],
            rho,
            radial,
            along,
        }
    }

    /// The 3D vector with radial component `r` and axial component `a`.
    pub fn vector(&self, r: f64, a: f64) -> Vector3<f64> {
        self.radial * r + self.along * a
    }
}
