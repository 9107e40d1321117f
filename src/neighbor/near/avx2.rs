//! The AVX2 form of the near list's pick ([`super::pick`] with the cutoff
//! test and no exclusion), four candidates at a time.
//!
//! Lane by lane it performs the scalar form's operations in its order:
//! `d = x_i - x_j` by component, then `(dx*dx + dy*dy) + dz*dz` (what
//! nalgebra's `norm_squared` of a `Vector3` computes, after a leading
//! `0.0 +` that changes no non-negative value), the strict test `rsq <
//! cut2` (false for NaN). So it keeps the same entries with the same bits.
//! The kept lanes are packed to the front with a permutation chosen by the
//! 4-bit mask of the test, and all four lanes are stored at the write
//! position, which never passes the first candidate's slot: the lanes past
//! the kept ones land inside the row's segment and are overwritten later
//! (or are past the row's end, as in the scalar form).

use std::arch::x86_64::*;

use nalgebra::Vector3;

/// By 4-bit mask `m` of kept lanes: the byte shuffle that packs the kept
/// `u32` lanes of `m` to the front (`J`) and the `u32`-lane permutation
/// that packs the kept `f64` lanes (`R`); the other lanes are don't-care.
struct Packing {
    j: [[u8; 16]; 16],
    r: [[i32; 8]; 16],
}

const PACKING: Packing = packing();

const fn packing() -> Packing {
    let mut p = Packing {
        j: [[0; 16]; 16],
        r: [[0; 8]; 16],
    };
    let mut m = 0;
    while m < 16 {
        let (mut lane, mut k) = (0, 0);
        while lane < 4 {
            if (m >> lane) & 1 == 1 {
                let mut b = 0;
                while b < 4 {
                    p.j[m][4 * k + b] = (4 * lane + b) as u8;
                    b += 1;
                }
                p.r[m][2 * k] = 2 * lane as i32;
                p.r[m][2 * k + 1] = 2 * lane as i32 + 1;
                k += 1;
            }
            lane += 1;
        }
        m += 1;
    }
    p
}

/// Writes the entries of `js` closer than `cut2` (squared) to `xi` to the
/// front of `jb`, their squared distances to the front of `rb`; returns
/// how many: the result of `super::pick::<true>(.., |_| true)`, bit for bit.
///
/// Panics (as the scalar form) when an entry is no index of `x`, or when
/// `jb` or `rb` is shorter than `js`.
#[target_feature(enable = "avx2")]
pub(super) fn pick_within(
    js: &[u32],
    x: &[Vector3<f64>],
    xi: Vector3<f64>,
    cut2: f64,
    jb: &mut [u32],
    rb: &mut [f64],
) -> usize {
    assert!(jb.len() >= js.len() && rb.len() >= js.len());
    let (xx, xy, xz) = (
        _mm256_set1_pd(xi.x),
        _mm256_set1_pd(xi.y),
        _mm256_set1_pd(xi.z),
    );
    let c2 = _mm256_set1_pd(cut2);
    let xyz = _mm256_setr_epi64x(-1, -1, -1, 0);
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
        // contiguous `f64`; the mask loads those three only.
        let [r0, r1, r2, r3] = p.map(|p| unsafe { _mm256_maskload_pd(p, xyz) });
        // Rows (x, y, z, 0) to columns.
        let (t0, t1) = (_mm256_unpacklo_pd(r0, r1), _mm256_unpackhi_pd(r0, r1));
        let (t2, t3) = (_mm256_unpacklo_pd(r2, r3), _mm256_unpackhi_pd(r2, r3));
        let dx = _mm256_sub_pd(xx, _mm256_permute2f128_pd::<0x20>(t0, t2));
        let dy = _mm256_sub_pd(xy, _mm256_permute2f128_pd::<0x20>(t1, t3));
        let dz = _mm256_sub_pd(xz, _mm256_permute2f128_pd::<0x31>(t0, t2));
        let rsq = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
            _mm256_mul_pd(dz, dz),
        );
        let m = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(rsq, c2)) as usize;
        // SAFETY: `q` is four `u32`, the tables' rows 16 and 32 bytes.
        let (jv, pj, pr) = unsafe {
            (
                _mm_loadu_si128(q.as_ptr().cast()),
                _mm_loadu_si128(PACKING.j[m].as_ptr().cast()),
                _mm256_loadu_si256(PACKING.r[m].as_ptr().cast()),
            )
        };
        let jc = _mm_shuffle_epi8(jv, pj);
        let rc = _mm256_castsi256_pd(_mm256_permutevar8x32_epi32(_mm256_castpd_si256(rsq), pr));
        // `k` is at most the index of `q[0]` in `js`, so `k + 4 <= js.len()`.
        let (jd, rd) = (&mut jb[k..k + 4], &mut rb[k..k + 4]);
        // SAFETY: `jd` is four `u32`, `rd` four `f64`.
        unsafe {
            _mm_storeu_si128(jd.as_mut_ptr().cast(), jc);
            _mm256_storeu_pd(rd.as_mut_ptr(), rc);
        }
        k += m.count_ones() as usize;
    }
    k + super::pick::<true>(tail, x, xi, cut2, &mut jb[k..], &mut rb[k..], |_| true)
}
