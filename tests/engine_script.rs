//! A whole script through the setup commands and the run commands: a
//! miniature of the paper's Example 1 (a layer on an inclined plane,
//! periodic in x and y, wall particles below).

use talus::input::source::SourceFile;
use talus::output::console::{Capture, Console};
use talus::simulation::{Options, Simulation};

const SCRIPT: &str = "\
units           si
boundary        p p f
atom_style      sph
variable        dx equal 0.01
lattice         sc ${dx}
region          box block 0 6 0 4 -3 20
create_box      2 box
region          floor block INF INF INF INF -3 -0.5
region          layer block INF INF INF INF 0 7
create_atoms    2 region floor
create_atoms    1 region layer
mass            * $(1550*v_dx^3)
set             type * sph/rho 1550
group           wall type 2
group           grain type 1
region          surface block INF INF INF INF INF $(-0.5*v_dx) units box
pair_style      sph/granular $(1.2*v_dx)
pair_coeff      * * rho0 1550 kappa 1e5 mu_s 0.268 mu_p 0.557 dstar 15
pair_coeff      2 2 wall yes
neighbor        0.003 bin
fix             w wall sph/wall surface
fix             g grain gravity 9.81 chute 24
fix             i grain sph/granular
fix             dt all dt/sph
thermo          100
run             400 post no
";

#[test]
fn inclined_layer_script_runs_and_shears_downslope() {
    let cap = Capture::default();
    let options = Options {
        threads: 2,
        ..Options::default()
    };
    let mut sim = Simulation::new(Console::new(Some(Box::new(cap.clone()))), options);
    sim.run_file(SourceFile::new("ex1.in", SCRIPT))
        .unwrap_or_else(|e| panic!("{e}\n{}", cap.text()));
    let out = cap.text();
    assert!(
        out.contains("Step           Time             Dt          Atoms         KinEng"),
        "{out}"
    );
    let a = &sim.system.atoms;
    assert_eq!(a.nlocal, 72 + 192);
    // After 0.12 s at 24 deg (above atan(mu_s) = 15 deg) the layer flows
    // down +x, faster at the top than at the base: the mean velocity of the
    // top two layers exceeds that of the bottom two (measured 2.0x).
    let mean_vx = |lo: f64, hi: f64| {
        let sel: Vec<usize> = (0..a.nlocal)
            .filter(|&i| a.kind[i] == 1 && (lo..hi).contains(&a.x[i].z))
            .collect();
        sel.iter().map(|&i| a.v[i].x).sum::<f64>() / sel.len() as f64
    };
    let (base, top) = (mean_vx(-0.01, 0.015), mean_vx(0.055, 0.2));
    eprintln!("t = {}: base {base} top {top} m/s", sim.system.time);
    assert!(base > 0.0 && top > 1.2 * base, "base {base}, top {top}");
    assert!(sim.system.time > 0.1);
}
