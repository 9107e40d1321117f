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
}

impl Search<'_> {
    /// Writes the tag ranks of the neighbours of atom `i` (in slot order)
    /// to `buf[at..]`, growing `buf` as needed (never shrinking it);
    /// returns how many.
    pub fn collect(&self, i: usize, buf: &mut Vec<u32>, at: usize) -> usize {
        let Some(class) = self.pairs.classes() else {
            return scan(self, self.all, i, buf, at, |_| true);
        };
        let ci = class[i];
        match (self.pairs, ci, self.one_class) {
            (Pairs::Except(_), 0, _) => scan(self, self.all, i, buf, at, |_| true),
            (Pairs::Within(_), 0, _) => 0,
            (_, _, true) => scan(self, self.sub, i, buf, at, |_| true),
            (Pairs::Within(_), _, false) => {
                scan(self, self.sub, i, buf, at, |j| class[j as usize] == ci)
            }
            (_, _, false) => scan(self, self.all, i, buf, at, |j| class[j as usize] != ci),
        }
    }
}

/// [`Search::collect`] in the bins `b`, keeping the candidates `j` with
/// `keep(j)`.
#[inline(always)]
fn scan(
    s: &Search,
    b: Ranked,
    i: usize,
    buf: &mut Vec<u32>,
    at: usize,
    keep: impl Fn(u32) -> bool,
) -> usize {
    let (xi, me) = (s.positions[i], i as u32);
    let (xs, slots) = (b.bins.sorted_positions(), b.bins.slots());
    let mut k = at;
    b.bins
        .for_each_near_range(s.stencil, b.bins.cell_of(i), |r| {
            if buf.len() < k + r.len() {
                buf.resize(2 * (k + r.len()), 0);
            }
            k += write_hits(
                &xs[r.clone()],
                &slots[r.clone()],
                &b.rank[r],
                xi,
                me,
                s.r2,
                &mut buf[k..],
                &keep,
            );
        });
    k - at
}

/// Whether a candidate at `x` with atom index `j` is a neighbour of atom
/// `me` at `xi` (the criterion of `verlet`'s module docs).
#[inline(always)]
fn is_hit(x: &Vector3<f64>, j: u32, xi: &Vector3<f64>, me: u32, r2: f64) -> bool {
    ((x - xi).norm_squared() <= r2) & (j != me)
}

/// Writes `values` of the neighbours among one run of candidates that
/// `keep` accepts to the front of `out` (at least as long as the run),
/// branch-free (the hit rate is ~25% and unpredictable); returns how many.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn write_hits(
    xs: &[Vector3<f64>],
    slots: &[u32],
    values: &[u32],
    xi: Vector3<f64>,
    me: u32,
    r2: f64,
    out: &mut [u32],
    keep: &impl Fn(u32) -> bool,
) -> usize {
    let mut k = 0;
    for ((x, &j), &v) in xs.iter().zip(slots).zip(values) {
        out[k] = v;
        k += usize::from(is_hit(x, j, &xi, me, r2) & keep(j));
    }
    k
}
