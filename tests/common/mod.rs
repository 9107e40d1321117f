//! Helpers shared by the engine tests: build a box and lattices of atoms
//! through the library API, then drive the engine with script commands.

#![allow(dead_code, clippy::result_large_err)]

use nalgebra::Vector3;
use talus::input::diagnostics::Diagnostic;
use talus::input::source::SourceFile;
use talus::output::console::{Capture, Console};
use talus::simulation::{Options, Simulation};
use talus::system::atoms::NewAtom;
use talus::system::domain::{Boundary, Domain};
use talus::system::lattice::Units;
use talus::system::region::{Block, Region, ShapeRegion, Side};

pub const P: Boundary = Boundary::Periodic;
pub const F: Boundary = Boundary::Fixed;

/// A simulation in SI units with the box `[lo, hi)` and `ntypes` types;
/// screen output goes to the returned capture.
pub fn new_sim(
    lo: [f64; 3],
    hi: [f64; 3],
    dimension: usize,
    boundary: [[Boundary; 2]; 3],
    ntypes: usize,
) -> (Simulation, Capture) {
    let cap = Capture::default();
    let console = Console::new(Some(Box::new(cap.clone())));
    let mut sim = Simulation::new(console, Options::default());
    let s = &mut sim.system;
    s.units = Units::Si;
    s.dimension = dimension;
    s.boundary = boundary;
    s.domain = Some(
        Domain::new(Vector3::from(lo), Vector3::from(hi), dimension, boundary).expect("valid box"),
    );
    s.ntypes = ntypes;
    s.type_mass = vec![None; ntypes];
    (sim, cap)
}

/// Adds atoms of `kind` on a simple cubic lattice of spacing `dx` at the
/// cell centres of `[lo, hi)` (2D: z = 0), each of mass `rho0 dx^d` and
/// density `rho0`, to group `group` (created if needed; "all" for none).
/// Returns the number added.
pub fn add_lattice(
    sim: &mut Simulation,
    lo: [f64; 3],
    hi: [f64; 3],
    dx: f64,
    kind: u32,
    rho0: f64,
    group: &str,
) -> usize {
    let dim = sim.system.dimension;
    let bit = sim.system.groups.find_or_create(group).expect("group slot");
    let n = |d: usize| ((hi[d] - lo[d]) / dx).round() as usize;
    let nz = if dim == 2 { 1 } else { n(2) };
    let mass = rho0 * dx.powi(dim as i32);
    let mut added = 0;
    for k in 0..nz {
        for j in 0..n(1) {
            for i in 0..n(0) {
                let z = if dim == 2 {
                    0.0
                } else {
                    lo[2] + (k as f64 + 0.5) * dx
                };
                let x = Vector3::new(
                    lo[0] + (i as f64 + 0.5) * dx,
                    lo[1] + (j as f64 + 0.5) * dx,
                    z,
                );
                let atoms = &mut sim.system.atoms;
                let tag = atoms.max_tag() + 1;
                atoms.push_local(NewAtom {
                    tag,
                    kind,
                    x,
                    mass,
                    rho: rho0,
                });
                let last = atoms.nlocal - 1;
                atoms.mask[last] |= 1 << bit;
                added += 1;
            }
        }
    }
    added
}

/// Adds a block region `[lo, hi]` (components may be infinite).
pub fn add_block(sim: &mut Simulation, id: &str, lo: [f64; 3], hi: [f64; 3]) {
    let r: Box<dyn Region> = Box::new(ShapeRegion::new(
        Block::new(Vector3::from(lo), Vector3::from(hi)).unwrap(),
        Side::In,
    ));
    sim.system.regions.insert(id.to_string(), r);
}

/// A 3D box `lx` x `ly`, periodic in x and y, from `z_lo` to `z_hi`
/// (fixed), with 2 types: the region `floor` (z <= 0) and type-2 wall
/// particles of spacing `dx` and density `rho0` from `wall_bottom` to 0,
/// in group `wall`.
pub fn periodic_floor(
    [lx, ly]: [f64; 2],
    [z_lo, z_hi]: [f64; 2],
    wall_bottom: f64,
    dx: f64,
    rho0: f64,
) -> Simulation {
    let (mut sim, _) = new_sim(
        [0.0, 0.0, z_lo],
        [lx, ly, z_hi],
        3,
        [[P, P], [P, P], [F, F]],
        2,
    );
    let inf = f64::INFINITY;
    add_block(&mut sim, "floor", [-inf, -inf, -inf], [inf, inf, 0.0]);
    add_lattice(
        &mut sim,
        [0.0, 0.0, wall_bottom],
        [lx, ly, 0.0],
        dx,
        2,
        rho0,
        "wall",
    );
    sim
}

/// Runs script text (commands separated by newlines).
pub fn script(sim: &mut Simulation, text: &str) -> Result<(), Diagnostic> {
    sim.run_file(SourceFile::new("test.in", text))
}

/// A small deterministic generator in [0, 1).
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Total momentum of the local atoms.
pub fn momentum(sim: &Simulation) -> Vector3<f64> {
    let a = &sim.system.atoms;
    (0..a.nlocal).map(|i| a.v[i] * a.mass[i]).sum()
}

/// Local atom with tag `tag`.
pub fn index_of(sim: &Simulation, tag: i64) -> usize {
    let a = &sim.system.atoms;
    (0..a.nlocal)
        .find(|&i| a.tag[i] == tag)
        .expect("tag present")
}

/// A layer of 120 grains on 60 wall particles, inclined 21 degrees
/// (Example 1 in miniature, as tests/scripts/good/run_inclined_layer.in).
/// Index variables (a script may set them first: the first definition
/// wins): `lx` box length and `zhi` box top in spacings, `ltop` layer top,
/// `chute` slope in degrees.
pub const LAYER: &str = "\
variable        lx index 5
variable        zhi index 12
variable        ltop index 5
variable        chute index 21
units           si
boundary        p p f
atom_style      sph
variable        dx equal 0.01
lattice         sc ${dx}
region          box block 0 ${lx} 0 4 -3 ${zhi}
create_box      2 box
region          floor block INF INF INF INF -3 -0.5
region          layer block INF INF INF INF 0 ${ltop}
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
fix             g grain gravity 9.81 chute ${chute}
fix             i grain sph/granular
fix             dt all dt/sph
";

/// Two atoms moved at `${v}` m/s along x by `fix move` in a fixed box
/// 0.7 m long, from x = 0.5 and 0.6 m (atom 2 reaches the face after
/// 0.1/v s, atom 1 after 0.2/v s), with a pair style whose cutoff (0.05 m)
/// they never come within: the neighbour list is rebuilt only because
/// they move (skin 0.001 m, the si default). dt = 1 ms.
pub const MOVING: &str = "\
units           si
boundary        f f f
atom_style      sph
lattice         sc 0.1
region          box block 0 7 0 10 0 10
create_box      1 box
create_atoms    1 single 5 5 5
create_atoms    1 single 6 5 5
mass            1 1.0
set             type 1 sph/rho 1.0
pair_style      sph/idealgas
pair_coeff      * * 0.0 0.05
timestep        0.001
fix             m all move linear ${v} 0 0 units box
";

/// A fresh directory `<test binary>_<name>` under the test scratch folder.
pub fn workdir(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

/// Writes `script` as `in.test` in `dir` and runs the talus binary there
/// with `-in in.test` and `args`, without `OMP_NUM_THREADS` unless `env`
/// sets it.
pub fn run_talus(
    dir: &std::path::Path,
    script: &str,
    args: &[&str],
    env: &[(&str, &str)],
) -> std::process::Output {
    std::fs::write(dir.join("in.test"), script).expect("write the script");
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_talus"));
    cmd.current_dir(dir)
        .args(["-in", "in.test"])
        .args(args)
        .env_remove("OMP_NUM_THREADS");
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().expect("talus runs")
}
