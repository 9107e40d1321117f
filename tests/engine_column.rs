//! A column of granular material settled under gravity on a wall: the
//! vertical stress is hydrostatic.

mod common;
use common::*;

const DX: f64 = 0.01;
const RHO0: f64 = 1550.0;
const G: f64 = 9.81;

/// 4 x 4 x 20 particles (Ex. 1 material, dx = 1 cm, h = 1.2 dx) on three
/// layers of wall particles, periodic in x and y, gravity switched on at
/// t = 0 and the adaptive step of Eq. 22 (about 3e-4 s). After 800 steps
/// (0.24 s, ~12 sound crossings) the column is settled up to a chatter of
/// the frictional stress: at rest |D| >> eps, so the shear part of Eq. 2 is
/// mu p in a direction that flips with the velocity noise (mm/s), which
/// moves sigma_zz of single particles by up to +-20 % while p is smooth.
/// Averaging sigma_zz over 400 more steps and over layers of 2 cm (32
/// particles) removes the chatter.
#[test]
fn settled_column_has_hydrostatic_sigma_zz() {
    let (w, h0) = (4.0 * DX, 20.0 * DX);
    let mut sim = periodic_floor([w, w], [-0.04, 0.4], -0.03, DX, RHO0);
    let n = add_lattice(&mut sim, [0.0, 0.0, 0.0], [w, w, h0], DX, 1, RHO0, "grain");
    script(
        &mut sim,
        &format!(
            "pair_style sph/granular 0.012\n\
             pair_coeff * * rho0 1550 kappa 1e5 mu_s 0.268 mu_p 0.557 dstar 15\n\
             pair_coeff 2 2 wall yes\n\
             neighbor 0.003 bin\n\
             fix w wall sph/wall floor\n\
             fix g grain gravity {G} vector 0 0 -1\n\
             fix i grain sph/granular\n\
             fix dt all dt/sph\n\
             run 800 post no\n"
        ),
    )
    .unwrap();
    let avg = 400;
    let mut sum = vec![0.0; 2 * n + 1];
    for _ in 0..avg {
        sim.engine.step(&mut sim.system).unwrap();
        let a = &sim.system.atoms;
        for i in 0..a.nlocal {
            sum[a.tag[i] as usize] -= a.stress[i][(2, 2)];
        }
    }
    let a = &sim.system.atoms;
    let grains: Vec<usize> = (0..a.nlocal).filter(|&i| a.kind[i] == 1).collect();
    assert_eq!(grains.len(), n);
    let top = grains.iter().map(|&i| a.x[i].z).fold(f64::MIN, f64::max);
    let surface = top + 0.5 * DX;
    let (mut worst_rho0, mut worst_weight): (f64, f64) = (0.0, 0.0);
    let mut checked = 0;
    for k in 0..10 {
        let (z0, z1) = (k as f64 * 2.0 * DX, (k + 1) as f64 * 2.0 * DX);
        let layer: Vec<usize> = grains
            .iter()
            .copied()
            .filter(|&i| (z0..z1).contains(&a.x[i].z))
            .collect();
        if layer.is_empty() {
            continue;
        }
        let zm = layer.iter().map(|&i| a.x[i].z).sum::<f64>() / layer.len() as f64;
        let szz = layer.iter().map(|&i| sum[a.tag[i] as usize]).sum::<f64>()
            / (avg as f64 * layer.len() as f64);
        // rho0 g (h - z), and the exact weight per area of the grains above.
        let hydrostatic = RHO0 * G * (surface - zm);
        let weight: f64 = grains
            .iter()
            .filter(|&&i| a.x[i].z > zm)
            .map(|&i| a.mass[i])
            .sum::<f64>()
            * G
            / (w * w);
        let away = zm > 2.5 * DX && surface - zm > 5.0 * DX;
        eprintln!("z {zm:.4}: sigma_zz {szz:7.1} Pa, rho0 g (h - z) {hydrostatic:7.1}, weight above {weight:7.1}");
        if away {
            checked += 1;
            worst_rho0 = worst_rho0.max((szz / hydrostatic - 1.0).abs());
            worst_weight = worst_weight.max((szz / weight - 1.0).abs());
        }
    }
    eprintln!("worst deviation: {worst_rho0:.4} from rho0 g (h - z), {worst_weight:.4} from the weight above");
    assert!(checked >= 6, "only {checked} layers checked");
    // The bulk is compressed by p/kappa ~ 2 % (Eq. 4, rho ~ 1.01-1.02 rho0),
    // so rho0 g (h - z) is ~2 % below the weight it carries; 5 % (the
    // brief's bound) leaves room for the remaining chatter. Measured 2.2 %.
    assert!(
        worst_rho0 < 0.05,
        "sigma_zz deviates by {worst_rho0} from rho0 g (h - z)"
    );
    // Against the weight above, the force balance itself: measured 2.5 %
    // (the weight is counted from particle centres, coarse at 2 cm layers).
    assert!(
        worst_weight < 0.04,
        "sigma_zz deviates by {worst_weight} from the weight above"
    );
}
