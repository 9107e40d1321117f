//! Per-atom storage, structure of arrays. The first `nlocal` entries are the
//! atoms this rank owns ("local"); entries after them are halo atoms (copies
//! of periodic images or of other ranks' atoms, made by `crate::comm`), which
//! carry only what the passes of the step need and are rebuilt at every
//! reneighbouring.
//!
//! Fields follow LAMMPS `atom_style sph` (id type x v mass rho drho esph
//! desph cv vest) plus the granular state of Hurley & Andrade (2017).

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

/// Expands `$m!(field, ...)` with every per-atom array of [`Atoms`], so that
/// copying, truncating and permuting cannot forget a field.
macro_rules! per_atom_fields {
    ($m:ident) => {
        $m!(
            tag,
            kind,
            mask,
            x,
            v,
            vest,
            vhalf,
            f,
            image,
            mass,
            rho,
            drho,
            esph,
            desph,
            cv,
            rho_sum,
            pressure,
            strain_rate,
            mu,
            beta,
            stress,
            vgrad,
            wall,
            wall_dist,
            wall_vel
        )
    };
}

mod columns;
pub use columns::Column;

/// The per-atom arrays.
#[derive(Debug, Clone, Default)]
pub struct Atoms {
    /// Number of local (owned) atoms; `tag.len() - nlocal` are halo atoms.
    pub nlocal: usize,
    /// Global atom ID (LAMMPS "id"), unique among local atoms of all ranks.
    pub tag: Vec<i64>,
    /// Atom type, from 1.
    pub kind: Vec<u32>,
    /// Group membership bits (bit 0 is group `all`).
    pub mask: Vec<u32>,
    /// Position.
    pub x: Vec<Vector3<f64>>,
    /// Velocity.
    pub v: Vec<Vector3<f64>>,
    /// Velocity estimate at the end of the step (LAMMPS `vest`), used by the
    /// passes that need a velocity at the new positions (paper section 3.5).
    pub vest: Vec<Vector3<f64>>,
    /// Velocity of the last drift, `v^{n+1/2}` of Eq. 19 (zero before the
    /// first step), set by `fix sph/granular`: the wall contact damps it
    /// (`sph::wall_contact`), at the set-up of a run too, so that a run
    /// continued from a restart file, or split in two, is the same run bit
    /// for bit (at the set-up `v` is already `v^{n+1}`).
    pub vhalf: Vec<Vector3<f64>>,
    /// Force (mass times acceleration), LAMMPS convention.
    pub f: Vec<Vector3<f64>>,
    /// Periodic image counts (unwrapped = x + image * L).
    pub image: Vec<[i32; 3]>,
    /// Per-atom mass (set from the type's mass at creation, or by `set mass`).
    pub mass: Vec<f64>,
    /// Density (after the Shepard filter for granular SPH, Eq. 14).
    pub rho: Vec<f64>,
    /// Density rate (LAMMPS SPH styles).
    pub drho: Vec<f64>,
    /// Specific internal energy (LAMMPS SPH styles).
    pub esph: Vec<f64>,
    /// Internal energy rate.
    pub desph: Vec<f64>,
    /// Heat capacity.
    pub cv: Vec<f64>,
    /// Unfiltered summation density of this step (Eq. 13).
    pub rho_sum: Vec<f64>,
    /// Pressure from the equation of state (Eq. 4).
    pub pressure: Vec<f64>,
    /// Strain-rate norm |D| (Eq. 2).
    pub strain_rate: Vec<f64>,
    /// Friction coefficient used (Eq. 11).
    pub mu: Vec<f64>,
    /// Dilatancy term (Eq. 10).
    pub beta: Vec<f64>,
    /// Cauchy stress (Eq. 2).
    pub stress: Vec<Matrix3<f64>>,
    /// Velocity gradient `L_ij = dv_i/dx_j` (Eq. 16) of the last stress
    /// pass: the force pass takes `D = L + L^T` from it (walls, Eq. 2) and
    /// the hourglass control (`sph::hourglass`) the residual velocity.
    pub vgrad: Vec<Matrix3<f64>>,
    /// Wall surface of a wall particle: 0 for none, else 1 + the index of
    /// the surface in the run's wall table (set by `fix sph/wall`).
    pub wall: Vec<u32>,
    /// Distance of a wall particle to its wall surface (`d_b` of Eq. 18).
    pub wall_dist: Vec<f64>,
    /// Velocity `v_w` of the wall surface at a wall particle (Eq. 18).
    pub wall_vel: Vec<Vector3<f64>>,
}

/// The values of one new atom.
#[derive(Debug, Clone, Copy)]
pub struct NewAtom {
    /// Global ID.
    pub tag: i64,
    /// Type, from 1.
    pub kind: u32,
    /// Position.
    pub x: Vector3<f64>,
    /// Mass.
    pub mass: f64,
    /// Initial density.
    pub rho: f64,
}

impl Atoms {
    /// Number of local plus halo atoms.
    pub fn len(&self) -> usize {
        self.tag.len()
    }

    /// Whether there are no atoms at all.
    pub fn is_empty(&self) -> bool {
        self.tag.is_empty()
    }

    /// Number of halo atoms.
    pub fn nhalo(&self) -> usize {
        self.len() - self.nlocal
    }

    /// Appends a local atom. Halo atoms must have been dropped first
    /// ([`Atoms::truncate_halo`]).
    pub fn push_local(&mut self, a: NewAtom) {
        debug_assert_eq!(self.nhalo(), 0, "push_local with halo atoms present");
        self.push_raw(a.tag, a.kind, 1, a.x, a.mass, a.rho);
        self.nlocal += 1;
    }

    fn push_raw(&mut self, tag: i64, kind: u32, mask: u32, x: Vector3<f64>, mass: f64, rho: f64) {
        let zero = Vector3::zeros();
        self.tag.push(tag);
        self.kind.push(kind);
        self.mask.push(mask);
        self.x.push(x);
        self.v.push(zero);
        self.vest.push(zero);
        self.vhalf.push(zero);
        self.f.push(zero);
        self.image.push([0; 3]);
        self.mass.push(mass);
        self.rho.push(rho);
        self.drho.push(0.0);
        self.esph.push(0.0);
        self.desph.push(0.0);
        self.cv.push(1.0);
        self.rho_sum.push(rho);
        self.pressure.push(0.0);
        self.strain_rate.push(0.0);
        self.mu.push(0.0);
        self.beta.push(0.0);
        self.stress.push(Matrix3::zeros());
        self.vgrad.push(Matrix3::zeros());
        self.wall.push(0);
        self.wall_dist.push(0.0);
        self.wall_vel.push(zero);
    }

    /// Appends an entry with default values after every other (a halo entry
    /// unless the caller raises `nlocal`), for a communicator to fill from a
    /// buffer; returns its index.
    pub fn push_blank(&mut self) -> usize {
        self.push_raw(0, 1, 1, Vector3::zeros(), 1.0, 1.0);
        self.len() - 1
    }

    /// Appends a halo copy of atom `src` shifted by `shift`; returns its index.
    pub fn push_halo_copy(&mut self, src: usize, shift: Vector3<f64>) -> usize {
        let i = self.len();
        self.push_raw(
            self.tag[src],
            self.kind[src],
            self.mask[src],
            self.x[src] + shift,
            self.mass[src],
            self.rho[src],
        );
        self.copy_fields(src, i);
        self.x[i] = self.x[src] + shift;
        i
    }

    /// Copies every per-atom value of `src` into `dst` (positions included).
    pub fn copy_fields(&mut self, src: usize, dst: usize) {
        macro_rules! copy {
            ($($f:ident),*) => { $( self.$f[dst] = self.$f[src]; )* };
        }
        per_atom_fields!(copy);
    }

    /// Bytes of the per-atom arrays of the local and halo atoms (by length,
    /// so that the figure does not depend on how the arrays grew): the
    /// atoms' share of LAMMPS's "Per MPI rank memory allocation".
    pub fn memory_bytes(&self) -> usize {
        macro_rules! bytes {
            ($($f:ident),*) => { 0 $( + std::mem::size_of_val(&self.$f[..]) )* };
        }
        per_atom_fields!(bytes)
    }

    /// Drops every halo atom.
    pub fn truncate_halo(&mut self) {
        self.truncate(self.nlocal);
    }

    fn truncate(&mut self, n: usize) {
        macro_rules! cut {
            ($($f:ident),*) => { $( self.$f.truncate(n); )* };
        }
        per_atom_fields!(cut);
    }

    /// Removes the local atoms for which `remove` is true (halo atoms must be
    /// dropped first), keeping the order of the others.
    pub fn retain_local(&mut self, remove: &[bool]) {
        debug_assert_eq!(self.nhalo(), 0);
        let mut k = 0;
        for (i, &gone) in remove.iter().enumerate().take(self.nlocal) {
            if !gone {
                if k != i {
                    self.copy_fields(i, k);
                }
                k += 1;
            }
        }
        self.truncate(k);
        self.nlocal = k;
    }

    /// Reorders local atoms: new atom `i` is old atom `perm[i]`.
    pub fn permute_local(&mut self, perm: &[u32]) {
        debug_assert_eq!(perm.len(), self.nlocal);
        macro_rules! perm {
            ($($f:ident),*) => { $( let old = std::mem::take(&mut self.$f);
                self.$f = perm.iter().map(|&p| old[p as usize]).collect(); )* };
        }
        self.truncate_halo();
        per_atom_fields!(perm);
    }

    /// Calls `op(x, v, vest, f, m)` on every local atom of the group with
    /// mask bit `bit`, in parallel (the drift of an integrator fix).
    pub fn drift_group(
        &mut self,
        bit: u32,
        op: impl Fn(&mut Vector3<f64>, &mut Vector3<f64>, &mut Vector3<f64>, &Vector3<f64>, f64) + Sync,
    ) {
        let n = self.nlocal;
        self.x[..n]
            .par_iter_mut()
            .zip(self.v[..n].par_iter_mut())
            .zip(self.vest[..n].par_iter_mut())
            .zip(self.f[..n].par_iter().zip(self.mass[..n].par_iter()))
            .zip(self.mask[..n].par_iter())
            .for_each(|((((x, v), ve), (f, m)), mk)| {
                if mk & bit != 0 {
                    op(x, v, ve, f, *m);
                }
            });
    }

    /// `vhalf = v` for every local atom of the group with mask bit `bit`
    /// (after the drift: the velocity of the drift).
    pub fn keep_drift_velocity(&mut self, bit: u32) {
        let n = self.nlocal;
        self.vhalf[..n]
            .par_iter_mut()
            .zip(self.v[..n].par_iter())
            .zip(self.mask[..n].par_iter())
            .for_each(|((vh, v), mk)| {
                if mk & bit != 0 {
                    *vh = *v;
                }
            });
    }

    /// Calls `op(v, f, m)` on every local atom of the group with mask bit
    /// `bit`, in parallel (the second half kick of an integrator fix).
    pub fn kick_group(
        &mut self,
        bit: u32,
        op: impl Fn(&mut Vector3<f64>, &Vector3<f64>, f64) + Sync,
    ) {
        let n = self.nlocal;
        self.v[..n]
            .par_iter_mut()
            .zip(self.f[..n].par_iter().zip(self.mass[..n].par_iter()))
            .zip(self.mask[..n].par_iter())
            .for_each(|((v, (f, m)), mk)| {
                if mk & bit != 0 {
                    op(v, f, *m);
                }
            });
    }

    /// The largest tag of the local atoms (0 when there are none).
    pub fn max_tag(&self) -> i64 {
        self.tag[..self.nlocal].iter().copied().max().unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn atom(tag: i64) -> NewAtom {
        NewAtom {
            tag,
            kind: 1,
            x: Vector3::new(tag as f64, 0.0, 0.0),
            mass: 1.0,
            rho: 1.0,
        }
    }

    #[test]
    fn halo_copies_and_truncation() {
        let mut a = Atoms::default();
        for t in 1..=3 {
            a.push_local(atom(t));
        }
        let h = a.push_halo_copy(1, Vector3::new(10.0, 0.0, 0.0));
        assert_eq!((a.len(), a.nlocal, a.tag[h]), (4, 3, 2));
        assert_eq!(a.x[h].x, 12.0);
        a.truncate_halo();
        assert_eq!(a.len(), 3);
    }

    #[test]
    fn retain_and_permute_keep_fields_together() {
        let mut a = Atoms::default();
        for t in 1..=4 {
            a.push_local(atom(t));
        }
        a.retain_local(&[false, true, false, false]);
        assert_eq!(a.tag, [1, 3, 4]);
        a.permute_local(&[2, 0, 1]);
        assert_eq!(a.tag, [4, 1, 3]);
        assert_eq!(a.x[0].x, 4.0);
        assert_eq!(a.max_tag(), 4);
    }
}
