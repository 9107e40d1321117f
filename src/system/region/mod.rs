//! Geometric regions of space (LAMMPS `region`).
//!
//! A style is a [`Shape`]: a closed geometric body in its own frame, with
//! its extent and its nearest-surface query. [`ShapeRegion`] turns a shape
//! into a [`Region`] by adding the side (`in`/`out`) and the motion
//! (LAMMPS `move`/`rotate`). Unions and intersections ([`Compound`]) own their
//! members as `Box<dyn Region>`.
//!
//! The caller resolves script conventions before calling a constructor:
//! `INF` becomes `±f64::INFINITY`, `EDGE` the current box bound, and
//! `units lattice` values are multiplied by the lattice spacings
//! ([`crate::system::lattice::Lattice::spacings`]).
//!
//! As in LAMMPS, regions are always 3D bodies, are not wrapped across
//! periodic boundaries, and points exactly on the surface belong to a
//! `side in` region and not to a `side out` one.

mod axis;
mod block;
mod compound;
mod cone;
mod cylinder;
mod motion;
mod plane;
mod prism;
mod sphere;

pub use axis::Axis;
pub use block::Block;
pub use compound::{Compound, CompoundKind};
pub use cone::Cone;
pub use cylinder::Cylinder;
pub use motion::Motion;
pub use plane::Plane;
pub use prism::Prism;
pub use sphere::Sphere;

use nalgebra::Vector3;
use std::fmt;

/// Axis-aligned bounding box `(lo, hi)`; components may be infinite.
pub type Bounds = (Vector3<f64>, Vector3<f64>);

/// Distance to a surface and the unit normal there.
pub type SurfaceHit = (f64, Vector3<f64>);

/// Which side of its geometry a region is (LAMMPS `side` keyword).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Side {
    /// The region is the geometric body, surface included (the default).
    #[default]
    In,
    /// The region is everything outside the body, surface excluded.
    Out,
}

/// A region of space, as used by `create_atoms`, `group`, walls and fixes.
pub trait Region: Send + Sync + fmt::Debug {
    /// True when `x` belongs to the region (side and motion applied).
    fn contains(&self, x: &Vector3<f64>) -> bool;

    /// An axis-aligned box that holds the whole region, used to limit loops
    /// (e.g. over lattice cells); components may be `±infinity` along
    /// directions where the region is unbounded, and callers clip it with the
    /// simulation box. `None` when no bound is known (e.g. a `side out`
    /// region).
    fn bounding_box(&self) -> Option<Bounds>;

    /// Distance from `x` to the nearest point of the region's surface, and
    /// the unit normal there pointing out of the region (from the region
    /// into its complement), for `x` on either side. This is the wall
    /// distance `d` of the wall-particle velocity rule (paper Eq. 18).
    /// `None` when the region has no surface (e.g. a block with all bounds
    /// infinite).
    fn surface_distance(&self, x: &Vector3<f64>) -> Option<SurfaceHit>;

    /// The current motion (displacement and rotation) of the region.
    fn motion(&self) -> &Motion;

    /// Replaces the motion; a fix that moves the region calls this each step
    /// with the displacement and angle it evaluated for the current time.
    fn set_motion(&mut self, motion: Motion);

    /// Sets the displacement of the region (LAMMPS `move`), keeping any
    /// rotation.
    fn set_displacement(&mut self, displacement: Vector3<f64>) {
        let mut motion = self.motion().clone();
        motion.set_displacement(displacement);
        self.set_motion(motion);
    }

    /// An owned copy, so that a union or intersection can hold copies of
    /// regions kept elsewhere.
    fn clone_box(&self) -> Box<dyn Region>;
}

impl Clone for Box<dyn Region> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// The geometric body of one region style, in its own (unmoved) frame.
pub trait Shape: Send + Sync + fmt::Debug + Clone + 'static {
    /// True when `x` is in the closed body (surface included).
    fn inside(&self, x: &Vector3<f64>) -> bool;

    /// Axis-aligned bounds of the body (components may be infinite), or
    /// `None` when it is unbounded in every direction.
    fn extent(&self) -> Option<Bounds>;

    /// Distance from `x` to the nearest surface point of the body and the
    /// unit normal there pointing out of the body; `None` when the body has
    /// no surface.
    fn surface(&self, x: &Vector3<f64>) -> Option<SurfaceHit>;
}

/// A region made of one shape, a side and a motion.
#[derive(Debug, Clone)]
pub struct ShapeRegion<S: Shape> {
    shape: S,
    side: Side,
    motion: Motion,
}

impl<S: Shape> ShapeRegion<S> {
    /// A region of `shape` on the given `side`, at rest.
    pub fn new(shape: S, side: Side) -> Self {
        ShapeRegion {
            shape,
            side,
            motion: Motion::default(),
        }
    }

    /// The shape of the region.
    pub fn shape(&self) -> &S {
        &self.shape
    }

    /// The side of the region.
    pub fn side(&self) -> Side {
        self.side
    }
}

impl<S: Shape> Region for ShapeRegion<S> {
    fn contains(&self, x: &Vector3<f64>) -> bool {
        let inside = self.shape.inside(&self.motion.to_body(x));
        inside == (self.side == Side::In)
    }

    fn bounding_box(&self) -> Option<Bounds> {
        match self.side {
            Side::In => self
                .shape
                .extent()
                .and_then(|bounds| self.motion.bounds_to_space(&bounds)),
            Side::Out => None,
        }
    }

    fn surface_distance(&self, x: &Vector3<f64>) -> Option<SurfaceHit> {
        let (distance, normal) = self.shape.surface(&self.motion.to_body(x))?;
        let normal = self.motion.direction_to_space(&normal);
        match self.side {
            Side::In => Some((distance, normal)),
            Side::Out => Some((distance, -normal)),
        }
    }

    fn motion(&self) -> &Motion {
        &self.motion
    }

    fn set_motion(&mut self, motion: Motion) {
        self.motion = motion;
    }

    fn clone_box(&self) -> Box<dyn Region> {
        Box::new(self.clone())
    }
}

/// Checks that every component of `values` is a finite number.
fn require_finite(style: &str, names: &[&str], values: &[f64]) -> Result<(), String> {
    for (name, value) in names.iter().zip(values) {
        if !value.is_finite() {
            return Err(format!(
                "region {style}: {name} must be a finite number, got {value}"
            ));
        }
    }
    Ok(())
}

/// Checks that `lo < hi` (infinite values allowed, NaN rejected).
fn require_ordered(style: &str, axis: &str, lo: f64, hi: f64) -> Result<(), String> {
    if lo < hi {
        Ok(())
    } else {
        Err(format!(
            "region {style}: {axis}lo = {lo} must be less than {axis}hi = {hi}"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    fn unit_block(side: Side) -> ShapeRegion<Block> {
        ShapeRegion::new(
            Block::new(v(0.0, 0.0, 0.0), v(1.0, 1.0, 1.0)).expect("valid"),
            side,
        )
    }

    #[test]
    fn side_out_inverts_contains_and_excludes_the_surface() {
        let inside = unit_block(Side::In);
        let outside = unit_block(Side::Out);
        for x in [
            v(0.5, 0.5, 0.5),
            v(2.0, 0.5, 0.5),
            v(1.0, 0.5, 0.5),
            v(-0.1, 0.0, 0.0),
        ] {
            assert_ne!(inside.contains(&x), outside.contains(&x), "{x:?}");
        }
        // Surface points belong to side in only (LAMMPS rule).
        assert!(inside.contains(&v(1.0, 1.0, 1.0)));
        assert!(!outside.contains(&v(1.0, 1.0, 1.0)));
        assert!(outside.bounding_box().is_none());
    }

    #[test]
    fn side_out_flips_the_normal() {
        let x = v(0.5, 0.5, 0.9);
        let (d_in, n_in) = unit_block(Side::In).surface_distance(&x).unwrap();
        let (d_out, n_out) = unit_block(Side::Out).surface_distance(&x).unwrap();
        // Same nearest face (z = 1) at 0.1: one subtraction, 1 ulp.
        assert!((d_in - 0.1).abs() < 1e-15 && d_in == d_out);
        assert_eq!(n_in, v(0.0, 0.0, 1.0));
        assert_eq!(n_out, v(0.0, 0.0, -1.0));
    }

    #[test]
    fn displacement_moves_a_block_gate() {
        let mut gate = unit_block(Side::In);
        gate.set_displacement(v(0.0, 0.0, 2.0));
        assert!(!gate.contains(&v(0.5, 0.5, 0.5)));
        assert!(gate.contains(&v(0.5, 0.5, 2.5)));
        let (lo, hi) = gate.bounding_box().unwrap();
        assert_eq!((lo, hi), (v(0.0, 0.0, 2.0), v(1.0, 1.0, 3.0)));
        // Point 0.5 below the moved bottom face: distance 0.5, normal -z.
        let (d, n) = gate.surface_distance(&v(0.5, 0.5, 1.5)).unwrap();
        assert_eq!(d, 0.5);
        assert_eq!(n, v(0.0, 0.0, -1.0));
    }

    #[test]
    fn rotation_turns_the_shape_and_its_normals() {
        // Block [0,2]x[0,1]x[0,1] turned 90 degrees about z through the origin
        // occupies [-1,0]x[0,2]x[0,1].
        let mut r = ShapeRegion::new(
            Block::new(v(0.0, 0.0, 0.0), v(2.0, 1.0, 1.0)).unwrap(),
            Side::In,
        );
        let motion = Motion::new(Vector3::zeros())
            .with_rotation(
                std::f64::consts::FRAC_PI_2,
                v(0.0, 0.0, 0.0),
                v(0.0, 0.0, 1.0),
            )
            .unwrap();
        r.set_motion(motion);
        assert!(r.contains(&v(-0.5, 1.5, 0.5)));
        assert!(!r.contains(&v(1.5, 0.5, 0.5)));
        // Nearest face of (-0.5, 1.9, 0.5) is the turned x-hi face at y = 2.
        let (d, n) = r.surface_distance(&v(-0.5, 1.9, 0.5)).unwrap();
        // Rotation by pi/2 in f64 leaves ~1e-16 residues in the matrix.
        assert!((d - 0.1).abs() < 1e-12);
        assert!((n - v(0.0, 1.0, 0.0)).norm() < 1e-12);
        let (lo, hi) = r.bounding_box().unwrap();
        assert!((lo - v(-1.0, 0.0, 0.0)).norm() < 1e-12);
        assert!((hi - v(0.0, 2.0, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn boxed_regions_clone() {
        let a: Box<dyn Region> = Box::new(unit_block(Side::In));
        let b = a.clone();
        assert!(b.contains(&v(0.5, 0.5, 0.5)));
        assert!(!b.contains(&v(1.5, 0.5, 0.5)));
    }

    /// Every shape, for the consistency property below.
    fn shapes() -> Vec<Box<dyn Region>> {
        let inf = f64::INFINITY;
        vec![
            Box::new(ShapeRegion::new(
                Block::new(v(-1.0, -2.0, 0.0), v(2.0, 1.0, 1.5)).unwrap(),
                Side::In,
            )),
            Box::new(ShapeRegion::new(
                Block::new(v(-inf, -inf, -inf), v(inf, inf, 0.5)).unwrap(),
                Side::In,
            )),
            Box::new(ShapeRegion::new(
                Sphere::new(v(0.5, 0.0, -0.5), 1.7).unwrap(),
                Side::In,
            )),
            Box::new(ShapeRegion::new(
                Cylinder::new(Axis::Y, 0.2, -0.3, 1.2, -1.0, 2.0).unwrap(),
                Side::In,
            )),
            Box::new(ShapeRegion::new(
                Cone::new(Axis::Z, 0.0, 0.5, 0.4, 1.8, -1.5, 1.0).unwrap(),
                Side::In,
            )),
            Box::new(ShapeRegion::new(
                Plane::new(v(0.1, 0.2, 0.3), v(1.0, -2.0, 0.5)).unwrap(),
                Side::Out,
            )),
            Box::new(ShapeRegion::new(
                Prism::new(v(-1.0, -1.0, -1.0), v(1.0, 1.5, 0.5), 0.7, -0.4, 0.3).unwrap(),
                Side::In,
            )),
            // A hollow shell: block minus a ball, where the compound's
            // distances are exact on both sides.
            Box::new(ShapeRegion::new(
                Compound::intersect(vec![
                    Box::new(ShapeRegion::new(
                        Block::new(v(-2.0, -2.0, -2.0), v(2.0, 2.0, 2.0)).unwrap(),
                        Side::In,
                    )),
                    Box::new(ShapeRegion::new(
                        Sphere::new(v(0.3, 0.0, 0.0), 1.0).unwrap(),
                        Side::Out,
                    )),
                ])
                .unwrap(),
                Side::In,
            )),
        ]
    }

    proptest::proptest! {
        /// For any point x with surface hit (d, n): the foot y reached by
        /// going d towards the surface is on the surface (distance ~0), just
        /// beyond y along n is outside the region, and for x inside, just
        /// before y is inside. (For x outside, the step back along -n from a
        /// sharp edge may leave the body, so it is not asserted.)
        #[test]
        fn surface_hits_are_consistent(x in -3.0f64..3.0, y in -3.0f64..3.0, z in -3.0f64..3.0) {
            let p = v(x, y, z);
            for region in shapes() {
                let (d, n) = region.surface_distance(&p).unwrap();
                proptest::prop_assert!((n.norm() - 1.0).abs() < 1e-12);
                let sign = if region.contains(&p) { 1.0 } else { -1.0 };
                let foot = p + n * (sign * d);
                // Round-off of O(1) coordinates: 1e-9 is generous.
                let (d_foot, _) = region.surface_distance(&foot).unwrap();
                proptest::prop_assert!(d_foot < 1e-9, "{region:?} at {p:?}: {d_foot}");
                proptest::prop_assert!(!region.contains(&(foot + n * 1e-6)), "{region:?} at {p:?}");
                if sign > 0.0 {
                    proptest::prop_assert!(region.contains(&(foot - n * 1e-6)), "{region:?} at {p:?}");
                }
            }
        }
    }
}
