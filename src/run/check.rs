//! The stability check of every step: each local atom has a finite
//! position and velocity (and density), inside the fixed faces of the box.

use super::RunError;
use crate::system::atoms::Atoms;
use crate::system::domain::{Boundary, Domain};
use nalgebra::Vector3;
use rayon::prelude::*;

const AXES: [&str; 3] = ["x", "y", "z"];

/// Checks every local atom: finite position and velocity (and density when
/// `density`), inside the fixed faces of the box. The error names the atom
/// with the smallest tag among those affected (deterministic).
pub fn check_atoms(
    atoms: &Atoms,
    domain: Option<&Domain>,
    step: u64,
    density: bool,
) -> Result<(), RunError> {
    if all_sound(atoms, domain, density) {
        return Ok(());
    }
    let cause = |i: usize| -> Option<String> {
        let x = atoms.x[i];
        let fmt_x = || format!("({}, {}, {})", x.x, x.y, x.z);
        if !x.iter().all(|c| c.is_finite()) {
            return Some(format!("has a non-finite position {}", fmt_x()));
        }
        let v = atoms.v[i];
        if !v.iter().all(|c| c.is_finite()) {
            return Some(format!(
                "has a non-finite velocity ({}, {}, {})",
                v.x, v.y, v.z
            ));
        }
        if density && !atoms.rho[i].is_finite() {
            return Some(format!("has a non-finite density {}", atoms.rho[i]));
        }
        let domain = domain?;
        let (lo, hi) = (domain.lo(), domain.hi());
        for d in 0..3 {
            let [b_lo, b_hi] = domain.boundary(d);
            if (b_lo == Boundary::Fixed && x[d] < lo[d])
                || (b_hi == Boundary::Fixed && x[d] >= hi[d])
            {
                return Some(format!(
                    "left the box through the fixed {} boundary [{}, {}]: position {}",
                    AXES[d],
                    lo[d],
                    hi[d],
                    fmt_x()
                ));
            }
        }
        None
    };
    let bad = (0..atoms.nlocal)
        .into_par_iter()
        .filter_map(|i| cause(i).map(|c| (atoms.tag[i], c)))
        .min_by_key(|(tag, _)| *tag);
    match bad {
        None => Ok(()),
        Some((tag, cause)) => Err(RunError::Unstable { step, tag, cause }),
    }
}

/// Atoms per parallel task of [`all_sound`].
const CHUNK: usize = 4096;

/// Whether every local atom passes the checks of [`check_atoms`]: one pass
/// without branches (the search for the failing atom with the smallest tag,
/// and its message, run only when one fails). Twice a step, so it must
/// cost little: a position is inside a face that is not fixed for any
/// finite coordinate (bounds of minus and plus infinity).
fn all_sound(atoms: &Atoms, domain: Option<&Domain>, density: bool) -> bool {
    let mut lo = Vector3::repeat(f64::NEG_INFINITY);
    let mut hi = Vector3::repeat(f64::INFINITY);
    if let Some(domain) = domain {
        for d in 0..3 {
            let [b_lo, b_hi] = domain.boundary(d);
            if b_lo == Boundary::Fixed {
                lo[d] = domain.lo()[d];
            }
            if b_hi == Boundary::Fixed {
                hi[d] = domain.hi()[d];
            }
        }
    }
    let n = atoms.nlocal;
    let finite = |v: &Vector3<f64>| v.x.is_finite() & v.y.is_finite() & v.z.is_finite();
    let inside = |x: &Vector3<f64>| {
        (x.x >= lo.x) & (x.y >= lo.y) & (x.z >= lo.z) & (x.x < hi.x) & (x.y < hi.y) & (x.z < hi.z)
    };
    atoms.x[..n]
        .par_chunks(CHUNK)
        .zip(atoms.v[..n].par_chunks(CHUNK))
        .zip(atoms.rho[..n].par_chunks(CHUNK))
        .all(|((xs, vs), rhos)| {
            xs.iter().zip(vs).zip(rhos).fold(true, |ok, ((x, v), rho)| {
                ok & finite(x) & inside(x) & finite(v) & (!density | rho.is_finite())
            })
        })
}
