//! `compute ID GROUP sph/rho/atom`: the SPH density of each atom of the
//! group (a per-atom vector, 0 outside the group), LAMMPS
//! `compute sph/rho/atom`. For granular SPH this is the Shepard-filtered
//! density of Eq. 14.

use super::registry::{ComputeArgs, ComputeStyleEntry, FIRST};
use crate::input::diagnostics::Result;
use crate::run::{Compute, ComputeInfo, Evaluator};

/// The registry entry.
pub const ENTRY: ComputeStyleEntry = ComputeStyleEntry {
    name: "sph/rho/atom",
    usage: "compute ID GROUP sph/rho/atom",
    summary: "per-atom SPH density",
    create,
};

fn create(ca: &ComputeArgs) -> Result<Box<dyn Compute>> {
    ca.args.count(FIRST, FIRST)?;
    Ok(Box::new(SphRhoAtom {
        id: ca.id.clone(),
        group: ca.group.clone(),
        groupbit: ca.groupbit,
    }))
}

/// The compute.
#[derive(Clone, Debug)]
pub struct SphRhoAtom {
    id: String,
    group: String,
    groupbit: u32,
}

impl Compute for SphRhoAtom {
    fn id(&self) -> &str {
        &self.id
    }

    fn style(&self) -> &'static str {
        "sph/rho/atom"
    }

    fn group(&self) -> &str {
        &self.group
    }

    fn info(&self) -> ComputeInfo {
        ComputeInfo {
            per_atom: Some(0),
            ..ComputeInfo::default()
        }
    }

    fn per_atom(
        &self,
        ev: &mut dyn Evaluator,
        column: Option<usize>,
    ) -> std::result::Result<Vec<f64>, String> {
        if column.is_some() {
            return Err(format!(
                "c_{}[i]: compute sph/rho/atom has one value per atom, not columns",
                self.id
            ));
        }
        let a = &ev.system().atoms;
        Ok((0..a.nlocal)
            .map(|i| {
                if a.mask[i] & self.groupbit != 0 {
                    a.rho[i]
                } else {
                    0.0
                }
            })
            .collect())
    }
}
