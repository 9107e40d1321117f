//! Momentum equation, Eq. 15 in its conservative form.

use nalgebra::{Matrix3, Vector3};

use super::sym::Sym3;

/// One neighbour's contribution to the acceleration of `a`,
/// `a_a += m_b (sigma_a/rho_a^2 + sigma_b/rho_b^2 - Pi_ab I) . grad_a W_ab`
/// with `grad_a W_ab = dW/dr r_ab/r`, `r_ab = x_a - x_b`,
/// `(sigma . g)_i = sigma_ij g_j`.
///
/// Eq. 15 as printed has a stray `rho_a` prefactor, no `m_b` and `+ Pi_ab`;
/// this is the standard symmetric form. With `sigma = -p I` it is
/// `-m_b (p_a/rho_a^2 + p_b/rho_b^2 + Pi_ab) grad_a W_ab`, the usual
/// repulsive pressure force, and `Pi_ab >= 0` ([`super::viscosity`]) adds to
/// the pressure, damping approach. `m_a a_ab = -m_b a_ba`, so linear
/// momentum is conserved pair by pair. The body force `b` is added by the
/// fixes (gravity), not here.
#[inline]
pub fn momentum_pair_term(
    m_b: f64,
    sigma_a: &Matrix3<f64>,
    rho_a: f64,
    sigma_b: &Matrix3<f64>,
    rho_b: f64,
    pi_ab: f64,
    grad_w_ab: &Vector3<f64>,
) -> Vector3<f64> {
    let t = sigma_a / (rho_a * rho_a) + sigma_b / (rho_b * rho_b)
        - Matrix3::from_diagonal_element(pi_ab);
    (t * grad_w_ab) * m_b
}

/// [`momentum_pair_term`] for the neighbour loop: `s_a = sigma_a/rho_a^2`
/// and `s_b = sigma_b/rho_b^2` precomputed per atom (symmetric, six
/// components), `m_b ((s_a + s_b - Pi_ab I) . g)` with the operations of
/// the `Matrix3` form in the same order, so the same numbers.
/// `s_a + s_b` commutes exactly and the product is linear in `g`, so
/// `m_a a_ab = -m_b a_ba` holds as before.
#[inline(always)]
pub fn momentum_pair_term_sym(
    m_b: f64,
    s_a: &Sym3,
    s_b: &Sym3,
    pi_ab: f64,
    grad_w_ab: &Vector3<f64>,
) -> Vector3<f64> {
    s_a.add(s_b).shifted_dot(pi_ab, grad_w_ab) * m_b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::cubic_spline::CubicSpline;
    use crate::sph::kernel::{Dimension, Kernel};
    use crate::sph::viscosity::{ArtificialViscosity, DEFAULT_ALPHA};
    use proptest::prelude::*;

    const H: f64 = 0.012;

    fn kernel() -> CubicSpline {
        CubicSpline::new(H, Dimension::Three).unwrap()
    }

    fn sym(v: [f64; 6]) -> Matrix3<f64> {
        Matrix3::new(v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2])
    }

    /// `m_a a_ab` and `m_b a_ba` for a pair with the given states.
    #[allow(clippy::too_many_arguments)]
    fn pair_forces(
        x: [Vector3<f64>; 2],
        v: [Vector3<f64>; 2],
        m: [f64; 2],
        rho: [f64; 2],
        sigma: [Matrix3<f64>; 2],
        c: [f64; 2],
    ) -> (Vector3<f64>, Vector3<f64>) {
        let k = kernel();
        let av = ArtificialViscosity::new(DEFAULT_ALPHA, H).unwrap();
        let side = |a: usize, b: usize| {
            let r_ab = x[a] - x[b];
            let g = k.grad_w(&r_ab, r_ab.norm());
            let pi = av.pi_ab(c[a], c[b], rho[a], rho[b], &(v[a] - v[b]), &r_ab);
            momentum_pair_term(m[b], &sigma[a], rho[a], &sigma[b], rho[b], pi, &g) * m[a]
        };
        (side(0, 1), side(1, 0))
    }

    proptest! {
        #[test]
        fn pair_term_is_antisymmetric(
            d in prop::array::uniform3(-0.013f64..0.013),
            va in prop::array::uniform3(-2.0f64..2.0),
            vb in prop::array::uniform3(-2.0f64..2.0),
            m in prop::array::uniform2(1e-3f64..3e-3),
            rho in prop::array::uniform2(1400.0f64..1700.0),
            sa in prop::array::uniform6(-5e3f64..5e3),
            sb in prop::array::uniform6(-5e3f64..5e3),
            c in prop::array::uniform2(5.0f64..15.0),
        ) {
            // Same products in a different order: |m_a a_ab + m_b a_ba|
            // is a few ulps of the force scale.
            let x = [Vector3::zeros(), Vector3::from(d)];
            let (f_ab, f_ba) = pair_forces(
                x, [Vector3::from(va), Vector3::from(vb)], m, rho, [sym(sa), sym(sb)], c);
            prop_assert!((f_ab + f_ba).norm() <= 1e-14 * f_ab.norm().max(f64::MIN_POSITIVE));
        }
    }

    proptest! {
        #[test]
        fn symmetric_form_matches_matrix_form(
            d in prop::array::uniform3(-0.013f64..0.013),
            rho in prop::array::uniform2(1400.0f64..1700.0),
            sa in prop::array::uniform6(-5e3f64..5e3),
            sb in prop::array::uniform6(-5e3f64..5e3),
            pi in 0.0f64..1.0,
        ) {
            // The same operations in the same order: the same bits.
            let k = kernel();
            let r_ab = Vector3::from(d);
            let g = k.grad_w(&r_ab, r_ab.norm());
            let (sig_a, sig_b) = (sym(sa), sym(sb));
            let full = momentum_pair_term(1.5e-3, &sig_a, rho[0], &sig_b, rho[1], pi, &g);
            let s_a = Sym3::from_upper(&sig_a).div(rho[0] * rho[0]);
            let s_b = Sym3::from_upper(&sig_b).div(rho[1] * rho[1]);
            let fast = momentum_pair_term_sym(1.5e-3, &s_a, &s_b, pi, &g);
            prop_assert_eq!(full, fast);
            prop_assert_eq!(momentum_pair_term_sym(1.5e-3, &s_b, &s_a, pi, &-g), -fast);
        }
    }

    #[test]
    fn pressure_only_is_standard_and_repulsive() {
        // sigma = -p I, Pi = 0: the term equals -m_b (p_a/rho_a^2 +
        // p_b/rho_b^2) grad_a W_ab (one rounding per operation) and pushes
        // a away from b: a_ab . r_ab > 0.
        let k = kernel();
        let r_ab = Vector3::new(0.006, -0.002, 0.003);
        let g = k.grad_w(&r_ab, r_ab.norm());
        let (pa, pb, ra, rb, mb) = (2000.0, 3000.0, 1560.0, 1580.0, 1.5e-3);
        let sa = Matrix3::identity() * -pa;
        let sb = Matrix3::identity() * -pb;
        let a = momentum_pair_term(mb, &sa, ra, &sb, rb, 0.0, &g);
        let standard = -g * (mb * (pa / (ra * ra) + pb / (rb * rb)));
        assert!((a - standard).norm() < 1e-14 * standard.norm());
        assert!(a.dot(&r_ab) > 0.0);
    }

    #[test]
    fn viscosity_damps_approach() {
        // Two particles at rest pressure-wise (sigma = 0) approaching along x:
        // the AV accelerations oppose the relative velocity.
        let x = [Vector3::zeros(), Vector3::new(0.01, 0.0, 0.0)];
        let v = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(-1.0, 0.0, 0.0)];
        let z = Matrix3::zeros();
        let (f_ab, f_ba) = pair_forces(x, v, [1e-3; 2], [1550.0; 2], [z, z], [10.0; 2]);
        assert!(f_ab.x < 0.0 && f_ba.x > 0.0);
        assert!((f_ab - f_ab.x * Vector3::x()).norm() == 0.0);
        // Receding: no AV, no force.
        let (g_ab, _) = pair_forces(x, [v[1], v[0]], [1e-3; 2], [1550.0; 2], [z, z], [10.0; 2]);
        assert_eq!(g_ab, Vector3::zeros());
    }

    #[test]
    fn cloud_conserves_momentum() {
        // Gather over a small irregular cloud with random states: the total
        // sum_a m_a a_a vanishes to round-off of the largest pair force.
        let n = 12;
        let mut seed = 12345u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let x: Vec<Vector3<f64>> = (0..n)
            .map(|_| Vector3::new(rnd(), rnd(), rnd()) * 0.03)
            .collect();
        let v: Vec<Vector3<f64>> = (0..n).map(|_| Vector3::new(rnd(), rnd(), rnd())).collect();
        let m: Vec<f64> = (0..n).map(|_| 1e-3 * (1.5 + rnd())).collect();
        let rho: Vec<f64> = (0..n).map(|_| 1550.0 + 100.0 * rnd()).collect();
        let s: Vec<Matrix3<f64>> = (0..n)
            .map(|_| sym([rnd(), rnd(), rnd(), rnd(), rnd(), rnd()]) * 4e3)
            .collect();
        let (mut total, mut scale) = (Vector3::zeros(), 0.0f64);
        for a in 0..n {
            for b in (0..n).filter(|&b| b != a) {
                let (f, _) = pair_forces(
                    [x[a], x[b]],
                    [v[a], v[b]],
                    [m[a], m[b]],
                    [rho[a], rho[b]],
                    [s[a], s[b]],
                    [10.0, 11.0],
                );
                total += f;
                scale = scale.max(f.norm());
            }
        }
        assert!(scale > 0.0);
        assert!(total.norm() < 1e-13 * scale, "{total}");
    }
}
