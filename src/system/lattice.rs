//! Lattices (LAMMPS `lattice`) and the lattice points that `create_atoms`
//! fills a box or region with.
//!
//! A lattice is a unit cell (edge vectors `a1, a2, a3`) with basis points
//! given in cell fractions, mapped into the box by a scale factor, a
//! rotation (`orient`) and a shift (`origin`): the point of cell `(i, j, k)`
//! and basis `b` is at `R (s [a1 a2 a3] ((i, j, k) + b)) + origin * spacing`,
//! where `R` has the normalized orient vectors as rows and `s` is the scale
//! factor.
//!
//! The scale argument is the lattice constant in distance units, except in
//! `lj` units where it is a reduced density `rho*`: then
//! `s^dim = (n_basis / V_cell) / rho*`, so that the created points have
//! number density `rho*`.
//!
//! Enumeration follows LAMMPS `create_atoms`: a point is taken when it is in
//! the (sub-)box `[lo, hi)` and in the region (surface included). Along a
//! periodic dimension the box is shifted down by `1e-6 L` at the lower box
//! face and `2e-6 L` at the upper one, so that a point on both periodic faces
//! is created once, at the lower face, whatever the round-off.

use crate::system::domain::Domain;
use crate::system::region::Region;
use nalgebra::{Matrix3, Vector3};

/// Fraction of the box length by which the insertion box is shifted at
/// periodic faces (LAMMPS create_atoms `EPSILON`).
const PERIODIC_EPSILON: f64 = 1.0e-6;

/// Largest number of candidate points (cells times basis) one enumeration
/// may scan; beyond it the lattice is almost surely too fine for the box.
const MAX_CANDIDATES: f64 = 1.0e10;

/// Unit system of the run, as far as the lattice cares (LAMMPS `units`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Units {
    /// Lennard-Jones reduced units: the scale is a reduced density.
    Lj,
    /// `real`.
    Real,
    /// `metal`.
    Metal,
    /// `si`.
    Si,
    /// `cgs`.
    Cgs,
    /// `electron`.
    Electron,
    /// `micro`.
    Micro,
    /// `nano`.
    Nano,
}

/// A unit cell given explicitly (LAMMPS style `custom`).
#[derive(Debug, Clone, PartialEq)]
pub struct CustomCell {
    /// Edge vectors of the unit cell.
    pub a: [Vector3<f64>; 3],
    /// Basis points in fractions of the cell, each component in `[0, 1)`.
    pub basis: Vec<Vector3<f64>>,
}

/// Lattice style (LAMMPS `lattice` styles).
#[derive(Debug, Clone, PartialEq)]
pub enum LatticeStyle {
    /// No unit cell: only spacings (all equal to the scale); cannot create atoms.
    None,
    /// 3D simple cubic, 1 basis point.
    Sc,
    /// 3D body-centred cubic, 2 basis points.
    Bcc,
    /// 3D face-centred cubic, 4 basis points.
    Fcc,
    /// 3D hexagonal close-packed, 4 basis points in a `1 x sqrt(3) x sqrt(8/3)` cell.
    Hcp,
    /// 3D diamond, 8 basis points.
    Diamond,
    /// 2D square, 1 basis point.
    Sq,
    /// 2D square with a centred point, 2 basis points.
    Sq2,
    /// 2D hexagonal, 2 basis points in a `1 x sqrt(3)` cell.
    Hex,
    /// Any cell, 2D or 3D.
    Custom(CustomCell),
}

impl LatticeStyle {
    /// Script name of the style.
    pub fn name(&self) -> &'static str {
        match self {
            LatticeStyle::None => "none",
            LatticeStyle::Sc => "sc",
            LatticeStyle::Bcc => "bcc",
            LatticeStyle::Fcc => "fcc",
            LatticeStyle::Hcp => "hcp",
            LatticeStyle::Diamond => "diamond",
            LatticeStyle::Sq => "sq",
            LatticeStyle::Sq2 => "sq2",
            LatticeStyle::Hex => "hex",
            LatticeStyle::Custom(_) => "custom",
        }
    }

    /// The dimension the style is made for, `None` for styles usable in both.
    fn dimension(&self) -> Option<usize> {
        match self {
            LatticeStyle::Sc
            | LatticeStyle::Bcc
            | LatticeStyle::Fcc
            | LatticeStyle::Hcp
            | LatticeStyle::Diamond => Some(3),
            LatticeStyle::Sq | LatticeStyle::Sq2 | LatticeStyle::Hex => Some(2),
            LatticeStyle::None | LatticeStyle::Custom(_) => None,
        }
    }

    /// Edge vectors and basis of the unit cell.
    fn cell(&self) -> ([Vector3<f64>; 3], Vec<Vector3<f64>>) {
        let cube = [Vector3::x(), Vector3::y(), Vector3::z()];
        let b = |pts: &[[f64; 3]]| pts.iter().map(|p| Vector3::from(*p)).collect::<Vec<_>>();
        let hex_cell = [
            Vector3::x(),
            Vector3::new(0.0, 3f64.sqrt(), 0.0),
            Vector3::z(),
        ];
        match self {
            LatticeStyle::None => (cube, Vec::new()),
            LatticeStyle::Sc | LatticeStyle::Sq => (cube, b(&[[0.0, 0.0, 0.0]])),
            LatticeStyle::Bcc => (cube, b(&[[0.0, 0.0, 0.0], [0.5, 0.5, 0.5]])),
            LatticeStyle::Fcc => (
                cube,
                b(&[
                    [0.0, 0.0, 0.0],
                    [0.5, 0.5, 0.0],
                    [0.5, 0.0, 0.5],
                    [0.0, 0.5, 0.5],
                ]),
            ),
            LatticeStyle::Hcp => (
                [
                    Vector3::x(),
                    Vector3::new(0.0, 3f64.sqrt(), 0.0),
                    Vector3::new(0.0, 0.0, (8.0f64 / 3.0).sqrt()),
                ],
                b(&[
                    [0.0, 0.0, 0.0],
                    [0.5, 0.5, 0.0],
                    [0.5, 5.0 / 6.0, 0.5],
                    [0.0, 1.0 / 3.0, 0.5],
                ]),
            ),
            LatticeStyle::Diamond => (
                cube,
                b(&[
                    [0.0, 0.0, 0.0],
                    [0.0, 0.5, 0.5],
                    [0.5, 0.0, 0.5],
                    [0.5, 0.5, 0.0],
                    [0.25, 0.25, 0.25],
                    [0.25, 0.75, 0.75],
                    [0.75, 0.25, 0.75],
                    [0.75, 0.75, 0.25],
                ]),
            ),
            LatticeStyle::Sq2 => (cube, b(&[[0.0, 0.0, 0.0], [0.5, 0.5, 0.0]])),
            LatticeStyle::Hex => (hex_cell, b(&[[0.0, 0.0, 0.0], [0.5, 0.5, 0.0]])),
            LatticeStyle::Custom(cell) => (cell.a, cell.basis.clone()),
        }
    }
}

/// Arguments of the `lattice` command, with LAMMPS defaults for the keywords.
#[derive(Debug, Clone, PartialEq)]
pub struct LatticeParams {
    /// The style.
    pub style: LatticeStyle,
    /// Lattice constant (distance units), or reduced density in `lj` units.
    pub scale: f64,
    /// Unit system of the run.
    pub units: Units,
    /// Dimension of the run (2 or 3).
    pub dimension: usize,
    /// `origin`: shift in fractions of the lattice spacings, each in `[0, 1)`.
    pub origin: Vector3<f64>,
    /// `orient x/y/z`: the lattice directions along box x, y, z (integers,
    /// mutually orthogonal, right-handed).
    pub orient: [[i32; 3]; 3],
    /// `spacing`: lattice spacings in unit-cell lengths (multiplied by the
    /// scale factor), instead of the computed ones.
    pub spacing: Option<Vector3<f64>>,
}

impl LatticeParams {
    /// Parameters with the keyword defaults: origin 0, orient identity,
    /// computed spacings.
    pub fn new(style: LatticeStyle, scale: f64, units: Units, dimension: usize) -> Self {
        LatticeParams {
            style,
            scale,
            units,
            dimension,
            origin: Vector3::zeros(),
            orient: [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
            spacing: None,
        }
    }
}

/// One created lattice point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeSite {
    /// Position in the box.
    pub position: Vector3<f64>,
    /// Unit-cell indices `(i, j, k)`: with `basis`, a name of the point that
    /// is the same whatever the decomposition (sort by it to number atoms
    /// independently of the number of ranks).
    pub cell: [i64; 3],
    /// Index of the basis point in the cell (LAMMPS `basis` keyword counts
    /// from 1; this counts from 0).
    pub basis: usize,
}

/// The part of the box a caller fills: the whole box, or one rank's
/// sub-box. The flags tell which faces are faces of the global box, where
/// the periodic rule applies (comparing coordinates instead would be
/// fragile under round-off).
#[derive(Debug, Clone, PartialEq)]
pub struct SubBox {
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    at_box_lo: [bool; 3],
    at_box_hi: [bool; 3],
}

impl SubBox {
    /// The whole box of `domain`.
    pub fn whole(domain: &Domain) -> Self {
        SubBox {
            lo: domain.lo(),
            hi: domain.hi(),
            at_box_lo: [true; 3],
            at_box_hi: [true; 3],
        }
    }

    /// The sub-box `[lo, hi)`; `at_box_lo[d]` (`at_box_hi[d]`) tells whether
    /// its lower (upper) face in dimension `d` is the box face.
    pub fn new(
        lo: Vector3<f64>,
        hi: Vector3<f64>,
        at_box_lo: [bool; 3],
        at_box_hi: [bool; 3],
    ) -> Result<Self, String> {
        for d in 0..3 {
            if !(lo[d].is_finite() && hi[d].is_finite() && lo[d] < hi[d]) {
                return Err(format!(
                    "sub-box bounds must be finite with lo < hi, got {} and {} in dimension {d}",
                    lo[d], hi[d]
                ));
            }
        }
        Ok(SubBox {
            lo,
            hi,
            at_box_lo,
            at_box_hi,
        })
    }
}

/// A lattice mapped into the box.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    style: LatticeStyle,
    dimension: usize,
    /// Columns: cell edge vectors times the scale factor.
    cell: Matrix3<f64>,
    /// Rows: normalized orient vectors.
    rotation: Matrix3<f64>,
    basis: Vec<Vector3<f64>>,
    scale_factor: f64,
    spacings: Vector3<f64>,
    /// Shift in box units: origin fractions times the spacings.
    shift: Vector3<f64>,
}

impl Default for Lattice {
    /// LAMMPS's default `lattice none 1.0`: spacings of one distance unit.
    fn default() -> Self {
        Lattice::spacing_only(1.0)
    }
}

impl Lattice {
    /// `lattice none scale`: spacings all equal to `scale` (> 0), whatever
    /// the units; cannot create atoms.
    pub fn none(scale: f64) -> Result<Self, String> {
        check_scale(scale)?;
        Ok(Self::spacing_only(scale))
    }

    /// The `none` lattice of a valid scale.
    fn spacing_only(scale: f64) -> Self {
        Lattice {
            style: LatticeStyle::None,
            dimension: 3,
            cell: Matrix3::identity() * scale,
            rotation: Matrix3::identity(),
            basis: Vec::new(),
            scale_factor: scale,
            spacings: Vector3::repeat(scale),
            shift: Vector3::zeros(),
        }
    }

    /// Builds the lattice of `params`, with the checks of LAMMPS `lattice`.
    pub fn new(params: &LatticeParams) -> Result<Self, String> {
        let name = params.style.name();
        if params.style == LatticeStyle::None {
            return Self::none(params.scale);
        }
        check_scale(params.scale)?;
        if params.dimension != 2 && params.dimension != 3 {
            return Err(format!(
                "dimension must be 2 or 3, got {}",
                params.dimension
            ));
        }
        if let Some(dim) = params.style.dimension() {
            if dim != params.dimension {
                return Err(format!(
                    "lattice style {name} is for {dim}d simulations, this one is {}d",
                    params.dimension
                ));
            }
        }
        let (a, basis) = params.style.cell();
        check_cell(&a, &basis)?;
        check_origin(&params.origin)?;
        let rotation = orient_matrix(&params.orient)?;
        if params.dimension == 2 {
            check_2d(params, &a, &basis)?;
        }
        let edges = Matrix3::from_columns(&a);
        let volume = edges.determinant().abs();
        let scale_factor = match params.units {
            // Number density n_basis / (s^dim V) must equal rho*.
            Units::Lj => {
                (basis.len() as f64 / volume / params.scale).powf(1.0 / params.dimension as f64)
            }
            _ => params.scale,
        };
        let cell = edges * scale_factor;
        let spacings = match params.spacing {
            Some(spacing) => {
                if spacing.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
                    return Err(format!(
                        "lattice spacings must be positive numbers, got {} {} {}",
                        spacing.x, spacing.y, spacing.z
                    ));
                }
                spacing * scale_factor
            }
            None => cell_extent(&(rotation * cell)),
        };
        Ok(Lattice {
            style: params.style.clone(),
            dimension: params.dimension,
            cell,
            rotation,
            basis,
            scale_factor,
            spacings,
            shift: params.origin.component_mul(&spacings),
        })
    }

    /// The style.
    pub fn style(&self) -> &LatticeStyle {
        &self.style
    }

    /// Lattice spacings `xlattice, ylattice, zlattice`: the factors that turn
    /// `units lattice` numbers into distances. Per LAMMPS region rules, block
    /// and prism bounds use the spacing of their own dimension (prism tilts
    /// `xy`, `xz` the x spacing, `yz` the y one); a cylinder or cone scales
    /// its axial bounds by the axis spacing, `c1, c2` by theirs, and radii by
    /// the spacing of `c1`'s dimension; a sphere's radius uses the x spacing;
    /// a plane's point and normal use all three.
    pub fn spacings(&self) -> Vector3<f64> {
        self.spacings
    }

    /// The multiplicative factor between the unit cell and the box.
    pub fn scale_factor(&self) -> f64 {
        self.scale_factor
    }

    /// Basis points in cell fractions.
    pub fn basis(&self) -> &[Vector3<f64>] {
        &self.basis
    }

    /// Box position of the lattice-coordinate point `u` (cell index plus
    /// basis fraction).
    pub fn lattice_to_box(&self, u: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * (self.cell * u) + self.shift
    }

    /// Lattice coordinates of the box position `x`.
    fn box_to_lattice(&self, x: &Vector3<f64>, cell_inverse: &Matrix3<f64>) -> Vector3<f64> {
        cell_inverse * (self.rotation.transpose() * (x - self.shift))
    }

    /// The lattice points in `sub` (half-open, with the periodic rule of
    /// the module docs) and in `region` if given, in LAMMPS order: cells by
    /// z, then y, then x index, and basis points innermost. In 2D only the
    /// z = 0 layer is created.
    pub fn sites(
        &self,
        domain: &Domain,
        sub: &SubBox,
        region: Option<&dyn Region>,
    ) -> Result<Vec<LatticeSite>, String> {
        if self.basis.is_empty() {
            return Err(
                "cannot create atoms with lattice style none: define a lattice first".to_string(),
            );
        }
        if self.dimension != domain.dimension() {
            return Err(format!(
                "the lattice was defined for {}d but the simulation is {}d",
                self.dimension,
                domain.dimension()
            ));
        }
        let (accept_lo, accept_hi) = acceptance_bounds(domain, sub);
        let (scan_lo, scan_hi) = scan_bounds(sub, region);
        let cell_inverse = self
            .cell
            .try_inverse()
            .ok_or_else(|| "the lattice unit cell is degenerate".to_string())?;
        let (first, last) = self.cell_range(&scan_lo, &scan_hi, &cell_inverse)?;
        let mut sites = Vec::new();
        for k in first[2]..=last[2] {
            for j in first[1]..=last[1] {
                for i in first[0]..=last[0] {
                    let cell = Vector3::new(i as f64, j as f64, k as f64);
                    for (m, b) in self.basis.iter().enumerate() {
                        let x = self.lattice_to_box(&(cell + b));
                        let in_sub = (0..3).all(|d| x[d] >= accept_lo[d] && x[d] < accept_hi[d]);
                        if in_sub && region.is_none_or(|r| r.contains(&x)) {
                            sites.push(LatticeSite {
                                position: x,
                                cell: [i, j, k],
                                basis: m,
                            });
                        }
                    }
                }
            }
        }
        Ok(sites)
    }

    /// Range of cell indices whose points may fall in the scan box: the
    /// lattice-space bounding box of its corners, widened by one cell
    /// against round-off (as LAMMPS does); in 2D only the `k = 0` layer.
    fn cell_range(
        &self,
        lo: &Vector3<f64>,
        hi: &Vector3<f64>,
        cell_inverse: &Matrix3<f64>,
    ) -> Result<([i64; 3], [i64; 3]), String> {
        let mut u_lo = Vector3::repeat(f64::INFINITY);
        let mut u_hi = Vector3::repeat(f64::NEG_INFINITY);
        for corner in 0..8 {
            let x = Vector3::from_fn(|d, _| if corner & (1 << d) == 0 { lo[d] } else { hi[d] });
            let u = self.box_to_lattice(&x, cell_inverse);
            u_lo = u_lo.inf(&u);
            u_hi = u_hi.sup(&u);
        }
        let mut first = u_lo.map(|u| u.floor() - 1.0);
        let mut last = u_hi.map(|u| u.ceil() + 1.0);
        if self.dimension == 2 {
            // A 2D lattice lives in the z = 0 plane: only the k = 0 layer,
            // however thick the box is in z (a deliberate guard: LAMMPS
            // would stack layers if the z extent allowed it).
            first.z = 0.0;
            last.z = 0.0;
        }
        let candidates = (last - first + Vector3::repeat(1.0)).product() * self.basis.len() as f64;
        if !(candidates.is_finite() && candidates <= MAX_CANDIDATES) {
            return Err(format!(
                "creating atoms would scan {candidates:.3e} lattice points (limit {MAX_CANDIDATES:.0e}): \
                 the lattice is too fine for the box or region"
            ));
        }
        // Bounded by the check above, so the conversions are exact.
        Ok((
            [first.x as i64, first.y as i64, first.z as i64],
            [last.x as i64, last.y as i64, last.z as i64],
        ))
    }
}

/// The half-open interval `[lo, hi)` a point must be in, with the periodic
/// shift at box faces.
fn acceptance_bounds(domain: &Domain, sub: &SubBox) -> (Vector3<f64>, Vector3<f64>) {
    let lengths = domain.lengths();
    let mut lo = sub.lo;
    let mut hi = sub.hi;
    for d in 0..3 {
        if domain.is_periodic(d) {
            let epsilon = lengths[d] * PERIODIC_EPSILON;
            if sub.at_box_lo[d] {
                lo[d] -= epsilon;
            }
            if sub.at_box_hi[d] {
                hi[d] -= 2.0 * epsilon;
            }
        }
    }
    (lo, hi)
}

/// The box to scan: the sub-box narrowed to the region's bounding box.
fn scan_bounds(sub: &SubBox, region: Option<&dyn Region>) -> (Vector3<f64>, Vector3<f64>) {
    let mut lo = sub.lo;
    let mut hi = sub.hi;
    if let Some((r_lo, r_hi)) = region.and_then(|r| r.bounding_box()) {
        // min/max (not clamp) so that an odd bound can never panic; lo <= hi
        // holds even when the region misses the sub-box.
        lo = lo.sup(&r_lo).inf(&sub.hi);
        hi = hi.inf(&r_hi).sup(&lo);
    }
    (lo, hi)
}

/// Extent of the unit cell (columns of `cell`) along x, y, z: the spread of
/// its eight corners (LAMMPS's computed lattice spacings).
fn cell_extent(cell: &Matrix3<f64>) -> Vector3<f64> {
    let mut lo = Vector3::zeros();
    let mut hi = Vector3::zeros();
    for corner in 1..8u32 {
        let p = (0..3)
            .filter(|bit| corner & (1 << bit) != 0)
            .map(|bit| cell.column(bit).into_owned())
            .sum::<Vector3<f64>>();
        lo = lo.inf(&p);
        hi = hi.sup(&p);
    }
    hi - lo
}

/// Validates the scale argument.
fn check_scale(scale: f64) -> Result<(), String> {
    if scale.is_finite() && scale > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "lattice scale must be a positive number, got {scale}"
        ))
    }
}

/// Validates the cell vectors and basis points.
fn check_cell(a: &[Vector3<f64>; 3], basis: &[Vector3<f64>]) -> Result<(), String> {
    if a.iter().flat_map(|v| v.iter()).any(|c| !c.is_finite()) {
        return Err("lattice cell vectors a1, a2, a3 must be finite".to_string());
    }
    // Volume relative to the product of edge lengths: 1 for an orthogonal
    // cell, 0 for a flat one; 1e-12 is far below any sensible cell.
    let lengths: f64 = a.iter().map(|v| v.norm()).product();
    if Matrix3::from_columns(a).determinant().abs() <= 1e-12 * lengths {
        return Err("lattice cell vectors a1, a2, a3 must not be coplanar".to_string());
    }
    if basis.is_empty() {
        return Err("a custom lattice needs at least one basis point".to_string());
    }
    for b in basis {
        if b.iter().any(|c| !(*c >= 0.0 && *c < 1.0)) {
            return Err(format!(
                "lattice basis coordinates must be in [0, 1), got {} {} {}",
                b.x, b.y, b.z
            ));
        }
    }
    Ok(())
}

/// Validates the origin fractions.
fn check_origin(origin: &Vector3<f64>) -> Result<(), String> {
    if origin.iter().any(|c| !(*c >= 0.0 && *c < 1.0)) {
        return Err(format!(
            "lattice origin values must be in [0, 1), got {} {} {}",
            origin.x, origin.y, origin.z
        ));
    }
    Ok(())
}

/// The rotation with the normalized orient vectors as rows; they must be
/// non-zero, mutually orthogonal and right-handed.
fn orient_matrix(orient: &[[i32; 3]; 3]) -> Result<Matrix3<f64>, String> {
    let v: Vec<Vector3<f64>> = orient
        .iter()
        .map(|o| Vector3::new(f64::from(o[0]), f64::from(o[1]), f64::from(o[2])))
        .collect();
    let names = ["x", "y", "z"];
    for (n, vec) in names.iter().zip(&v) {
        if vec.norm_squared() == 0.0 {
            return Err(format!("lattice orient {n} must not be 0 0 0"));
        }
    }
    // Integer components below 2^31: the products are exact in f64.
    if v[0].dot(&v[1]) != 0.0 || v[1].dot(&v[2]) != 0.0 || v[0].dot(&v[2]) != 0.0 {
        return Err("lattice orient vectors must be mutually orthogonal".to_string());
    }
    if v[0].cross(&v[1]).dot(&v[2]) <= 0.0 {
        return Err("lattice orient vectors must be right-handed (x cross y along z)".to_string());
    }
    Ok(Matrix3::from_rows(&[
        v[0].normalize().transpose(),
        v[1].normalize().transpose(),
        v[2].normalize().transpose(),
    ]))
}

/// The 2D restrictions: everything stays in the z = 0 plane.
fn check_2d(
    params: &LatticeParams,
    a: &[Vector3<f64>; 3],
    basis: &[Vector3<f64>],
) -> Result<(), String> {
    let [ox, oy, oz] = params.orient;
    if params.origin.z != 0.0 {
        return Err("in 2d the lattice origin z must be 0".to_string());
    }
    if ox[2] != 0 || oy[2] != 0 || oz[0] != 0 || oz[1] != 0 {
        return Err(
            "in 2d the lattice orient x and y must have z = 0 and orient z must be 0 0 1"
                .to_string(),
        );
    }
    if a[0].z != 0.0 || a[1].z != 0.0 || a[2].x != 0.0 || a[2].y != 0.0 {
        return Err("in 2d the lattice a1, a2 must lie in the xy plane and a3 along z".to_string());
    }
    if basis.iter().any(|b| b.z != 0.0) {
        return Err("in 2d the lattice basis points must have z = 0".to_string());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::domain::Boundary;
    use crate::system::region::{Block, ShapeRegion, Side, Sphere};

    const P: Boundary = Boundary::Periodic;
    const F: Boundary = Boundary::Fixed;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    fn lattice(style: LatticeStyle, scale: f64, dimension: usize) -> Lattice {
        Lattice::new(&LatticeParams::new(style, scale, Units::Si, dimension))
            .expect("valid lattice")
    }

    fn periodic_box(hi: Vector3<f64>) -> Domain {
        Domain::new(Vector3::zeros(), hi, 3, [[P, P]; 3]).expect("valid box")
    }

    fn count(l: &Lattice, d: &Domain, region: Option<&dyn Region>) -> usize {
        l.sites(d, &SubBox::whole(d), region)
            .expect("enumerates")
            .len()
    }

    /// The paper's Ex. 1: dx = 0.01 in a 10 x 5 x 15 cm block, periodic in x
    /// and y, fixed in z, gives exactly 10 * 5 * 15 = 750 interior particles,
    /// with or without a half-cell origin shift, and by box or by region.
    #[test]
    fn paper_example_1_has_750_points() {
        let d = Domain::new(
            Vector3::zeros(),
            v(0.1, 0.05, 0.15),
            3,
            [[P, P], [P, P], [F, F]],
        )
        .unwrap();
        let sc = lattice(LatticeStyle::Sc, 0.01, 3);
        assert_eq!(count(&sc, &d, None), 750);
        let mut params = LatticeParams::new(LatticeStyle::Sc, 0.01, Units::Si, 3);
        params.origin = v(0.5, 0.5, 0.5);
        let shifted = Lattice::new(&params).unwrap();
        let sites = shifted.sites(&d, &SubBox::whole(&d), None).unwrap();
        assert_eq!(sites.len(), 750);
        // First point at half a spacing from the corner (1 ulp of 0.005).
        assert!((sites[0].position - v(0.005, 0.005, 0.005)).amax() < 1e-17);
        // A taller box with walls below: the region picks the same 750.
        let tall = Domain::new(
            v(0.0, 0.0, -0.03),
            v(0.1, 0.05, 0.2),
            3,
            [[P, P], [P, P], [F, F]],
        )
        .unwrap();
        let block = ShapeRegion::new(
            Block::new(
                v(f64::NEG_INFINITY, f64::NEG_INFINITY, 0.0),
                v(f64::INFINITY, f64::INFINITY, 0.145),
            )
            .unwrap(),
            Side::In,
        );
        assert_eq!(count(&sc, &tall, Some(&block)), 750);
    }

    #[test]
    fn cubic_cells_have_their_basis_counts() {
        let d = periodic_box(v(3.0, 3.0, 3.0));
        // 27 cells of edge 1 in a periodic 3 x 3 x 3 box.
        assert_eq!(count(&lattice(LatticeStyle::Sc, 1.0, 3), &d, None), 27);
        assert_eq!(count(&lattice(LatticeStyle::Bcc, 1.0, 3), &d, None), 2 * 27);
        assert_eq!(count(&lattice(LatticeStyle::Fcc, 1.0, 3), &d, None), 4 * 27);
        assert_eq!(
            count(&lattice(LatticeStyle::Diamond, 1.0, 3), &d, None),
            8 * 27
        );
        // hcp: cell 1 x sqrt(3) x sqrt(8/3), 4 points; a 2 x 2 x 2 cell box.
        let h = lattice(LatticeStyle::Hcp, 1.0, 3);
        let dh = periodic_box(2.0 * h.spacings());
        assert_eq!(count(&h, &dh, None), 4 * 8);
    }

    #[test]
    fn hex_and_square_2d_counts() {
        let hex = lattice(LatticeStyle::Hex, 0.5, 2);
        // Spacings 0.5 and 0.5 sqrt(3); z spacing is the scale (8 corners).
        assert_eq!(hex.spacings(), v(0.5, 0.5 * 3f64.sqrt(), 0.5));
        let s = hex.spacings();
        let d = Domain::new(
            v(0.0, 0.0, -0.5 * s.z),
            v(4.0 * s.x, 3.0 * s.y, 0.5 * s.z),
            2,
            [[P, P]; 3],
        )
        .unwrap();
        let sites = hex.sites(&d, &SubBox::whole(&d), None).unwrap();
        assert_eq!(sites.len(), 2 * 4 * 3);
        assert!(sites.iter().all(|p| p.position.z == 0.0));
        // A box much thicker in z than the spacing still gets one layer.
        let sq = lattice(LatticeStyle::Sq, 0.1, 2);
        let thick = Domain::new(v(0.0, 0.0, -0.5), v(1.0, 1.0, 0.5), 2, [[P, P]; 3]).unwrap();
        assert_eq!(count(&sq, &thick, None), 100);
        let sq2 = lattice(LatticeStyle::Sq2, 1.0, 2);
        let d2 = Domain::new(v(0.0, 0.0, -0.5), v(5.0, 2.0, 0.5), 2, [[P, P]; 3]).unwrap();
        assert_eq!(count(&sq2, &d2, None), 2 * 10);
    }

    #[test]
    fn lj_scale_is_a_reduced_density() {
        // fcc rho* = 0.8442: the cube edge is (4 / 0.8442)^(1/3) = 1.6796...
        let fcc =
            Lattice::new(&LatticeParams::new(LatticeStyle::Fcc, 0.8442, Units::Lj, 3)).unwrap();
        let a = (4.0f64 / 0.8442).cbrt();
        assert!((fcc.scale_factor() - a).abs() < 1e-14);
        assert!((a - 1.6796).abs() < 1e-4); // the value LAMMPS prints
                                            // Number density of created points equals rho* (2D hex, 5 x 4 cells).
        let hex = Lattice::new(&LatticeParams::new(LatticeStyle::Hex, 0.8, Units::Lj, 2)).unwrap();
        let s = hex.spacings();
        let d = Domain::new(
            v(0.0, 0.0, -0.5),
            v(5.0 * s.x, 4.0 * s.y, 0.5),
            2,
            [[P, P]; 3],
        )
        .unwrap();
        let n = count(&hex, &d, None) as f64;
        assert_eq!(n, 40.0);
        // Area product of a few roundings: relative 1e-14.
        assert!((n / d.volume() - 0.8).abs() < 1e-13);
        // Non-lj units: the scale is the lattice constant.
        assert_eq!(
            lattice(LatticeStyle::Fcc, 3.52, 3).spacings(),
            v(3.52, 3.52, 3.52)
        );
    }

    #[test]
    fn orient_rotates_the_cell() {
        let mut params = LatticeParams::new(LatticeStyle::Fcc, 3.52, Units::Metal, 3);
        params.orient = [[1, 1, 0], [-1, 1, 0], [0, 0, 1]];
        let l = Lattice::new(&params).unwrap();
        // LAMMPS prints 4.97803 4.97803 3.52 for this lattice.
        let s = l.spacings();
        assert!((s.x - 3.52 * 2f64.sqrt()).abs() < 1e-12 && (s.y - s.x).abs() < 1e-12);
        assert!((s.z - 3.52).abs() < 1e-12);
        // The [110]/[-110]/[001] box of those spacings holds 2 cubes: 8 points.
        let d = periodic_box(s);
        assert_eq!(count(&l, &d, None), 8);
        params.orient = [[1, 1, 0], [1, -1, 0], [0, 0, 1]];
        assert!(Lattice::new(&params).unwrap_err().contains("right-handed"));
        params.orient = [[1, 1, 0], [1, 0, 0], [0, 0, 1]];
        assert!(Lattice::new(&params).unwrap_err().contains("orthogonal"));
    }

    #[test]
    fn origin_shifts_points_by_spacing_fractions() {
        let d = Domain::new(Vector3::zeros(), v(2.6, 3.0, 3.0), 3, [[F, F]; 3]).unwrap();
        assert_eq!(count(&lattice(LatticeStyle::Sc, 1.0, 3), &d, None), 27); // x: 0, 1, 2
        let mut params = LatticeParams::new(LatticeStyle::Sc, 1.0, Units::Si, 3);
        params.origin = v(0.7, 0.0, 0.0);
        let l = Lattice::new(&params).unwrap();
        let sites = l.sites(&d, &SubBox::whole(&d), None).unwrap();
        assert_eq!(sites.len(), 18); // x: 0.7, 1.7 (2.7 is outside)
        assert_eq!(sites[0].position, v(0.7, 0.0, 0.0));
        params.origin = v(1.0, 0.0, 0.0);
        assert!(Lattice::new(&params).is_err());
    }

    #[test]
    fn periodic_faces_never_duplicate() {
        // Box lengths written as decimals that are not exact multiples of
        // the spacing in binary: the periodic rule keeps exactly n points.
        for n in 1..=40 {
            for a in [0.1, 0.01, 0.3, 0.7] {
                let length: f64 = format!("{:.6}", n as f64 * a).parse().unwrap();
                let d = Domain::new(Vector3::zeros(), v(length, a, a), 3, [[P, P]; 3]).unwrap();
                let sc = lattice(LatticeStyle::Sc, a, 3);
                assert_eq!(count(&sc, &d, None), n, "n = {n}, a = {a}");
            }
        }
    }

    #[test]
    fn sub_boxes_partition_the_points() {
        let d = periodic_box(v(1.0, 1.0, 1.0));
        let fcc = lattice(LatticeStyle::Fcc, 0.1, 3);
        let mut whole = fcc.sites(&d, &SubBox::whole(&d), None).unwrap();
        assert_eq!(whole.len(), 4000);
        // Three ranks along x, cut at 0.3 (on lattice planes) and 0.65.
        let cuts = [0.0, 0.3, 0.65, 1.0];
        let mut parts = Vec::new();
        for r in 0..3 {
            let sub = SubBox::new(
                v(cuts[r], 0.0, 0.0),
                v(cuts[r + 1], 1.0, 1.0),
                [r == 0, true, true],
                [r == 2, true, true],
            )
            .unwrap();
            parts.extend(fcc.sites(&d, &sub, None).unwrap());
        }
        let key = |s: &LatticeSite| (s.cell, s.basis);
        whole.sort_by_key(key);
        parts.sort_by_key(key);
        assert_eq!(parts, whole);
    }

    #[test]
    fn region_points_include_the_region_surface() {
        let d = periodic_box(v(10.0, 10.0, 10.0));
        let sc = lattice(LatticeStyle::Sc, 1.0, 3);
        let block = ShapeRegion::new(
            Block::new(v(2.0, 2.0, 2.0), v(5.0, 5.0, 5.0)).unwrap(),
            Side::In,
        );
        // Closed region: 2, 3, 4, 5 in each dimension.
        assert_eq!(count(&sc, &d, Some(&block)), 64);
        // Ball of radius 2 at a lattice point: brute-force count of integer
        // points with i^2 + j^2 + k^2 <= 4 is 33.
        let ball = ShapeRegion::new(Sphere::new(v(5.0, 5.0, 5.0), 2.0).unwrap(), Side::In);
        assert_eq!(count(&sc, &d, Some(&ball)), 33);
        // Side out: the complement within the box.
        let hole = ShapeRegion::new(Sphere::new(v(5.0, 5.0, 5.0), 2.0).unwrap(), Side::Out);
        assert_eq!(count(&sc, &d, Some(&hole)), 1000 - 33);
        // A region outside the sub-box yields nothing, without error.
        let far = ShapeRegion::new(
            Block::new(v(20.0, 20.0, 20.0), v(30.0, 30.0, 30.0)).unwrap(),
            Side::In,
        );
        assert_eq!(count(&sc, &d, Some(&far)), 0);
    }

    #[test]
    fn order_is_z_then_y_then_x_then_basis() {
        let d = periodic_box(v(2.0, 2.0, 2.0));
        let sites = lattice(LatticeStyle::Bcc, 1.0, 3)
            .sites(&d, &SubBox::whole(&d), None)
            .unwrap();
        let keys: Vec<_> = sites
            .iter()
            .map(|s| (s.cell[2], s.cell[1], s.cell[0], s.basis))
            .collect();
        let mut sorted = keys.clone();
        sorted.sort();
        assert_eq!(keys, sorted);
        assert_eq!(keys.len(), 16);
    }

    #[test]
    fn errors_instead_of_panics() {
        let d = periodic_box(v(1.0, 1.0, 1.0));
        assert!(Lattice::default()
            .sites(&d, &SubBox::whole(&d), None)
            .is_err());
        assert_eq!(Lattice::default().spacings(), v(1.0, 1.0, 1.0));
        // Dimension mismatch: a 2D style in 3D, a 3D lattice in a 2D box.
        assert!(Lattice::new(&LatticeParams::new(LatticeStyle::Hex, 1.0, Units::Si, 3)).is_err());
        let d2 = Domain::new(v(0.0, 0.0, -0.5), v(1.0, 1.0, 0.5), 2, [[P, P]; 3]).unwrap();
        let sc = lattice(LatticeStyle::Sc, 0.1, 3);
        assert!(sc.sites(&d2, &SubBox::whole(&d2), None).is_err());
        // A spacing far too fine for the box.
        let tiny = lattice(LatticeStyle::Sc, 1e-6, 3);
        let big = periodic_box(v(10.0, 10.0, 10.0));
        assert!(tiny.sites(&big, &SubBox::whole(&big), None).is_err());
        for scale in [0.0, -1.0, f64::NAN] {
            assert!(
                Lattice::new(&LatticeParams::new(LatticeStyle::Sc, scale, Units::Si, 3)).is_err()
            );
        }
        let custom = CustomCell {
            a: [Vector3::x(), Vector3::y(), Vector3::x() + Vector3::y()],
            basis: vec![Vector3::zeros()],
        };
        let err = Lattice::new(&LatticeParams::new(
            LatticeStyle::Custom(custom),
            1.0,
            Units::Si,
            3,
        ))
        .unwrap_err();
        assert!(err.contains("coplanar"), "{err}");
        let mut params = LatticeParams::new(LatticeStyle::Sq, 1.0, Units::Si, 2);
        params.origin = v(0.0, 0.0, 0.5);
        assert!(Lattice::new(&params).is_err());
        params.origin = Vector3::zeros();
        params.spacing = Some(v(1.0, 0.0, 1.0));
        assert!(Lattice::new(&params).is_err());
    }

    #[test]
    fn spacing_keyword_overrides_computed_spacings() {
        let mut params = LatticeParams::new(LatticeStyle::Fcc, 2.0, Units::Si, 3);
        params.orient = [[1, 1, 0], [-1, 1, 0], [0, 0, 1]];
        params.spacing = Some(v(1.0, 2.0, 0.5));
        // Spacings are in unit-cell lengths, times the scale factor.
        assert_eq!(Lattice::new(&params).unwrap().spacings(), v(2.0, 4.0, 1.0));
    }
}
