//! Checks at the set-up of a run that warn, not stop: a fixed time step
//! above the pair style's stability limit (Eq. 22, the terms `fix dt/sph`
//! uses), and an initial summation density far from `rho0`. Both ran
//! silently before: a run at 3x the Courant step whose kinetic energy grew
//! without bound, a mass 1000x too large that flung grains at 70 m/s.
//!
//! Both are collective (reductions over ranks in fixed order) and read the
//! fields of the set-up's force evaluation.

use super::pair::Pair;
use super::thermo::format_g;
use crate::comm::{Comm, ReduceOp};
use crate::system::atoms::Atoms;

/// Relative departure of the initial summation density from `rho0` above
/// which the set-up warns.
pub const DENSITY_TOLERANCE: f64 = 0.05;

/// The warning for a fixed time step `dt` above the smallest Courant or
/// force limit of any atom (`0.25 h / c`, `0.25 sqrt(h / |a|)`), or `None`
/// when it is below or the pair style has no limits.
pub fn fixed_dt_warning(
    pair: &dyn Pair,
    atoms: &Atoms,
    comm: &dyn Comm,
    dt: f64,
) -> Option<String> {
    let lim = pair.timestep_limits(atoms, u32::MAX);
    let mut v = [lim.courant, lim.force];
    comm.allreduce_slice(&mut v, ReduceOp::Min);
    let [courant, force] = v;
    let limit = courant.min(force);
    (limit.is_finite() && dt > limit).then(|| {
        format!(
            "timestep {} is above the stability limit {} of pair {} (Courant 0.25 h/c = {}, \
             force 0.25 sqrt(h/|a|) = {}): use fix dt/sph or a timestep <= {}",
            format_g(dt, 6),
            format_g(limit, 6),
            pair.style(),
            format_g(courant, 6),
            format_g(force, 6),
            format_g(limit, 6)
        )
    })
}

/// One warning per type whose largest initial summation density (the
/// interior of the packing; free surfaces only lower the sum) departs from
/// the type's `rho0` by more than [`DENSITY_TOLERANCE`].
pub fn density_warnings(pair: &dyn Pair, atoms: &Atoms, comm: &dyn Comm) -> Vec<String> {
    let rho0 = pair.summation_rho0();
    if rho0.iter().all(Option::is_none) {
        return Vec::new();
    }
    let mut largest = vec![f64::NEG_INFINITY; rho0.len()];
    for i in 0..atoms.nlocal {
        if let Some(m) = largest.get_mut(atoms.kind[i] as usize - 1) {
            *m = m.max(atoms.rho_sum[i]);
        }
    }
    comm.allreduce_slice(&mut largest, ReduceOp::Max);
    let mut warnings = Vec::new();
    for (k, (max, rho0)) in largest.iter().zip(&rho0).enumerate() {
        let Some(rho0) = rho0 else { continue };
        let departure = max / rho0 - 1.0;
        if max.is_finite() && departure.abs() > DENSITY_TOLERANCE {
            warnings.push(format!(
                "atoms of type {}: initial summation density up to {} is {:.1}% {} rho0 {} of \
                 pair {}: check the mass (rho0 dx^3 in 3d, rho0 dx^2 in 2d) and the lattice spacing",
                k + 1,
                format_g(*max, 6),
                100.0 * departure.abs(),
                if departure > 0.0 { "above" } else { "below" },
                format_g(*rho0, 6),
                pair.style()
            ));
        }
    }
    warnings
}
