//! A grit column at rest on a floor of wall particles at a low EOS
//! stiffness (docs/theory.md, 3.4, "Wall pressure"): with the wall
//! particles' own pressure (0 in their under-dense top layers) the pressure
//! field drops to half at the wall surface, which pushes the bottom grain
//! layer into the floor; `wall_pressure mirror` removes the drop.

mod common;
use common::*;

const DX: f64 = 0.01;
const G: f64 = 9.81;
/// Grain layers (H0 = 13 cm, the parametric collapse's height).
const LAYERS: usize = 13;

/// What a settled column shows: grains below the wall surface (z < 0),
/// the mean height of the lowest grain layer (initially 0.5 dx) and the
/// mean height of all grains (initially 6.5 dx).
struct Settled {
    below: usize,
    bottom: f64,
    mean: f64,
}

/// 4 x 4 x 13 grit grains (Table 2: rho0 1404, mu 0.74, mu_b 0.335, slip)
/// on three wall layers, periodic in x and y, gravity from t = 0, the
/// Eq. 22 step, run to `t_end`.
fn settle(kappa: f64, wall: &str, step: &str, t_end: f64) -> Settled {
    let w = 4.0 * DX;
    let mut sim = periodic_floor([w, w], [-0.1, 0.3], -0.03, DX, 1404.0);
    let h0 = LAYERS as f64 * DX;
    let n = add_lattice(
        &mut sim,
        [0.0, 0.0, 0.0],
        [w, w, h0],
        DX,
        1,
        1404.0,
        "grain",
    );
    assert_eq!(n, 16 * LAYERS);
    script(
        &mut sim,
        &format!(
            "pair_style sph/granular 0.012\n\
             pair_coeff * * rho0 1404 kappa {kappa} mu_s 0.74\n\
             pair_coeff 2 2 wall yes mu_b 0.335 mode slip {wall}\n\
             neighbor 0.003 bin\n\
             fix w wall sph/wall floor\n\
             fix g grain gravity {G} vector 0 0 -1\n\
             fix i grain sph/granular\n\
             {step}\n\
             region lost block INF INF INF INF INF -0.04 units box\n"
        ),
    )
    .unwrap();
    while sim.system.time < t_end {
        script(&mut sim, "run 10 post no\ndelete_atoms region lost\n").unwrap();
    }
    let a = &sim.system.atoms;
    let grains: Vec<usize> = (0..a.nlocal).filter(|&i| a.kind[i] == 1).collect();
    let mut z: Vec<f64> = grains.iter().map(|&i| a.x[i].z).collect();
    z.sort_by(f64::total_cmp);
    let below = n - z.len() + z.iter().filter(|&&z| z < 0.0).count();
    let bottom = z[..16.min(z.len())].iter().sum::<f64>() / 16.0;
    let mean = z.iter().sum::<f64>() / z.len() as f64;
    eprintln!(
        "kappa {kappa:e}, {wall}, {step}: t = {:.3} s, {below} grains below z = 0, lowest layer at {:.2} dx, mean z {:.2} dx",
        sim.system.time,
        bottom / DX,
        mean / DX
    );
    Settled {
        below,
        bottom,
        mean,
    }
}

/// Mean height of the grains of a laterally periodic column of `LAYERS`
/// layers at rest under Eq. 4, in units of dx: layer k (from the bottom)
/// carries the weight above its centre, `p_k = rho0 g dx (LAYERS - k -
/// 1/2)`, and is `dx rho0/rho(p_k)` thick, `rho = rho0 (1 +
/// p/kappa)^(1/gamma)` (the column can only shorten: x and y are
/// periodic).
fn hydrostatic_mean_z(kappa: f64) -> f64 {
    let (mut top, mut sum) = (0.0, 0.0);
    for k in 0..LAYERS {
        let p = 1404.0 * G * DX * ((LAYERS - k) as f64 - 0.5);
        let t = 1.0 / (1.0 + p / kappa).powf(1.0 / 1.5);
        sum += top + 0.5 * t;
        top += t;
    }
    sum / LAYERS as f64
}

const DT: &str = "fix dt all dt/sph";

#[test]
fn hydrostatic_reference_values() {
    // The compression the column must show (13 layers, 1.8 kPa at the
    // base): 6.449, 6.035 and 3.947 dx at kappa 1e5, 1e4 and 1e3, against
    // 6.5 dx uncompressed.
    for (kappa, z) in [(1e5, 6.449), (1e4, 6.035), (1e3, 3.947)] {
        assert!((hydrostatic_mean_z(kappa) - z).abs() < 1e-3, "{kappa}");
    }
}

/// kappa = 1e4: with the wall's own pressure the bottom layer is pushed
/// into the floor and the column drains through it (measured: 23 grains
/// below z = 0 at 0.6 s, 59 of 208 at 1.5 s, mean height 4.41 dx against
/// the 6.035 dx of Eq. 4); with `wall_pressure mirror` it stays on the
/// floor (1 grain below at 1.5 s, mean height 5.89 dx, -2.4 %; the
/// lowest layer at 0.34 dx instead of its hydrostatic 0.45 dx, which is
/// most of the difference).
#[test]
fn mirror_wall_pressure_holds_a_soft_column() {
    let zh = hydrostatic_mean_z(1e4);
    let own = settle(1e4, "wall_pressure own", DT, 1.5);
    assert!(own.below >= 30, "own: {} grains below the floor", own.below);
    assert!(own.mean / DX < 0.85 * zh, "own: mean z {}", own.mean / DX);
    let mirror = settle(1e4, "wall_pressure mirror", DT, 1.5);
    // 2 of 208: one grain caught in a hollow of the wall lattice is
    // what the measured run shows; the drain of the default is 30 times
    // that.
    assert!(mirror.below <= 2, "mirror: {} grains below", mirror.below);
    // 4 %: the measured -2.4 % plus room for the chatter of a column
    // that bounces on a soft EOS (sound speed 3.3 m/s).
    let dev = mirror.mean / DX / zh - 1.0;
    assert!(
        dev.abs() < 0.04,
        "mirror: mean z {} dx ({dev})",
        mirror.mean / DX
    );
    assert!(
        mirror.bottom > 0.25 * DX,
        "mirror: lowest layer {}",
        mirror.bottom / DX
    );
}

/// kappa = 1e5 (the paper's): neither rule loses a grain and both give
/// the hydrostatic height (measured 6.42 dx, -0.45 %, for both).
#[test]
fn mirror_wall_pressure_leaves_the_stiff_column_alone() {
    let zh = hydrostatic_mean_z(1e5);
    for wall in ["wall_pressure own", "wall_pressure mirror"] {
        let s = settle(1e5, wall, DT, 0.6);
        assert_eq!(s.below, 0, "{wall}");
        let dev = s.mean / DX / zh - 1.0;
        assert!(dev.abs() < 0.01, "{wall}: mean z {} dx", s.mean / DX);
        assert!(
            (s.bottom / DX - 0.5).abs() < 0.05,
            "{wall}: lowest layer {}",
            s.bottom / DX
        );
    }
}

/// kappa = 1e3: the grains need rho = 2 rho0 at the base (Eq. 4); neither
/// the mirror pressure nor a 10 times smaller step keeps them above the
/// floor (measured at 0.6 s: 149 grains below with `mirror`, 134 with
/// `mirror` at dt = 2.9e-4 s, 167 with `own`). A wall with its own
/// stiffness, `kappa 1e5` on the wall type, holds the column: no grain
/// below, mean height 4.22 dx against 3.947 dx from Eq. 4 (+7 %; 10 %
/// allowed: at rho ~ 1.5-2 rho0 the compressed lattice is far from the
/// summation density's uniform lattice).
#[test]
fn a_stiff_wall_holds_the_softest_column() {
    let mirror = settle(1e3, "wall_pressure mirror", DT, 0.3);
    assert!(mirror.below >= 50, "mirror: {} grains below", mirror.below);
    let stiff = settle(1e3, "kappa 1e5", DT, 0.6);
    assert_eq!(stiff.below, 0);
    let dev = stiff.mean / DX / hydrostatic_mean_z(1e3) - 1.0;
    assert!(
        dev.abs() < 0.10,
        "stiff wall: mean z {} dx ({dev})",
        stiff.mean / DX
    );
}

#[test]
fn bad_wall_pressure_is_a_diagnostic() {
    let (mut sim, _) = new_sim([0.0; 3], [0.1; 3], 3, [[F, F], [F, F], [F, F]], 2);
    let e = script(
        &mut sim,
        "pair_style sph/granular 0.012\npair_coeff 2 2 wall yes wall_pressure wall\n",
    )
    .unwrap_err();
    let text = format!("{e:?}");
    assert!(text.contains("own or mirror"), "{text}");
}
