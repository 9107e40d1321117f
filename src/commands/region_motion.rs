//! Dynamic regions: the variables of the `region` keywords `move` and
//! `rotate`. They are evaluated when the region is defined and again before
//! the set-up and every step of a run (LAMMPS evaluates them each
//! timestep), with the clock of the step about to be taken, so that a
//! region follows its variables in time.

use crate::input::diagnostics::{Diagnostic, Result};
use crate::input::evaluate;
use crate::input::source::Location;
use crate::simulation::Simulation;
use crate::system::region::Motion;
use nalgebra::Vector3;

/// The `rotate` keyword of a region: angle variable, where it was written,
/// the point P (already in box units) and the axis.
#[derive(Clone, Debug)]
pub struct Rotation {
    /// The equal-style variable giving the angle in radians.
    pub variable: String,
    /// Where the variable was named in the script.
    pub at: Location,
    /// The point the axis goes through.
    pub point: Vector3<f64>,
    /// The axis direction (not zero).
    pub axis: Vector3<f64>,
}

/// The variables that move one region.
#[derive(Clone, Debug, Default)]
pub struct RegionMotion {
    /// `move`: per component, the equal-style variable of the displacement
    /// and where it was named; `None` for `NULL`.
    pub moves: [Option<(String, Location)>; 3],
    /// `rotate`.
    pub rotation: Option<Rotation>,
}

impl RegionMotion {
    /// The motion for the current values of the variables: the rotation
    /// first, about the axis through P, then the displacement (LAMMPS
    /// applies `move` to P, which is the same).
    pub fn evaluate(&self, sim: &mut Simulation) -> Result<Motion> {
        let mut displacement = Vector3::zeros();
        for (d, var) in self.moves.iter().enumerate() {
            if let Some((name, at)) = var {
                displacement[d] = evaluate::variable_number(sim, name, at.clone())?;
            }
        }
        let motion = Motion::new(displacement);
        match &self.rotation {
            None => Ok(motion),
            Some(r) => {
                let angle = evaluate::variable_number(sim, &r.variable, r.at.clone())?;
                motion
                    .with_rotation(angle, r.point, r.axis)
                    .map_err(|m| Diagnostic::at(r.at.clone(), m))
            }
        }
    }
}

/// Puts every dynamic region where its variables say it is now, in the
/// order of the region IDs.
pub fn update_regions(sim: &mut Simulation) -> Result<()> {
    if sim.region_motions.is_empty() {
        return Ok(());
    }
    let motions = std::mem::take(&mut sim.region_motions);
    let mut result = Ok(());
    for (id, spec) in &motions {
        match spec.evaluate(sim) {
            Ok(m) => {
                if let Some(region) = sim.system.regions.get_mut(id) {
                    region.set_motion(m);
                }
            }
            Err(e) => {
                result = Err(e);
                break;
            }
        }
    }
    sim.region_motions = motions;
    result
}
