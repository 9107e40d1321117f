//! The sub-box logic: a regular grid of ranks over the box, each rank's
//! sub-box and neighbours, and the staged swap plan of the halo exchange
//! (LAMMPS `CommBrick::setup`, single cutoff).
//!
//! Ranks are numbered with x fastest: `rank = cx + px (cy + py cz)`. The
//! neighbour of a rank in a periodic dimension wraps around the grid, so with
//! one rank along a periodic dimension a rank is its own neighbour; along a
//! non-periodic dimension the ranks at the box faces have no neighbour
//! beyond them.

use super::CommError;
use crate::system::domain::Domain;
use nalgebra::Vector3;

/// Direction of a swap: towards the lower or the upper neighbour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dir {
    /// Send to the lower neighbour (atoms near this sub-box's lower face).
    Lower = 0,
    /// Send to the upper neighbour (atoms near the upper face).
    Upper = 1,
}

/// One swap of the halo exchange.
#[derive(Clone, Debug, PartialEq)]
pub struct SwapSpec {
    /// Dimension (0, 1, 2).
    pub dim: usize,
    /// Direction of the send.
    pub dir: Dir,
    /// Hop: 0 for the first swap of a direction; `k > 0` forwards the halos
    /// that arrived in hop `k - 1` of this dimension (cutoff longer than a
    /// sub-box).
    pub hop: usize,
    /// Rank sent to (`None`: nothing is sent).
    pub send_to: Option<usize>,
    /// Rank received from (`None`: nothing arrives).
    pub recv_from: Option<usize>,
    /// Atoms with `slab.0 <= x[dim] <= slab.1` are sent.
    pub slab: (f64, f64),
    /// Added to the positions sent (a box length when the send crosses a
    /// periodic boundary, else zero).
    pub shift: Vector3<f64>,
}

/// This rank's place in the grid of ranks.
#[derive(Clone, Debug, PartialEq)]
pub struct Decomposition {
    grid: [usize; 3],
    coords: [usize; 3],
    rank: usize,
    dimension: usize,
    periodic: [bool; 3],
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    sublo: Vector3<f64>,
    subhi: Vector3<f64>,
    /// Per dimension, the cut positions as fractions of the box length
    /// (`grid[d] + 1` values from 0 to 1; LAMMPS `xsplit`); uniform unless
    /// a `balance` moved them.
    splits: [Vec<f64>; 3],
}

impl Decomposition {
    /// The decomposition of `domain` into the grid `grid` (ranks per
    /// dimension), seen from `rank`. In 2D the grid must have one rank in z.
    pub fn new(domain: &Domain, grid: [usize; 3], rank: usize) -> Result<Self, CommError> {
        if grid.contains(&0) {
            return Err(CommError::Decomposition(format!(
                "processor grid {grid:?} has a zero"
            )));
        }
        if domain.dimension() == 2 && grid[2] != 1 {
            return Err(CommError::Decomposition(
                "a 2d simulation cannot be split in z".to_string(),
            ));
        }
        let size = grid[0] * grid[1] * grid[2];
        if rank >= size {
            return Err(CommError::Decomposition(format!(
                "rank {rank} outside the processor grid {grid:?}"
            )));
        }
        let coords = [
            rank % grid[0],
            rank / grid[0] % grid[1],
            rank / (grid[0] * grid[1]),
        ];
        let (lo, hi) = (domain.lo(), domain.hi());
        let mut d = Decomposition {
            grid,
            coords,
            rank,
            dimension: domain.dimension(),
            periodic: domain.periodicity(),
            lo,
            hi,
            sublo: lo,
            subhi: hi,
            splits: grid.map(uniform_splits),
        };
        d.set_sub_box();
        Ok(d)
    }

    /// The same grid with the cuts at `splits` (fractions of the box
    /// length, `grid[d] + 1` increasing values from 0 to 1 per dimension).
    pub fn with_splits(mut self, splits: &[Vec<f64>; 3]) -> Result<Self, CommError> {
        for d in 0..3 {
            let s = &splits[d];
            let ok = s.len() == self.grid[d] + 1
                && s.first() == Some(&0.0)
                && s.last() == Some(&1.0)
                && s.windows(2).all(|w| w[0] < w[1]);
            if !ok {
                return Err(CommError::Decomposition(format!(
                    "cuts {s:?} do not split {} ranks along {}",
                    self.grid[d],
                    ["x", "y", "z"][d]
                )));
            }
        }
        self.splits = splits.clone();
        self.set_sub_box();
        Ok(self)
    }

    /// The cut positions (fractions of the box length) per dimension.
    pub fn splits(&self) -> &[Vec<f64>; 3] {
        &self.splits
    }

    /// Periodicity per dimension.
    pub fn periodic(&self) -> [bool; 3] {
        self.periodic
    }

    /// The 1-rank decomposition: the sub-box is the box.
    pub fn serial(domain: &Domain) -> Self {
        Self::new(domain, [1, 1, 1], 0).expect("a 1x1x1 grid always fits")
    }

    /// A grid for `size` ranks that minimises the surface of the sub-boxes
    /// (LAMMPS's default `processors * * *`); 2D grids have one rank in z.
    /// `fixed` holds the counts the `processors` command set (`None` for
    /// `*`); `None` when no grid fits them.
    pub fn grid_for(size: usize, domain: &Domain, fixed: [Option<usize>; 3]) -> Option<[usize; 3]> {
        let l = domain.lengths();
        let mut best: (Option<[usize; 3]>, f64) = (None, f64::INFINITY);
        for px in 1..=size {
            if !size.is_multiple_of(px) {
                continue;
            }
            for py in 1..=size / px {
                if !(size / px).is_multiple_of(py) {
                    continue;
                }
                let pz = size / px / py;
                if domain.dimension() == 2 && pz != 1 {
                    continue;
                }
                let fits = [px, py, pz]
                    .iter()
                    .zip(&fixed)
                    .all(|(&p, f)| f.is_none_or(|f| f == p));
                if !fits {
                    continue;
                }
                let (sx, sy, sz) = (l.x / px as f64, l.y / py as f64, l.z / pz as f64);
                let area = if domain.dimension() == 2 {
                    sx + sy
                } else {
                    sx * sy + sy * sz + sx * sz
                };
                if area < best.1 {
                    best = (Some([px, py, pz]), area);
                }
            }
        }
        best.0
    }

    fn set_sub_box(&mut self) {
        for d in 0..3 {
            self.sublo[d] = self.edge(d, self.coords[d]);
            self.subhi[d] = self.edge(d, self.coords[d] + 1);
        }
    }

    /// The lower edge of grid slice `c` in `dim` (`c` from 0 to the ranks
    /// in `dim`), computed exactly as the sub-boxes are.
    fn edge(&self, dim: usize, c: usize) -> f64 {
        let p = self.grid[dim];
        if c == 0 {
            self.lo[dim]
        } else if c == p {
            self.hi[dim]
        } else {
            self.lo[dim] + (self.hi[dim] - self.lo[dim]) * self.splits[dim][c]
        }
    }

    /// The grid coordinate in `dim` of the rank that owns coordinate `x`:
    /// slice `c` holds `edge(c) <= x < edge(c + 1)`; the first and last
    /// slices also hold whatever lies beyond the box (atoms on or past a
    /// shrink-wrapped face).
    pub fn owner_coord(&self, dim: usize, x: f64) -> usize {
        let p = self.grid[dim];
        let mut c = (((x - self.lo[dim]) / (self.hi[dim] - self.lo[dim])) * p as f64)
            .floor()
            .clamp(0.0, (p - 1) as f64) as usize;
        // The estimate can be one off at an edge: settle it with the same
        // comparisons the sub-box bounds use.
        while c > 0 && x < self.edge(dim, c) {
            c -= 1;
        }
        while c + 1 < p && x >= self.edge(dim, c + 1) {
            c += 1;
        }
        c
    }

    /// Whether this rank owns an atom at `x` (every position has exactly one
    /// owner; see [`Decomposition::owner_coord`]).
    pub fn owns(&self, x: &Vector3<f64>) -> bool {
        (0..3).all(|d| self.grid[d] == 1 || self.owner_coord(d, x[d]) == self.coords[d])
    }

    /// The rank owning position `x`.
    pub fn owner(&self, x: &Vector3<f64>) -> usize {
        let c = [0, 1, 2].map(|d| {
            if self.grid[d] == 1 {
                0
            } else {
                self.owner_coord(d, x[d])
            }
        });
        self.rank_at(c)
    }

    /// Where an atom at `x` goes from this rank in `dim` during migration:
    /// `None` to stay, else the direction of the neighbour one step closer
    /// to its owner (the shorter way around a periodic ring).
    pub fn migration(&self, dim: usize, x: f64) -> Option<Dir> {
        let (p, c) = (self.grid[dim], self.coords[dim]);
        if p == 1 {
            return None;
        }
        let o = self.owner_coord(dim, x);
        if o == c {
            return None;
        }
        if self.periodic[dim] {
            let up = (o + p - c) % p;
            Some(if up <= p / 2 { Dir::Upper } else { Dir::Lower })
        } else if o > c {
            Some(Dir::Upper)
        } else {
            Some(Dir::Lower)
        }
    }

    /// Ranks per dimension.
    pub fn grid(&self) -> [usize; 3] {
        self.grid
    }

    /// This rank's coordinates in the grid.
    pub fn coords(&self) -> [usize; 3] {
        self.coords
    }

    /// This rank.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Lower corner of this rank's sub-box.
    pub fn sublo(&self) -> Vector3<f64> {
        self.sublo
    }

    /// Upper corner of this rank's sub-box.
    pub fn subhi(&self) -> Vector3<f64> {
        self.subhi
    }

    /// Number of dimensions that take part in the exchange (z is skipped in
    /// 2D, as in LAMMPS).
    pub fn active_dims(&self) -> usize {
        self.dimension
    }

    fn rank_at(&self, coords: [usize; 3]) -> usize {
        coords[0] + self.grid[0] * (coords[1] + self.grid[1] * coords[2])
    }

    /// The neighbour rank in `dim` towards `dir`, `None` beyond a
    /// non-periodic face.
    pub fn neighbor(&self, dim: usize, dir: Dir) -> Option<usize> {
        let (p, c) = (self.grid[dim], self.coords[dim]);
        let next = match dir {
            Dir::Lower if c > 0 => c - 1,
            Dir::Lower if self.periodic[dim] => p - 1,
            Dir::Upper if c + 1 < p => c + 1,
            Dir::Upper if self.periodic[dim] => 0,
            _ => return None,
        };
        let mut coords = self.coords;
        coords[dim] = next;
        Some(self.rank_at(coords))
    }

    /// Whether a send from this rank towards `dir` in `dim` crosses the
    /// periodic boundary of the box.
    pub fn crosses_boundary(&self, dim: usize, dir: Dir) -> bool {
        self.periodic[dim]
            && match dir {
                Dir::Lower => self.coords[dim] == 0,
                Dir::Upper => self.coords[dim] + 1 == self.grid[dim],
            }
    }

    /// How many hops each direction of `dim` needs so that every atom within
    /// `cutoff` arrives: `floor(cutoff / thinnest sub-box length) + 1`, capped at the
    /// ranks beyond this one along a non-periodic dimension.
    pub fn hops(&self, dim: usize, cutoff: f64) -> usize {
        if !self.periodic[dim] && self.grid[dim] == 1 {
            return 0;
        }
        // Every rank must plan the same number of hops: use the thinnest
        // slice of the grid.
        let len = (0..self.grid[dim])
            .map(|c| self.edge(dim, c + 1) - self.edge(dim, c))
            .fold(f64::INFINITY, f64::min);
        let need = (cutoff / len).floor() as usize + 1;
        if self.periodic[dim] {
            need
        } else {
            need.min(self.grid[dim] - 1)
        }
    }

    /// The staged swap plan for halos within `cutoff`: for x, then y, then z
    /// (z skipped in 2D), for each hop, a swap to the lower and then to the
    /// upper neighbour.
    pub fn swaps(&self, cutoff: f64) -> Vec<SwapSpec> {
        let mut out = Vec::new();
        for dim in 0..self.active_dims() {
            let mid = 0.5 * (self.sublo[dim] + self.subhi[dim]);
            let len = self.hi[dim] - self.lo[dim];
            for hop in 0..self.hops(dim, cutoff) {
                for dir in [Dir::Lower, Dir::Upper] {
                    let slab = match dir {
                        Dir::Lower => (
                            if hop == 0 { f64::NEG_INFINITY } else { mid },
                            self.sublo[dim] + cutoff,
                        ),
                        Dir::Upper => (
                            self.subhi[dim] - cutoff,
                            if hop == 0 { f64::INFINITY } else { mid },
                        ),
                    };
                    let mut shift = Vector3::zeros();
                    if self.crosses_boundary(dim, dir) {
                        shift[dim] = match dir {
                            Dir::Lower => len,
                            Dir::Upper => -len,
                        };
                    }
                    let opposite = match dir {
                        Dir::Lower => Dir::Upper,
                        Dir::Upper => Dir::Lower,
                    };
                    out.push(SwapSpec {
                        dim,
                        dir,
                        hop,
                        send_to: self.neighbor(dim, dir),
                        recv_from: self.neighbor(dim, opposite),
                        slab,
                        shift,
                    });
                }
            }
        }
        out
    }
}

/// `p + 1` evenly spaced cuts from 0 to 1.
fn uniform_splits(p: usize) -> Vec<f64> {
    (0..=p).map(|c| c as f64 / p as f64).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::domain::Boundary::{Fixed as F, Periodic as P};

    fn unit_box(b: [[crate::system::domain::Boundary; 2]; 3]) -> Domain {
        Domain::new(Vector3::zeros(), Vector3::new(2.0, 1.0, 1.0), 3, b).unwrap()
    }

    #[test]
    fn serial_rank_is_its_own_periodic_neighbour() {
        let d = Decomposition::serial(&unit_box([[P, P], [P, P], [F, F]]));
        assert_eq!(d.neighbor(0, Dir::Lower), Some(0));
        assert_eq!(d.neighbor(1, Dir::Upper), Some(0));
        assert_eq!(d.neighbor(2, Dir::Lower), None);
        let swaps = d.swaps(0.3);
        // x and y: one hop each way; z: none.
        assert_eq!(swaps.len(), 4);
        assert_eq!(swaps[0].shift, Vector3::new(2.0, 0.0, 0.0));
        assert_eq!(swaps[1].shift, Vector3::new(-2.0, 0.0, 0.0));
        assert_eq!(swaps[0].slab.1, 0.3);
        assert_eq!(swaps[1].slab.0, 2.0 - 0.3);
        // A cutoff longer than the box in y needs two hops there.
        assert_eq!(d.hops(1, 1.2), 2);
    }

    #[test]
    fn grid_of_ranks() {
        let dom = unit_box([[P, P], [P, P], [F, F]]);
        assert_eq!(Decomposition::grid_for(2, &dom, [None; 3]), Some([2, 1, 1]));
        // 4 ranks with x fixed at 1 on a 2 x 1 x 1 box: sub-box surfaces
        // (xy + yz + xz) 2.75 for 1x1x4, 2.25 for 1x2x2, 2.75 for 1x4x1.
        assert_eq!(
            Decomposition::grid_for(4, &dom, [Some(1), None, None]),
            Some([1, 2, 2])
        );
        assert_eq!(
            Decomposition::grid_for(4, &dom, [Some(3), None, None]),
            None
        );
        let d = Decomposition::new(&dom, [2, 1, 1], 1).unwrap();
        assert_eq!((d.sublo().x, d.subhi().x), (1.0, 2.0));
        assert_eq!(d.neighbor(0, Dir::Upper), Some(0));
        assert!(d.crosses_boundary(0, Dir::Upper));
        assert!(!d.crosses_boundary(0, Dir::Lower));
        assert!(Decomposition::new(&dom, [2, 1, 1], 2).is_err());
    }

    #[test]
    fn every_position_has_one_owner_and_migration_takes_the_short_way() {
        let dom = unit_box([[P, P], [F, F], [F, F]]);
        let ranks: Vec<Decomposition> = (0..4)
            .map(|r| Decomposition::new(&dom, [4, 1, 1], r).unwrap())
            .collect();
        // x in [0, 2): slices of 0.5; the edge 0.5 belongs to rank 1.
        for x in [0.0, 0.3, 0.5, 0.999_999, 1.0, 1.5, 1.999_999] {
            let p = Vector3::new(x, 0.5, 0.5);
            let owners: Vec<usize> = (0..4).filter(|&r| ranks[r].owns(&p)).collect();
            assert_eq!(owners, vec![ranks[0].owner(&p)], "x = {x}");
        }
        assert_eq!(ranks[0].owner_coord(0, 0.5), 1);
        // Beyond the box (shrink-wrapped faces): the edge slices own it.
        assert_eq!(ranks[0].owner_coord(0, -3.0), 0);
        assert_eq!(ranks[0].owner_coord(0, 7.0), 3);
        // Periodic ring of 4: from rank 3, an atom wrapped to x = 0.1 (rank
        // 0) goes up through the periodic face, not down through ranks 2, 1.
        assert_eq!(ranks[3].migration(0, 0.1), Some(Dir::Upper));
        assert_eq!(ranks[0].migration(0, 1.9), Some(Dir::Lower));
        assert_eq!(ranks[1].migration(0, 1.2), Some(Dir::Upper));
        assert_eq!(ranks[1].migration(0, 0.7), None);
    }

    #[test]
    fn balance_cuts_move_the_sub_boxes() {
        let dom = unit_box([[P, P], [P, P], [F, F]]);
        let splits = [vec![0.0, 0.25, 1.0], vec![0.0, 1.0], vec![0.0, 1.0]];
        let d = Decomposition::new(&dom, [2, 1, 1], 0)
            .unwrap()
            .with_splits(&splits)
            .unwrap();
        // 0.25 of the length 2.
        assert_eq!((d.sublo().x, d.subhi().x), (0.0, 0.5));
        assert_eq!(d.owner_coord(0, 0.6), 1);
        // The thinnest slice (0.5) sets the hops: a cutoff of 0.6 needs 2.
        assert_eq!(d.hops(0, 0.6), 2);
        let bad = [vec![0.0, 1.2, 1.0], vec![0.0, 1.0], vec![0.0, 1.0]];
        assert!(Decomposition::new(&dom, [2, 1, 1], 0)
            .unwrap()
            .with_splits(&bad)
            .is_err());
    }
}
