//! The 1-rank communicator: [`StagedComm`] over a loop-back transport. In a
//! periodic dimension the only rank is its own neighbour, so the staged
//! swaps of `borders` make the periodic images, exactly as they would make
//! the halos of other ranks with MPI.

use super::staged::{StagedComm, Transport};
use super::ReduceOp;

/// The transport of a single rank: what is sent to rank 0 is received from
/// rank 0; reductions are the identity.
#[derive(Clone, Copy, Debug, Default)]
pub struct Loopback;

impl Transport for Loopback {
    fn rank(&self) -> usize {
        0
    }

    fn size(&self) -> usize {
        1
    }

    fn sendrecv(&self, send: &[f64], to: Option<usize>, recv: &mut Vec<f64>, from: Option<usize>) {
        recv.clear();
        if to == Some(0) && from == Some(0) {
            recv.extend_from_slice(send);
        }
    }

    fn allreduce(&self, _xs: &mut [f64], _op: ReduceOp) {}

    fn allgather(&self, local: &[f64]) -> Vec<f64> {
        local.to_vec()
    }
}

/// The serial communicator.
pub type SerialComm = StagedComm<Loopback>;

impl SerialComm {
    /// A 1-rank communicator.
    pub fn new() -> Self {
        StagedComm::with_transport(Loopback, [Some(1); 3])
    }
}

impl Default for SerialComm {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::comm::{Comm, CommError, Fields};
    use crate::system::atoms::{Atoms, NewAtom};
    use crate::system::domain::{Boundary, Domain};
    use nalgebra::Vector3;
    use std::collections::BTreeSet;

    const P: Boundary = Boundary::Periodic;
    const F: Boundary = Boundary::Fixed;

    /// A small deterministic generator (no dependency on rand).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn random_atoms(domain: &Domain, n: usize, seed: u64) -> Atoms {
        let mut rng = Lcg(seed);
        let (lo, l) = (domain.lo(), domain.lengths());
        let mut a = Atoms::default();
        for t in 0..n {
            let x = Vector3::from_fn(|d, _| lo[d] + l[d] * rng.next());
            a.push_local(NewAtom {
                tag: t as i64 + 1,
                kind: 1,
                x,
                mass: 1.0,
                rho: 1.0,
            });
        }
        a
    }

    /// Halo set as (tag, image shift in box lengths), from the atoms.
    fn halo_set(a: &Atoms, domain: &Domain) -> BTreeSet<(i64, [i64; 3])> {
        let l = domain.lengths();
        (a.nlocal..a.len())
            .map(|i| {
                let src = (0..a.nlocal).find(|&j| a.tag[j] == a.tag[i]).unwrap();
                let s = (a.x[i] - a.x[src]).component_div(&l);
                (
                    a.tag[i],
                    [s.x.round() as i64, s.y.round() as i64, s.z.round() as i64],
                )
            })
            .collect()
    }

    /// Brute force: every image `x + s L` (s != 0, |s_d| <= 3, s_d = 0 in
    /// non-periodic dimensions) that lies within `rc` of the box in every
    /// dimension (the slab rule: faces, edges and corners).
    fn brute_force(a: &Atoms, domain: &Domain, rc: f64) -> BTreeSet<(i64, [i64; 3])> {
        let (lo, hi, l) = (domain.lo(), domain.hi(), domain.lengths());
        let range = |d: usize| {
            if domain.is_periodic(d) && d < domain.dimension() {
                -3..=3
            } else {
                0..=0
            }
        };
        let mut out = BTreeSet::new();
        for i in 0..a.nlocal {
            for sx in range(0) {
                for sy in range(1) {
                    for sz in range(2) {
                        if (sx, sy, sz) == (0, 0, 0) {
                            continue;
                        }
                        let s = [sx, sy, sz];
                        let inside = (0..3).all(|d| {
                            let y = a.x[i][d] + s[d] as f64 * l[d];
                            y >= lo[d] - rc && y <= hi[d] + rc
                        });
                        if inside {
                            out.insert((a.tag[i], s));
                        }
                    }
                }
            }
        }
        out
    }

    #[test]
    fn halos_of_a_periodic_box_are_the_atoms_near_faces_edges_and_corners() {
        // Cutoffs below a box length (one hop) and above (two or three hops).
        for (rc, n, seed) in [(0.3, 400, 1), (0.45, 300, 2), (1.3, 60, 3)] {
            let domain = Domain::new(
                Vector3::zeros(),
                Vector3::new(1.0, 1.2, 0.9),
                3,
                [[P, P]; 3],
            )
            .unwrap();
            let mut a = random_atoms(&domain, n, seed);
            let mut comm = SerialComm::new();
            comm.exchange(&mut a, &domain).unwrap();
            comm.borders(&mut a, &domain, rc).unwrap();
            let got = halo_set(&a, &domain);
            // No duplicates: as many halo atoms as distinct (tag, image).
            assert_eq!(got.len(), a.nhalo(), "rc {rc}");
            assert_eq!(got, brute_force(&a, &domain, rc), "rc {rc}");
        }
    }

    #[test]
    fn mixed_boundaries_and_2d() {
        let domain = Domain::new(
            Vector3::zeros(),
            Vector3::new(1.0, 0.5, 0.8),
            3,
            [[P, P], [F, F], [P, P]],
        )
        .unwrap();
        let mut a = random_atoms(&domain, 300, 4);
        let mut comm = SerialComm::new();
        comm.exchange(&mut a, &domain).unwrap();
        comm.borders(&mut a, &domain, 0.2).unwrap();
        assert_eq!(halo_set(&a, &domain), brute_force(&a, &domain, 0.2));
        // 2D: no z swaps at all, even though z is periodic.
        let d2 = Domain::new(
            Vector3::new(0.0, 0.0, -0.5),
            Vector3::new(1.0, 1.0, 0.5),
            2,
            [[P, P]; 3],
        )
        .unwrap();
        let mut a = random_atoms(&d2, 200, 5);
        for x in &mut a.x {
            x.z = 0.0;
        }
        comm.exchange(&mut a, &d2).unwrap();
        comm.borders(&mut a, &d2, 0.25).unwrap();
        let got = halo_set(&a, &d2);
        assert!(got.iter().all(|(_, s)| s[2] == 0));
        assert_eq!(got, brute_force(&a, &d2, 0.25));
    }

    #[test]
    fn forward_refreshes_exactly_the_listed_fields() {
        let domain = Domain::new(
            Vector3::zeros(),
            Vector3::new(1.0, 1.0, 1.0),
            3,
            [[P, P]; 3],
        )
        .unwrap();
        let mut a = random_atoms(&domain, 200, 6);
        let mut comm = SerialComm::new();
        comm.exchange(&mut a, &domain).unwrap();
        comm.borders(&mut a, &domain, 0.3).unwrap();
        let before = a.clone();
        for i in 0..a.nlocal {
            a.x[i] += Vector3::new(1e-3, -2e-3, 0.5e-3) * (i as f64 + 1.0) / 200.0;
            a.rho[i] = 1000.0 + i as f64;
            a.v[i] = Vector3::repeat(i as f64);
        }
        comm.forward(&mut a, Fields::X | Fields::RHO);
        for i in a.nlocal..a.len() {
            let (src, shift) = comm.halo_source(i).unwrap();
            // Same additions in the same order as borders: exact.
            assert_eq!(a.x[i], a.x[src] + shift);
            let owner = (0..a.nlocal).find(|&j| a.tag[j] == a.tag[i]).unwrap();
            assert_eq!(a.rho[i], a.rho[owner]);
            // v was not listed: still the value copied by borders.
            assert_eq!(a.v[i], before.v[i]);
        }
        // A fresh borders gives bitwise the same position for every halo
        // (tag, image) both have (a few atoms crossed a slab edge).
        let key = |a: &Atoms, i: usize| {
            let owner = (0..a.nlocal).find(|&j| a.tag[j] == a.tag[i]).unwrap();
            let s = (a.x[i] - a.x[owner]).component_div(&domain.lengths());
            (
                a.tag[i],
                [s.x.round() as i64, s.y.round() as i64, s.z.round() as i64],
            )
        };
        let forwarded: std::collections::BTreeMap<_, _> =
            (a.nlocal..a.len()).map(|i| (key(&a, i), a.x[i])).collect();
        let mut b = a.clone();
        comm.borders(&mut b, &domain, 0.3).unwrap();
        let mut common = 0;
        for i in b.nlocal..b.len() {
            if let Some(x) = forwarded.get(&key(&b, i)) {
                assert_eq!(*x, b.x[i]);
                common += 1;
            }
        }
        assert!(
            common > 9 * forwarded.len() / 10,
            "{common} of {}",
            forwarded.len()
        );
    }

    #[test]
    fn wrap_keeps_image_flags_consistent() {
        let domain = Domain::new(
            Vector3::new(-1.0, 0.0, 0.0),
            Vector3::new(1.0, 0.5, 2.0),
            3,
            [[P, P], [P, P], [F, F]],
        )
        .unwrap();
        let mut a = random_atoms(&domain, 50, 7);
        let mut rng = Lcg(8);
        let unwrapped: Vec<_> = (0..a.nlocal)
            .map(|i| {
                a.x[i].x += 10.0 * (rng.next() - 0.5);
                a.x[i].y += 3.0 * (rng.next() - 0.5);
                domain.unwrap(&a.x[i], &a.image[i])
            })
            .collect();
        let mut comm = SerialComm::new();
        comm.exchange(&mut a, &domain).unwrap();
        for (i, before) in unwrapped.iter().enumerate() {
            assert!(domain.inside(&a.x[i]), "{:?}", a.x[i]);
            // Shifts by whole lengths of 2 and 0.5 of values below 6: a few ulps.
            assert!((domain.unwrap(&a.x[i], &a.image[i]) - before).amax() < 1e-14);
        }
    }

    #[test]
    fn atom_outside_a_fixed_face_is_an_error_naming_it() {
        let domain = Domain::new(
            Vector3::zeros(),
            Vector3::new(1.0, 1.0, 1.0),
            3,
            [[P, P], [P, P], [F, F]],
        )
        .unwrap();
        let mut a = random_atoms(&domain, 10, 9);
        a.x[3].z = 1.25;
        a.x[6].z = -0.5;
        let err = SerialComm::new().exchange(&mut a, &domain).unwrap_err();
        // The smallest offending tag is reported (deterministic).
        assert!(
            matches!(err, CommError::OutsideFixedBoundary { tag: 4, dim: 2, .. }),
            "{err:?}"
        );
        assert!(err.to_string().contains("atom 4 at"), "{err}");
        a.x[3].z = f64::NAN;
        let err = SerialComm::new().exchange(&mut a, &domain).unwrap_err();
        assert!(
            matches!(err, CommError::NonFinitePosition { tag: 4, .. }),
            "{err:?}"
        );
    }

    #[test]
    fn reductions_are_the_identity() {
        let comm = SerialComm::new();
        assert_eq!(comm.allreduce_sum(2.5), 2.5);
        assert_eq!(comm.allreduce_min(-1.0), -1.0);
        assert!(comm.allreduce_or(true) && !comm.allreduce_or(false));
        assert_eq!((comm.rank(), comm.size()), (0, 1));
    }
}
