//! Speed and memory of `pair_style sph/granular` on a periodic block
//! (`docs/performance.md`, "Granular pair style"). Ignored by default:
//!
//! `cargo test --release --test bench_granular -- --ignored --nocapture`
//!
//! Environment: `TALUS_BENCH_THREADS` (default `1,2`), `TALUS_BENCH_STEPS`
//! (default 60), `TALUS_BENCH_N` (lattice `NX,NY,NZ`, default `50,50,40`).

mod common;
use common::*;
use nalgebra::Vector3;
use std::time::Instant;
use talus::system::atoms::NewAtom;

/// CPU seconds of the whole process so far (user + system, all threads):
/// robust against other programs sharing the cores.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<f64> = rest
        .split_whitespace()
        .map(|w| w.parse().unwrap_or(0.0))
        .collect();
    // Fields 14 and 15 of proc(5) (utime, stime) in clock ticks of 1/100 s.
    (f.get(11).copied().unwrap_or(0.0) + f.get(12).copied().unwrap_or(0.0)) / 100.0
}

const DX: f64 = 0.01;
/// Ex. 2 grit (rho0 1404, mu_s = mu_p = 0.74, rate independent).
const COEFFS: &str = "pair_style sph/granular 0.012\n\
    pair_coeff * * rho0 1404 kappa 1e5 gamma 1.5 mu_s 0.74\n\
    neighbor 0.003 bin\n";

fn vm_kib(key: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

fn env_list(key: &str, default: &str) -> Vec<usize> {
    std::env::var(key)
        .unwrap_or_else(|_| default.to_string())
        .split(',')
        .map(|s| s.trim().parse().expect("a number"))
        .collect()
}

/// A periodic block of `n` lattice cells with random velocities of up to
/// 0.1 m/s per component and a 3 % jitter.
fn block(n: [usize; 3]) -> talus::simulation::Simulation {
    let hi = [n[0] as f64 * DX, n[1] as f64 * DX, n[2] as f64 * DX];
    let (mut sim, _) = new_sim([0.0; 3], hi, 3, [[P, P]; 3], 1);
    // Same lattice as common::add_lattice (cell centres, tags in x-fastest
    // order), without its O(N^2) tag search.
    let mut rng = Lcg(7);
    let a = &mut sim.system.atoms;
    let mass = 1404.0 * DX.powi(3);
    let mut tag = 0;
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                tag += 1;
                let x = Vector3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * DX;
                a.push_local(NewAtom {
                    tag,
                    kind: 1,
                    x,
                    mass,
                    rho: 1404.0,
                });
            }
        }
    }
    for i in 0..a.nlocal {
        a.x[i] += Vector3::from_fn(|_, _| 0.03 * DX * (rng.next() - 0.5));
        a.v[i] = Vector3::from_fn(|_, _| 0.2 * (rng.next() - 0.5));
    }
    sim
}

#[test]
#[ignore]
fn bench_granular_block() {
    let n = env_list("TALUS_BENCH_N", "50,50,40");
    let n = [n[0], n[1], n[2]];
    let steps = env_list("TALUS_BENCH_STEPS", "60")[0];
    let rss0 = vm_kib("VmRSS:");
    for threads in env_list("TALUS_BENCH_THREADS", "1,2") {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = block(n);
            let atoms = sim.system.atoms.nlocal;
            let rss_atoms = vm_kib("VmRSS:");
            script(
                &mut sim,
                &format!("{COEFFS}fix 1 all sph/granular\nfix 2 all dt/sph\nrun 0 post no\n"),
            )
            .unwrap();
            let dump = |sim: &talus::simulation::Simulation, what: &str| {
                let Ok(path) = std::env::var("TALUS_BENCH_DUMP") else {
                    return;
                };
                let a = &sim.system.atoms;
                let mut rows: Vec<(i64, String)> = (0..a.nlocal)
                    .map(|i| {
                        let s = &a.stress[i];
                        let line = format!(
                            "{} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e}\n",
                            a.tag[i], a.f[i].x, a.f[i].y, a.f[i].z, a.rho[i], a.rho_sum[i],
                            a.pressure[i], s[(0, 0)], s[(1, 1)], s[(2, 2)], s[(0, 1)], s[(0, 2)],
                            s[(1, 2)], a.strain_rate[i], a.v[i].x, a.v[i].y, a.v[i].z
                        );
                        (a.tag[i], line)
                    })
                    .collect();
                rows.sort();
                let text: String = rows.into_iter().map(|r| r.1).collect();
                std::fs::write(format!("{path}.{what}.t{threads}"), text).unwrap();
            };
            dump(&sim, "setup");
            let rss_setup = vm_kib("VmRSS:");
            println!(
                "rss bytes/particle: created {:.0}, after setup {:.0}, hwm after setup {:.0}; neighbour list {} (list proper {})",
                (rss_atoms * 1024) as f64 / atoms as f64,
                (rss_setup * 1024) as f64 / atoms as f64,
                (vm_kib("VmHWM:") * 1024) as f64 / atoms as f64,
                sim.engine.neighbor_list().memory_bytes() / atoms,
                sim.engine.neighbor_list().list_bytes() / atoms,
            );
            let builds0 = sim.engine.rebuild_count();
            let t = Instant::now();
            let cpu0 = cpu_seconds();
            script(&mut sim, &format!("run {steps} pre no post no\n")).unwrap();
            let wall = t.elapsed().as_secs_f64();
            let cpu = cpu_seconds() - cpu0;
            let builds = sim.engine.rebuild_count() - builds0;
            dump(&sim, "end");
            let nl = sim.engine.neighbor_list();
            let hwm = vm_kib("VmHWM:");
            let a = &sim.system.atoms;
            let f_sum: f64 = (0..a.nlocal).map(|i| a.f[i].norm()).sum();
            println!(
                "{{\"program\": \"talus\", \"case\": \"granular_block\", \"particles\": {atoms}, \
                 \"steps\": {steps}, \"threads\": {threads}, \"wall_s\": {wall:.4}, \
                 \"ms_per_step\": {:.2}, \"cpu_ms_per_step\": {:.2}, \"particle_steps_per_s\": {:.0}, \
                 \"rebuilds\": {builds}, \"halo_atoms\": {}, \"neighbours_per_atom\": {:.1}, \
                 \"neighbour_bytes_per_atom\": {:.0}, \"peak_rss_bytes\": {}, \
                 \"peak_rss_bytes_per_particle\": {:.0}, \"rss_before_bytes\": {}, \
                 \"check_sum_f\": {f_sum:e}}}",
                1e3 * wall / steps as f64,
                1e3 * cpu / steps as f64,
                atoms as f64 * steps as f64 / wall,
                a.nhalo(),
                nl.n_pairs() as f64 / atoms as f64,
                nl.memory_bytes() as f64 / atoms as f64,
                hwm * 1024,
                (hwm * 1024) as f64 / atoms as f64,
                rss0 * 1024,
            );
        });
    }
}
