//! The simulation box: an orthogonal box with a boundary style on each face
//! (LAMMPS `create_box` and `boundary`).
//!
//! Conventions follow LAMMPS:
//! - a position is inside the box when `lo <= x < hi` in every dimension;
//! - image flags count how many box lengths an atom has been shifted back into
//!   the box: the unwrapped position is `x + image * L`;
//! - a shrink-wrapped face (`s`, `m`) is placed a small margin
//!   (`1e-4` of the box length at creation) beyond the outermost atom, and an
//!   `m` face never moves inside the position it had at creation.

use nalgebra::Vector3;

/// Relative margin kept between a shrink-wrapped face and the outermost atom
/// (LAMMPS's `SMALL`, times the box length at creation).
const SHRINK_MARGIN: f64 = 1.0e-4;

/// Style of one face of the box (LAMMPS `boundary` letters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Boundary {
    /// `p`: periodic; must be set on both faces of a dimension.
    Periodic,
    /// `f`: non-periodic, the face stays where it is.
    Fixed,
    /// `s`: non-periodic, the face follows the atoms (shrink-wrapped).
    Shrink,
    /// `m`: shrink-wrapped, but never inside the position the face had when
    /// the box was created.
    ShrinkMin,
}

impl Boundary {
    /// True for the two shrink-wrapped styles (`s` and `m`).
    pub fn is_shrink(self) -> bool {
        matches!(self, Boundary::Shrink | Boundary::ShrinkMin)
    }
}

/// Every number of a [`Domain`], for restart files.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxState {
    /// Lower corner.
    pub lo: Vector3<f64>,
    /// Upper corner.
    pub hi: Vector3<f64>,
    /// Lower corner at creation (bound of `m` faces).
    pub min_lo: Vector3<f64>,
    /// Upper corner at creation.
    pub min_hi: Vector3<f64>,
    /// Shrink-wrap margin per dimension.
    pub margin: Vector3<f64>,
    /// 2 or 3.
    pub dimension: usize,
    /// Face styles.
    pub boundary: [[Boundary; 2]; 3],
}

/// The orthogonal simulation box.
#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    dimension: usize,
    boundary: [[Boundary; 2]; 3],
    /// Face positions at creation: the bounds that `m` faces never cross.
    min_lo: Vector3<f64>,
    min_hi: Vector3<f64>,
    /// Margin kept by shrink-wrapped faces, per dimension.
    margin: Vector3<f64>,
}

impl Domain {
    /// Creates the box `[lo, hi)` for a `dimension`-D run (2 or 3) with
    /// `boundary[d] = [lower face, upper face]` for d = x, y, z.
    ///
    /// As in LAMMPS `create_box`: a periodic style must be on both faces of
    /// a dimension; in 2D the z dimension must be periodic and `lo.z < 0 <
    /// hi.z`; `s` faces are pushed out by the shrink margin so that atoms on
    /// them are inside.
    pub fn new(
        lo: Vector3<f64>,
        hi: Vector3<f64>,
        dimension: usize,
        boundary: [[Boundary; 2]; 3],
    ) -> Result<Self, String> {
        if dimension != 2 && dimension != 3 {
            return Err(format!("dimension must be 2 or 3, got {dimension}"));
        }
        for d in 0..3 {
            let axis = AXIS_NAMES[d];
            if !lo[d].is_finite() || !hi[d].is_finite() {
                return Err(format!(
                    "box bounds must be finite numbers, got {axis}lo = {} and {axis}hi = {}",
                    lo[d], hi[d]
                ));
            }
            if lo[d] >= hi[d] {
                return Err(format!(
                    "box {axis}lo = {} must be less than {axis}hi = {}",
                    lo[d], hi[d]
                ));
            }
            let [b_lo, b_hi] = boundary[d];
            if (b_lo == Boundary::Periodic) != (b_hi == Boundary::Periodic) {
                return Err(format!(
                    "both faces of the {axis} dimension must be periodic, or neither"
                ));
            }
        }
        if dimension == 2 {
            if boundary[2][0] != Boundary::Periodic {
                return Err("the z dimension must be periodic in a 2d simulation".to_string());
            }
            if !(lo.z < 0.0 && hi.z > 0.0) {
                return Err(format!(
                    "in a 2d simulation the box must straddle z = 0, got zlo = {} and zhi = {}",
                    lo.z, hi.z
                ));
            }
        }
        let margin = (hi - lo) * SHRINK_MARGIN;
        let mut domain = Domain {
            lo,
            hi,
            dimension,
            boundary,
            min_lo: lo,
            min_hi: hi,
            margin,
        };
        for d in 0..3 {
            if boundary[d][0] == Boundary::Shrink {
                domain.lo[d] -= margin[d];
            }
            if boundary[d][1] == Boundary::Shrink {
                domain.hi[d] += margin[d];
            }
        }
        Ok(domain)
    }

    /// Everything that defines the box, private bounds included (for
    /// restart files).
    pub fn state(&self) -> BoxState {
        BoxState {
            lo: self.lo,
            hi: self.hi,
            min_lo: self.min_lo,
            min_hi: self.min_hi,
            margin: self.margin,
            dimension: self.dimension,
            boundary: self.boundary,
        }
    }

    /// The box of [`Domain::state`], checked as [`Domain::new`] checks.
    pub fn from_state(s: &BoxState) -> Result<Self, String> {
        let mut d = Domain::new(s.lo, s.hi, s.dimension, s.boundary)?;
        if ![s.min_lo, s.min_hi, s.margin]
            .iter()
            .all(|v| v.iter().all(|c| c.is_finite()))
        {
            return Err("box creation bounds must be finite".into());
        }
        d.lo = s.lo;
        d.hi = s.hi;
        d.min_lo = s.min_lo;
        d.min_hi = s.min_hi;
        d.margin = s.margin;
        Ok(d)
    }
    /// Lower corner of the box.
    pub fn lo(&self) -> Vector3<f64> {
        self.lo
    }

    /// Upper corner of the box.
    pub fn hi(&self) -> Vector3<f64> {
        self.hi
    }

    /// Dimension of the simulation (2 or 3).
    pub fn dimension(&self) -> usize {
        self.dimension
    }

    /// Boundary styles `[lower, upper]` of dimension `dim` (0, 1, 2 for x, y, z;
    /// larger values are clamped to z).
    pub fn boundary(&self, dim: usize) -> [Boundary; 2] {
        self.boundary[dim.min(2)]
    }

    /// True when dimension `dim` (0, 1, 2) is periodic.
    pub fn is_periodic(&self, dim: usize) -> bool {
        self.boundary(dim)[0] == Boundary::Periodic
    }

    /// Periodicity flags of x, y, z.
    pub fn periodicity(&self) -> [bool; 3] {
        [
            self.is_periodic(0),
            self.is_periodic(1),
            self.is_periodic(2),
        ]
    }

    /// Box lengths `hi - lo`.
    pub fn lengths(&self) -> Vector3<f64> {
        self.hi - self.lo
    }

    /// Volume of the box; in 2D the area `Lx * Ly`.
    pub fn volume(&self) -> f64 {
        let l = self.lengths();
        if self.dimension == 2 {
            l.x * l.y
        } else {
            l.x * l.y * l.z
        }
    }

    /// True when `lo <= x < hi` in every dimension (LAMMPS `Domain::inside`).
    pub fn inside(&self, x: &Vector3<f64>) -> bool {
        (0..3).all(|d| x[d] >= self.lo[d] && x[d] < self.hi[d])
    }

    /// Maps `x` into the box along its periodic dimensions and updates the
    /// image flags so that `x + image * L` is unchanged (LAMMPS
    /// `Domain::remap`). Non-periodic dimensions and non-finite coordinates
    /// are left as they are.
    pub fn wrap(&self, x: &mut Vector3<f64>, image: &mut [i32; 3]) {
        for d in 0..3 {
            if !self.is_periodic(d) || !x[d].is_finite() {
                continue;
            }
            let length = self.hi[d] - self.lo[d];
            let shifts = ((x[d] - self.lo[d]) / length).floor();
            if shifts != 0.0 {
                x[d] -= shifts * length;
                // `as` saturates at the i32 range; such atoms are lost anyway.
                image[d] = image[d].saturating_add(shifts as i32);
            }
            // Round-off can leave x a hair outside [lo, hi) after the shift.
            if x[d] >= self.hi[d] {
                x[d] -= length;
                image[d] = image[d].saturating_add(1);
            } else if x[d] < self.lo[d] {
                x[d] += length;
                image[d] = image[d].saturating_sub(1);
            }
            if x[d] < self.lo[d] || x[d] >= self.hi[d] {
                x[d] = self.lo[d];
            }
        }
    }

    /// The unwrapped position `x + image * L` (periodic dimensions only;
    /// image flags of non-periodic dimensions are ignored).
    pub fn unwrap(&self, x: &Vector3<f64>, image: &[i32; 3]) -> Vector3<f64> {
        let l = self.lengths();
        Vector3::from_fn(|d, _| {
            if self.is_periodic(d) {
                x[d] + f64::from(image[d]) * l[d]
            } else {
                x[d]
            }
        })
    }

    /// The minimum-image version of a separation vector `dx`: along periodic
    /// dimensions, each component is shifted by whole box lengths into
    /// `[-L/2, L/2]` (a component of exactly `±L/2` is kept, as in LAMMPS).
    pub fn minimum_image(&self, dx: &Vector3<f64>) -> Vector3<f64> {
        let l = self.lengths();
        Vector3::from_fn(|d, _| {
            let v = dx[d];
            if self.is_periodic(d) && v.abs() > 0.5 * l[d] {
                v - (v / l[d]).round() * l[d]
            } else {
                v
            }
        })
    }

    /// Sets each shrink-wrapped face to the atom extent `[ext_lo, ext_hi]`
    /// (the global extent: an MPI caller reduces it over ranks first) plus the
    /// shrink margin; `m` faces stay at or beyond their creation position.
    /// Periodic and fixed faces are untouched (LAMMPS `Domain::reset_box`).
    pub fn shrink_wrap_to_extent(
        &mut self,
        ext_lo: &Vector3<f64>,
        ext_hi: &Vector3<f64>,
    ) -> Result<(), String> {
        let mut lo = self.lo;
        let mut hi = self.hi;
        for d in 0..3 {
            let [b_lo, b_hi] = self.boundary[d];
            let shrinks = b_lo.is_shrink() || b_hi.is_shrink();
            if shrinks && !(ext_lo[d].is_finite() && ext_hi[d].is_finite()) {
                return Err(format!(
                    "cannot shrink-wrap the box around a non-finite {} coordinate",
                    AXIS_NAMES[d]
                ));
            }
            match b_lo {
                Boundary::Shrink => lo[d] = ext_lo[d] - self.margin[d],
                Boundary::ShrinkMin => lo[d] = (ext_lo[d] - self.margin[d]).min(self.min_lo[d]),
                Boundary::Periodic | Boundary::Fixed => {}
            }
            match b_hi {
                Boundary::Shrink => hi[d] = ext_hi[d] + self.margin[d],
                Boundary::ShrinkMin => hi[d] = (ext_hi[d] + self.margin[d]).max(self.min_hi[d]),
                Boundary::Periodic | Boundary::Fixed => {}
            }
            if lo[d] >= hi[d] {
                return Err(format!(
                    "shrink-wrapping would make an empty box in {}: lo = {} >= hi = {}",
                    AXIS_NAMES[d], lo[d], hi[d]
                ));
            }
        }
        self.lo = lo;
        self.hi = hi;
        Ok(())
    }

    /// Shrink-wraps the box around `positions` (serial form of
    /// [`Domain::shrink_wrap_to_extent`]); an empty set leaves the box as it is.
    pub fn shrink_wrap(&mut self, positions: &[Vector3<f64>]) -> Result<(), String> {
        match extent(positions) {
            Some((lo, hi)) => self.shrink_wrap_to_extent(&lo, &hi),
            None => Ok(()),
        }
    }
}

/// Axis-aligned extent (componentwise min and max) of a set of positions;
/// `None` for an empty set.
pub fn extent(positions: &[Vector3<f64>]) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let first = positions.first()?;
    Some(
        positions
            .iter()
            .fold((*first, *first), |(lo, hi), x| (lo.inf(x), hi.sup(x))),
    )
}

/// Names of the axes, for messages.
const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

#[cfg(test)]
mod tests {
    use super::*;

    const P: Boundary = Boundary::Periodic;
    const F: Boundary = Boundary::Fixed;
    const S: Boundary = Boundary::Shrink;
    const M: Boundary = Boundary::ShrinkMin;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    /// The paper's Ex. 1 box: periodic in x and y, fixed in z.
    fn ex1_box() -> Domain {
        Domain::new(
            v(0.0, 0.0, 0.0),
            v(0.1, 0.05, 0.15),
            3,
            [[P, P], [P, P], [F, F]],
        )
        .expect("valid box")
    }

    #[test]
    fn rejects_bad_boxes() {
        let lo = v(0.0, 0.0, 0.0);
        let hi = v(1.0, 1.0, 1.0);
        assert!(Domain::new(lo, hi, 4, [[P, P]; 3]).is_err());
        assert!(Domain::new(hi, lo, 3, [[P, P]; 3]).is_err());
        assert!(Domain::new(lo, v(1.0, f64::NAN, 1.0), 3, [[P, P]; 3]).is_err());
        let err = Domain::new(lo, hi, 3, [[P, F], [P, P], [P, P]]).unwrap_err();
        assert!(err.contains("periodic"), "{err}");
        // 2D needs a periodic z that straddles zero.
        assert!(Domain::new(lo, hi, 2, [[P, P]; 3]).is_err());
        assert!(Domain::new(v(0.0, 0.0, -0.5), hi, 2, [[P, P], [P, P], [F, F]]).is_err());
        assert!(Domain::new(v(0.0, 0.0, -0.5), hi, 2, [[P, P]; 3]).is_ok());
    }

    #[test]
    fn lengths_and_volume() {
        let d = ex1_box();
        // 0.1 * 0.05 * 0.15 = 7.5e-4; products of three decimals round to ~1 ulp.
        assert!((d.volume() - 7.5e-4).abs() < 1e-18);
        let d2 = Domain::new(v(0.0, 0.0, -0.5), v(2.0, 3.0, 0.5), 2, [[P, P]; 3]).unwrap();
        assert_eq!(d2.volume(), 6.0); // area only in 2D; exact in binary
        assert_eq!(d2.lengths(), v(2.0, 3.0, 1.0));
    }

    #[test]
    fn inside_is_half_open() {
        let d = ex1_box();
        assert!(d.inside(&v(0.0, 0.0, 0.0)));
        assert!(!d.inside(&v(0.1, 0.01, 0.01)));
        assert!(!d.inside(&v(0.05, 0.01, 0.15)));
        assert!(!d.inside(&v(-1e-12, 0.01, 0.01)));
    }

    #[test]
    fn wrap_updates_image_flags_lammps_convention() {
        let d = Domain::new(
            v(-1.0, 0.0, 0.0),
            v(1.0, 4.0, 1.0),
            3,
            [[P, P], [P, P], [F, F]],
        )
        .unwrap();
        // x: 5.5 is 3 lengths (of 2) above -0.5; y: -9 is 3 lengths (of 4) below 3.
        let mut x = v(5.5, -9.0, 7.0);
        let mut image = [0, 1, 0];
        d.wrap(&mut x, &mut image);
        assert_eq!(x, v(-0.5, 3.0, 7.0)); // exact: shifts by whole binary lengths
        assert_eq!(image, [3, -2, 0]); // z is fixed: neither moved nor counted
                                       // A point exactly on the upper face goes to the lower face.
        let mut x = v(1.0, 4.0, 0.5);
        let mut image = [0, 0, 0];
        d.wrap(&mut x, &mut image);
        assert_eq!(x, v(-1.0, 0.0, 0.5));
        assert_eq!(image, [1, 1, 0]);
    }

    #[test]
    fn wrap_unwrap_round_trip() {
        let d = ex1_box();
        let original = [
            v(0.37, -0.12, 0.07),
            v(-0.01, 0.049, 0.2),
            v(1e3, -1e3, 0.0),
        ];
        for x0 in original {
            let mut x = x0;
            let mut image = [0, 0, 0];
            d.wrap(&mut x, &mut image);
            assert!(x.x >= 0.0 && x.x < 0.1 && x.y >= 0.0 && x.y < 0.05, "{x:?}");
            let back = d.unwrap(&x, &image);
            // Each shift is k*L subtracted then added back: round-off of a few
            // ulps of the largest magnitude involved (1e3 -> ~1e-13).
            assert!(
                (back - x0).amax() < 1e-12 * (1.0 + x0.amax()),
                "{back:?} vs {x0:?}"
            );
        }
    }

    #[test]
    fn wrap_leaves_non_finite_alone() {
        let d = ex1_box();
        let mut x = v(f64::INFINITY, f64::NAN, 0.0);
        let mut image = [0, 0, 0];
        d.wrap(&mut x, &mut image);
        assert_eq!(image, [0, 0, 0]);
        assert!(x.x.is_infinite() && x.y.is_nan());
    }

    #[test]
    fn minimum_image_components() {
        let d = Domain::new(
            v(0.0, 0.0, 0.0),
            v(10.0, 10.0, 10.0),
            3,
            [[P, P], [P, P], [F, F]],
        )
        .unwrap();
        let r = d.minimum_image(&v(7.0, -6.0, 9.0));
        assert_eq!(r, v(-3.0, 4.0, 9.0)); // z not periodic: kept
        assert_eq!(d.minimum_image(&v(5.0, -5.0, 0.0)), v(5.0, -5.0, 0.0));
        assert_eq!(d.minimum_image(&v(23.0, -17.0, 0.0)), v(3.0, 3.0, 0.0));
    }

    #[test]
    fn shrink_wrap_with_and_without_minimum() {
        let mut d = Domain::new(
            v(0.0, 0.0, 0.0),
            v(1.0, 1.0, 2.0),
            3,
            [[P, P], [F, S], [M, M]],
        )
        .unwrap();
        // Creation pushes the `s` face out by 1e-4 of the length.
        assert!((d.hi().y - 1.0001).abs() < 1e-15);
        let atoms = [v(0.5, 0.2, 0.5), v(0.1, 3.0, 1.0), v(0.9, 0.4, 2.5)];
        d.shrink_wrap(&atoms).unwrap();
        // y upper: 3.0 + 1e-4 * 1; fixed y lower stays 0.
        assert!((d.hi().y - 3.0001).abs() < 1e-15);
        assert_eq!(d.lo().y, 0.0);
        // z lower: atoms reach 0.5 only, but `m` keeps the creation value 0.
        assert_eq!(d.lo().z, 0.0);
        // z upper: atoms reach 2.5 > 2, so 2.5 + 1e-4 * 2.
        assert!((d.hi().z - 2.5002).abs() < 1e-15);
        // Periodic x untouched.
        assert_eq!((d.lo().x, d.hi().x), (0.0, 1.0));
        // Empty set: no change.
        let before = d.clone();
        d.shrink_wrap(&[]).unwrap();
        assert_eq!(d, before);
        assert!(d.shrink_wrap(&[v(0.0, f64::NAN, 0.0)]).is_err());
    }

    proptest::proptest! {
        /// Any finite position wraps into the box, and unwrapping with the
        /// updated image flags gives it back.
        #[test]
        fn wrap_round_trip_property(x in -50.0f64..50.0, y in -50.0f64..50.0, z in -50.0f64..50.0,
                                    i0 in -5i32..5) {
            let d = Domain::new(v(-0.3, 0.1, 0.0), v(0.7, 0.35, 2.0), 3, [[P, P], [P, P], [F, S]]).unwrap();
            let x0 = v(x, y, z);
            let mut w = x0;
            let mut image = [i0, -i0, 0];
            let start = d.unwrap(&x0, &image);
            d.wrap(&mut w, &mut image);
            proptest::prop_assert!(w.x >= -0.3 && w.x < 0.7 && w.y >= 0.1 && w.y < 0.35);
            proptest::prop_assert_eq!(w.z, z);
            // |x| <= 50 with lengths ~0.25..1: shifts lose at most a few ulps of 50.
            proptest::prop_assert!((d.unwrap(&w, &image) - start).amax() < 1e-12);
        }

        /// The minimum image is within half a box length and differs from
        /// the input by whole box lengths.
        #[test]
        fn minimum_image_property(x in -10.0f64..10.0, y in -10.0f64..10.0) {
            let d = Domain::new(v(0.0, 0.0, 0.0), v(1.5, 0.4, 1.0), 3, [[P, P], [P, P], [F, F]]).unwrap();
            let r = d.minimum_image(&v(x, y, 3.0));
            proptest::prop_assert!(r.x.abs() <= 0.75 + 1e-12 && r.y.abs() <= 0.2 + 1e-12);
            let kx = (x - r.x) / 1.5;
            // Whole numbers of lengths up to round-off of |x| <= 10.
            proptest::prop_assert!((kx - kx.round()).abs() < 1e-12);
            proptest::prop_assert_eq!(r.z, 3.0);
        }
    }
}
