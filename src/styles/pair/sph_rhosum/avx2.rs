//! The AVX2 form of the density sums of one kernel for every pair
//! ([`super::SphRhosum`] with a `Uniform` kernel): the terms `mass_j *
//! W(rsq)` of four entries of a row at a time (`W`: [`QuarticW::at`] on
//! [`F64x4`] lanes; an exact zero beyond `hsq`), then added to the sum one
//! by one in list order, as the scalar loop does. So every atom's sum has
//! the bits of the scalar loop.

use std::arch::x86_64::*;

use crate::neighbor::NearList;
use crate::simd::F64x4;
use crate::sph::lammps_sph::QuarticW;

/// For local atoms `i` in `lo..lo + out.len()`: `out[i - lo] = init(i) +
/// sum_j mass[j] W(r_ij)` over the near-list entries of `i` with `r^2 <
/// w.hsq`, in list order, bit for bit the scalar sum
/// (`SphRhosum::density`).
///
/// Panics (as the scalar form) when an entry is no index of `mass`.
#[target_feature(enable = "avx2")]
pub(super) fn sums(
    near: &NearList,
    mass: &[f64],
    w: &QuarticW,
    lo: usize,
    init: impl Fn(usize) -> f64,
    out: &mut [f64],
) {
    let hsq = _mm256_set1_pd(w.hsq);
    for (a, out) in out.iter_mut().enumerate() {
        let i = lo + a;
        let (js, rsqs) = near.iter(i);
        let mut rho = init(i);
        let (jq, rq) = (js.chunks_exact(4), rsqs.chunks_exact(4));
        let (jt, rt) = (jq.remainder(), rq.remainder());
        for (j, r) in jq.zip(rq) {
            let m = [
                mass[j[0] as usize],
                mass[j[1] as usize],
                mass[j[2] as usize],
                mass[j[3] as usize],
            ];
            // SAFETY: `m` and `r` are four `f64`.
            let (mj, rsq) = unsafe { (_mm256_loadu_pd(m.as_ptr()), _mm256_loadu_pd(r.as_ptr())) };
            let term = _mm256_mul_pd(mj, w.at(F64x4(rsq)).0);
            let term = _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(rsq, hsq), term);
            let mut terms = [0.0; 4];
            // SAFETY: `terms` is four `f64`.
            unsafe { _mm256_storeu_pd(terms.as_mut_ptr(), term) };
            for t in terms {
                rho += t;
            }
        }
        for (&j, &rsq) in jt.iter().zip(rt) {
            rho += super::term(w, mass[j as usize], rsq);
        }
        *out = rho;
    }
}
