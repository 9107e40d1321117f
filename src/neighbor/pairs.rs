//! Which pairs a Verlet list holds ([`Pairs`]), and the search of one
//! atom's neighbours in cell bins that the build of
//! [`super::NeighborList`] runs for every local atom.
//!
//! **Classes.** [`Pairs::Except`] and [`Pairs::Within`] name a class for
//! every atom (0: none); the pairs of two atoms of one class (not 0) are
//! left out of, or alone kept in, the lists (the frozen atoms of
//! `crate::run::frozen`, whose classes are their velocity estimates).
//! **Fast path.** With a single class, as when every frozen atom rests, an
//! atom of that class searches bins of the other atoms only (class 0 for
//! `Except`, the class for `Within`): the pairs left out cost no distance.
//! With several classes it searches all candidates and drops the pairs by
//! class.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::bins::{CellBins, Stencil};
use super::hits::{scan_all, write_hits, Centre, Run};

/// Which pairs a [`super::NeighborList`] holds, by a class of each atom
/// (indexed like the positions; 0: none).
#[derive(Clone, Copy, Debug, Default)]
pub enum Pairs<'a> {
    /// Every pair.
    #[default]
    All,
    /// Every pair but those of two atoms of one class (not 0).
    Except(&'a [u32]),
    /// Only the pairs of two atoms of one class (not 0): atoms of class 0
    /// get empty lists.
    Within(&'a [u32]),
}

impl<'a> Pairs<'a> {
    /// Whether the pair of two atoms of classes `ci` and `cj` is listed
    /// (the definition; the search uses it only with several classes).
    pub fn keeps(&self, ci: u32, cj: u32) -> bool {
        let same = ci != 0 && ci == cj;
        match self {
            Pairs::All => true,
            Pairs::Except(_) => !same,
            Pairs::Within(_) => same,
        }
    }

    /// The classes, unless every pair is listed.
    pub fn classes(&self) -> Option<&'a [u32]> {
        match *self {
            Pairs::All => None,
            Pairs::Except(c) | Pairs::Within(c) => Some(c),
        }
    }

    /// Which atoms the second bins hold ([`Search::sub`]), if any: the
    /// class-0 atoms for `Except`, the classed ones for `Within`; `None`
    /// for `All` and for `Except` without classed atoms.
    pub(super) fn subset(&self) -> Option<impl Fn(usize) -> bool + 'a> {
        let (class, within) = match *self {
            Pairs::All => return None,
            Pairs::Except(c) => (c, false),
            Pairs::Within(c) => (c, true),
        };
        (within || class.par_iter().any(|&c| c != 0)).then_some(move |j| (class[j] != 0) == within)
    }
}

/// Whether all classes but 0 are one.
pub(super) fn single_class(class: &[u32]) -> bool {
    let first = class.iter().copied().find(|&c| c != 0).unwrap_or(0);
    class.par_iter().all(|&c| c == 0 || c == first)
}

/// Bins and the tag rank of each of their slots.
#[derive(Clone, Copy)]
pub(super) struct Ranked<'a> {
    pub bins: &'a CellBins,
    pub rank: &'a [u32],
}

/// What the search of one atom's neighbours reads.
pub(super) struct Search<'a> {
    /// Every atom (unused for [`Pairs::Within`]).
    pub all: Ranked<'a>,
    /// The atoms of [`Pairs::subset`] (empty bins when none).
    pub sub: Ranked<'a>,
    pub stencil: &'a Stencil,
    pub positions: &'a [Vector3<f64>],
    pub r2: f64,
    pub pairs: Pairs<'a>,
    /// [`single_class`] of the classes of `pairs`.
    pub one_class: bool,
    /// The AVX2 form of the hit test ([`crate::simd::avx2`]).
    pub avx2: bool,
}

impl Search<'_> {
    /// Writes the tag ranks of the neighbours of atom `i` (in slot order)
    /// to `buf[at..]`, growing `buf` as needed (never shrinking it);
    /// returns how many.
    pub fn collect(&self, i: usize, buf: &mut Vec<u32>, at: usize) -> usize {
        let Some(class) = self.pairs.classes() else {
            return scan(self, self.all, i, buf, at, None);
        };
        let ci = class[i];
        match (self.pairs, ci, self.one_class) {
            (Pairs::Except(_), 0, _) => scan(self, self.all, i, buf, at, None),
            (Pairs::Within(_), 0, _) => 0,
            (_, _, true) => scan(self, self.sub, i, buf, at, None),
            (Pairs::Within(_), _, false) => {
                let same = |j: u32| class[j as usize] == ci;
                scan(self, self.sub, i, buf, at, Some(&same))
            }
            (_, _, false) => {
                let other = |j: u32| class[j as usize] != ci;
                scan(self, self.all, i, buf, at, Some(&other))
            }
        }
    }
}

/// [`Search::collect`] in the bins `b`, keeping the candidates `j` with
/// `keep(j)` (`None`: all).
#[inline(always)]
fn scan(
    s: &Search,
    b: Ranked,
    i: usize,
    buf: &mut Vec<u32>,
    at: usize,
    keep: Option<&dyn Fn(u32) -> bool>,
) -> usize {
    let c = Centre {
        x: s.positions[i],
        me: i as u32,
        r2: s.r2,
    };
    let Some(keep) = keep else {
        return scan_all(b.bins, b.rank, s.stencil, c, buf, at, s.avx2);
    };
    let ([xs, ys, zs], slots) = (b.bins.sorted_coords(), b.bins.slots());
    let mut k = at;
    for r in b.bins.near_ranges(s.stencil, b.bins.cell_of(i)) {
        if buf.len() < k + r.len() {
            buf.resize(2 * (k + r.len()), 0);
        }
        let run = Run {
            coords: [&xs[r.clone()], &ys[r.clone()], &zs[r.clone()]],
            slots: &slots[r.clone()],
            values: &b.rank[r],
        };
        k += write_hits(run, c, &mut buf[k..], &keep);
    }
    k - at
}

#[cfg(test)]
mod tests {
    use super::super::testutil::{
        brute_force, lists, pool, random_points, shuffled_tags, with_images, Rng,
    };
    use super::super::NeighborList;
    use super::*;

    /// The O(N^2) reference of `pairs`: every pair within `radius`, in
    /// tag order, those `pairs` does not keep dropped.
    fn reference(
        x: &[Vector3<f64>],
        tags: &[i64],
        n_local: usize,
        radius: f64,
        pairs: Pairs,
    ) -> Vec<Vec<u32>> {
        let class = pairs.classes();
        let keeps = |i: usize, j: u32| class.is_none_or(|c| pairs.keeps(c[i], c[j as usize]));
        let rows = brute_force(x, tags, n_local, radius)
            .into_iter()
            .enumerate();
        rows.map(|(i, row)| row.into_iter().filter(|&j| keeps(i, j)).collect())
            .collect()
    }

    /// 300 atoms in a periodic unit box with all their images, and a class
    /// in `0..=classes` for each tag (images share their atom's class).
    fn periodic_set(seed: u64, classes: u32) -> (Vec<Vector3<f64>>, Vec<i64>, Vec<u32>) {
        let mut rng = Rng(seed);
        let l = Vector3::repeat(1.0);
        let local = random_points(&mut rng, 300, l);
        let tags = shuffled_tags(&mut rng, 300);
        let by_tag: Vec<u32> = (0..=300)
            .map(|_| rng.below(classes as usize + 1) as u32)
            .collect();
        let (x, t) = with_images(&local, &tags, l);
        let class = t.iter().map(|&tag| by_tag[tag as usize]).collect();
        (x, t, class)
    }

    #[test]
    fn lists_without_or_with_only_the_pairs_within_a_class_match_brute_force() {
        // One class (the fast path: bins of the other atoms) and three
        // classes (all candidates, dropped by class), at radii from a few
        // neighbours to several images of one atom (radius 0.7 > L/2).
        for classes in [1, 3] {
            let (x, t, class) = periodic_set(20 + classes as u64, classes);
            assert_eq!(single_class(&class), classes == 1);
            let mut list = NeighborList::new();
            for radius in [0.1, 0.3, 0.7] {
                for pairs in [Pairs::All, Pairs::Except(&class), Pairs::Within(&class)] {
                    let (cutoff, skin) = (0.8 * radius, 0.2 * radius);
                    list.build_pairs(&x, &t, 300, cutoff, skin, pairs)
                        .expect("valid input");
                    let want = reference(&x, &t, 300, radius, pairs);
                    assert_eq!(
                        lists(&list),
                        want,
                        "{classes} classes, radius {radius}, {pairs:?}"
                    );
                }
                // Except and Within split the full list.
                let all = reference(&x, &t, 300, radius, Pairs::All).concat().len();
                let except = reference(&x, &t, 300, radius, Pairs::Except(&class)).concat();
                let within = reference(&x, &t, 300, radius, Pairs::Within(&class)).concat();
                assert_eq!(except.len() + within.len(), all);
                assert!(!within.is_empty() && !except.is_empty());
            }
        }
    }

    #[test]
    fn regroup_gives_the_list_of_the_other_classes() {
        // Built without the pairs of classes `old`, regrouped to `new`: the
        // list built without those of `new`, or with every pair.
        let (x, t, old) = periodic_set(31, 1);
        let (_, _, new) = periodic_set(32, 2);
        let (cutoff, skin) = (0.25, 0.05);
        let built = |pairs| {
            let mut list = NeighborList::new();
            list.build_pairs(&x, &t, 300, cutoff, skin, pairs)
                .expect("valid input");
            list
        };
        for (back, out, want) in [
            (Some(&old[..]), Some(&new[..]), Pairs::Except(&new)),
            (Some(&old[..]), None, Pairs::All),
        ] {
            let mut list = built(Pairs::Except(&old));
            list.regroup(&x, &t, back, out).expect("valid input");
            assert_eq!(lists(&list), lists(&built(want)));
            assert_eq!(list.max_displacement_sq(&x), 0.0, "build positions kept");
        }
        let mut list = built(Pairs::All);
        list.regroup(&x, &t, None, Some(&new)).expect("valid input");
        assert_eq!(
            lists(&list),
            reference(&x, &t, 300, 0.3, Pairs::Except(&new))
        );
    }

    #[test]
    fn tags_wider_than_32_bits_and_threads_change_nothing() {
        // Tags 2^33 apart take the comparison sort of the tag order; the
        // lists are those of the same set with small tags, for 1 and 4
        // threads alike.
        let (x, t, class) = periodic_set(41, 1);
        let wide: Vec<i64> = t.iter().map(|&tag| tag << 33).collect();
        let build = |tags: &[i64], threads| {
            pool(threads).install(|| {
                let mut list = NeighborList::new();
                (list.build_pairs(&x, tags, 300, 0.2, 0.05, Pairs::Except(&class)))
                    .expect("valid input");
                (list.offsets().to_vec(), list.neighbors().to_vec())
            })
        };
        let one = build(&t, 1);
        assert!(one.1.len() > 300, "the test needs non-trivial lists");
        assert_eq!(build(&wide, 1), one);
        assert_eq!(build(&t, 4), one);
        assert_eq!(build(&wide, 4), one);
    }
}
