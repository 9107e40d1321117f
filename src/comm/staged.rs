//! The communicator algorithm, written once over a send/receive primitive
//! ([`Transport`]): migration, staged halo swaps and their replay.

use super::decomposition::{Decomposition, Dir, SwapSpec};
use super::pack::{pack_atom, pack_fields, unpack_atom, unpack_fields, Reader};
use super::{Comm, CommError, Fields, ReduceOp};
use crate::system::atoms::Atoms;
use crate::system::domain::{Boundary, Domain};
use nalgebra::Vector3;

/// The message-passing primitive under [`StagedComm`].
pub trait Transport: Send + Sync {
    /// This rank.
    fn rank(&self) -> usize;

    /// Number of ranks.
    fn size(&self) -> usize;

    /// Sends `send` to rank `to` and receives from rank `from` into `recv`
    /// (cleared first), as `MPI_Sendrecv`; `None` means no partner (nothing
    /// sent, or nothing received).
    fn sendrecv(&self, send: &[f64], to: Option<usize>, recv: &mut Vec<f64>, from: Option<usize>);

    /// Element-wise global reduction of `xs`, in place.
    fn allreduce(&self, xs: &mut [f64], op: ReduceOp);
}

/// One recorded swap: what was sent, and where what arrived was put.
#[derive(Clone, Debug)]
struct Swap {
    spec: SwapSpec,
    /// Indices (local or earlier halos) sent, in order.
    send: Vec<u32>,
    /// Index of the first halo atom received.
    recv_first: usize,
    /// Number of halo atoms received.
    recv_count: usize,
}

/// A communicator on a regular grid of ranks over any [`Transport`].
#[derive(Debug)]
pub struct StagedComm<T: Transport> {
    transport: T,
    /// Ranks per dimension; `None` picks [`Decomposition::grid_for`].
    grid: Option<[usize; 3]>,
    decomposition: Option<Decomposition>,
    swaps: Vec<Swap>,
    send_buf: Vec<f64>,
    recv_buf: Vec<f64>,
}

impl<T: Transport> StagedComm<T> {
    /// A communicator over `transport`; `grid` fixes the ranks per dimension
    /// (their product must be the rank count), `None` chooses it.
    pub fn with_transport(transport: T, grid: Option<[usize; 3]>) -> Self {
        StagedComm {
            transport,
            grid,
            decomposition: None,
            swaps: Vec::new(),
            send_buf: Vec::new(),
            recv_buf: Vec::new(),
        }
    }

    /// The current decomposition (after [`Comm::setup`] or an exchange).
    pub fn decomposition(&self) -> Option<&Decomposition> {
        self.decomposition.as_ref()
    }

    /// The transport.
    pub fn transport(&self) -> &T {
        &self.transport
    }

    /// Number of recorded swaps (after [`Comm::borders`]).
    pub fn swap_count(&self) -> usize {
        self.swaps.len()
    }

    /// For halo atom `i`, the index it was copied from on the sending rank
    /// and the shift added to its position (serial: the source is an atom of
    /// this rank, possibly itself a halo of an earlier stage).
    pub fn halo_source(&self, i: usize) -> Option<(usize, Vector3<f64>)> {
        self.swaps.iter().find_map(|s| {
            let k = i.checked_sub(s.recv_first).filter(|&k| k < s.recv_count)?;
            s.send.get(k).map(|&src| (src as usize, s.spec.shift))
        })
    }

    fn decompose(&mut self, domain: &Domain) -> Result<&Decomposition, CommError> {
        let size = self.transport.size();
        let grid = self
            .grid
            .unwrap_or_else(|| Decomposition::grid_for(size, domain));
        if grid[0] * grid[1] * grid[2] != size {
            return Err(CommError::Decomposition(format!(
                "processor grid {grid:?} does not match {size} ranks"
            )));
        }
        let d = Decomposition::new(domain, grid, self.transport.rank())?;
        Ok(self.decomposition.insert(d))
    }

    /// Wraps, checks and migrates local atoms (halos already dropped).
    fn wrap_and_check(atoms: &mut Atoms, domain: &Domain) -> Result<(), CommError> {
        let (lo, hi) = (domain.lo(), domain.hi());
        let mut worst: Option<CommError> = None;
        let mut worst_tag = i64::MAX;
        for i in 0..atoms.nlocal {
            let x = atoms.x[i];
            let tag = atoms.tag[i];
            if !x.iter().all(|c| c.is_finite()) {
                if tag < worst_tag {
                    worst_tag = tag;
                    worst = Some(CommError::NonFinitePosition { tag, x });
                }
                continue;
            }
            domain.wrap(&mut atoms.x[i], &mut atoms.image[i]);
            let x = atoms.x[i];
            for d in 0..3 {
                let [b_lo, b_hi] = domain.boundary(d);
                let out = (b_lo == Boundary::Fixed && x[d] < lo[d])
                    || (b_hi == Boundary::Fixed && x[d] >= hi[d]);
                if out && tag < worst_tag {
                    worst_tag = tag;
                    worst = Some(CommError::OutsideFixedBoundary {
                        tag,
                        x,
                        dim: d,
                        lo: lo[d],
                        hi: hi[d],
                    });
                }
            }
        }
        worst.map_or(Ok(()), Err)
    }
}

impl<T: Transport> Comm for StagedComm<T> {
    fn rank(&self) -> usize {
        self.transport.rank()
    }

    fn size(&self) -> usize {
        self.transport.size()
    }

    fn setup(&mut self, domain: &Domain) -> Result<(), CommError> {
        self.decompose(domain).map(|_| ())
    }

    fn exchange(&mut self, atoms: &mut Atoms, domain: &Domain) -> Result<(), CommError> {
        atoms.truncate_halo();
        self.swaps.clear();
        Self::wrap_and_check(atoms, domain)?;
        let decomposition = self.decompose(domain)?.clone();
        for dim in 0..decomposition.active_dims() {
            if decomposition.grid()[dim] == 1 {
                continue;
            }
            let (sublo, subhi) = (decomposition.sublo()[dim], decomposition.subhi()[dim]);
            let mut to_lower = Vec::new();
            let mut to_upper = Vec::new();
            let mut leaving = vec![false; atoms.nlocal];
            for (i, gone) in leaving.iter_mut().enumerate() {
                let x = atoms.x[i][dim];
                if x < sublo {
                    pack_atom(atoms, i, &Vector3::zeros(), &mut to_lower);
                    *gone = true;
                } else if x >= subhi {
                    pack_atom(atoms, i, &Vector3::zeros(), &mut to_upper);
                    *gone = true;
                }
            }
            atoms.retain_local(&leaving);
            for (buf, dir, from) in [
                (to_lower, Dir::Lower, Dir::Upper),
                (to_upper, Dir::Upper, Dir::Lower),
            ] {
                self.transport.sendrecv(
                    &buf,
                    decomposition.neighbor(dim, dir),
                    &mut self.recv_buf,
                    decomposition.neighbor(dim, from),
                );
                let mut r = Reader::new(&self.recv_buf);
                while !r.done() {
                    let j = unpack_atom(atoms, &mut r);
                    atoms.nlocal += 1;
                    let x = atoms.x[j];
                    if x[dim] < sublo || x[dim] >= subhi {
                        return Err(CommError::LostAtom {
                            tag: atoms.tag[j],
                            x,
                        });
                    }
                }
            }
        }
        Ok(())
    }

    fn borders(
        &mut self,
        atoms: &mut Atoms,
        domain: &Domain,
        cutoff: f64,
    ) -> Result<(), CommError> {
        atoms.truncate_halo();
        self.swaps.clear();
        let specs = self.decompose(domain)?.swaps(cutoff);
        // Candidate range of the current hop: fixed at its first (lower)
        // swap, so both directions of a hop scan the same atoms.
        let mut range = (0usize, 0usize);
        for spec in specs {
            if spec.dir == Dir::Lower {
                range = if spec.hop == 0 {
                    (0, atoms.len())
                } else {
                    (range.1, atoms.len())
                };
            }
            let mut send = Vec::new();
            self.send_buf.clear();
            if spec.send_to.is_some() {
                let (lo, hi) = spec.slab;
                for i in range.0..range.1 {
                    let c = atoms.x[i][spec.dim];
                    if c >= lo && c <= hi {
                        send.push(i as u32);
                        pack_atom(atoms, i, &spec.shift, &mut self.send_buf);
                    }
                }
            }
            self.transport.sendrecv(
                &self.send_buf,
                spec.send_to,
                &mut self.recv_buf,
                spec.recv_from,
            );
            let recv_first = atoms.len();
            let mut r = Reader::new(&self.recv_buf);
            while !r.done() {
                unpack_atom(atoms, &mut r);
            }
            self.swaps.push(Swap {
                spec,
                send,
                recv_first,
                recv_count: atoms.len() - recv_first,
            });
        }
        // Whole atom records, far larger than what `forward` sends: freed
        // rather than kept through the neighbour build and the force passes
        // (docs/performance.md, "Granular pair style").
        self.send_buf = Vec::new();
        self.recv_buf = Vec::new();
        Ok(())
    }

    fn forward(&mut self, atoms: &mut Atoms, fields: Fields) {
        if fields.is_empty() {
            return;
        }
        for swap in &self.swaps {
            self.send_buf.clear();
            for &i in &swap.send {
                pack_fields(
                    atoms,
                    i as usize,
                    fields,
                    &swap.spec.shift,
                    &mut self.send_buf,
                );
            }
            self.transport.sendrecv(
                &self.send_buf,
                swap.spec.send_to,
                &mut self.recv_buf,
                swap.spec.recv_from,
            );
            let mut r = Reader::new(&self.recv_buf);
            for j in swap.recv_first..swap.recv_first + swap.recv_count {
                unpack_fields(atoms, j, fields, &mut r);
            }
        }
    }

    fn allreduce(&self, x: f64, op: ReduceOp) -> f64 {
        let mut v = [x];
        self.transport.allreduce(&mut v, op);
        v[0]
    }

    fn allreduce_slice(&self, xs: &mut [f64], op: ReduceOp) {
        self.transport.allreduce(xs, op);
    }
}
