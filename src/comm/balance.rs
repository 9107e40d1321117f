//! Static load balance by moving the cuts between sub-boxes (LAMMPS
//! `balance ... shift`): along each chosen dimension, the cuts go to the
//! quantiles of the atoms' coordinates, so that each slice of the grid holds
//! the same number of atoms (what LAMMPS's iterated bisection converges to).
//! Where the sub-boxes are changes which rank owns an atom, never the
//! atom's values.

use super::Comm;
use crate::system::atoms::Atoms;
use crate::system::domain::Domain;

/// Smallest slice kept between two cuts, as a fraction of the box length
/// (two cuts never coincide, however clustered the atoms are).
const MIN_SLICE: f64 = 1e-3;

/// Max over ranks of the local atom count divided by the mean (1 = perfectly
/// balanced; LAMMPS's imbalance factor).
pub fn imbalance(comm: &dyn Comm, nlocal: usize) -> f64 {
    let n = nlocal as f64;
    let total = comm.allreduce_sum(n);
    if total == 0.0 {
        return 1.0;
    }
    comm.allreduce_max(n) / (total / comm.size() as f64)
}

/// New cuts (fractions of the box length per dimension, as
/// [`super::Decomposition::with_splits`] takes them) that balance the local
/// atoms of all ranks along each dimension of `dims`; the other dimensions
/// keep the current cuts. Collective: every rank must call it.
pub fn shift_splits(
    comm: &dyn Comm,
    atoms: &Atoms,
    domain: &Domain,
    dims: &[usize],
) -> [Vec<f64>; 3] {
    let current = comm.decomposition().map(|d| d.splits().clone());
    let mut splits = current.unwrap_or_else(|| [vec![0.0, 1.0], vec![0.0, 1.0], vec![0.0, 1.0]]);
    let (lo, len) = (domain.lo(), domain.lengths());
    for &d in dims {
        let mine: Vec<f64> = atoms.x[..atoms.nlocal].iter().map(|x| x[d]).collect();
        let mut all = comm.allgather(&mine);
        let p = splits[d].len() - 1;
        if p == 1 || all.is_empty() {
            continue;
        }
        all.sort_by(f64::total_cmp);
        let n = all.len();
        let mut cuts = vec![0.0; p + 1];
        cuts[p] = 1.0;
        for c in 1..p {
            let k = (c * n / p).clamp(1, n - 1);
            let at = 0.5 * (all[k - 1] + all[k]);
            let room_above = (p - c) as f64 * MIN_SLICE;
            let f = ((at - lo[d]) / len[d]).clamp(cuts[c - 1] + MIN_SLICE, 1.0 - room_above);
            cuts[c] = f;
        }
        splits[d] = cuts;
    }
    splits
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::comm::SerialComm;
    use crate::system::atoms::NewAtom;
    use crate::system::domain::Boundary;
    use nalgebra::Vector3;

    #[test]
    fn one_rank_is_balanced_and_keeps_its_cuts() {
        let domain = Domain::new(
            Vector3::zeros(),
            Vector3::new(1.0, 1.0, 1.0),
            3,
            [[Boundary::Periodic; 2]; 3],
        )
        .unwrap();
        let mut a = Atoms::default();
        for t in 0..10 {
            a.push_local(NewAtom {
                tag: t + 1,
                kind: 1,
                x: Vector3::new(0.05 * t as f64, 0.5, 0.5),
                mass: 1.0,
                rho: 1.0,
            });
        }
        let mut comm = SerialComm::new();
        comm.setup(&domain).unwrap();
        assert_eq!(imbalance(&comm, a.nlocal), 1.0);
        let s = shift_splits(&comm, &a, &domain, &[0, 1]);
        assert_eq!(s[0], vec![0.0, 1.0]);
    }
}
