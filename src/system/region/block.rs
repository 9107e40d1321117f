//! Style `block`: an axis-aligned box `xlo xhi ylo yhi zlo zhi`; any bound
//! may be infinite (LAMMPS `INF`).

use super::{require_ordered, Bounds, Shape, SurfaceHit};
use nalgebra::Vector3;

/// An axis-aligned box, possibly unbounded along some directions.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    lo: Vector3<f64>,
    hi: Vector3<f64>,
}

impl Block {
    /// The box `[lo, hi]`; needs `lo < hi` in every dimension, where `lo`
    /// may be `-inf` and `hi` may be `+inf`.
    pub fn new(lo: Vector3<f64>, hi: Vector3<f64>) -> Result<Self, String> {
        for (d, axis) in ["x", "y", "z"].iter().enumerate() {
            require_ordered("block", axis, lo[d], hi[d])?;
        }
        Ok(Block { lo, hi })
    }

    /// Lower corner.
    pub fn lo(&self) -> Vector3<f64> {
        self.lo
    }

    /// Upper corner.
    pub fn hi(&self) -> Vector3<f64> {
        self.hi
    }
}

impl Shape for Block {
    fn inside(&self, x: &Vector3<f64>) -> bool {
        (0..3).all(|d| x[d] >= self.lo[d] && x[d] <= self.hi[d])
    }

    fn extent(&self) -> Option<Bounds> {
        Some((self.lo, self.hi))
    }

    fn surface(&self, x: &Vector3<f64>) -> Option<SurfaceHit> {
        if self.inside(x) {
            // Nearest finite face; its outward normal.
            let mut best: Option<SurfaceHit> = None;
            for d in 0..3 {
                let faces = [(x[d] - self.lo[d], -1.0), (self.hi[d] - x[d], 1.0)];
                for (distance, sign) in faces {
                    if distance.is_finite() && best.is_none_or(|(b, _)| distance < b) {
                        let mut normal = Vector3::zeros();
                        normal[d] = sign;
                        best = Some((distance, normal));
                    }
                }
            }
            best
        } else {
            // Outside: the nearest point is the clamp of x onto the box.
            let nearest = Vector3::from_fn(|d, _| x[d].clamp(self.lo[d], self.hi[d]));
            let offset = x - nearest;
            let distance = offset.norm();
            (distance > 0.0 && distance.is_finite()).then(|| (distance, offset / distance))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    fn block() -> Block {
        Block::new(v(0.0, 0.0, 0.0), v(2.0, 1.0, 3.0)).unwrap()
    }

    #[test]
    fn validation() {
        assert!(Block::new(v(1.0, 0.0, 0.0), v(0.0, 1.0, 1.0)).is_err());
        assert!(Block::new(v(0.0, 0.0, 0.0), v(1.0, f64::NAN, 1.0)).is_err());
        let inf = f64::INFINITY;
        assert!(Block::new(v(-inf, -inf, 0.0), v(inf, inf, 1.0)).is_ok());
        assert!(Block::new(v(inf, 0.0, 0.0), v(inf, 1.0, 1.0)).is_err());
    }

    #[test]
    fn contains_hand_picked_points() {
        let b = block();
        assert!(b.inside(&v(1.0, 0.5, 1.5)));
        assert!(b.inside(&v(0.0, 0.0, 0.0))); // corner counts as inside
        assert!(b.inside(&v(2.0, 1.0, 3.0)));
        assert!(!b.inside(&v(2.0001, 0.5, 1.5)));
        assert!(!b.inside(&v(1.0, -0.0001, 1.5)));
        assert!(!b.inside(&v(1.0, 0.5, 3.5)));
    }

    #[test]
    fn surface_inside_picks_nearest_face() {
        let (d, n) = block().surface(&v(1.0, 0.8, 1.5)).unwrap();
        // 1 - 0.8 = 0.19999999999999996 in f64: 1 ulp.
        assert!((d - 0.2).abs() < 1e-15);
        assert_eq!(n, v(0.0, 1.0, 0.0));
        let (d, n) = block().surface(&v(0.25, 0.5, 1.5)).unwrap();
        assert_eq!((d, n), (0.25, v(-1.0, 0.0, 0.0)));
    }

    #[test]
    fn surface_outside_faces_edges_corners() {
        let b = block();
        // In front of a face: straight distance, face normal.
        assert_eq!(
            b.surface(&v(1.0, 0.5, 4.0)).unwrap(),
            (1.0, v(0.0, 0.0, 1.0))
        );
        // Beyond an edge (x > 2, z > 3): distance to the edge, diagonal normal.
        let (d, n) = b.surface(&v(5.0, 0.5, 7.0)).unwrap();
        assert_eq!(d, 5.0); // 3-4-5 triangle, exact
        assert_eq!(n, v(0.6, 0.0, 0.8));
        // Beyond a corner.
        let (d, _) = b.surface(&v(-1.0, -2.0, -2.0)).unwrap();
        assert_eq!(d, 3.0); // sqrt(1 + 4 + 4), exact
    }

    #[test]
    fn half_infinite_floor() {
        // A floor: everything below z = 0.
        let inf = f64::INFINITY;
        let floor = Block::new(v(-inf, -inf, -inf), v(inf, inf, 0.0)).unwrap();
        let (d, n) = floor.surface(&v(3.0, -7.0, -0.25)).unwrap();
        assert_eq!((d, n), (0.25, v(0.0, 0.0, 1.0)));
        let (d, n) = floor.surface(&v(3.0, -7.0, 0.5)).unwrap();
        assert_eq!((d, n), (0.5, v(0.0, 0.0, 1.0)));
        // All bounds infinite: no surface at all.
        let all = Block::new(Vector3::repeat(-inf), Vector3::repeat(inf)).unwrap();
        assert!(all.surface(&v(0.0, 0.0, 0.0)).is_none());
    }
}
