//! Style `sphere`: center `x y z` and `radius`.

use super::{require_finite, Bounds, Shape, SurfaceHit};
use nalgebra::Vector3;

/// A ball.
#[derive(Debug, Clone, PartialEq)]
pub struct Sphere {
    center: Vector3<f64>,
    radius: f64,
}

impl Sphere {
    /// The ball of `radius >= 0` around `center`.
    pub fn new(center: Vector3<f64>, radius: f64) -> Result<Self, String> {
        require_finite(
            "sphere",
            &["x", "y", "z", "radius"],
            &[center.x, center.y, center.z, radius],
        )?;
        if radius < 0.0 {
            return Err(format!("region sphere: radius must be >= 0, got {radius}"));
        }
        Ok(Sphere { center, radius })
    }
}

impl Shape for Sphere {
    fn inside(&self, x: &Vector3<f64>) -> bool {
        (x - self.center).norm_squared() <= self.radius * self.radius
    }

    fn extent(&self) -> Option<Bounds> {
        let r = Vector3::repeat(self.radius);
        Some((self.center - r, self.center + r))
    }

    fn surface(&self, x: &Vector3<f64>) -> Option<SurfaceHit> {
        let offset = x - self.center;
        let r = offset.norm();
        // At the very center every direction is nearest: take +x.
        let normal = if r > 0.0 { offset / r } else { Vector3::x() };
        Some(((r - self.radius).abs(), normal))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    #[test]
    fn contains_and_validation() {
        let s = Sphere::new(v(1.0, 1.0, 1.0), 2.0).unwrap();
        assert!(s.inside(&v(1.0, 1.0, 3.0))); // on the surface
        assert!(s.inside(&v(2.0, 2.0, 2.0))); // |d| = sqrt(3) < 2
        assert!(!s.inside(&v(2.2, 2.2, 2.2))); // |d| = sqrt(4.32) > 2
        assert!(Sphere::new(v(0.0, 0.0, 0.0), -1.0).is_err());
        assert!(Sphere::new(v(f64::INFINITY, 0.0, 0.0), 1.0).is_err());
    }

    #[test]
    fn surface_distance_and_normal() {
        let s = Sphere::new(v(0.0, 0.0, 0.0), 5.0).unwrap();
        // Outside at (6, 8, 0): |x| = 10, 5 beyond the surface, normal (0.6, 0.8, 0).
        assert_eq!(
            s.surface(&v(6.0, 8.0, 0.0)).unwrap(),
            (5.0, v(0.6, 0.8, 0.0))
        );
        // Inside at (0, 0, -3): 2 from the surface, outward normal -z.
        assert_eq!(
            s.surface(&v(0.0, 0.0, -3.0)).unwrap(),
            (2.0, v(0.0, 0.0, -1.0))
        );
        assert_eq!(s.extent().unwrap(), (v(-5.0, -5.0, -5.0), v(5.0, 5.0, 5.0)));
    }
}
