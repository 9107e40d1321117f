//! Cell binning: a regular grid over the bounding box of the given positions
//! and a counting sort of atoms into its cells, stored in flat arrays
//! (`cell_start` offsets plus atom indices, CSR style, no per-cell `Vec`).
//!
//! Cells may be a fraction of the search radius; a [`Stencil`] then lists,
//! per `(dy, dz)` row of neighbouring cells, how far along x a neighbour can
//! be, pruning rows and corners that lie entirely beyond the radius. Because
//! cells are numbered x-fastest, the cells of one stencil row are contiguous
//! in the sorted arrays, so a search visits a few contiguous slot ranges.

use std::ops::Range;

use nalgebra::Vector3;
use rayon::prelude::*;

use super::NeighborError;

/// Relative margin added to the requested minimum cell size. With it, two
/// points exactly `min_cell_size` apart differ by less than one cell in
/// scaled coordinates even after the rounding of `(x - origin) / size`
/// (a few ulps, about 1e-16 relative), so they always fall in the same or
/// in adjacent cells; the stencil uses the same margin on its radius.
const CELL_MARGIN: f64 = 1.0 + 1.0e-9;

/// Entries after the last slot of [`CellBins::padded`].
pub const PAD: usize = 3;

/// Largest number of cells along one axis (keeps Morton codes in 21 bits).
pub const MAX_CELLS_PER_AXIS: usize = 1 << 21;

/// Cap on the number of cells for `n` atoms: a sparse cloud in a large box
/// then gets larger cells instead of an unbounded, mostly empty grid.
pub fn max_cells_for(n: usize) -> usize {
    n.saturating_mul(2).saturating_add(1024)
}

/// A regular grid of cells covering an axis-aligned bounding box.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    origin: Vector3<f64>,
    size: Vector3<f64>,
    inv_size: Vector3<f64>,
    dims: [usize; 3],
}

impl Default for Grid {
    fn default() -> Self {
        Self {
            origin: Vector3::zeros(),
            size: Vector3::repeat(1.0),
            inv_size: Vector3::repeat(1.0),
            dims: [1, 1, 1],
        }
    }
}

impl Grid {
    /// The grid over the bounding box of `positions` whose cells have an edge
    /// of at least `min_cell_size` along every axis, with at most
    /// `max_cells` cells in all (cells are enlarged, never shrunk, to respect
    /// that cap) and at most [`MAX_CELLS_PER_AXIS`] along each axis. A flat
    /// direction (e.g. all z = 0) gets a single layer of cells.
    pub fn covering(
        positions: &[Vector3<f64>],
        min_cell_size: f64,
        max_cells: usize,
    ) -> Result<Self, NeighborError> {
        if !(min_cell_size.is_finite() && min_cell_size > 0.0) {
            return Err(NeighborError::InvalidBinSize(min_cell_size));
        }
        if let Some(index) = positions
            .par_iter()
            .position_first(|x| !x.iter().all(|c| c.is_finite()))
        {
            return Err(NeighborError::NonFinitePosition { index });
        }
        let (lo, hi) = bounding_box(positions);
        let extent = hi - lo;
        let wanted = min_cell_size * CELL_MARGIN;
        let mut dims = [1usize; 3];
        for (d, n) in dims.iter_mut().enumerate() {
            let fit = (extent[d] / wanted).floor();
            if fit >= 1.0 {
                // `as` saturates; the min keeps the value in range anyway.
                *n = fit.min(MAX_CELLS_PER_AXIS as f64) as usize;
            }
        }
        let max_cells = max_cells.max(1) as u128;
        while dims.iter().map(|&n| n as u128).product::<u128>() > max_cells {
            let widest = (0..3).max_by_key(|&d| (dims[d], d)).unwrap_or(0);
            dims[widest] = dims[widest].div_ceil(2);
        }
        let mut size = Vector3::zeros();
        for d in 0..3 {
            size[d] = if dims[d] > 1 {
                extent[d] / dims[d] as f64
            } else {
                extent[d].max(wanted)
            };
        }
        Ok(Self {
            origin: lo,
            size,
            inv_size: size.map(|s| 1.0 / s),
            dims,
        })
    }

    /// Number of cells along x, y and z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Total number of cells.
    pub fn n_cells(&self) -> usize {
        self.dims.iter().product()
    }

    /// Edge lengths of a cell.
    pub fn cell_size(&self) -> Vector3<f64> {
        self.size
    }

    /// Lower corner of the grid (the bounding-box minimum).
    pub fn origin(&self) -> Vector3<f64> {
        self.origin
    }

    /// Integer cell coordinates of a point, clamped into the grid (points
    /// outside the bounding box land in the nearest boundary cell).
    pub fn coords(&self, x: &Vector3<f64>) -> [usize; 3] {
        let mut c = [0usize; 3];
        for (d, cd) in c.iter_mut().enumerate() {
            let s = ((x[d] - self.origin[d]) * self.inv_size[d]).floor();
            // NaN and negative values map to 0, huge values saturate.
            *cd = if s > 0.0 {
                (s as usize).min(self.dims[d] - 1)
            } else {
                0
            };
        }
        c
    }

    /// Flat cell index, x fastest: `x + nx * (y + ny * z)`.
    pub fn index(&self, c: [usize; 3]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Inverse of [`Grid::index`].
    pub fn coords_of_index(&self, index: usize) -> [usize; 3] {
        let [nx, ny, _] = self.dims;
        [index % nx, (index / nx) % ny, index / (nx * ny)]
    }
}

/// Component-wise minimum and maximum of finite points (zeros when empty).
fn bounding_box(positions: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    if positions.is_empty() {
        return (Vector3::zeros(), Vector3::zeros());
    }
    let inf = Vector3::repeat(f64::INFINITY);
    positions
        .par_iter()
        .fold(|| (inf, -inf), |(lo, hi), x| (lo.inf(x), hi.sup(x)))
        .reduce(|| (inf, -inf), |a, b| (a.0.inf(&b.0), a.1.sup(&b.1)))
}

/// One row of a [`Stencil`]: cells at offsets `(-reach_x..=reach_x, dy, dz)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StencilRow {
    /// Cell offset along y.
    pub dy: i32,
    /// Cell offset along z.
    pub dz: i32,
    /// Largest cell offset along x that can hold a point within the radius.
    pub reach_x: u32,
    /// Flat index offset of cell `(0, dy, dz)` on the grid of the stencil.
    pub offset: isize,
}

/// The neighbouring cells of a cell that may hold points within a radius.
///
/// A cell at offset `d` (in cells) is separated from the centre cell by at
/// least `max(|d| - 1, 0) * size` along each axis; a cell is kept when that
/// gap is within the radius (times the same safety margin as the grid).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stencil {
    rows: Vec<StencilRow>,
    /// The largest cell offset along x, y and z.
    reach: [usize; 3],
}

impl Stencil {
    /// Recomputes the stencil for `grid` and search `radius`, reusing the
    /// row buffer.
    pub fn rebuild(&mut self, grid: &Grid, radius: f64) {
        let r = radius * CELL_MARGIN;
        let r2 = r * r;
        let size = grid.cell_size();
        let dims = grid.dims();
        let reach = |d: usize| -> i32 {
            let k = (r / size[d]).ceil().max(0.0).min((dims[d] - 1) as f64);
            k as i32
        };
        let gap2 = |d: usize, off: i32| -> f64 {
            let g = (off.abs() - 1).max(0) as f64 * size[d];
            g * g
        };
        let (kx, ky, kz) = (reach(0), reach(1), reach(2));
        self.reach = [kx as usize, ky as usize, kz as usize];
        self.rows.clear();
        for dz in -kz..=kz {
            for dy in -ky..=ky {
                let gyz = gap2(1, dy) + gap2(2, dz);
                if gyz > r2 {
                    continue;
                }
                let reach_x = (0..=kx).take_while(|&dx| gap2(0, dx) + gyz <= r2).last();
                let (nx, ny) = (dims[0] as isize, dims[1] as isize);
                self.rows.push(StencilRow {
                    dy,
                    dz,
                    reach_x: reach_x.unwrap_or(0) as u32,
                    offset: nx * (dy as isize + ny * dz as isize),
                });
            }
        }
    }

    /// The rows, z-major then y (increasing offsets).
    pub fn rows(&self) -> &[StencilRow] {
        &self.rows
    }

    /// Number of cells the stencil covers (before clipping at the grid edge).
    pub fn n_cells(&self) -> usize {
        self.rows.iter().map(|r| 2 * r.reach_x as usize + 1).sum()
    }
}

/// Atoms counting-sorted into the cells of a [`Grid`].
///
/// Slots `cell_start[c]..cell_start[c + 1]` of [`CellBins::slots`] hold the
/// indices of the atoms of cell `c` in increasing order; the positions are
/// copied in the same slot order so that searches read them contiguously.
#[derive(Clone, Debug, Default)]
pub struct CellBins {
    grid: Grid,
    cell_start: Vec<u32>,
    slots: Vec<u32>,
    cell_of: Vec<u32>,
    /// The x, y and z coordinates in slot order.
    sorted: [Vec<f64>; 3],
}

impl CellBins {
    /// Empty bins; buffers grow on the first [`CellBins::build`].
    pub fn new() -> Self {
        Self::default()
    }

    /// Bins all `positions` into cells of edge at least `min_cell_size`
    /// (see [`Grid::covering`]), reusing every buffer.
    pub fn build(
        &mut self,
        positions: &[Vector3<f64>],
        min_cell_size: f64,
    ) -> Result<(), NeighborError> {
        let n = positions.len();
        if n >= u32::MAX as usize {
            return Err(NeighborError::TooManyAtoms(n));
        }
        self.grid = Grid::covering(positions, min_cell_size, max_cells_for(n))?;
        let grid = &self.grid;
        self.cell_of.resize(n, 0);
        self.cell_of
            .par_iter_mut()
            .zip(positions.par_iter())
            .for_each(|(c, x)| *c = grid.index(grid.coords(x)) as u32);
        self.sort_into_cells(positions, |_| true);
        Ok(())
    }

    /// Bins the atoms `i` with `keep(i)` only, on the grid of `all` (bins
    /// of the same `positions`): a search around any atom, kept or not,
    /// may use these bins ([`CellBins::cell_of`] covers every atom).
    pub fn build_subset(
        &mut self,
        all: &CellBins,
        positions: &[Vector3<f64>],
        keep: impl Fn(usize) -> bool,
    ) {
        self.grid = all.grid.clone();
        self.cell_of.clear();
        self.cell_of.extend_from_slice(&all.cell_of);
        self.sort_into_cells(positions, keep);
    }

    /// Counting sort of the atoms with `keep` by `cell_of`: counts,
    /// exclusive prefix sum, scatter in index order; then the positions in
    /// slot order.
    fn sort_into_cells(&mut self, positions: &[Vector3<f64>], keep: impl Fn(usize) -> bool) {
        let n_cells = self.grid.n_cells();
        self.cell_start.clear();
        self.cell_start.resize(n_cells + 1, 0);
        let mut kept = 0;
        for (i, &c) in self.cell_of.iter().enumerate() {
            if keep(i) {
                self.cell_start[c as usize + 1] += 1;
                kept += 1;
            }
        }
        for c in 0..n_cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.slots.clear();
        self.slots.resize(kept + PAD, 0);
        for (i, &c) in self.cell_of.iter().enumerate() {
            if keep(i) {
                let s = &mut self.cell_start[c as usize];
                self.slots[*s as usize] = i as u32;
                *s += 1;
            }
        }
        // The scatter advanced each start to the next cell's start: shift back.
        self.cell_start.copy_within(0..n_cells, 1);
        self.cell_start[0] = 0;

        let slots = &self.slots[..kept];
        for (d, coords) in self.sorted.iter_mut().enumerate() {
            coords.clear();
            coords.resize(kept + PAD, 0.0);
            (coords[..kept].par_iter_mut())
                .zip(slots.par_iter())
                .for_each(|(c, &i)| *c = positions[i as usize][d]);
        }
    }

    /// The grid of the last build.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Slot to atom index: atoms grouped by cell, increasing within a cell.
    pub fn slots(&self) -> &[u32] {
        &self.slots[..self.slots.len().saturating_sub(PAD)]
    }

    /// [`CellBins::slots`] and [`CellBins::sorted_coords`] followed by
    /// [`PAD`] entries (0), so that a vector loop may read a few lanes past
    /// the end of a slot range (and ignore them).
    pub fn padded(&self) -> ([&[f64]; 3], &[u32]) {
        let [x, y, z] = &self.sorted;
        ([x, y, z], &self.slots)
    }

    /// The coordinates in slot order, x, y and z apart
    /// (`sorted_coords()[d][s] == positions[slots()[s]][d]`).
    pub fn sorted_coords(&self) -> [&[f64]; 3] {
        let n = self.slots().len();
        [
            &self.sorted[0][..n],
            &self.sorted[1][..n],
            &self.sorted[2][..n],
        ]
    }

    /// Cell offsets: cell `c` owns slots `cell_starts()[c]..cell_starts()[c + 1]`.
    pub fn cell_starts(&self) -> &[u32] {
        &self.cell_start
    }

    /// Cell index of atom `atom` (an index into the binned positions).
    pub fn cell_of(&self, atom: usize) -> usize {
        self.cell_of[atom] as usize
    }

    /// Slots of cell `cell`.
    pub fn cell_slots(&self, cell: usize) -> Range<usize> {
        self.cell_start[cell] as usize..self.cell_start[cell + 1] as usize
    }

    /// Calls `f` with the contiguous slot range of every stencil row around
    /// `cell`, clipped to the grid: together they hold every atom that may
    /// lie within the stencil radius of any point of `cell`. `stencil` must
    /// have been built for this grid ([`StencilRow::offset`]).
    #[inline]
    pub fn for_each_near_range(&self, stencil: &Stencil, cell: usize, f: impl FnMut(Range<usize>)) {
        self.near_ranges(stencil, cell).for_each(f);
    }

    /// The ranges of [`CellBins::for_each_near_range`], in the same order.
    #[inline(always)]
    pub fn near_ranges<'s>(&'s self, stencil: &'s Stencil, cell: usize) -> NearRanges<'s> {
        let at = self.grid.coords_of_index(cell);
        let dims = self.grid.dims();
        let interior =
            (0..3).all(|d| at[d] >= stencil.reach[d] && at[d] + stencil.reach[d] < dims[d]);
        NearRanges {
            cell_start: &self.cell_start,
            rows: stencil.rows.iter(),
            cell,
            at,
            dims,
            interior,
        }
    }

    /// Frees every buffer (the grid stays): bins that are rebuilt only now
    /// and then need not hold their ~32 B per atom in between. The next
    /// [`CellBins::build`] allocates them again.
    pub fn release(&mut self) {
        self.cell_start = Vec::new();
        self.slots = Vec::new();
        self.cell_of = Vec::new();
        self.sorted = Default::default();
    }

    /// Bytes held by the bins' buffers (capacity, not length).
    pub fn memory_bytes(&self) -> usize {
        4 * (self.cell_start.capacity() + self.slots.capacity() + self.cell_of.capacity())
            + 8 * self.sorted.iter().map(Vec::capacity).sum::<usize>()
    }
}

/// The slot ranges of the stencil rows around one cell
/// ([`CellBins::near_ranges`]): rows of a cell whose whole stencil lies in
/// the grid need no clipping.
pub struct NearRanges<'s> {
    cell_start: &'s [u32],
    rows: std::slice::Iter<'s, StencilRow>,
    cell: usize,
    at: [usize; 3],
    dims: [usize; 3],
    interior: bool,
}

impl Iterator for NearRanges<'_> {
    type Item = Range<usize>;

    #[inline(always)]
    fn next(&mut self) -> Option<Range<usize>> {
        let [cx, cy, cz] = self.at;
        let [nx, ny, nz] = self.dims;
        loop {
            let row = self.rows.next()?;
            let reach = row.reach_x as usize;
            let centre = self.cell.wrapping_add_signed(row.offset);
            if self.interior {
                let (first, end) = (centre - reach, centre + reach + 1);
                return Some(self.cell_start[first] as usize..self.cell_start[end] as usize);
            }
            let y = cy.wrapping_add_signed(row.dy as isize);
            let z = cz.wrapping_add_signed(row.dz as isize);
            if y >= ny || z >= nz {
                continue;
            }
            let first = centre - reach.min(cx);
            let last = centre + reach.min(nx - 1 - cx);
            return Some(self.cell_start[first] as usize..self.cell_start[last + 1] as usize);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::testutil::{random_points, Rng};
    use super::*;

    #[test]
    fn grid_cells_are_at_least_the_minimum_and_capped() {
        let mut rng = Rng(11);
        let x = random_points(&mut rng, 500, Vector3::new(7.0, 3.0, 0.5));
        for min in [0.05, 0.3, 1.0, 10.0] {
            let g = Grid::covering(&x, min, max_cells_for(x.len())).expect("valid input");
            for d in 0..3 {
                assert!(g.cell_size()[d] >= min, "axis {d}, min {min}");
            }
            assert!(g.n_cells() <= max_cells_for(x.len()));
        }
        // Without the cap, a 0.05 grid over 7 x 3 x 0.5 has 139*59*9 cells;
        // capped at 50 cells the widest axes are halved until it fits.
        let g = Grid::covering(&x, 0.05, 50).expect("valid input");
        assert!(g.n_cells() <= 50 && g.cell_size().min() >= 0.05);
    }

    #[test]
    fn flat_direction_gets_one_layer_and_points_stay_inside() {
        let mut rng = Rng(12);
        let x = random_points(&mut rng, 300, Vector3::new(2.0, 1.0, 0.0));
        let g = Grid::covering(&x, 0.1, max_cells_for(x.len())).expect("valid input");
        // floor(2 / (0.1 (1 + 1e-9))) = 19 (2 is not quite reached by the
        // random extent), floor(~1 / 0.1..) = 9, and one layer in z.
        assert_eq!(g.dims()[2], 1);
        assert!(g.dims()[0] >= 18 && g.dims()[0] <= 19);
        let outside = Vector3::new(-5.0, 9.0, 1.0);
        assert_eq!(g.coords(&outside), [0, g.dims()[1] - 1, 0]);
        for p in &x {
            let c = g.coords(p);
            assert_eq!(g.coords_of_index(g.index(c)), c);
        }
    }

    #[test]
    fn non_finite_positions_and_bin_sizes_are_errors() {
        let x = vec![
            Vector3::zeros(),
            Vector3::new(f64::INFINITY, 0.0, 0.0),
            Vector3::new(f64::NAN, 0.0, 0.0),
        ];
        assert_eq!(
            Grid::covering(&x, 1.0, 10),
            Err(NeighborError::NonFinitePosition { index: 1 })
        );
        assert_eq!(
            Grid::covering(&x[..1], -1.0, 10),
            Err(NeighborError::InvalidBinSize(-1.0))
        );
        let mut bins = CellBins::new();
        assert!(bins.build(&x, 1.0).is_err());
    }

    #[test]
    fn counting_sort_groups_atoms_by_cell_in_index_order() {
        let mut rng = Rng(13);
        let x = random_points(&mut rng, 2000, Vector3::new(1.0, 2.0, 3.0));
        let mut bins = CellBins::new();
        bins.build(&x, 0.2).expect("valid input");
        let g = bins.grid().clone();
        let mut seen = vec![false; x.len()];
        for c in 0..g.n_cells() {
            let atoms = &bins.slots()[bins.cell_slots(c)];
            assert!(atoms.windows(2).all(|w| w[0] < w[1]));
            for &a in atoms {
                assert_eq!(g.index(g.coords(&x[a as usize])), c);
                assert_eq!(bins.cell_of(a as usize), c);
                seen[a as usize] = true;
            }
        }
        assert!(seen.iter().all(|&s| s), "every atom is in exactly one cell");
        for (s, &a) in bins.slots().iter().enumerate() {
            for (coords, &c) in bins.sorted_coords().iter().zip(x[a as usize].iter()) {
                assert_eq!(coords[s], c);
            }
        }
        assert_eq!(bins.cell_starts().last().copied(), Some(2000));
    }

    #[test]
    fn stencil_sizes_for_one_two_three_cells_per_radius() {
        // Radius 1 on a 100-long grid. Cells >= 1 (1.0101): 3^3 = 27.
        // Cells >= 0.5 (0.5025): 5^3 = 125, as the far corner (2, 2, 2) is
        // only sqrt(3) * 0.5025 < 1 away. Cells >= 0.34 (0.3401, reach 3):
        // of 7^3 = 343 the 8 corners (3, 3, 3) (gap^2 = 12 s^2 = 1.39) and
        // the 24 cells like (3, 3, 2) (9 s^2 = 1.04) are dropped, 311 stay
        // ((3, 3, 1) has 8 s^2 = 0.93 and is kept).
        let x = vec![Vector3::zeros(), Vector3::repeat(100.0)];
        let mut stencil = Stencil::default();
        for (min_cell, cells) in [(1.0, 27), (0.5, 125), (0.34, 311)] {
            let g = Grid::covering(&x, min_cell, 1 << 30).expect("valid input");
            stencil.rebuild(&g, 1.0);
            assert_eq!(stencil.n_cells(), cells, "cells >= {min_cell}");
        }
    }

    #[test]
    fn near_ranges_hold_every_point_within_the_radius() {
        // Brute force over all pairs for several cell fractions, including
        // anisotropic cells: no pair within the radius may be missed.
        let mut rng = Rng(14);
        let x = random_points(&mut rng, 700, Vector3::new(2.0, 1.0, 0.4));
        let radius = 0.21;
        let mut bins = CellBins::new();
        let mut stencil = Stencil::default();
        for min_cell in [radius, radius / 2.0, radius / 3.0, 0.07, 1.5] {
            bins.build(&x, min_cell).expect("valid input");
            stencil.rebuild(bins.grid(), radius);
            for i in 0..x.len() {
                let mut near = vec![false; x.len()];
                bins.for_each_near_range(&stencil, bins.cell_of(i), |r| {
                    for s in r {
                        near[bins.slots()[s] as usize] = true;
                    }
                });
                for j in 0..x.len() {
                    if (x[j] - x[i]).norm() <= radius {
                        assert!(near[j], "cell {min_cell}: pair ({i}, {j}) missed");
                    }
                }
            }
        }
    }
}
