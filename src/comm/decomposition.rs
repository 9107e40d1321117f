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
        };
        d.set_sub_box();
        Ok(d)
    }

    /// The 1-rank decomposition: the sub-box is the box.
    pub fn serial(domain: &Domain) -> Self {
        Self::new(domain, [1, 1, 1], 0).expect("a 1x1x1 grid always fits")
    }

    /// A grid for `size` ranks that minimises the surface of the sub-boxes
    /// (LAMMPS's default `processors * * *`); 2D grids have one rank in z.
    pub fn grid_for(size: usize, domain: &Domain) -> [usize; 3] {
        let l = domain.lengths();
        let mut best = ([size, 1, 1], f64::INFINITY);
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
                let (sx, sy, sz) = (l.x / px as f64, l.y / py as f64, l.z / pz as f64);
                let area = if domain.dimension() == 2 {
                    sx + sy
                } else {
                    sx * sy + sy * sz + sx * sz
                };
                if area < best.1 {
                    best = ([px, py, pz], area);
                }
            }
        }
        best.0
    }

    fn set_sub_box(&mut self) {
        for d in 0..3 {
            let (p, c) = (self.grid[d] as f64, self.coords[d] as f64);
            let len = self.hi[d] - self.lo[d];
            self.sublo[d] = if self.coords[d] == 0 {
                self.lo[d]
            } else {
                self.lo[d] + len * c / p
            };
            self.subhi[d] = if self.coords[d] + 1 == self.grid[d] {
                self.hi[d]
            } else {
                self.lo[d] + len * (c + 1.0) / p
            };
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
    /// `cutoff` arrives: `floor(cutoff / sub-box length) + 1`, capped at the
    /// ranks beyond this one along a non-periodic dimension.
    pub fn hops(&self, dim: usize, cutoff: f64) -> usize {
        if !self.periodic[dim] && self.grid[dim] == 1 {
            return 0;
        }
        let len = (self.hi[dim] - self.lo[dim]) / self.grid[dim] as f64;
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
        assert_eq!(Decomposition::grid_for(2, &dom), [2, 1, 1]);
        let d = Decomposition::new(&dom, [2, 1, 1], 1).unwrap();
        assert_eq!((d.sublo().x, d.subhi().x), (1.0, 2.0));
        assert_eq!(d.neighbor(0, Dir::Upper), Some(0));
        assert!(d.crosses_boundary(0, Dir::Upper));
        assert!(!d.crosses_boundary(0, Dir::Lower));
        assert!(Decomposition::new(&dom, [2, 1, 1], 2).is_err());
    }
}
