//! `fix move` styles `rotate` and `variable`, its `units` keyword, and
//! dynamic regions (`region ... move/rotate` variables evaluated before
//! every step), on a few atoms without a pair style.

mod common;
use common::script;
use nalgebra::Vector3;
use talus::output::console::{Capture, Console};
use talus::simulation::{Options, Simulation};

/// Four atoms on a 0.1 m lattice in a fixed 1 m box, dt = 1 ms.
const SETUP: &str = "\
units           si
boundary        f f f
atom_style      sph
lattice         sc 0.1
region          box block 0 10 0 10 0 10
create_box      1 box
create_atoms    1 single 5 5 5
create_atoms    1 single 6 5 5
create_atoms    1 single 5 7 5
create_atoms    1 single 5 5 8
mass            1 1.0
timestep        0.001
";

fn sim_after(extra: &str) -> Simulation {
    let cap = Capture::default();
    let mut sim = Simulation::new(
        Console::new(Some(Box::new(cap.clone()))),
        Options::default(),
    );
    script(&mut sim, &format!("{SETUP}{extra}")).unwrap_or_else(|e| panic!("{e}\n{}", cap.text()));
    sim
}

fn positions(sim: &Simulation) -> Vec<(i64, Vector3<f64>, Vector3<f64>)> {
    let a = &sim.system.atoms;
    let mut p: Vec<_> = (0..a.nlocal).map(|i| (a.tag[i], a.x[i], a.v[i])).collect();
    p.sort_by_key(|e| e.0);
    p
}

#[test]
fn variable_style_equals_linear_bit_for_bit() {
    // LAMMPS: linear is the variable style with a displacement growing
    // linearly in time. Both prescribe x = x0 + 1 (t + dt - t0) with the
    // same floating-point operations, so the states agree exactly.
    let linear = sim_after("fix m all move linear 1 NULL NULL units box\nrun 250 post no\n");
    let variable = sim_after(
        "variable dx equal 1*time\nvariable vx equal 1\n\
         fix m all move variable v_dx NULL NULL v_vx NULL NULL\nrun 250 post no\n",
    );
    assert_eq!(positions(&linear), positions(&variable));
    let p = positions(&linear);
    assert!((p[0].1.x - (0.5 + 0.25)).abs() < 1e-12, "{:?}", p[0]);
    assert_eq!(p[0].2.x, 1.0);
}

#[test]
fn variable_style_component_rules() {
    // x: displacement only (velocity untouched: stays 0); y: velocity only
    // (position integrated with it: 0.3 m/s for 0.1 s); z: both NULL,
    // integrated with the (zero) force. An atom-style variable moves each
    // atom by its own amount (0.1 x0).
    let sim = sim_after(
        "variable dx atom 0.1*x\nvariable vy equal 0.3\n\
         fix m all move variable v_dx NULL NULL NULL v_vy NULL\nrun 100 post no\n",
    );
    for (tag, x, v) in positions(&sim) {
        let x0 = [0.5, 0.6, 0.5, 0.5][(tag - 1) as usize];
        // The atom-style variable reads the current x before each step:
        // x_{n+1} = x0 + 0.1 x_n, which converges (by 10x per step) to the
        // fixed point x0 / 0.9.
        let fixed = x0 / 0.9;
        assert!((x.x - fixed).abs() < 1e-12 * fixed, "tag {tag}: x {}", x.x);
        assert_eq!(v.x, 0.0);
        assert!((v.y - 0.3).abs() < 1e-15);
        let y0 = [0.5, 0.5, 0.7, 0.5][(tag - 1) as usize];
        assert!((x.y - (y0 + 0.03)).abs() < 1e-12, "tag {tag}: y {}", x.y);
        assert_eq!(v.z, 0.0);
    }
}

#[test]
fn rotate_style_turns_atoms_about_the_axis() {
    // About z through (0.5, 0.5, 0), period 0.4 s: a quarter turn after
    // 100 steps of 1 ms. The atom at (0.6, 0.5, 0.5) goes to (0.5, 0.6,
    // 0.5) with speed omega r = (2 pi / 0.4) 0.1 along -x.
    let sim = sim_after("fix m all move rotate 5 5 0 0 0 1 0.4\nrun 100 post no\n");
    let p = positions(&sim);
    let (_, x, v) = p[1];
    assert!((x - Vector3::new(0.5, 0.6, 0.5)).norm() < 1e-12, "{x:?}");
    let w = 2.0 * std::f64::consts::PI / 0.4 * 0.1;
    assert!((v - Vector3::new(-w, 0.0, 0.0)).norm() < 1e-12, "{v:?}");
    // Atoms on the axis stay put; the one above the axis point too.
    assert!((p[0].1 - Vector3::new(0.5, 0.5, 0.5)).norm() < 1e-15);
    assert!((p[3].1 - Vector3::new(0.5, 0.5, 0.8)).norm() < 1e-15);
}

#[test]
fn units_lattice_is_the_default_as_in_lammps() {
    // 2 lattice spacings per second = 0.2 m/s with lattice sc 0.1.
    let sim = sim_after("fix m all move linear 0 0 2\nrun 100 post no\n");
    let p = positions(&sim);
    assert!((p[0].2.z - 0.2).abs() < 1e-15);
    assert!((p[0].1.z - (0.5 + 0.2 * 0.1)).abs() < 1e-12);
}

#[test]
fn dynamic_region_follows_its_variable_every_step() {
    // LAMMPS evaluates move variables each timestep: after 40 steps of
    // 1 ms the region is displaced by 0.5 * time (0.02 m), evaluated with
    // the clock of the last step, so exactly the end time's value.
    let sim = sim_after(
        "variable dz equal 0.5*time\n\
         region probe block 4.5 5.5 4.5 5.5 4.5 5.5 move NULL NULL v_dz\n\
         run 40 post no\n",
    );
    let r = &sim.system.regions["probe"];
    assert_eq!(r.motion().displacement().z, 0.5 * sim.system.time);
    assert!((sim.system.time - 0.04).abs() < 1e-15);
}
