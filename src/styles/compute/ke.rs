//! `compute ID GROUP ke`: the kinetic energy `sum 1/2 m v^2` of the group
//! (a global scalar, extensive), LAMMPS `compute ke`.

use super::registry::{ComputeArgs, ComputeStyleEntry, FIRST};
use crate::input::diagnostics::Result;
use crate::run::thermo::{deterministic_sum, mvv2e};
use crate::run::{Compute, ComputeInfo, Evaluator};

/// The registry entry.
pub const ENTRY: ComputeStyleEntry = ComputeStyleEntry {
    name: "ke",
    usage: "compute ID GROUP ke",
    summary: "kinetic energy of the group (global scalar)",
    create,
};

fn create(ca: &ComputeArgs) -> Result<Box<dyn Compute>> {
    ca.args.count(FIRST, FIRST)?;
    Ok(Box::new(Ke {
        id: ca.id.clone(),
        group: ca.group.clone(),
        groupbit: ca.groupbit,
    }))
}

/// The compute.
#[derive(Clone, Debug)]
pub struct Ke {
    id: String,
    group: String,
    groupbit: u32,
}

impl Compute for Ke {
    fn id(&self) -> &str {
        &self.id
    }

    fn style(&self) -> &'static str {
        "ke"
    }

    fn group(&self) -> &str {
        &self.group
    }

    fn info(&self) -> ComputeInfo {
        ComputeInfo {
            scalar: true,
            extensive: true,
            ..ComputeInfo::default()
        }
    }

    fn reads_forces(&self) -> bool {
        false
    }

    fn scalar(&self, ev: &mut dyn Evaluator) -> std::result::Result<f64, String> {
        let sys = ev.system();
        let a = &sys.atoms;
        let bit = self.groupbit;
        let local = deterministic_sum(a.nlocal, |i| {
            if a.mask[i] & bit != 0 {
                0.5 * a.mass[i] * a.v[i].norm_squared()
            } else {
                0.0
            }
        });
        Ok(ev.comm().allreduce_sum(local) * mvv2e(sys.units))
    }
}
