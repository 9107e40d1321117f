//! Spatial sort of local atoms: a permutation that orders them along a
//! Morton (Z-order) curve of grid cells, for cache locality of the neighbour
//! loops, and its in-place application to the engine's SoA arrays.
//!
//! The permutation is a gather: after sorting, new slot `k` holds the atom
//! that was at `perm[k]`. Ties within a cell are broken by tag, then by
//! index, so the result is deterministic (and the parallel sort's keys are
//! unique, so it does not depend on the thread count). Sort after atoms
//! migrate and before halos are built, as halo send lists refer to local
//! indices. Sum order is unaffected: neighbour lists are sorted by tag.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::bins::{max_cells_for, Grid};
use super::NeighborError;

/// Interleaves the low 21 bits of three cell coordinates (x lowest).
pub fn morton(c: [usize; 3]) -> u64 {
    /// Spreads the low 21 bits of `v` to every third bit.
    fn spread(v: usize) -> u64 {
        let mut x = v as u64 & 0x1f_ffff;
        x = (x | x << 32) & 0x001f_0000_0000_ffff;
        x = (x | x << 16) & 0x001f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        x = (x | x << 2) & 0x1249_2492_4924_9249;
        x
    }
    spread(c[0]) | spread(c[1]) << 1 | spread(c[2]) << 2
}

/// Computes spatial-sort permutations and applies them, reusing its
/// permutation buffers (the sort keys are freed after each sort).
#[derive(Clone, Debug, Default)]
pub struct SpatialSort {
    keys: Vec<(u64, i64, u32)>,
    perm: Vec<u32>,
    visited: Vec<u64>,
}

impl SpatialSort {
    /// Empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// The permutation of the first `n_local` atoms ordering them by Morton
    /// code of their cell in a grid of cells of edge `>= bin_size` over the
    /// local atoms' bounding box (LAMMPS sorts with half the neighbour
    /// radius; the same is a good choice here), then by tag, then by index.
    pub fn compute(
        &mut self,
        positions: &[Vector3<f64>],
        tags: &[i64],
        n_local: usize,
        bin_size: f64,
    ) -> Result<&[u32], NeighborError> {
        if positions.len() < n_local || tags.len() < n_local {
            return Err(NeighborError::LengthMismatch {
                what: "positions and tags (at least the local atom count)",
                expected: n_local,
                found: positions.len().min(tags.len()),
            });
        }
        if n_local >= u32::MAX as usize {
            return Err(NeighborError::TooManyAtoms(n_local));
        }
        let local = &positions[..n_local];
        let grid = Grid::covering(local, bin_size, max_cells_for(n_local))?;
        self.keys.clear();
        self.keys.par_extend(
            local
                .par_iter()
                .zip(tags[..n_local].par_iter())
                .enumerate()
                .map(|(i, (x, &t))| (morton(grid.coords(x)), t, i as u32)),
        );
        self.keys.par_sort_unstable();
        self.perm.clear();
        self.perm.extend(self.keys.iter().map(|k| k.2));
        // The keys (24 B per atom) are needed only here: freed rather than
        // kept until the next sort.
        self.keys = Vec::new();
        Ok(&self.perm)
    }

    /// The permutation of the last [`SpatialSort::compute`].
    pub fn permutation(&self) -> &[u32] {
        &self.perm
    }

    /// Applies the last permutation to `v` (see [`apply_permutation`]).
    pub fn apply<T: Copy>(&mut self, v: &mut [T]) -> Result<(), NeighborError> {
        apply_permutation(v, &self.perm, &mut self.visited)
    }
}

/// Permutes the first `perm.len()` entries of `v` in place so that new
/// `v[k]` is old `v[perm[k]]`; entries after them (e.g. halos) are left as
/// they are. `visited` is a reusable bit set (one `u64` per 64 atoms): it
/// does not depend on `T`, so one buffer serves every SoA array, and no copy
/// of the array is allocated. Pass a `&mut Vec<T>` as `v` directly.
///
/// Errors (leaving `v` untouched): `v` shorter than `perm`, or `perm` not a
/// bijection of `0..perm.len()`.
pub fn apply_permutation<T: Copy>(
    v: &mut [T],
    perm: &[u32],
    visited: &mut Vec<u64>,
) -> Result<(), NeighborError> {
    let n = perm.len();
    if v.len() < n {
        return Err(NeighborError::LengthMismatch {
            what: "array to permute (at least the permutation length)",
            expected: n,
            found: v.len(),
        });
    }
    let words = n.div_ceil(64);
    let seen = |bits: &[u64], k: usize| bits[k / 64] >> (k % 64) & 1 == 1;
    visited.clear();
    visited.resize(words, 0);
    for (k, &p) in perm.iter().enumerate() {
        let p = p as usize;
        if p >= n {
            return Err(NeighborError::InvalidPermutation(format!(
                "entry {k} is {p}, not below the length {n}"
            )));
        }
        if seen(visited, p) {
            return Err(NeighborError::InvalidPermutation(format!(
                "value {p} appears twice"
            )));
        }
        visited[p / 64] |= 1 << (p % 64);
    }
    // Follow each cycle: slot j takes the value of slot perm[j], which is
    // still unmodified when read because the cycle is walked in order.
    visited.iter_mut().for_each(|w| *w = 0);
    for start in 0..n {
        if seen(visited, start) {
            continue;
        }
        let first = v[start];
        let mut j = start;
        loop {
            visited[j / 64] |= 1 << (j % 64);
            let next = perm[j] as usize;
            if next == start {
                v[j] = first;
                break;
            }
            v[j] = v[next];
            j = next;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::testutil::{lists, pool, random_points, shuffled_tags, Rng};
    use super::super::NeighborList;
    use super::*;

    /// Bit-by-bit reference interleave.
    fn naive_morton(c: [usize; 3]) -> u64 {
        (0..21).fold(0, |m, b| {
            m | (0..3).fold(0, |acc, d| acc | ((c[d] as u64 >> b) & 1) << (3 * b + d))
        })
    }

    #[test]
    fn morton_interleaves_bits() {
        assert_eq!(morton([1, 0, 0]), 1);
        assert_eq!(morton([0, 1, 0]), 2);
        assert_eq!(morton([0, 0, 1]), 4);
        assert_eq!(morton([3, 3, 3]), 63);
        let mut rng = Rng(21);
        for _ in 0..1000 {
            let c = [rng.below(1 << 21), rng.below(1 << 21), rng.below(1 << 21)];
            assert_eq!(morton(c), naive_morton(c));
        }
    }

    #[test]
    fn compute_keeps_the_permutation_and_frees_the_keys() {
        let mut rng = Rng(23);
        let x = random_points(&mut rng, 3000, Vector3::repeat(1.0));
        let tags = shuffled_tags(&mut rng, 3000);
        let mut s = SpatialSort::new();
        let n = s.compute(&x, &tags, 3000, 0.05).expect("valid input").len();
        assert_eq!(n, 3000);
        assert_eq!(s.permutation().len(), 3000);
        assert_eq!(s.keys.capacity(), 0);
    }

    #[test]
    fn permutation_orders_by_cell_then_tag_and_is_thread_independent() {
        let mut rng = Rng(22);
        let x = random_points(&mut rng, 5000, Vector3::new(1.0, 1.0, 0.5));
        let tags = shuffled_tags(&mut rng, 5000);
        let perm = |threads| {
            pool(threads).install(|| {
                let mut s = SpatialSort::new();
                s.compute(&x, &tags, 4000, 0.05)
                    .expect("valid input")
                    .to_vec()
            })
        };
        let p = perm(1);
        assert_eq!(p, perm(4));
        let mut sorted = p.clone();
        sorted.sort_unstable();
        assert_eq!(
            sorted,
            (0..4000).collect::<Vec<u32>>(),
            "a bijection of the local atoms"
        );
        let g = Grid::covering(&x[..4000], 0.05, max_cells_for(4000)).expect("valid input");
        let key = |a: u32| (morton(g.coords(&x[a as usize])), tags[a as usize]);
        assert!(p.windows(2).all(|w| key(w[0]) < key(w[1])));
    }

    #[test]
    fn apply_matches_a_gather_and_keeps_the_tail() {
        let mut rng = Rng(23);
        let perm: Vec<u32> = shuffled_tags(&mut rng, 1000)
            .iter()
            .map(|&t| t as u32 - 1)
            .collect();
        let mut visited = Vec::new();
        let orig: Vec<f64> = (0..1010).map(|i| i as f64 * 0.5).collect();
        let mut v = orig.clone();
        apply_permutation(&mut v, &perm, &mut visited).expect("valid permutation");
        for (k, &p) in perm.iter().enumerate() {
            assert_eq!(v[k], orig[p as usize]);
        }
        assert_eq!(&v[1000..], &orig[1000..], "halo tail untouched");
        // Same buffer, another element type.
        let orig3: Vec<Vector3<f64>> = (0..1000).map(|i| Vector3::repeat(i as f64)).collect();
        let mut v3 = orig3.clone();
        apply_permutation(&mut v3, &perm, &mut visited).expect("valid permutation");
        assert!(perm
            .iter()
            .enumerate()
            .all(|(k, &p)| v3[k] == orig3[p as usize]));
    }

    #[test]
    fn invalid_permutations_are_errors_and_leave_data_alone() {
        let mut visited = Vec::new();
        let mut v = vec![10, 20, 30];
        for perm in [&[0u32, 0, 2][..], &[0, 1, 3], &[0, 1, 2, 3]] {
            assert!(
                apply_permutation(&mut v, perm, &mut visited).is_err(),
                "{perm:?}"
            );
            assert_eq!(v, vec![10, 20, 30]);
        }
    }

    #[test]
    fn sorted_system_has_the_same_lists_in_tag_space() {
        // Sorting moves atoms in memory only: each atom's neighbour tags,
        // in order, are unchanged.
        let mut rng = Rng(24);
        let mut x = random_points(&mut rng, 3000, Vector3::repeat(1.0));
        let mut tags = shuffled_tags(&mut rng, 3000);
        let tag_lists = |x: &[Vector3<f64>], tags: &[i64]| {
            let mut list = NeighborList::new();
            list.build(x, tags, x.len(), 0.08, 0.02)
                .expect("valid input");
            let mut by_tag: Vec<(i64, Vec<i64>)> = lists(&list)
                .into_iter()
                .enumerate()
                .map(|(i, l)| (tags[i], l.iter().map(|&j| tags[j as usize]).collect()))
                .collect();
            by_tag.sort_unstable();
            by_tag
        };
        let before = tag_lists(&x, &tags);
        let mut sorter = SpatialSort::new();
        sorter.compute(&x, &tags, 3000, 0.05).expect("valid input");
        sorter.apply(&mut x).expect("valid permutation");
        sorter.apply(&mut tags).expect("valid permutation");
        assert_eq!(tag_lists(&x, &tags), before);
    }
}
