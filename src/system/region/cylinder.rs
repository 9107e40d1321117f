//! Style `cylinder`: `dim c1 c2 radius lo hi`, an axis-aligned circular
//! cylinder whose end caps `lo`, `hi` may be infinite.

use super::axis::{Axis, Meridian};
use super::{require_finite, require_ordered, Bounds, Shape, SurfaceHit};
use nalgebra::Vector3;

/// An axis-aligned circular cylinder.
#[derive(Debug, Clone, PartialEq)]
pub struct Cylinder {
    axis: Axis,
    c1: f64,
    c2: f64,
    radius: f64,
    lo: f64,
    hi: f64,
}

impl Cylinder {
    /// The cylinder of `radius > 0` around the `axis` line through `(c1, c2)`
    /// (the other two coordinates in x, y, z order), from `lo` to `hi` along
    /// the axis (`lo < hi`, either may be infinite).
    pub fn new(
        axis: Axis,
        c1: f64,
        c2: f64,
        radius: f64,
        lo: f64,
        hi: f64,
    ) -> Result<Self, String> {
        require_finite("cylinder", &["c1", "c2", "radius"], &[c1, c2, radius])?;
        if radius <= 0.0 {
            return Err(format!("region cylinder: radius must be > 0, got {radius}"));
        }
        require_ordered("cylinder", "", lo, hi)?;
        Ok(Cylinder {
            axis,
            c1,
            c2,
            radius,
            lo,
            hi,
        })
    }
}

impl Shape for Cylinder {
    fn inside(&self, x: &Vector3<f64>) -> bool {
        let m = Meridian::of(self.axis, self.c1, self.c2, x);
        m.rho <= self.radius && m.axial >= self.lo && m.axial <= self.hi
    }

    fn extent(&self) -> Option<Bounds> {
        let r = self.radius;
        let lo = self.axis.point(self.c1 - r, self.c2 - r, self.lo);
        let hi = self.axis.point(self.c1 + r, self.c2 + r, self.hi);
        Some((lo, hi))
    }

    fn surface(&self, x: &Vector3<f64>) -> Option<SurfaceHit> {
        let m = Meridian::of(self.axis, self.c1, self.c2, x);
        if self.inside(x) {
            // Nearest of the side wall and the finite end caps.
            let candidates = [
                (self.radius - m.rho, m.vector(1.0, 0.0)),
                (m.axial - self.lo, m.vector(0.0, -1.0)),
                (self.hi - m.axial, m.vector(0.0, 1.0)),
            ];
            candidates
                .into_iter()
                .filter(|(d, _)| d.is_finite())
                .min_by(|a, b| a.0.total_cmp(&b.0))
        } else {
            // Nearest point of the meridian rectangle [0, R] x [lo, hi].
            let dr = m.rho - m.rho.min(self.radius);
            let da = m.axial - m.axial.clamp(self.lo, self.hi);
            let distance = dr.hypot(da);
            (distance > 0.0).then(|| (distance, m.vector(dr / distance, da / distance)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    /// LAMMPS doc example: `cylinder y 2 3 5 -5.0 EDGE` with EDGE = 10:
    /// axis along y at x = 2, z = 3.
    fn cylinder() -> Cylinder {
        Cylinder::new(Axis::Y, 2.0, 3.0, 5.0, -5.0, 10.0).unwrap()
    }

    #[test]
    fn validation() {
        assert!(Cylinder::new(Axis::Z, 0.0, 0.0, 0.0, 0.0, 1.0).is_err());
        assert!(Cylinder::new(Axis::Z, 0.0, 0.0, 1.0, 2.0, 1.0).is_err());
        assert!(Cylinder::new(Axis::Z, f64::NAN, 0.0, 1.0, 0.0, 1.0).is_err());
        assert!(Cylinder::new(Axis::Z, 0.0, 0.0, 1.0, f64::NEG_INFINITY, f64::INFINITY).is_ok());
    }

    #[test]
    fn contains_hand_picked_points() {
        let c = cylinder();
        assert!(c.inside(&v(2.0, 0.0, 3.0))); // on the axis
        assert!(c.inside(&v(5.0, 9.0, 7.0))); // rho = 5, on the side wall
        assert!(!c.inside(&v(5.0, 9.0, 7.1))); // rho > 5
        assert!(!c.inside(&v(2.0, 10.5, 3.0))); // beyond the upper cap
        assert!(c.inside(&v(2.0, -5.0, 3.0))); // on the lower cap
        let (lo, hi) = c.extent().unwrap();
        assert_eq!((lo, hi), (v(-3.0, -5.0, -2.0), v(7.0, 10.0, 8.0)));
    }

    #[test]
    fn surface_distances_and_normals() {
        let c = cylinder();
        // Inside, 1 from the side wall (rho = 4 along +x): radial normal.
        assert_eq!(
            c.surface(&v(6.0, 2.0, 3.0)).unwrap(),
            (1.0, v(1.0, 0.0, 0.0))
        );
        // Inside, 0.5 from the upper cap: +y.
        assert_eq!(
            c.surface(&v(2.0, 9.5, 3.0)).unwrap(),
            (0.5, v(0.0, 1.0, 0.0))
        );
        // Outside the side wall at rho = 10 along -z: 5 away, normal -z.
        assert_eq!(
            c.surface(&v(2.0, 0.0, -7.0)).unwrap(),
            (5.0, v(0.0, 0.0, -1.0))
        );
        // Outside beyond the rim: 3 radially, 4 axially below lo -> 5.
        let (d, n) = c.surface(&v(10.0, -9.0, 3.0)).unwrap();
        assert_eq!(d, 5.0);
        assert_eq!(n, v(0.6, -0.8, 0.0));
    }

    #[test]
    fn infinite_pipe_has_only_the_wall() {
        let pipe = Cylinder::new(Axis::Z, 0.0, 0.0, 2.0, f64::NEG_INFINITY, f64::INFINITY).unwrap();
        let (d, n) = pipe.surface(&v(0.0, 1.5, 1e6)).unwrap();
        assert_eq!((d, n), (0.5, v(0.0, 1.0, 0.0)));
    }
}
