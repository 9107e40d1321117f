//! `compute ID GROUP stress/atom TEMP-ID [KEYWORDS] [volume yes|no]`: the
//! granular stress of each atom of the group (a per-atom array of 6
//! columns `xx yy zz xy xz yz`, 0 outside the group).
//!
//! As LAMMPS `compute stress/atom`, the values are a stress times a volume
//! (pressure * volume units), with the sign such that the pressure of a
//! region is `-(c[1] + c[2] + c[3]) / (3 V)`: here `sigma_a V_a`, the Cauchy
//! stress of Eq. 2 times the particle volume `V_a = m_a / rho_a`.
//! `volume no` (a talus keyword) gives `sigma_a` itself, in pressure units,
//! which is what a stress profile wants. TEMP-ID (or NULL) and the LAMMPS
//! keywords `ke pair bond angle dihedral improper kspace fix virial` are
//! accepted and ignored: granular SPH has one stress, not a virial sum.

use super::registry::{ComputeArgs, ComputeStyleEntry, FIRST};
use crate::input::diagnostics::Result;
use crate::run::{Compute, ComputeInfo, Evaluator};

/// The registry entry.
pub const ENTRY: ComputeStyleEntry = ComputeStyleEntry {
    name: "stress/atom",
    usage: "compute ID GROUP stress/atom TEMP-ID|NULL [ke pair bond angle dihedral improper kspace fix virial] [volume yes|no]",
    summary: "per-atom granular stress times volume (6 columns xx yy zz xy xz yz)",
    create,
};

const IGNORED: [&str; 9] = [
    "ke", "pair", "bond", "angle", "dihedral", "improper", "kspace", "fix", "virial",
];

fn create(ca: &ComputeArgs) -> Result<Box<dyn Compute>> {
    let a = ca.args;
    a.count(FIRST + 1, usize::MAX)?;
    let mut volume = true;
    let mut i = FIRST + 1;
    while i < a.len() {
        let w = a.str(i, "a keyword")?;
        if w == "volume" {
            volume = a.yes_no(i + 1, "yes or no")?;
            i += 2;
            continue;
        }
        if !IGNORED.contains(&w) {
            return Err(a
                .error_at(i, format!("unknown compute stress/atom keyword '{w}'"))
                .expected(format!("one of {} volume", IGNORED.join(" "))));
        }
        i += 1;
    }
    Ok(Box::new(StressAtom {
        id: ca.id.clone(),
        group: ca.group.clone(),
        groupbit: ca.groupbit,
        volume,
    }))
}

/// The compute.
#[derive(Clone, Debug)]
pub struct StressAtom {
    id: String,
    group: String,
    groupbit: u32,
    volume: bool,
}

/// Tensor indices of the columns `xx yy zz xy xz yz`.
pub const COLUMNS: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];

impl Compute for StressAtom {
    fn id(&self) -> &str {
        &self.id
    }

    fn style(&self) -> &'static str {
        "stress/atom"
    }

    fn group(&self) -> &str {
        &self.group
    }

    fn info(&self) -> ComputeInfo {
        ComputeInfo {
            per_atom: Some(6),
            ..ComputeInfo::default()
        }
    }

    fn reads_forces(&self) -> bool {
        false
    }

    fn per_atom(
        &self,
        ev: &mut dyn Evaluator,
        column: Option<usize>,
    ) -> std::result::Result<Vec<f64>, String> {
        let c = column.ok_or_else(|| {
            format!(
                "c_{} has 6 columns (xx yy zz xy xz yz): use c_{}[1] ... c_{}[6]",
                self.id, self.id, self.id
            )
        })?;
        let (r, s) = *COLUMNS
            .get(c - 1)
            .ok_or_else(|| format!("c_{}[{c}]: compute stress/atom has 6 columns", self.id))?;
        let a = &ev.system().atoms;
        Ok((0..a.nlocal)
            .map(|i| {
                if a.mask[i] & self.groupbit == 0 {
                    return 0.0;
                }
                let v = if !self.volume {
                    1.0
                } else if a.rho[i] > 0.0 {
                    a.mass[i] / a.rho[i]
                } else {
                    0.0
                };
                a.stress[i][(r, s)] * v
            })
            .collect())
    }
}
