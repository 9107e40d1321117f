//! Full Verlet neighbour lists with a skin, in CSR form, each list sorted by
//! tag (see `docs/architecture.md`, "The step").
//!
//! **Criterion.** Atom `j` is a neighbour of local atom `i` when `j != i`,
//! `(x_j - x_i).norm_squared() <= (cutoff + skin)^2`, evaluated in `f64`
//! exactly as written (inclusive at the list radius), and the pair is one
//! of those asked for ([`Pairs`]: all, all but those within a class, or
//! only those). Halo atoms are listed but have no lists of their own (full
//! list, newton off).
//!
//! **Order.** Each list is sorted by tag; atoms that share a tag (periodic
//! images of one atom, possible when a box is shorter than twice the list
//! radius) are ordered by their position's x, then y, then z
//! (`f64::total_cmp`), and only exact duplicates fall back to their index in
//! the positions slice. The order thus depends on tags and positions, not on
//! where an atom sits in the slice, so gather sums run in the same order for
//! any thread or rank count.
//!
//! **Build.** Bins (and, for a class, bins of the atoms it searches:
//! `pairs`), a global tag order of all atoms (parallel sort of integer
//! keys), then one pass over blocks of local atoms in parallel: each atom's
//! neighbours are written as tag ranks to its block's buffer and sorted as
//! plain integers; a prefix sum of the counts places the blocks, whose
//! ranks are mapped back to indices, group of blocks after group (the
//! buffers serve the next group). Every entry is a function of the inputs
//! alone, so the result is the same for any number of rayon threads. The
//! list's buffers are kept and reused by the next build.

use std::cmp::Ordering;

use nalgebra::Vector3;
use rayon::prelude::*;

use super::bins::{CellBins, Stencil, PAD};
use super::pairs::{single_class, Pairs, Ranked, Search};
use super::NeighborError;

/// Default cells per list radius along each axis (LAMMPS's default bin
/// size is also half the list radius). Half-radius cells make the stencil
/// 5x5x5 cells of volume (r/2)^3, i.e. 15.6 r^3 of candidates against 27 r^3
/// for 3x3x3 cells of the full radius, in short contiguous rows. On the
/// 200k-atom SPH lattice (`bench_lattice_200k`) 2 was ~20% faster than 1 and
/// within noise of 3, which needs more row overhead and cells.
const DEFAULT_CELLS_PER_RADIUS: f64 = 2.0;

/// Local atoms per parallel task of the search pass. Fixed, so the work
/// split does not depend on the thread count (the result would not either,
/// but timings are easier to compare).
const BLOCK: usize = 256;

/// Blocks searched before their entries are placed in the list: their
/// buffers (~2 x 4 B per entry of 8,192 atoms) are all the scratch the
/// entries need besides the list itself.
const GROUP: usize = 32;

/// A full neighbour list of the local atoms in CSR form.
///
/// `neighbors[offsets[i]..offsets[i + 1]]` are the indices (into the
/// positions slice of the last build) of the neighbours of local atom `i`.
#[derive(Clone, Debug, Default)]
pub struct NeighborList {
    offsets: Vec<u32>,
    neighbors: Vec<u32>,
    cutoff: f64,
    skin: f64,
    bin_size: Option<f64>,
    built: bool,
    x_at_build: Vec<Vector3<f64>>,
    bins: CellBins,
    /// The bins of [`Pairs::subset`] (empty when none).
    sub: CellBins,
    stencil: Stencil,
    /// Tag order: position in the order -> atom index.
    order: Vec<u32>,
    /// Atom index -> position in the tag order (scratch).
    rank: Vec<u32>,
    /// Bin slot -> position in the tag order, for `bins` and `sub` (with
    /// the bins' padding, [`CellBins::padded`]).
    slot_rank: Vec<u32>,
    sub_rank: Vec<u32>,
}

/// The total order of every neighbour list (see the module docs).
fn tag_order(tags: &[i64], x: &[Vector3<f64>], a: usize, b: usize) -> Ordering {
    tags[a]
        .cmp(&tags[b])
        .then_with(|| x[a].x.total_cmp(&x[b].x))
        .then_with(|| x[a].y.total_cmp(&x[b].y))
        .then_with(|| x[a].z.total_cmp(&x[b].z))
        .then_with(|| a.cmp(&b))
}

impl NeighborList {
    /// An empty, unbuilt list.
    pub fn new() -> Self {
        Self::default()
    }

    /// Rebuilds the list for `positions` (local atoms first, then halo atoms)
    /// with global `tags`, the first `n_local` atoms being local, and list
    /// radius `cutoff + skin`, with every pair. Stores the local positions
    /// for the skin test.
    ///
    /// Errors: invalid cutoff or skin, mismatched lengths, non-finite
    /// positions, more than `u32::MAX - 1` atoms or `u32::MAX` pairs. After
    /// an error the list is empty and [`NeighborList::needs_rebuild`] is true.
    pub fn build(
        &mut self,
        positions: &[Vector3<f64>],
        tags: &[i64],
        n_local: usize,
        cutoff: f64,
        skin: f64,
    ) -> Result<(), NeighborError> {
        self.build_pairs(positions, tags, n_local, cutoff, skin, Pairs::All)
    }

    /// [`NeighborList::build`] with the pairs of `pairs` only; its classes
    /// (if any) index like `positions` (else a length error).
    pub fn build_pairs(
        &mut self,
        positions: &[Vector3<f64>],
        tags: &[i64],
        n_local: usize,
        cutoff: f64,
        skin: f64,
        pairs: Pairs,
    ) -> Result<(), NeighborError> {
        self.built = false;
        self.offsets.clear();
        self.neighbors.clear();
        self.x_at_build.clear();
        let radius = cutoff + skin;
        let valid = cutoff.is_finite() && cutoff > 0.0 && skin.is_finite() && skin >= 0.0;
        if !(valid && radius.is_finite()) {
            return Err(NeighborError::InvalidCutoff { cutoff, skin });
        }
        let n = positions.len();
        let lengths = [
            ("tags (one per position)", tags.len()),
            (
                "classes (one per position)",
                pairs.classes().map_or(n, <[u32]>::len),
            ),
        ];
        if let Some(&(what, found)) = lengths.iter().find(|l| l.1 != n) {
            return Err(NeighborError::LengthMismatch {
                what,
                expected: n,
                found,
            });
        }
        if n_local > n {
            return Err(NeighborError::LengthMismatch {
                what: "positions (at least the local atom count)",
                expected: n_local,
                found: n,
            });
        }
        let bin_size = self.bin_size.unwrap_or(radius / DEFAULT_CELLS_PER_RADIUS);
        self.bins.build(positions, bin_size)?;
        match pairs.subset() {
            Some(keep) => self.sub.build_subset(&self.bins, positions, keep),
            None => self.sub.release(),
        }
        self.stencil.rebuild(self.bins.grid(), radius);
        self.rank_by_tag(positions, tags);

        let search = Search {
            all: Ranked {
                bins: &self.bins,
                rank: &self.slot_rank,
            },
            sub: Ranked {
                bins: &self.sub,
                rank: &self.sub_rank,
            },
            stencil: &self.stencil,
            positions,
            r2: radius * radius,
            pairs,
            one_class: pairs.classes().is_some_and(single_class),
            avx2: crate::simd::avx2(),
        };
        self.offsets.resize(n_local + 1, 0);
        let capacity = self.neighbors.capacity();
        let mut bufs = vec![Vec::new(); GROUP];
        let mut total = 0u64;
        for a0 in (0..n_local).step_by(GROUP * BLOCK) {
            let a1 = (a0 + GROUP * BLOCK).min(n_local);
            let counts = &mut self.offsets[a0 + 1..a1 + 1];
            let bufs = &mut bufs[..(a1 - a0).div_ceil(BLOCK)];
            gather(&search, a0, counts, bufs);
            for o in counts {
                total += u64::from(*o);
                *o = total as u32;
            }
            if total > u64::from(u32::MAX) {
                self.offsets.clear();
                self.neighbors.clear();
                return Err(NeighborError::TooManyPairs(total));
            }
            let start = self.neighbors.len();
            self.neighbors.resize(total as usize, 0);
            place(bufs, &self.order, &mut self.neighbors[start..]);
        }
        if self.neighbors.capacity() > capacity {
            // Grown group by group (doubling): hold what the list needs.
            self.neighbors.shrink_to_fit();
        }

        // The search scratch (bins, tag order: ~44 B per atom) is rebuilt
        // from scratch by every build; freeing it here keeps it from adding
        // to the memory of the force passes in between
        // (docs/performance.md, "Granular pair style").
        self.bins.release();
        self.sub.release();
        self.order = Vec::new();
        self.slot_rank = Vec::new();
        self.sub_rank = Vec::new();
        self.x_at_build.extend_from_slice(&positions[..n_local]);
        self.cutoff = cutoff;
        self.skin = skin;
        self.built = true;
        Ok(())
    }

    /// Sorts all atoms into the tag order and records each bin slot's rank.
    /// Tags spanning less than 2^32 sort as integer keys (tag, index), and
    /// runs of one tag (periodic images) are then re-sorted by
    /// [`tag_order`]; wider tags sort by [`tag_order`] alone.
    fn rank_by_tag(&mut self, positions: &[Vector3<f64>], tags: &[i64]) {
        let n = positions.len();
        let lo = tags.par_iter().copied().min().unwrap_or(0);
        let hi = tags.par_iter().copied().max().unwrap_or(0);
        let by_order = |a: &u32, b: &u32| tag_order(tags, positions, *a as usize, *b as usize);
        self.order.clear();
        if (hi as i128 - lo as i128) < 1 << 32 {
            let mut keys: Vec<u64> = (0..n)
                .into_par_iter()
                .map(|a| ((tags[a] - lo) as u64) << 32 | a as u64)
                .collect();
            keys.par_sort_unstable();
            self.order.extend(keys.iter().map(|&k| k as u32));
            let mut start = 0;
            while start < n {
                let tag = tags[self.order[start] as usize];
                let run = self.order[start..]
                    .iter()
                    .take_while(|&&a| tags[a as usize] == tag)
                    .count();
                if run > 1 {
                    self.order[start..start + run].sort_unstable_by(by_order);
                }
                start += run;
            }
        } else {
            self.order.extend(0..n as u32);
            self.order.par_sort_unstable_by(by_order);
        }
        self.rank.resize(n, 0);
        for (k, &a) in self.order.iter().enumerate() {
            self.rank[a as usize] = k as u32;
        }
        let rank = &self.rank;
        for (bins, out) in [
            (&self.bins, &mut self.slot_rank),
            (&self.sub, &mut self.sub_rank),
        ] {
            out.clear();
            out.resize(bins.slots().len() + PAD, 0);
            out.par_iter_mut()
                .zip(bins.slots().par_iter())
                .for_each(|(r, &a)| *r = rank[a as usize]);
        }
        self.rank = Vec::new();
    }

    /// Changes which pairs the list holds without searching anew the pairs
    /// it keeps: adds back the pairs within a class of `back` (searched at
    /// `positions` with the radius of the last build: the pairs of the
    /// last build when those atoms have not moved since), then leaves out
    /// those within a class of `out`. The lists stay in tag order; the
    /// positions of the last build (the skin test) stay as they are. An
    /// unbuilt list stays unbuilt; after an error the list is unchanged.
    pub fn regroup(
        &mut self,
        positions: &[Vector3<f64>],
        tags: &[i64],
        back: Option<&[u32]>,
        out: Option<&[u32]>,
    ) -> Result<(), NeighborError> {
        if !self.built {
            return Ok(());
        }
        let n_local = self.n_local();
        let mut rows: Vec<Vec<u32>> = (0..n_local).map(|i| self.iter(i).to_vec()).collect();
        if let Some(class) = back {
            let mut within = NeighborList::new();
            within.set_bin_size(self.bin_size);
            let (cutoff, skin) = (self.cutoff, self.skin);
            within.build_pairs(positions, tags, n_local, cutoff, skin, Pairs::Within(class))?;
            let by_tag = |a: u32, b: u32| tag_order(tags, positions, a as usize, b as usize);
            for (i, row) in rows.iter_mut().enumerate() {
                *row = merge(row, within.iter(i), by_tag);
            }
        }
        if let Some(class) = out {
            let except = Pairs::Except(class);
            for (i, row) in rows.iter_mut().enumerate() {
                row.retain(|&j| except.keeps(class[i], class[j as usize]));
            }
        }
        let total: usize = rows.iter().map(Vec::len).sum();
        let total = u32::try_from(total).map_err(|_| NeighborError::TooManyPairs(total as u64))?;
        self.neighbors.clear();
        self.offsets.clear();
        self.offsets.push(0);
        for row in &rows {
            self.neighbors.extend_from_slice(row);
            self.offsets.push(self.neighbors.len() as u32);
        }
        debug_assert_eq!(self.neighbors.len(), total as usize);
        Ok(())
    }

    /// Sets the minimum cell edge used to bin atoms (`neigh_modify binsize`);
    /// `None` (the default) uses half the list radius. Any positive size
    /// gives the same list, only the speed changes; a non-positive or
    /// non-finite size makes the next build fail with `InvalidBinSize`.
    pub fn set_bin_size(&mut self, bin_size: Option<f64>) {
        self.bin_size = bin_size;
    }

    /// Whether the last build succeeded.
    pub fn is_built(&self) -> bool {
        self.built
    }

    /// Number of local atoms (atoms that have a list).
    pub fn n_local(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Neighbours of local atom `i`, sorted by tag. Panics if `i >= n_local()`.
    pub fn iter(&self, i: usize) -> &[u32] {
        &self.neighbors[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// CSR offsets, length `n_local() + 1` (empty before the first build).
    pub fn offsets(&self) -> &[u32] {
        &self.offsets
    }

    /// All neighbour indices, list after list.
    pub fn neighbors(&self) -> &[u32] {
        &self.neighbors
    }

    /// Number of (directed) pairs: a local-local pair appears in both lists.
    pub fn n_pairs(&self) -> usize {
        self.neighbors.len()
    }

    /// Bytes of the list proper (offsets and neighbours, by length).
    pub fn list_bytes(&self) -> usize {
        4 * (self.offsets.len() + self.neighbors.len())
    }

    /// Bytes held by all buffers (list, bins, tag order, stored positions),
    /// by capacity: what the list costs the process between builds (the
    /// bins and the tag order are freed at the end of each build).
    pub fn memory_bytes(&self) -> usize {
        4 * (self.offsets.capacity()
            + self.neighbors.capacity()
            + self.order.capacity()
            + self.rank.capacity()
            + self.slot_rank.capacity()
            + self.sub_rank.capacity())
            + std::mem::size_of::<Vector3<f64>>() * self.x_at_build.capacity()
            + self.bins.memory_bytes()
            + self.sub.memory_bytes()
    }

    /// Kernel support of the last build.
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }

    /// Skin of the last build.
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// List radius of the last build, `cutoff + skin`.
    pub fn list_radius(&self) -> f64 {
        self.cutoff + self.skin
    }

    /// Largest squared displacement of a local atom since the last build.
    ///
    /// `positions` must hold the local atoms in the order of the build (halo
    /// entries after them are ignored) and must not have been wrapped
    /// through a periodic boundary since (the engine wraps only when it
    /// rebuilds). Returns infinity when unbuilt, when fewer positions than
    /// local atoms are given, or when a displacement is NaN, so that the
    /// caller rebuilds (and the build reports the bad position). The maximum
    /// is exact, hence independent of the thread count.
    pub fn max_displacement_sq(&self, positions: &[Vector3<f64>]) -> f64 {
        if !self.built || positions.len() < self.x_at_build.len() {
            return f64::INFINITY;
        }
        self.x_at_build
            .par_iter()
            .zip(positions.par_iter())
            .map(|(x0, x)| {
                let d2 = (x - x0).norm_squared();
                if d2.is_nan() {
                    f64::INFINITY
                } else {
                    d2
                }
            })
            .reduce(|| 0.0, f64::max)
    }

    /// True when some local atom moved more than `skin / 2` since the last
    /// build (strictly: exactly `skin / 2` does not trigger), or when the
    /// list is unbuilt. With MPI the engine instead reduces
    /// [`NeighborList::max_displacement_sq`] over ranks (max) and compares.
    pub fn needs_rebuild(&self, positions: &[Vector3<f64>], skin: f64) -> bool {
        let half = 0.5 * skin;
        self.max_displacement_sq(positions) > half * half
    }
}

/// The entries of two lists sorted by `order`, merged in that order.
fn merge(a: &[u32], b: &[u32], order: impl Fn(u32, u32) -> Ordering) -> Vec<u32> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if order(b[j], a[i]) == Ordering::Less {
            out.push(b[j]);
            j += 1;
        } else {
            out.push(a[i]);
            i += 1;
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}

/// The search pass over the local atoms `a0..a0 + counts.len()`, in
/// blocks of [`BLOCK`] atoms in parallel: each block writes the tag ranks
/// of its atoms' neighbours, sorted, one atom after the other, to its
/// buffer in `bufs` (reused from group to group), and each atom's count to
/// `counts`.
fn gather(search: &Search, a0: usize, counts: &mut [u32], bufs: &mut [Vec<u32>]) {
    (counts.par_chunks_mut(BLOCK))
        .zip(bufs.par_iter_mut())
        .enumerate()
        .for_each(|(b, (counts, buf))| {
            let mut k = 0;
            for (a, count) in counts.iter_mut().enumerate() {
                let hits = search.collect(a0 + b * BLOCK + a, buf, k);
                sort_ranks(&mut buf[k..k + hits]);
                *count = hits as u32;
                k += hits;
            }
            buf.truncate(k);
        });
}

/// Sorts one atom's tag ranks (distinct). Rows come nearly sorted when the
/// tags follow a lattice (the stencil visits cells by z, y, then x), so
/// insertion sort goes first, with a budget of moves proportional to the
/// row; past it the row is handed to `sort_unstable`.
fn sort_ranks(ranks: &mut [u32]) {
    let mut budget = 2 * ranks.len();
    for i in 1..ranks.len() {
        let v = ranks[i];
        let mut j = i;
        while j > 0 && ranks[j - 1] > v {
            ranks[j] = ranks[j - 1];
            j -= 1;
        }
        ranks[j] = v;
        if i - j > budget {
            ranks.sort_unstable();
            return;
        }
        budget -= i - j;
    }
}

/// Writes the buffers of [`gather`] one after the other, ranks mapped back
/// to atom indices through the tag `order`; they own disjoint slices of
/// `out`, so they are placed in parallel.
fn place(blocks: &[Vec<u32>], order: &[u32], out: &mut [u32]) {
    let mut slices = Vec::with_capacity(blocks.len());
    let mut rest = out;
    for ranks in blocks {
        let (head, tail) = std::mem::take(&mut rest).split_at_mut(ranks.len());
        slices.push(head);
        rest = tail;
    }
    debug_assert!(rest.is_empty(), "blocks and counts disagree");
    slices
        .into_par_iter()
        .zip(blocks.par_iter())
        .for_each(|(out, ranks)| {
            for (v, &r) in out.iter_mut().zip(ranks) {
                *v = order[r as usize];
            }
        });
}

#[cfg(test)]
mod tests {
    use super::super::testutil::{
        brute_force, lists, pool, random_points, shuffled_tags, with_images, Rng,
    };
    use super::*;
    use proptest::prelude::*;

    /// Builds a list and asserts it equals the O(N^2) reference exactly
    /// (same indices, same order): integer data, no tolerance.
    fn check_against_brute_force(
        x: &[Vector3<f64>],
        tags: &[i64],
        n_local: usize,
        cutoff: f64,
        skin: f64,
    ) {
        let mut list = NeighborList::new();
        list.build(x, tags, n_local, cutoff, skin)
            .expect("valid input");
        let reference = brute_force(x, tags, n_local, cutoff + skin);
        assert_eq!(lists(&list), reference);
        assert_eq!(
            list.n_pairs(),
            reference.iter().map(Vec::len).sum::<usize>()
        );
    }

    #[test]
    fn matches_brute_force_3d_periodic_at_several_densities() {
        // Box 1^3, 300 atoms plus all 26 image boxes as halos. Mean neighbour
        // counts from ~0.6 to ~430; at radius 0.7 > L/2 an atom sees several
        // images of one atom (same tag), exercising the tie-break.
        let mut rng = Rng(1);
        let l = Vector3::repeat(1.0);
        let local = random_points(&mut rng, 300, l);
        let tags = shuffled_tags(&mut rng, 300);
        let (x, t) = with_images(&local, &tags, l);
        for radius in [0.08, 0.2, 0.45, 0.7] {
            check_against_brute_force(&x, &t, local.len(), 0.8 * radius, 0.2 * radius);
        }
    }

    #[test]
    fn matches_brute_force_2d_plane() {
        // All z = 0 (a single layer of cells along z), periodic in x and y.
        let mut rng = Rng(2);
        let l = Vector3::new(2.0, 1.0, 0.0);
        let local = random_points(&mut rng, 400, l);
        let tags = shuffled_tags(&mut rng, 400);
        let (x, t) = with_images(&local, &tags, l);
        for radius in [0.05, 0.15, 0.6] {
            check_against_brute_force(&x, &t, local.len(), 0.9 * radius, 0.1 * radius);
        }
    }

    #[test]
    fn matches_brute_force_with_anisotropic_halo() {
        // A long thin slab whose last 40% are halo atoms of another rank.
        let mut rng = Rng(3);
        let x = random_points(&mut rng, 2000, Vector3::new(10.0, 1.0, 0.3));
        let tags = shuffled_tags(&mut rng, 2000);
        check_against_brute_force(&x, &tags, 1200, 0.25, 0.05);
    }

    #[test]
    fn inclusive_at_list_radius() {
        // cutoff 4 + skin 1 = 5; 3-4-5 triangles give squared distances of
        // exactly 25.0 in f64, so the inclusive test (<=) must keep them, and
        // a point one ulp beyond 5 must be dropped.
        let beyond = 5.0f64.next_up();
        let x = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(3.0, 4.0, 0.0),
            Vector3::new(0.0, -3.0, -4.0),
            Vector3::new(beyond, 0.0, 0.0),
            Vector3::new(0.0, 0.0, 5.0),
        ];
        let tags = [10, 20, 30, 40, 50];
        let mut list = NeighborList::new();
        list.build(&x, &tags, 1, 4.0, 1.0).expect("valid input");
        assert_eq!(list.iter(0), &[1, 2, 4]);
    }

    #[test]
    fn lists_are_in_tag_order_and_images_by_position() {
        // Local atom tag 7 at the origin; halo: image of tag 3 at x = +1
        // (index 1) and at x = -1 (index 2), and tag 5. Tag order with the
        // position tie-break gives [3 @ -1, 3 @ +1, 5] = indices [2, 1, 3],
        // not the index order.
        let x = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(-1.0, 0.0, 0.0),
            Vector3::new(0.0, 0.5, 0.0),
        ];
        let tags = [7, 3, 3, 5];
        let mut list = NeighborList::new();
        list.build(&x, &tags, 1, 1.0, 0.1).expect("valid input");
        assert_eq!(list.iter(0), &[2, 1, 3]);

        // On a random periodic set, every list is strictly increasing in
        // (tag, x, y, z).
        let mut rng = Rng(4);
        let l = Vector3::repeat(1.0);
        let local = random_points(&mut rng, 200, l);
        let tags = shuffled_tags(&mut rng, 200);
        let (x, t) = with_images(&local, &tags, l);
        list.build(&x, &t, 200, 0.5, 0.1).expect("valid input");
        let key = |j: u32| {
            let p = x[j as usize];
            (t[j as usize], p.x, p.y, p.z)
        };
        for i in 0..200 {
            assert!(list.iter(i).windows(2).all(|w| key(w[0]) < key(w[1])));
        }
    }

    #[test]
    fn same_result_for_1_and_4_threads() {
        // The list is a pure function of the input: bitwise equal arrays.
        let mut rng = Rng(5);
        let x = random_points(&mut rng, 30_000, Vector3::repeat(1.0));
        let tags = shuffled_tags(&mut rng, 30_000);
        let build = |threads| {
            pool(threads).install(|| {
                let mut list = NeighborList::new();
                list.build(&x, &tags, 25_000, 0.04, 0.01)
                    .expect("valid input");
                (list.offsets().to_vec(), list.neighbors().to_vec())
            })
        };
        let one = build(1);
        assert!(one.1.len() > 25_000, "the test needs non-trivial lists");
        assert_eq!(one, build(4));
    }

    #[test]
    fn build_frees_its_search_scratch() {
        let mut rng = Rng(9);
        let x = random_points(&mut rng, 2000, Vector3::repeat(1.0));
        let tags = shuffled_tags(&mut rng, 2000);
        let mut list = NeighborList::new();
        list.build(&x, &tags, 2000, 0.1, 0.02).expect("valid input");
        // Only the list proper and the stored positions stay allocated.
        assert_eq!(list.bins.memory_bytes(), 0);
        assert_eq!(
            list.order.capacity() + list.rank.capacity() + list.slot_rank.capacity(),
            0
        );
        assert_eq!(
            list.memory_bytes(),
            4 * (list.offsets.capacity() + list.neighbors.capacity())
                + 24 * list.x_at_build.capacity()
        );
        assert_eq!(lists(&list), brute_force(&x, &tags, 2000, 0.12));
    }

    #[test]
    fn rebuild_reuses_buffers_and_leaves_no_stale_entries() {
        let mut rng = Rng(6);
        let big = random_points(&mut rng, 3000, Vector3::repeat(1.0));
        let big_tags = shuffled_tags(&mut rng, 3000);
        let small = random_points(&mut rng, 500, Vector3::repeat(1.0));
        let small_tags = shuffled_tags(&mut rng, 500);
        let mut list = NeighborList::new();
        list.build(&big, &big_tags, 3000, 0.1, 0.02)
            .expect("valid input");
        let ptr = list.neighbors().as_ptr();
        let bytes = list.memory_bytes();
        list.build(&small, &small_tags, 500, 0.1, 0.02)
            .expect("valid input");
        assert_eq!(lists(&list), brute_force(&small, &small_tags, 500, 0.12));
        list.build(&big, &big_tags, 3000, 0.1, 0.02)
            .expect("valid input");
        // Same sizes as the first build: no buffer grew or moved.
        assert_eq!(list.neighbors().as_ptr(), ptr);
        assert_eq!(list.memory_bytes(), bytes);
        assert_eq!(lists(&list), brute_force(&big, &big_tags, 3000, 0.12));
    }

    #[test]
    fn rebuild_triggers_strictly_beyond_half_skin() {
        // skin 0.5: a move of exactly 0.25 (1.0 -> 1.25, exact in binary,
        // squared 0.0625 exact) must not trigger, the next f64 up must.
        let x0 = vec![Vector3::new(1.0, 2.0, 3.0), Vector3::new(2.0, 2.0, 2.0)];
        let mut list = NeighborList::new();
        assert!(
            list.needs_rebuild(&x0, 0.5),
            "an unbuilt list needs a build"
        );
        list.build(&x0, &[1, 2], 2, 1.0, 0.5).expect("valid input");
        assert!(!list.needs_rebuild(&x0, 0.5));
        let mut x = x0.clone();
        x[1].x = 2.25;
        assert_eq!(list.max_displacement_sq(&x), 0.0625);
        assert!(!list.needs_rebuild(&x, 0.5));
        x[1].x = 2.25f64.next_up();
        assert!(list.needs_rebuild(&x, 0.5));
        // Guards: too few positions or a NaN ask for a rebuild.
        assert_eq!(list.max_displacement_sq(&x0[..1]), f64::INFINITY);
        x[0].y = f64::NAN;
        assert_eq!(list.max_displacement_sq(&x), f64::INFINITY);
    }

    #[test]
    fn invalid_input_is_an_error_not_a_panic() {
        let x = vec![Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.5, 0.0, 0.0)];
        let mut list = NeighborList::new();
        for (cutoff, skin) in [
            (0.0, 0.1),
            (1.0, -0.1),
            (f64::NAN, 0.1),
            (1.0, f64::INFINITY),
            (f64::MAX, f64::MAX),
        ] {
            assert!(matches!(
                list.build(&x, &[1, 2], 2, cutoff, skin),
                Err(NeighborError::InvalidCutoff { .. })
            ));
        }
        assert!(matches!(
            list.build(&x, &[1], 2, 1.0, 0.1),
            Err(NeighborError::LengthMismatch { .. })
        ));
        assert!(matches!(
            list.build(&x, &[1, 2], 3, 1.0, 0.1),
            Err(NeighborError::LengthMismatch { .. })
        ));
        let bad = vec![x[0], Vector3::new(0.0, f64::NAN, 0.0)];
        assert_eq!(
            list.build(&bad, &[1, 2], 2, 1.0, 0.1),
            Err(NeighborError::NonFinitePosition { index: 1 })
        );
        assert!(!list.is_built());
        assert_eq!(list.n_pairs(), 0);
    }

    #[test]
    fn empty_inputs_give_empty_lists() {
        let mut list = NeighborList::new();
        list.build(&[], &[], 0, 1.0, 0.1)
            .expect("no atoms is valid");
        assert_eq!(list.offsets(), &[0]);
        let x = vec![Vector3::new(0.0, 0.0, 0.0); 3];
        list.build(&x, &[1, 2, 3], 0, 1.0, 0.1)
            .expect("halo only is valid");
        assert_eq!((list.n_local(), list.n_pairs()), (0, 0));
        // Coincident atoms (distance 0) are neighbours of each other.
        list.build(&x, &[1, 2, 3], 3, 1.0, 0.1)
            .expect("valid input");
        assert_eq!(lists(&list), vec![vec![1, 2], vec![0, 2], vec![0, 1]]);
    }

    proptest! {
        /// Points on a coarse half-integer grid, so that many pairs sit
        /// exactly at the list radius (squared distances are exact) and some
        /// coincide; random halo split and duplicate tags.
        #[test]
        fn matches_brute_force_on_grid_points(
            pts in prop::collection::vec((0u8..7, 0u8..7, 0u8..3, 0i64..40), 0..80),
            local_frac in 0.0f64..=1.0,
            radius_halves in 1u8..6,
        ) {
            let x: Vec<_> = pts.iter().map(|&(a, b, c, _)| Vector3::new(a as f64, b as f64, c as f64) * 0.5).collect();
            let tags: Vec<_> = pts.iter().map(|p| p.3).collect();
            let n_local = (local_frac * x.len() as f64) as usize;
            let radius = radius_halves as f64 * 0.5;
            let mut list = NeighborList::new();
            list.build(&x, &tags, n_local, 0.75 * radius, 0.25 * radius).expect("valid input");
            prop_assert_eq!(lists(&list), brute_force(&x, &tags, n_local, radius));
        }
    }

    #[test]
    fn bin_size_changes_nothing_but_speed() {
        // From one cell for the whole set to cells ~1/10 of the radius
        // (anisotropic halo slab), every list must equal the reference.
        let mut rng = Rng(8);
        let x = random_points(&mut rng, 1500, Vector3::new(3.0, 1.0, 0.5));
        let tags = shuffled_tags(&mut rng, 1500);
        let reference = brute_force(&x, &tags, 1000, 0.3);
        let mut list = NeighborList::new();
        for bin in [
            None,
            Some(10.0),
            Some(0.3),
            Some(0.1),
            Some(0.031),
            Some(1e-6),
        ] {
            list.set_bin_size(bin);
            list.build(&x, &tags, 1000, 0.25, 0.05)
                .expect("valid input");
            assert_eq!(lists(&list), reference, "bin size {bin:?}");
        }
        list.set_bin_size(Some(0.0));
        assert_eq!(
            list.build(&x, &tags, 1000, 0.25, 0.05),
            Err(NeighborError::InvalidBinSize(0.0))
        );
    }

    /// Timing of the SPH case (not an assertion): 200,000 atoms on a cubic
    /// lattice of spacing dx, cutoff 2.4 dx (cubic spline, h = 1.2 dx),
    /// skin 0.3 dx, for 1, 2 and 3 cells per list radius, tags shuffled
    /// (worst case for the per-list sort) or in lattice order, 1 and 2
    /// threads. Run with
    /// `cargo test --release bench_lattice -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn bench_lattice_200k() {
        let dx = 0.01;
        let (nx, ny, nz) = (50, 50, 80);
        let mut x = Vec::with_capacity(nx * ny * nz);
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    x.push(Vector3::new(i as f64, j as f64, k as f64) * dx);
                }
            }
        }
        let n = x.len() as f64;
        let (cutoff, skin) = (2.4 * dx, 0.3 * dx);
        let ordered: Vec<i64> = (1..=x.len() as i64).collect();
        let shuffled = shuffled_tags(&mut Rng(7), x.len());
        for (name, tags) in [("shuffled", &shuffled), ("ordered", &ordered)] {
            for cells in [1.0, 2.0, 3.0] {
                for threads in [1, 2] {
                    pool(threads).install(|| {
                        let mut list = NeighborList::new();
                        list.set_bin_size(Some((cutoff + skin) / cells));
                        list.build(&x, tags, x.len(), cutoff, skin).expect("valid input");
                        // Best of 5: the machine is shared, the minimum is the least noisy.
                        let best = (0..5)
                            .map(|_| {
                                let t0 = std::time::Instant::now();
                                list.build(&x, tags, x.len(), cutoff, skin).expect("valid input");
                                t0.elapsed().as_secs_f64()
                            })
                            .fold(f64::INFINITY, f64::min);
                        println!(
                            "tags {name:8} cells/radius {cells} threads {threads}: build {:6.1} ms; \
                             {:.1} neighbours/atom, list {:.0} B/atom, all buffers {:.0} B/atom",
                            best * 1e3,
                            list.n_pairs() as f64 / n,
                            list.list_bytes() as f64 / n,
                            list.memory_bytes() as f64 / n
                        );
                        // Interior atom: integer vectors with |v|^2 <= 2.7^2 = 7.29
                        // number 6 + 12 + 8 + 6 + 24 + 24 = 80 (|v|^2 = 1..6; 7 is not
                        // a sum of three squares, the next shell 8 is far from 7.29).
                        let centre = 25 + nx * (25 + ny * 40);
                        assert_eq!(list.iter(centre).len(), 80);
                    });
                }
            }
        }
    }
}
