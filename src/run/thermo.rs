//! Built-in thermodynamic output (until a full `thermo_style` exists):
//! LAMMPS-like lines `Step Time Dt Atoms KinEng`.

use crate::comm::Comm;
use crate::system::atoms::Atoms;
use rayon::prelude::*;

/// Column names.
pub const COLUMNS: [&str; 5] = ["Step", "Time", "Dt", "Atoms", "KinEng"];

/// Atoms per block of the deterministic sums.
const SUM_BLOCK: usize = 4096;

/// One line of thermo values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThermoValues {
    /// Step.
    pub step: u64,
    /// Simulated time.
    pub time: f64,
    /// Current time step.
    pub dt: f64,
    /// Number of atoms (all ranks, halos excluded).
    pub atoms: u64,
    /// Kinetic energy `sum 1/2 m v^2` of all atoms.
    pub kinetic: f64,
}

/// A sum over local atoms that does not depend on the thread count: fixed
/// blocks summed in order, then the block sums in order.
pub fn deterministic_sum(n: usize, term: impl Fn(usize) -> f64 + Sync) -> f64 {
    let blocks: Vec<f64> = (0..n.div_ceil(SUM_BLOCK))
        .into_par_iter()
        .map(|b| {
            (b * SUM_BLOCK..((b + 1) * SUM_BLOCK).min(n))
                .map(&term)
                .sum()
        })
        .collect();
    blocks.iter().sum()
}

/// Kinetic energy of the local atoms, summed over ranks.
pub fn kinetic_energy(atoms: &Atoms, comm: &dyn Comm) -> f64 {
    let local = deterministic_sum(atoms.nlocal, |i| {
        0.5 * atoms.mass[i] * atoms.v[i].norm_squared()
    });
    comm.allreduce_sum(local)
}

/// The values of the current state.
pub fn values(atoms: &Atoms, comm: &dyn Comm, step: u64, time: f64, dt: f64) -> ThermoValues {
    ThermoValues {
        step,
        time,
        dt,
        atoms: comm.allreduce_sum(atoms.nlocal as f64) as u64,
        kinetic: kinetic_energy(atoms, comm),
    }
}

/// The header line.
pub fn header() -> String {
    let mut s = format!("{:>10}", COLUMNS[0]);
    for c in &COLUMNS[1..] {
        s.push_str(&format!(" {c:>14}"));
    }
    s
}

/// One line of values, aligned under [`header`].
pub fn line(v: &ThermoValues) -> String {
    format!(
        "{:>10} {:>14} {:>14} {:>14} {:>14}",
        v.step,
        format_g(v.time, 8),
        format_g(v.dt, 8),
        v.atoms,
        format_g(v.kinetic, 8)
    )
}

/// C's `%.{precision}g`.
pub fn format_g(x: f64, precision: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let p = precision.max(1);
    let sci = format!("{:.*e}", p - 1, x);
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if exp < -4 || exp >= p as i32 {
        let m = trim_zeros(mantissa);
        format!("{m}e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs())
    } else {
        let decimals = (p as i32 - 1 - exp).max(0) as usize;
        trim_zeros(&format!("{x:.decimals$}")).to_string()
    }
}

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_g() {
        assert_eq!(format_g(0.0003, 8), "0.0003");
        assert_eq!(format_g(1.0 / 3.0, 8), "0.33333333");
        assert_eq!(format_g(1.5e-5, 8), "1.5e-05");
        assert_eq!(format_g(123456789.0, 8), "1.2345679e+08");
        assert_eq!(format_g(-2.0, 8), "-2");
        assert_eq!(format_g(100.0, 3), "100");
    }

    #[test]
    fn deterministic_sum_is_the_blockwise_sum() {
        let n = 10_000;
        let s = deterministic_sum(n, |i| 1.0 / (i as f64 + 1.0));
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let s1 = pool.install(|| deterministic_sum(n, |i| 1.0 / (i as f64 + 1.0)));
        assert_eq!(s.to_bits(), s1.to_bits());
    }
}
