//! Style `plane`: `px py pz nx ny nz`, the half-space on the side the normal
//! points to (LAMMPS: "the inside of the plane is the half-space in the
//! direction of the normal vector").

use super::{require_finite, Bounds, Shape, SurfaceHit};
use nalgebra::Vector3;

/// A half-space bounded by a plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Plane {
    point: Vector3<f64>,
    /// Unit normal, pointing into the half-space.
    normal: Vector3<f64>,
}

impl Plane {
    /// The half-space `(x - point) . normal >= 0`; `normal` need not be of
    /// unit length but must not be zero.
    pub fn new(point: Vector3<f64>, normal: Vector3<f64>) -> Result<Self, String> {
        require_finite(
            "plane",
            &["px", "py", "pz", "nx", "ny", "nz"],
            &[point.x, point.y, point.z, normal.x, normal.y, normal.z],
        )?;
        let length = normal.norm();
        if length == 0.0 || !length.is_finite() {
            return Err("region plane: the normal vector must not be zero".to_string());
        }
        Ok(Plane {
            point,
            normal: normal / length,
        })
    }

    /// Signed distance of `x` from the plane, positive inside.
    fn height(&self, x: &Vector3<f64>) -> f64 {
        (x - self.point).dot(&self.normal)
    }
}

impl Shape for Plane {
    fn inside(&self, x: &Vector3<f64>) -> bool {
        self.height(x) >= 0.0
    }

    /// Bounded on one side only when the normal is along a coordinate axis.
    fn extent(&self) -> Option<Bounds> {
        let axes: Vec<usize> = (0..3).filter(|&d| self.normal[d] != 0.0).collect();
        let &[d] = axes.as_slice() else {
            return None;
        };
        let mut lo = Vector3::repeat(f64::NEG_INFINITY);
        let mut hi = Vector3::repeat(f64::INFINITY);
        if self.normal[d] > 0.0 {
            lo[d] = self.point[d];
        } else {
            hi[d] = self.point[d];
        }
        Some((lo, hi))
    }

    /// The surface is the plane itself; the body's outward normal is the
    /// opposite of the plane normal.
    fn surface(&self, x: &Vector3<f64>) -> Option<SurfaceHit> {
        Some((self.height(x).abs(), -self.normal))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::region::{Region, ShapeRegion, Side};

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    #[test]
    fn inside_is_where_the_normal_points() {
        let p = Plane::new(v(0.0, 0.0, 1.0), v(0.0, 0.0, 2.0)).unwrap();
        assert!(p.inside(&v(5.0, -3.0, 1.5)));
        assert!(p.inside(&v(5.0, -3.0, 1.0))); // on the plane
        assert!(!p.inside(&v(0.0, 0.0, 0.5)));
        assert_eq!(
            p.extent().unwrap(),
            (
                v(f64::NEG_INFINITY, f64::NEG_INFINITY, 1.0),
                Vector3::repeat(f64::INFINITY)
            )
        );
        let tilted = Plane::new(v(0.0, 0.0, 0.0), v(1.0, 1.0, 0.0)).unwrap();
        assert!(tilted.inside(&v(1.0, -0.5, 0.0)));
        assert!(!tilted.inside(&v(-1.0, 0.5, 0.0)));
        assert!(tilted.extent().is_none());
        assert!(Plane::new(v(0.0, 0.0, 0.0), v(0.0, 0.0, 0.0)).is_err());
    }

    #[test]
    fn surface_distance_and_normal() {
        // Inclined plane through the origin with normal (3, 0, 4)/5.
        let p = Plane::new(v(0.0, 0.0, 0.0), v(3.0, 0.0, 4.0)).unwrap();
        let (d, n) = p.surface(&v(3.0, 7.0, 4.0)).unwrap();
        // 0.6*3 + 0.8*4 = 5 up to the round-off of 0.6, 0.8 (1 ulp each).
        assert!((d - 5.0).abs() < 1e-14);
        assert_eq!(n, v(-0.6, 0.0, -0.8));
        // Below the plane: same distance rule.
        let (d, _) = p.surface(&v(-3.0, 0.0, -4.0)).unwrap();
        assert!((d - 5.0).abs() < 1e-14);
    }

    #[test]
    fn moving_plane_gate() {
        // A gate: the region x <= 0 (normal -x); a displacement of -0.2 in x
        // puts its face at x = -0.2.
        let mut gate = ShapeRegion::new(
            Plane::new(v(0.0, 0.0, 0.0), v(-1.0, 0.0, 0.0)).unwrap(),
            Side::In,
        );
        assert!(gate.contains(&v(-0.1, 0.0, 0.0)));
        gate.set_displacement(v(-0.2, 0.0, 0.0));
        assert!(!gate.contains(&v(-0.1, 0.0, 0.0)));
        let (d, n) = gate.surface_distance(&v(-0.5, 3.0, 1.0)).unwrap();
        // |-0.5 + 0.2| = 0.3 up to 1 ulp of the subtraction.
        assert!((d - 0.3).abs() < 1e-15);
        assert_eq!(n, v(1.0, 0.0, 0.0));
    }
}
