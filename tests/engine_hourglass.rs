//! The hourglass control of `pair_style sph/granular` (`pair_coeff ...
//! hourglass A`, docs/theory.md "Hourglass control") in the engine: it
//! damps the odd-even layer mode at the rate its lattice sum predicts,
//! leaves a linear velocity field alone and conserves momentum.

mod common;
use common::*;
use nalgebra::Vector3;
use talus::sph::{CubicSpline, Dimension, Kernel};

const DX: f64 = 0.01;
const H: f64 = 0.012;
const RHO0: f64 = 1550.0;

/// A periodic box of 4^3 particles (Ex. 1 material, no artificial
/// viscosity, no gravity) with `extra` keywords and velocities `v(x)`.
fn boxed(extra: &str, v: impl Fn(&Vector3<f64>) -> Vector3<f64>) -> talus::simulation::Simulation {
    let l = 4.0 * DX;
    let (mut sim, _) = new_sim([0.0; 3], [l; 3], 3, [[P, P]; 3], 1);
    add_lattice(&mut sim, [0.0; 3], [l; 3], DX, 1, RHO0, "all");
    let a = &mut sim.system.atoms;
    for i in 0..a.nlocal {
        a.v[i] = v(&a.x[i]);
    }
    script(
        &mut sim,
        &format!(
            "pair_style sph/granular {H}\n\
             pair_coeff * * rho0 1550 kappa 1e5 mu_s 0.268 alpha 0 {extra}\n\
             neighbor 0.003 bin\n\
             fix 1 all sph/granular\n\
             timestep 3e-5\n"
        ),
    )
    .unwrap();
    sim
}

/// The layer index of a lattice position.
fn layer(x: &Vector3<f64>) -> i64 {
    (x.z / DX).floor() as i64
}

/// Mean of `v_x (-1)^layer`: the amplitude of the odd-even mode.
fn odd_even_amplitude(sim: &talus::simulation::Simulation) -> f64 {
    let a = &sim.system.atoms;
    let s: f64 = (0..a.nlocal)
        .map(|i| a.v[i].x * if layer(&a.x[i]) % 2 == 0 { 1.0 } else { -1.0 })
        .sum();
    s / a.nlocal as f64
}

#[test]
fn odd_even_mode_decays_at_the_lattice_rate() {
    // v_x = u (-1)^layer: Eq. 16 gives L = 0 at every particle (the centred
    // sum does not see it), so Eq. 2 gives no shear stress and only the
    // hourglass term acts. Particle a feels, from each b one odd number of
    // layers away (e_ab = 2u; the others have e_ab = 0), an acceleration
    // 2u nu (2/rho) m f r^2/(r^2 + 0.01 h^2) with f = (dW/dr)/r < 0: the
    // mode decays as exp(-lambda t) with lambda = -4 nu m/rho sum_b f_b
    // r_b^2/(r_b^2 + 0.01 h^2) over the 26 neighbours at dz = +-dx within
    // 2h, nu = A h c. Positions move by u t = 3e-6 m, so the lattice stays
    // regular.
    let u = 1e-3;
    let sign = |x: &Vector3<f64>| if layer(x) % 2 == 0 { u } else { -u };
    let a_hg = 0.03;
    let mut sim = boxed(&format!("hourglass {a_hg}"), |x| {
        Vector3::new(sign(x), 0.0, 0.0)
    });
    let mut plain = boxed("", |x| Vector3::new(sign(x), 0.0, 0.0));
    let a0 = odd_even_amplitude(&sim);
    script(&mut sim, "run 100 post no\n").unwrap();
    script(&mut plain, "run 100 post no\n").unwrap();
    let (a1, p1) = (odd_even_amplitude(&sim), odd_even_amplitude(&plain));
    let t = sim.system.time;
    // The lattice rate, with the particle's own density and sound speed.
    let atoms = &sim.system.atoms;
    let (rho, m) = (atoms.rho[0], atoms.mass[0]);
    let c = (1e5 * 1.5 / RHO0).sqrt() * (rho / RHO0).powf(0.25).max(1.0);
    let nu = a_hg * H * c;
    let k = CubicSpline::new(H, Dimension::Three).unwrap();
    let mut sum = 0.0;
    for i in -2i32..=2 {
        for j in -2i32..=2 {
            for kz in [-1i32, 1] {
                let r2 = ((i * i + j * j + kz * kz) as f64) * DX * DX;
                let r = r2.sqrt();
                if r < 2.0 * H {
                    sum += k.dw_dr(r) / r * r2 / (r2 + 0.01 * H * H);
                }
            }
        }
    }
    let lambda = -4.0 * nu * m / rho * sum;
    let expected = a0 * (-lambda * t).exp();
    eprintln!(
        "odd-even amplitude {a0:.4e} -> {a1:.4e} after {t:.1e} s (no control: {p1:.4e}); \
         lattice rate {lambda:.2} 1/s: {expected:.4e}"
    );
    // The decay is the lattice rate's within 1 % (measured 0.6 %: explicit
    // steps of lambda dt = 0.004 make the decay per step 1 - lambda dt
    // instead of exp(-lambda dt), and the mode's pressure and position
    // changes are of order 1e-4).
    assert!(
        lambda * t > 0.3,
        "the test should damp visibly: {}",
        lambda * t
    );
    assert!(
        ((a0 - a1) / (a0 - expected) - 1.0).abs() < 1e-2,
        "decay {} vs {}",
        a0 - a1,
        a0 - expected
    );
    // Without the control nothing resists the mode (measured: a change of
    // 7e-4 relative, against 31 % with it).
    assert!((p1 - a0).abs() < 3e-3 * a0, "{p1} vs {a0}");
}

#[test]
fn linear_shear_is_left_alone_and_momentum_is_conserved() {
    // A periodic box cannot hold a linear shear; a uniform velocity plus a
    // rigid translation of every atom is the linear field a periodic box
    // can hold: the control must not act on it, and with a jittered random
    // velocity field (which it damps) the total momentum stays at its
    // initial value to round-off.
    let uniform = |_: &Vector3<f64>| Vector3::new(0.3, -0.1, 0.05);
    let mut sim = boxed("stress_law elastoplastic hourglass 0.03", uniform);
    script(&mut sim, "run 50 post no\n").unwrap();
    let a = &sim.system.atoms;
    for i in 0..a.nlocal {
        assert!(
            (a.v[i] - Vector3::new(0.3, -0.1, 0.05)).norm() < 1e-12,
            "{}",
            a.v[i]
        );
    }
    let mut rng = Lcg(5);
    let mut noisy = boxed("stress_law elastoplastic hourglass 0.03", |_| {
        Vector3::zeros()
    });
    let a = &mut noisy.system.atoms;
    for i in 0..a.nlocal {
        a.v[i] = Vector3::from_fn(|_, _| 0.02 * (rng.next() - 0.5));
    }
    let p0 = momentum(&noisy);
    let scale: f64 = {
        let a = &noisy.system.atoms;
        (0..a.nlocal).map(|i| a.mass[i] * a.v[i].norm()).sum()
    };
    script(&mut noisy, "run 300 post no\n").unwrap();
    let drift = (momentum(&noisy) - p0).norm() / scale;
    eprintln!("momentum drift {drift:e} of sum m|v|");
    // Pair terms antisymmetric up to the order of the products (as in
    // engine_conservation: ~1e-17 relative measured there).
    assert!(drift < 1e-13, "drift {drift:e}");
}
