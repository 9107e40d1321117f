//! The AVX2 form of the near list's pick ([`super::pick`] with the cutoff
//! test and no exclusion), four candidates at a time.
//!
//! Lane by lane it performs the scalar form's operations in its order:
//! `d = x_i - x_j` by component, then `(dx*dx + dy*dy) + dz*dz` (what
//! nalgebra's `norm_squared` of a `Vector3` computes, after a leading
//! `0.0 +` that changes no non-negative value), the strict test `rsq <
//! cut2` (false for NaN). So it keeps the same entries with the same bits.
//! A position is read as its `(x, y)` pair and its `z` (no masked loads),
//! which puts candidates 0, 1, 2, 3 of a quad in lanes 0, 2, 1, 3. The
//! kept lanes are packed to the front with a permutation chosen by the
//! 4-bit mask of the test, and all four lanes are stored at the write
//! position, which never passes the first candidate's slot: the lanes past
//! the kept ones land inside the row's segment and are overwritten later
//! (or are past the row's end, as in the scalar form).

use std::arch::x86_64::*;

use nalgebra::Vector3;

use super::{Block, Candidates};

/// For a 4-bit mask `m` of the test (bit `l`: lane `l`, which holds
/// candidate `c` where `LANE[c] == l`): the `u32`-lane permutation that
/// packs the squared distances of the kept candidates to the front in
/// candidate order (`r`), the byte shuffle that packs their indices (`j`,
/// whose lanes are in candidate order), and how many are kept (`n`); the
/// other lanes are don't-care. One cache line.
#[repr(C, align(64))]
struct Packing {
    r: [i32; 8],
    j: [u8; 16],
    n: usize,
}

static PACKING: [Packing; 16] = packing();

/// The lane of the vectors of coordinates that candidate `c` of a quad
/// takes (the order in which the loads interleave them).
const LANE: [usize; 4] = [0, 2, 1, 3];

/// The 16 rows of [`PACKING`].
const fn packing() -> [Packing; 16] {
    const EMPTY: Packing = Packing {
        r: [0; 8],
        j: [0; 16],
        n: 0,
    };
    let mut p = [EMPTY; 16];
    let mut m = 0;
    while m < 16 {
        let (mut c, mut k) = (0, 0);
        while c < 4 {
            let lane = LANE[c];
            if (m >> lane) & 1 == 1 {
                let mut b = 0;
                while b < 4 {
                    p[m].j[4 * k + b] = (4 * c + b) as u8;
                    b += 1;
                }
                p[m].r[2 * k] = 2 * lane as i32;
                p[m].r[2 * k + 1] = 2 * lane as i32 + 1;
                k += 1;
            }
            c += 1;
        }
        p[m].n = k;
        m += 1;
    }
    p
}

/// `super::fill_block` with, for every row `js` of atom `i`, the entries
/// closer than `cut2` (squared) to `x[i]` written to the front of `jb`,
/// their squared distances to the front of `rb`: the result of
/// `super::pick::<true>(.., |_| true)`, bit for bit.
///
/// Panics (as the scalar form) when an entry is no index of `x`.
#[target_feature(enable = "avx2")]
pub(super) fn fill_block(
    list: &impl Candidates,
    block: Block,
    base: u32,
    x: &[Vector3<f64>],
    cut2: f64,
) {
    let c2 = _mm256_set1_pd(cut2);
    super::fill_block(list, block, base, |i, js, jb, rb| {
        assert!(jb.len() >= js.len() && rb.len() >= js.len());
        let xi = x[i];
        let (xx, xy, xz) = (
            _mm256_set1_pd(xi.x),
            _mm256_set1_pd(xi.y),
            _mm256_set1_pd(xi.z),
        );
        let mut k = 0;
        let quads = js.chunks_exact(4);
        let tail = quads.remainder();
        for q in quads {
            let p = [
                x[q[0] as usize].as_ptr(),
                x[q[1] as usize].as_ptr(),
                x[q[2] as usize].as_ptr(),
                x[q[3] as usize].as_ptr(),
            ];
            // SAFETY: each `p[l]` points to a `Vector3<f64>` of `x`, three
            // contiguous `f64`: two are read at `p[l]`, one at `p[l] + 2`.
            let (xy01, xy23, z02, z13) = unsafe {
                (
                    _mm256_loadu2_m128d(p[1], p[0]),
                    _mm256_loadu2_m128d(p[3], p[2]),
                    _mm_loadh_pd(_mm_load_sd(p[0].add(2)), p[2].add(2)),
                    _mm_loadh_pd(_mm_load_sd(p[1].add(2)), p[3].add(2)),
                )
            };
            // Candidates 0, 1, 2, 3 in lanes 0, 2, 1, 3 (`LANE`).
            let dx = _mm256_sub_pd(xx, _mm256_unpacklo_pd(xy01, xy23));
            let dy = _mm256_sub_pd(xy, _mm256_unpackhi_pd(xy01, xy23));
            let dz = _mm256_sub_pd(xz, _mm256_set_m128d(z13, z02));
            let rsq = _mm256_add_pd(
                _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                _mm256_mul_pd(dz, dz),
            );
            let m = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(rsq, c2)) as usize;
            let pack = &PACKING[m];
            // SAFETY: `q` is four `u32`, `pack.j` 16 bytes, `pack.r` 32 bytes.
            let (jv, pj, pr) = unsafe {
                (
                    _mm_loadu_si128(q.as_ptr().cast()),
                    _mm_loadu_si128(pack.j.as_ptr().cast()),
                    _mm256_loadu_si256(pack.r.as_ptr().cast()),
                )
            };
            let jc = _mm_shuffle_epi8(jv, pj);
            let rc = _mm256_castsi256_pd(_mm256_permutevar8x32_epi32(_mm256_castpd_si256(rsq), pr));
            // SAFETY: `k` is at most the index of `q[0]` in `js` (each quad
            // keeps at most four), so `k + 4 <= js.len()`, at most the lengths
            // of `jb` (four `u32` written) and `rb` (four `f64`).
            unsafe {
                _mm_storeu_si128(jb.as_mut_ptr().add(k).cast(), jc);
                _mm256_storeu_pd(rb.as_mut_ptr().add(k), rc);
            }
            k += pack.n;
        }
        k + super::pick(tail, x, xi, cut2, &mut jb[k..], &mut rb[k..])
    });
}
