//! Style `cone`: `dim c1 c2 radlo radhi lo hi`, an axis-aligned truncated
//! cone whose radius goes linearly from `radlo` at `lo` to `radhi` at `hi`.
//!
//! In the meridian half-plane (distance from the axis, axial coordinate) the
//! cone is the trapezoid with corners `(0, lo)`, `(radlo, lo)`, `(radhi, hi)`,
//! `(0, hi)`; its surface is the two caps and the slanted side.

use super::axis::{Axis, Meridian};
use super::{require_finite, require_ordered, Bounds, Shape, SurfaceHit};
use nalgebra::{Vector2, Vector3};

/// An axis-aligned truncated cone.
#[derive(Debug, Clone, PartialEq)]
pub struct Cone {
    axis: Axis,
    c1: f64,
    c2: f64,
    radlo: f64,
    radhi: f64,
    lo: f64,
    hi: f64,
}

impl Cone {
    /// The cone around the `axis` line through `(c1, c2)`, from `lo` to `hi`
    /// (finite, `lo < hi`), with radii `radlo`, `radhi >= 0`, not both zero.
    pub fn new(
        axis: Axis,
        c1: f64,
        c2: f64,
        radlo: f64,
        radhi: f64,
        lo: f64,
        hi: f64,
    ) -> Result<Self, String> {
        require_finite(
            "cone",
            &["c1", "c2", "radlo", "radhi", "lo", "hi"],
            &[c1, c2, radlo, radhi, lo, hi],
        )?;
        if radlo < 0.0 || radhi < 0.0 {
            return Err(format!(
                "region cone: radii must be >= 0, got radlo = {radlo} and radhi = {radhi}"
            ));
        }
        if radlo == 0.0 && radhi == 0.0 {
            return Err("region cone: radlo and radhi cannot both be 0".to_string());
        }
        require_ordered("cone", "", lo, hi)?;
        Ok(Cone {
            axis,
            c1,
            c2,
            radlo,
            radhi,
            lo,
            hi,
        })
    }

    /// Radius of the cone at axial coordinate `a` (linear in `a`).
    fn radius_at(&self, a: f64) -> f64 {
        self.radlo + (self.radhi - self.radlo) * (a - self.lo) / (self.hi - self.lo)
    }

    /// The three surface segments in the meridian plane, each with the
    /// outward normal of the side it belongs to: lower cap, upper cap, slant.
    fn segments(&self) -> [(Vector2<f64>, Vector2<f64>, Vector2<f64>); 3] {
        let slant = Vector2::new(self.hi - self.lo, self.radlo - self.radhi).normalize();
        [
            (
                Vector2::new(0.0, self.lo),
                Vector2::new(self.radlo, self.lo),
                Vector2::new(0.0, -1.0),
            ),
            (
                Vector2::new(0.0, self.hi),
                Vector2::new(self.radhi, self.hi),
                Vector2::new(0.0, 1.0),
            ),
            (
                Vector2::new(self.radlo, self.lo),
                Vector2::new(self.radhi, self.hi),
                slant,
            ),
        ]
    }
}

/// Nearest point to `p` on the segment from `a` to `b`.
fn nearest_on_segment(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> Vector2<f64> {
    let ab = b - a;
    let len2 = ab.norm_squared();
    if len2 == 0.0 {
        return *a;
    }
    let t = ((p - a).dot(&ab) / len2).clamp(0.0, 1.0);
    a + ab * t
}

impl Shape for Cone {
    fn inside(&self, x: &Vector3<f64>) -> bool {
        let m = Meridian::of(self.axis, self.c1, self.c2, x);
        m.axial >= self.lo && m.axial <= self.hi && m.rho <= self.radius_at(m.axial)
    }

    fn extent(&self) -> Option<Bounds> {
        let r = self.radlo.max(self.radhi);
        let lo = self.axis.point(self.c1 - r, self.c2 - r, self.lo);
        let hi = self.axis.point(self.c1 + r, self.c2 + r, self.hi);
        Some((lo, hi))
    }

    fn surface(&self, x: &Vector3<f64>) -> Option<SurfaceHit> {
        let m = Meridian::of(self.axis, self.c1, self.c2, x);
        let p = Vector2::new(m.rho, m.axial);
        let inside = self.inside(x);
        let (distance, normal) = self
            .segments()
            .iter()
            .map(|(a, b, outward)| {
                let q = nearest_on_segment(&p, a, b);
                let offset = p - q;
                let distance = offset.norm();
                let normal = if inside || distance == 0.0 {
                    *outward
                } else {
                    offset / distance
                };
                (distance, normal)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))?;
        Some((distance, m.vector(normal.x, normal.y)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    /// LAMMPS doc example `cone z 10 10 2 5 0 10`: a funnel widening upwards.
    fn funnel() -> Cone {
        Cone::new(Axis::Z, 10.0, 10.0, 2.0, 5.0, 0.0, 10.0).unwrap()
    }

    #[test]
    fn validation() {
        assert!(Cone::new(Axis::Z, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0).is_err());
        assert!(Cone::new(Axis::Z, 0.0, 0.0, -1.0, 1.0, 0.0, 1.0).is_err());
        assert!(Cone::new(Axis::Z, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0).is_err());
        assert!(Cone::new(Axis::Z, 0.0, 0.0, 1.0, 1.0, f64::NEG_INFINITY, 1.0).is_err());
        assert!(Cone::new(Axis::Z, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0).is_ok());
    }

    #[test]
    fn contains_hand_picked_points() {
        let c = funnel();
        // Radius 2 at z = 0, 3.5 at z = 5, 5 at z = 10.
        assert!(c.inside(&v(12.0, 10.0, 0.0)));
        assert!(!c.inside(&v(12.1, 10.0, 0.0)));
        assert!(c.inside(&v(13.4, 10.0, 5.0)));
        assert!(!c.inside(&v(10.0, 13.6, 5.0)));
        assert!(c.inside(&v(15.0, 10.0, 10.0)));
        assert!(!c.inside(&v(10.0, 10.0, 10.1)));
        assert!(!c.inside(&v(10.0, 10.0, -0.1)));
    }

    #[test]
    fn surface_of_a_straight_cone_matches_a_cylinder() {
        // Equal radii: the slant is the side wall of a cylinder of radius 2.
        let c = Cone::new(Axis::X, 0.0, 0.0, 2.0, 2.0, 0.0, 4.0).unwrap();
        let (d, n) = c.surface(&v(2.0, 0.0, 1.5)).unwrap();
        assert_eq!(d, 0.5);
        assert_eq!(n, v(0.0, 0.0, 1.0));
        let (d, n) = c.surface(&v(-1.0, 0.5, 0.0)).unwrap();
        assert_eq!((d, n), (1.0, v(-1.0, 0.0, 0.0)));
    }

    #[test]
    fn surface_of_the_slant() {
        // Apex cone: radius 0 at z = 0 to 3 at z = 4; slant direction (3, 4)/5,
        // outward normal (4, -3)/5 in (rho, z).
        let c = Cone::new(Axis::Z, 0.0, 0.0, 0.0, 3.0, 0.0, 4.0).unwrap();
        // Outside point 2 along the normal from the slant midpoint (1.5, 2);
        // the caps are farther away (apex 3.2, upper rim 3.2).
        let p = v(1.5 + 2.0 * 0.8, 0.0, 2.0 - 2.0 * 0.6);
        let (d, n) = c.surface(&p).unwrap();
        // A few operations on decimals: round-off of a few ulps.
        assert!((d - 2.0).abs() < 1e-12, "{d}");
        assert!((n - v(0.8, 0.0, -0.6)).norm() < 1e-12, "{n:?}");
        // Inside point on the axis at z = 3.5: 0.5 below the cap, farther from
        // the slant (2.625 * 4/5 = 2.1), so the cap wins.
        let (d, n) = c.surface(&v(0.0, 0.0, 3.5)).unwrap();
        assert_eq!((d, n), (0.5, v(0.0, 0.0, 1.0)));
    }
}
