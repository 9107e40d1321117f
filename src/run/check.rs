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
    let inside = inside_fixed_faces(domain);
    let n = atoms.nlocal;
    let finite = |v: &Vector3<f64>| v.x.is_finite() & v.y.is_finite() & v.z.is_finite();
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

/// Whether a position is inside the fixed faces of `domain` (every position
/// is, without a domain): bounds of minus and plus infinity for the faces
/// that are not fixed.
fn inside_fixed_faces(domain: Option<&Domain>) -> impl Fn(&Vector3<f64>) -> bool + Sync {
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
    move |x: &Vector3<f64>| {
        (x.x >= lo.x) & (x.y >= lo.y) & (x.z >= lo.z) & (x.x < hi.x) & (x.y < hi.y) & (x.z < hi.z)
    }
}

/// Whether some local atom lies beyond a fixed face of `domain`.
pub fn any_outside_fixed_faces(atoms: &Atoms, domain: Option<&Domain>) -> bool {
    let inside = inside_fixed_faces(domain);
    !atoms.x[..atoms.nlocal].par_iter().all(inside)
}

/// Drops the local atoms beyond a fixed face of `domain` (LAMMPS loses
/// them at the next migration; `thermo_modify lost` says whether that is an
/// error). Halo atoms must be dropped first. Returns how many went.
pub fn drop_outside_fixed_faces(atoms: &mut Atoms, domain: &Domain) -> usize {
    let inside = inside_fixed_faces(Some(domain));
    let outside: Vec<bool> = atoms.x[..atoms.nlocal].iter().map(|x| !inside(x)).collect();
    let gone = outside.iter().filter(|&&o| o).count();
    if gone > 0 {
        atoms.retain_local(&outside);
    }
    gone
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::atoms::NewAtom;

    /// 5000 atoms on a line inside the unit box (more than one parallel
    /// task), periodic in x, fixed in y (lo) and z (both faces).
    fn setup() -> (Atoms, Domain) {
        let b = [
            [Boundary::Periodic; 2],
            [Boundary::Fixed, Boundary::Shrink],
            [Boundary::Fixed; 2],
        ];
        let domain = Domain::new(Vector3::zeros(), Vector3::repeat(1.0), 3, b).unwrap();
        let mut atoms = Atoms::default();
        for k in 0..5000 {
            let s = (k as f64 + 0.5) / 5000.0;
            atoms.push_local(NewAtom {
                tag: k + 1,
                kind: 1,
                x: Vector3::new(s, s, s),
                mass: 1.0,
                rho: 1.0,
            });
        }
        (atoms, domain)
    }

    #[test]
    fn sound_atoms_pass_and_each_fault_is_found_with_its_tag() {
        let (atoms, domain) = setup();
        assert!(all_sound(&atoms, Some(&domain), true));
        assert!(check_atoms(&atoms, Some(&domain), 7, true).is_ok());
        // Outside a face that is not fixed: no fault.
        let mut free = atoms.clone();
        free.x[10].x = -3.0;
        free.x[11].y = 5.0;
        assert!(all_sound(&free, Some(&domain), true));
        type Fault = fn(&mut Atoms);
        let faults: [(Fault, &str, bool); 6] = [
            (|a| a.x[4321].z = 1.0, "fixed z boundary", false),
            (|a| a.x[4321].y = -1e-12, "fixed y boundary", false),
            (|a| a.x[4321].x = f64::NAN, "non-finite position", false),
            (
                |a| a.v[4321].z = f64::INFINITY,
                "non-finite velocity",
                false,
            ),
            (|a| a.rho[4321] = f64::NAN, "non-finite density", true),
            (|a| a.x[4321].z = -0.5, "fixed z boundary", false),
        ];
        for (fault, cause, density_only) in faults {
            let mut bad = atoms.clone();
            fault(&mut bad);
            // A second fault on a larger tag: the message names the smaller.
            bad.x[4999].z = 2.0;
            assert!(!all_sound(&bad, Some(&domain), true), "{cause}");
            match check_atoms(&bad, Some(&domain), 7, true) {
                Err(RunError::Unstable {
                    step,
                    tag,
                    cause: c,
                }) => {
                    assert_eq!((step, tag), (7, 4322), "{cause}");
                    assert!(c.contains(cause), "{c}");
                }
                other => panic!("{cause}: {other:?}"),
            }
            if density_only {
                bad.x[4999].z = 0.5;
                assert!(all_sound(&bad, Some(&domain), false));
            }
        }
        // Without a box only non-finite values are faults.
        let mut far = atoms.clone();
        far.x[0].z = 1e9;
        assert!(all_sound(&far, None, true));
    }
}
