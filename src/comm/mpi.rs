//! The MPI transport (feature `mpi`): [`StagedComm`] over MPI point-to-point
//! messages on a Cartesian communicator, so that [`MpiComm`] runs exactly the
//! halo algorithm of the serial communicator with other ranks as neighbours.
//!
//! - Ranks of the Cartesian communicator are numbered as
//!   [`super::Decomposition`] numbers them (x fastest): its dimensions are
//!   given to MPI in the order z, y, x, without reordering.
//! - `sendrecv` posts a non-blocking send and a matched-probe receive of a
//!   message of any length (one message per swap).
//! - Reductions gather every rank's values and combine them in rank order on
//!   every rank: the result has the same bits everywhere and, for a given
//!   number of ranks, from run to run (`MPI_Allreduce` promises neither).
//!
//! MPI is initialised with `MPI_THREAD_SERIALIZED`: the interpreter makes
//! every MPI call, one at a time, from whichever thread runs the command
//! (a run executes on a worker of the thread pool).

use super::staged::{StagedComm, Transport};
use super::{ReduceOp, Timeout};
use mpi::datatype::PartitionMut;
use mpi::environment::Universe;
use mpi::point_to_point::{Destination, Source};
use mpi::topology::{CartesianCommunicator, Communicator, SimpleCommunicator};
use mpi::traits::*;
use mpi::Count;

/// Message tag of every halo and migration message (messages between two
/// ranks are not overtaken, so one tag keeps the swaps in order).
const TAG: i32 = 17;

/// The transport over MPI.
pub struct MpiTransport {
    world: SimpleCommunicator,
    /// A duplicate of the world for the agreement on command outcomes
    /// (`agree_statuses`): its collectives cannot match those of commands.
    control: SimpleCommunicator,
    cart: Option<CartesianCommunicator>,
    rank: usize,
    size: usize,
}

// SAFETY: MPI is initialised with MPI_THREAD_SERIALIZED (see
// `init_from_launcher`) and the interpreter issues MPI calls from one thread
// at a time (commands run one after another; parallel particle loops never
// communicate), which is what that level permits. The handles themselves are
// plain integers or pointers owned by the MPI library.
unsafe impl Send for MpiTransport {}
// SAFETY: as above; shared references are only used by the thread that runs
// the current command.
unsafe impl Sync for MpiTransport {}

impl std::fmt::Debug for MpiTransport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "MpiTransport(rank {} of {})", self.rank, self.size)
    }
}

impl MpiTransport {
    /// The transport of this process in `MPI_COMM_WORLD`.
    pub fn world() -> Self {
        let world = SimpleCommunicator::world();
        let (rank, size) = (world.rank() as usize, world.size() as usize);
        MpiTransport {
            control: world.duplicate(),
            world,
            cart: None,
            rank,
            size,
        }
    }

    fn comm(&self) -> &dyn CommunicatorAll {
        match &self.cart {
            Some(c) => c,
            None => &self.world,
        }
    }
}

/// The communicator operations the transport uses, object-safe over both
/// the world and the Cartesian communicator.
trait CommunicatorAll {
    fn sendrecv(&self, send: &[f64], to: Option<usize>, recv: &mut Vec<f64>, from: Option<usize>);
    fn gather_counts(&self, n: Count, out: &mut [Count]);
    fn gather_values(&self, local: &[f64], counts: &[Count], out: &mut [f64]);
}

impl<C: Communicator> CommunicatorAll for C {
    fn sendrecv(&self, send: &[f64], to: Option<usize>, recv: &mut Vec<f64>, from: Option<usize>) {
        mpi::request::scope(|scope| {
            let request = to.map(|t| {
                self.process_at_rank(t as i32)
                    .immediate_send_with_tag(scope, send, TAG)
            });
            if let Some(f) = from {
                let (v, _) = self
                    .process_at_rank(f as i32)
                    .receive_vec_with_tag::<f64>(TAG);
                *recv = v;
            }
            if let Some(r) = request {
                r.wait();
            }
        });
    }

    fn gather_counts(&self, n: Count, out: &mut [Count]) {
        self.all_gather_into(&n, out);
    }

    fn gather_values(&self, local: &[f64], counts: &[Count], out: &mut [f64]) {
        let displs: Vec<Count> = counts
            .iter()
            .scan(0, |acc, &c| {
                let d = *acc;
                *acc += c;
                Some(d)
            })
            .collect();
        let mut partition = PartitionMut::new(out, counts, &displs[..]);
        self.all_gather_varcount_into(local, &mut partition);
    }
}

impl Transport for MpiTransport {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.size
    }

    fn sendrecv(&self, send: &[f64], to: Option<usize>, recv: &mut Vec<f64>, from: Option<usize>) {
        recv.clear();
        if to == Some(self.rank) && from == Some(self.rank) {
            recv.extend_from_slice(send);
            return;
        }
        self.comm().sendrecv(send, to, recv, from);
    }

    fn allreduce(&self, xs: &mut [f64], op: ReduceOp) {
        let n = xs.len();
        let all = self.allgather(xs);
        for (k, x) in xs.iter_mut().enumerate() {
            *x = (1..self.size).fold(all[k], |acc, r| op.apply(acc, all[r * n + k]));
        }
    }

    fn allgather(&self, local: &[f64]) -> Vec<f64> {
        let mut counts = vec![0 as Count; self.size];
        self.comm().gather_counts(local.len() as Count, &mut counts);
        let total: usize = counts.iter().map(|&c| c as usize).sum();
        let mut out = vec![0.0; total];
        self.comm().gather_values(local, &counts, &mut out);
        out
    }

    fn set_topology(&mut self, grid: [usize; 3], periodic: [bool; 3]) {
        let dims = [grid[2] as Count, grid[1] as Count, grid[0] as Count];
        let periods = [periodic[2], periodic[1], periodic[0]];
        self.cart = self
            .world
            .create_cartesian_communicator(&dims, &periods, false);
    }

    fn abort(&self, status: i32) -> ! {
        self.world.abort(status)
    }

    fn agree_statuses(&self, status: f64, timeout: Option<Timeout>) -> Vec<f64> {
        let mut all = vec![0.0; self.size];
        let Some(timeout) = timeout else {
            self.control.all_gather_into(&status, &mut all[..]);
            return all;
        };
        let started = std::time::Instant::now();
        mpi::request::scope(|scope| {
            let mut request = self
                .control
                .immediate_all_gather_into(scope, &status, &mut all[..]);
            loop {
                match request.test() {
                    Ok(_) => return,
                    Err(pending) if started.elapsed() < timeout.limit => request = pending,
                    Err(_) => {
                        // The others are stuck in a collective of the
                        // command: end the job here (the request dies
                        // with the process).
                        (timeout.report)();
                        self.world.abort(1)
                    }
                }
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        });
        all
    }
}

/// The MPI communicator: the staged algorithm over [`MpiTransport`].
pub type MpiComm = StagedComm<MpiTransport>;

impl MpiComm {
    /// The communicator of `MPI_COMM_WORLD`; `grid` as in
    /// [`StagedComm::with_transport`].
    pub fn world(grid: [Option<usize>; 3]) -> Self {
        StagedComm::with_transport(MpiTransport::world(), grid)
    }
}

/// Ranks of this job on this node (Open MPI and MPICH announce it), for
/// the default thread count.
pub fn local_ranks() -> Option<usize> {
    [
        "OMPI_COMM_WORLD_LOCAL_SIZE",
        "MPI_LOCALNRANKS",
        "PMI_LOCAL_SIZE",
    ]
    .iter()
    .find_map(|&name| std::env::var(name).ok()?.trim().parse().ok())
}

/// MPI once per process, when a launcher started it; `Ok(None)` when no
/// launcher did (a plain `talus` runs without MPI). An `Err` explains a
/// mismatch between the launcher and the MPI library: the launcher
/// announced N ranks, but `MPI_COMM_WORLD` has another size (typically the
/// `mpirun` of another MPI implementation, which starts N separate
/// single-rank jobs).
pub fn init_from_launcher() -> Result<Option<Universe>, String> {
    let Some((variable, announced)) = super::launcher_size() else {
        return Ok(None);
    };
    let Some((universe, _)) = mpi::initialize_with_threading(mpi::Threading::Serialized) else {
        return Err("MPI was already initialised".into());
    };
    let size = universe.world().size() as usize;
    if size != announced {
        return Err(format!(
            "the launcher announced {announced} ranks ({variable}={announced}) but \
             MPI_COMM_WORLD has {size}: this mpirun belongs to another MPI library than the \
             one talus was built with, and started {announced} separate {size}-rank jobs; \
             use the mpirun of Open MPI (the library talus links), e.g. /usr/bin/mpirun.openmpi"
        ));
    }
    Ok(Some(universe))
}
