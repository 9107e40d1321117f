//! The run commands driven by script lines: errors that name what is wrong,
//! thermo output, run upto/pre/post, prescribed motion, 2d runs.

mod common;
use common::*;
use nalgebra::Vector3;

const DX: f64 = 0.01;
const RHO0: f64 = 1550.0;
const PAIR: &str = "pair_style sph/granular 0.012\n\
                    pair_coeff * * rho0 1550 kappa 1e5 mu_s 0.3\n\
                    neighbor 0.003 bin\n";

fn small_box() -> talus::simulation::Simulation {
    let (mut sim, _) = new_sim([0.0; 3], [0.06; 3], 3, [[P, P], [P, P], [F, F]], 1);
    add_lattice(
        &mut sim,
        [0.0, 0.0, 0.02],
        [0.06, 0.06, 0.04],
        DX,
        1,
        RHO0,
        "all",
    );
    sim
}

#[test]
fn particle_leaving_a_fixed_box_is_an_error_with_its_tag() {
    let mut sim = small_box();
    let i = index_of(&sim, 17);
    sim.system.atoms.v[i] = Vector3::new(0.0, 0.0, 5.0);
    let err = script(
        &mut sim,
        &format!("{PAIR}fix 1 all sph/granular\ntimestep 1e-4\nrun 200\n"),
    )
    .unwrap_err();
    let text = err.to_string();
    // 17 starts at z = 0.035 and moves 5e-4 m per step: it crosses z = 0.06
    // at step 50 if nothing slowed it; pressure and friction of its
    // neighbours slow it (measured: step 71).
    assert!(
        text.contains("atom 17 left the box through the fixed z boundary"),
        "{text}"
    );
    let step: u64 = text
        .split("at step ")
        .nth(1)
        .unwrap()
        .split(':')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((50..=150).contains(&step), "{text}");
    assert!(text.contains("run"), "{text}");
}

#[test]
fn missing_settings_are_named() {
    let mut sim = small_box();
    let e = script(&mut sim, "pair_coeff 1 1 rho0 1\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("pair_coeff before pair_style"), "{e}");
    let e = script(&mut sim, "pair_style sph/granular 0.012\nrun 1\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("atoms of type 1 have no coefficients"), "{e}");
    let e = script(&mut sim, "pair_coeff 1 1 rho0 1550 kappa 1e5\nrun 1\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("type 1 has no 'mu_s'"), "{e}");
    let e = script(&mut sim, "pair_coeff 1 1 rho0 1550 kapa 1e5\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown sph/granular keyword 'kapa'") && e.contains("test.in:1:26"),
        "{e}"
    );
    let e = script(&mut sim, "pair_coeff 1 1 mu_s 0.3 mu_p 0.5\nrun 1\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("no D* is given"), "{e}");
    let e = script(&mut sim, "pair_coeff 3 3 rho0 1\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("outside 1..1"), "{e}");
    let e = script(&mut sim, "fix 1 nogroup sph/granular\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("group 'nogroup' does not exist"), "{e}");
    let e = script(&mut sim, "fix 1 all gravty 9.8 vector 0 0 -1\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown fix style 'gravty'") && e.contains("gravity"),
        "{e}"
    );
    let e = script(&mut sim, "unfix 7\n").unwrap_err().to_string();
    assert!(e.contains("fix '7' does not exist"), "{e}");
    // A wall type without a fix sph/wall.
    let e = script(&mut sim, "pair_coeff 1 1 mu_p 0.3 wall yes\nrun 1\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("belongs to no wall surface") && e.contains("fix sph/wall"),
        "{e}"
    );
}

#[test]
fn thermo_lines_run_upto_and_the_clock() {
    let (mut sim, cap) = new_sim([0.0; 3], [0.06; 3], 3, [[P, P], [P, P], [F, F]], 1);
    add_lattice(
        &mut sim,
        [0.0, 0.0, 0.02],
        [0.06, 0.06, 0.04],
        DX,
        1,
        RHO0,
        "all",
    );
    script(&mut sim, &format!("{PAIR}fix 1 all sph/granular\nfix 2 all gravity 9.81 vector 0 0 -1\ntimestep 1e-4\nthermo 5\nrun 10\nrun 25 upto post no\n")).unwrap();
    assert_eq!(sim.system.step, 25);
    // 25 steps of exactly 1e-4 s: the time is their sum (25 additions).
    assert!(
        (sim.system.time - 25.0e-4).abs() < 1e-17,
        "{}",
        sim.system.time
    );
    let out = cap.text();
    let header = out
        .lines()
        .filter(|l| {
            l.split_whitespace().collect::<Vec<_>>() == ["Step", "Time", "Dt", "Atoms", "KinEng"]
        })
        .count();
    assert_eq!(header, 2, "{out}");
    let steps: Vec<u64> = out
        .lines()
        .filter_map(|l| l.split_whitespace().next()?.parse().ok())
        .collect();
    assert_eq!(steps, [0, 5, 10, 10, 15, 20, 25], "{out}");
    // `post no` keeps the loop time (as LAMMPS) and drops the rest.
    assert_eq!(out.matches("Loop time of").count(), 2, "{out}");
    assert_eq!(out.matches("CPU use with").count(), 1, "{out}");
    assert!(out.contains(" procs for 10 steps with 72 atoms"), "{out}");
    assert!(out.contains(" procs for 15 steps with 72 atoms"), "{out}");
    // Falling freely for 25 steps (the layer is too loose for pressure):
    // KinEng on the last line is positive.
    let last = out
        .lines()
        .rev()
        .find(|l| l.trim_start().starts_with("25 "))
        .unwrap();
    let ke: f64 = last.split_whitespace().nth(4).unwrap().parse().unwrap();
    assert!(ke > 0.0, "{last}");
    let e = script(&mut sim, "run 10 upto\n").unwrap_err().to_string();
    assert!(e.contains("already beyond"), "{e}");
}

#[test]
fn skiprun_sets_up_without_steps() {
    let mut sim = small_box();
    sim.options.skiprun = true;
    let x0 = sim.system.atoms.x.clone();
    script(
        &mut sim,
        &format!("{PAIR}fix 1 all sph/granular\nrun 100\n"),
    )
    .unwrap();
    assert_eq!(sim.system.step, 0);
    // The set-up computed densities: every atom of the 2-layer slab
    // (periodic in x and y, free faces in z) sees the same neighbours, so
    // the Shepard filter returns its summation density, rho0 dx^3 sum W
    // over the nodes (i, j, k) dx with k in {0, 1}: Eq. 12 (h = 0.012)
    // summed here, 0.790 rho0 (0.606 rho0 without the self term).
    let h = 0.012;
    let w = |r: f64| {
        let q = r / h;
        let n = 1.0 / (std::f64::consts::PI * h * h * h);
        if q < 1.0 {
            n * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        } else if q < 2.0 {
            n * 0.25 * (2.0 - q).powi(3)
        } else {
            0.0
        }
    };
    let mut slab = 0.0;
    for i in -3i32..=3 {
        for j in -3i32..=3 {
            for k in 0..=1i32 {
                slab += w(DX * f64::from(i * i + j * j + k * k).sqrt());
            }
        }
    }
    let expected = RHO0 * DX.powi(3) * slab;
    let a = &sim.system.atoms;
    assert_eq!(a.nlocal, 72);
    for i in 0..a.nlocal {
        // Round-off: positions on the lattice to an ulp, 25 terms summed.
        assert!(
            (a.rho[i] / expected - 1.0).abs() < 1e-12,
            "atom {}: rho {} against the lattice sum {expected}",
            a.tag[i],
            a.rho[i]
        );
        // No step: the atom is where it was put (tags in creation order).
        assert_eq!(a.x[i], x0[(a.tag[i] - 1) as usize], "atom {}", a.tag[i]);
    }
}

#[test]
fn fix_move_lifts_a_gate_and_its_wall_surface() {
    let (mut sim, _) = new_sim([0.0; 3], [0.06, 0.04, 0.3], 3, [[P, P], [P, P], [F, F]], 2);
    add_block(&mut sim, "gate", [0.04, -1.0, 0.0], [0.05, 1.0, 0.1]);
    add_lattice(
        &mut sim,
        [0.04, 0.0, 0.0],
        [0.05, 0.04, 0.1],
        DX,
        2,
        RHO0,
        "gate",
    );
    let z0: Vec<f64> = (0..sim.system.atoms.nlocal)
        .map(|i| sim.system.atoms.x[i].z)
        .collect();
    script(
        &mut sim,
        &format!(
            "{PAIR}pair_coeff 2 2 wall yes\n\
             fix w gate sph/wall gate\n\
             fix lift gate move linear NULL 0 2 region gate start 0.001\n\
             timestep 1e-4\nrun 60\n"
        ),
    )
    .unwrap();
    let a = &sim.system.atoms;
    // t = 60e-4 s; the motion starts at 1e-3 s: lifted 2 m/s x 5e-3 s.
    let lift = 2.0 * (60.0e-4 - 1.0e-3);
    for i in 0..a.nlocal {
        let k = (a.tag[i] - 1) as usize;
        assert!(
            (a.x[i].z - z0[k] - lift).abs() < 1e-12,
            "atom {} z {}",
            a.tag[i],
            a.x[i].z
        );
        assert_eq!(a.v[i].z, 2.0);
        assert_eq!(a.wall_vel[i], a.v[i]);
    }
    let gate = &sim.system.regions["gate"];
    assert!((gate.motion().displacement().z - lift).abs() < 1e-15);
    // The surface moved with the particles: they stay inside the region.
    assert!((0..a.nlocal).all(|i| gate.contains(&a.x[i])));
}

#[test]
fn two_d_run_with_enforce2d_stays_in_plane() {
    let (mut sim, _) = new_sim(
        [0.0, 0.0, -0.005],
        [0.08, 0.2, 0.005],
        2,
        [[P, P], [F, F], [P, P]],
        2,
    );
    let inf = f64::INFINITY;
    add_block(&mut sim, "floor", [-inf, -inf, -inf], [inf, 0.03, inf]);
    add_lattice(
        &mut sim,
        [0.0, 0.0, 0.0],
        [0.08, 0.03, 0.0],
        DX,
        2,
        RHO0,
        "wall",
    );
    let n = add_lattice(
        &mut sim,
        [0.0, 0.03, 0.0],
        [0.08, 0.1, 0.0],
        DX,
        1,
        RHO0,
        "grain",
    );
    assert_eq!(n, 56);
    script(
        &mut sim,
        &format!(
            "{PAIR}pair_coeff 2 2 wall yes mode noslip\n\
             fix w wall sph/wall floor\n\
             fix g grain gravity 9.81 chute 20\n\
             fix i grain sph/granular\n\
             fix e all enforce2d\n\
             fix dt all dt/sph max 2e-4\n\
             run 300 post no\n"
        ),
    )
    .unwrap();
    let a = &sim.system.atoms;
    assert!((0..a.nlocal).all(|i| a.x[i].z == 0.0 && a.v[i].z == 0.0));
    // 2D chute gravity points down -y; the grains stay above the wall.
    let lowest = (0..a.nlocal)
        .filter(|&i| a.kind[i] == 1)
        .map(|i| a.x[i].y)
        .fold(f64::MAX, f64::min);
    assert!(lowest > 0.03, "a grain went into the wall: y = {lowest}");
    assert!(sim.system.dt <= 2e-4);
    let e = script(&mut sim, "fix e2 all enforce2d\n").map(|_| ());
    assert!(e.is_ok());
}
