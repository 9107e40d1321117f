//! `fix ID GROUP balance Nfreq thresh shift dimstr Niter stopthresh`
//! (LAMMPS `fix balance`, shift style): rebalances the sub-boxes at the set-up
//! of each run and then at the first reneighbouring at least `Nfreq` steps
//! after the last rebalance (`Nfreq` 0: only at the set-up), when the
//! imbalance factor exceeds `thresh`. Rebalancing only at reneighbourings
//! keeps the particle state bitwise what it would be without the fix.

use super::registry::{FixArgs, FixStyleEntry, FIRST};
use crate::commands::parallel::shift_arguments;
use crate::input::diagnostics::Result;
use crate::run::{Fix, Hooks};

/// The registry entry.
pub const ENTRY: FixStyleEntry = FixStyleEntry {
    name: "balance",
    usage: "fix ID GROUP balance NFREQ THRESH shift DIMSTR NITER STOPTHRESH",
    summary: "rebalance the MPI sub-boxes now and then during runs (shift style)",
    create,
};

fn create(fa: &FixArgs) -> Result<Box<dyn Fix>> {
    let args = fa.args;
    args.count(FIRST + 6, FIRST + 6)?;
    let nfreq = args.int(FIRST, "the rebalance interval in steps")?;
    if nfreq < 0 {
        return Err(args
            .error_at(FIRST, format!("Nfreq must be >= 0, got {nfreq}"))
            .expected("a step count >= 0"));
    }
    let thresh = args.f64(FIRST + 1, "the imbalance threshold")?;
    if thresh < 1.0 {
        return Err(args
            .error_at(
                FIRST + 1,
                format!("thresh must be at least 1.0, got {thresh}"),
            )
            .expected("a ratio of max to average atoms per rank >= 1.0"));
    }
    args.choice(FIRST + 2, "balance style", &["shift"])?;
    let dims = shift_arguments(args, FIRST + 3, fa.system.dimension)?;
    Ok(Box::new(FixBalance {
        id: fa.id.clone(),
        groupbit: fa.groupbit,
        nfreq: nfreq as u64,
        thresh,
        dims,
        next: 0,
    }))
}

/// The fix.
#[derive(Clone, Debug)]
pub struct FixBalance {
    id: String,
    groupbit: u32,
    nfreq: u64,
    thresh: f64,
    dims: Vec<usize>,
    next: u64,
}

impl Fix for FixBalance {
    fn id(&self) -> &str {
        &self.id
    }

    fn style(&self) -> &'static str {
        "balance"
    }

    fn groupbit(&self) -> u32 {
        self.groupbit
    }

    fn hooks(&self) -> Hooks {
        Hooks::NONE
    }

    /// Reads no forces.
    fn forces_read(&self) -> u32 {
        0
    }

    fn balance_dims(&mut self, step: u64, setup: bool) -> Option<(Vec<usize>, f64)> {
        let due = setup || (self.nfreq > 0 && step >= self.next);
        if !due {
            return None;
        }
        self.next = step + self.nfreq;
        Some((self.dims.clone(), self.thresh))
    }
}
