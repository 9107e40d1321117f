//! Motion of a region: a displacement and an optional rotation about an axis
//! (LAMMPS region keywords `move` and `rotate`).
//!
//! A body point `y` is placed in space at `R (y - P) + P + d`: the rotation
//! is applied first, about the axis through `P`, then the displacement `d`
//! (LAMMPS applies `move` to the point `P`, which is the same thing).

use super::Bounds;
use nalgebra::{Rotation3, Unit, Vector3};

/// Displacement plus optional rotation of a region from its defined place.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Motion {
    displacement: Vector3<f64>,
    rotation: Option<Turn>,
}

/// A rotation about an axis through a point.
#[derive(Debug, Clone, PartialEq)]
struct Turn {
    point: Vector3<f64>,
    matrix: Rotation3<f64>,
}

impl Motion {
    /// A pure displacement.
    pub fn new(displacement: Vector3<f64>) -> Self {
        Motion {
            displacement,
            rotation: None,
        }
    }

    /// Adds a rotation by `angle` radians (right-hand rule about `axis`)
    /// about the axis through `point`.
    pub fn with_rotation(
        mut self,
        angle: f64,
        point: Vector3<f64>,
        axis: Vector3<f64>,
    ) -> Result<Self, String> {
        let finite = angle.is_finite()
            && point.iter().all(|c| c.is_finite())
            && axis.iter().all(|c| c.is_finite());
        if !finite {
            return Err("region rotate: angle, point and axis must be finite".to_string());
        }
        let axis = Unit::try_new(axis, 0.0)
            .ok_or_else(|| "region rotate: the rotation axis must not be zero".to_string())?;
        self.rotation = Some(Turn {
            point,
            matrix: Rotation3::from_axis_angle(&axis, angle),
        });
        Ok(self)
    }

    /// Whether the motion includes a rotation.
    pub fn rotates(&self) -> bool {
        self.rotation.is_some()
    }

    /// The displacement.
    pub fn displacement(&self) -> Vector3<f64> {
        self.displacement
    }

    /// Replaces the displacement, keeping the rotation.
    pub fn set_displacement(&mut self, displacement: Vector3<f64>) {
        self.displacement = displacement;
    }

    /// Maps a point of space into the body frame (the inverse placement).
    pub fn to_body(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let shifted = x - self.displacement;
        match &self.rotation {
            None => shifted,
            Some(turn) => {
                turn.matrix
                    .inverse_transform_vector(&(shifted - turn.point))
                    + turn.point
            }
        }
    }

    /// Maps a point of the body frame into space.
    pub fn to_space(&self, y: &Vector3<f64>) -> Vector3<f64> {
        let turned = match &self.rotation {
            None => *y,
            Some(turn) => turn.matrix * (y - turn.point) + turn.point,
        };
        turned + self.displacement
    }

    /// Maps a direction (e.g. a normal) of the body frame into space.
    pub fn direction_to_space(&self, n: &Vector3<f64>) -> Vector3<f64> {
        match &self.rotation {
            None => *n,
            Some(turn) => turn.matrix * n,
        }
    }

    /// Axis-aligned bounds in space of a body-frame box: the box of its
    /// eight placed corners. `None` if a rotated box has an infinite side.
    pub fn bounds_to_space(&self, bounds: &Bounds) -> Option<Bounds> {
        let (lo, hi) = bounds;
        if self.rotation.is_none() {
            return Some((lo + self.displacement, hi + self.displacement));
        }
        if lo.iter().chain(hi.iter()).any(|c| !c.is_finite()) {
            return None;
        }
        let mut out_lo = Vector3::repeat(f64::INFINITY);
        let mut out_hi = Vector3::repeat(f64::NEG_INFINITY);
        for corner in 0..8 {
            let y = Vector3::from_fn(|d, _| if corner & (1 << d) == 0 { lo[d] } else { hi[d] });
            let x = self.to_space(&y);
            out_lo = out_lo.inf(&x);
            out_hi = out_hi.sup(&x);
        }
        Some((out_lo, out_hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placement_round_trip() {
        let m = Motion::new(Vector3::new(1.0, -2.0, 0.5))
            .with_rotation(
                0.7,
                Vector3::new(0.3, 0.1, -0.2),
                Vector3::new(1.0, 2.0, 2.0),
            )
            .unwrap();
        let y = Vector3::new(0.4, -1.3, 2.2);
        let back = m.to_body(&m.to_space(&y));
        // Orthogonal matrix times its transpose: a few ulps of |y| ~ 2.6.
        assert!((back - y).norm() < 1e-14);
        // Rotation keeps lengths of directions.
        let n = m.direction_to_space(&Vector3::new(0.0, 0.6, 0.8));
        assert!((n.norm() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn rejects_zero_axis() {
        assert!(Motion::default()
            .with_rotation(1.0, Vector3::zeros(), Vector3::zeros())
            .is_err());
    }
}
