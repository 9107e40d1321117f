//! `fix ID GROUP sph/wall REGION [vel VX VY VZ]`: the atoms of GROUP are
//! wall particles on the surface of region REGION (paper section 3.4).
//!
//! The region is the body of the wall: wall particles lie inside it and
//! interior particles outside. Each step, before the pair passes, the fix
//! stores for each of its local atoms
//! - `wall`: the index of the surface (registered at the start of the run);
//! - `wall_dist`: `d_b`, its distance to the region surface
//!   (`Region::surface_distance`; negative if the atom is outside the
//!   region, which Eq. 18 treats as 0);
//! - `wall_vel`: `v_w` of Eq. 18, the `vel` vector if given, else the wall
//!   particle's own velocity (zero at rest, the prescribed velocity when a
//!   `fix move` moves the wall, e.g. a gate lifted at 2 m/s).
//!
//! These fields are forwarded to halo atoms. The pair style computes `d_a`
//! of an interior atom from the same region, so a region moved by
//! `fix move ... region REGION` moves the surface too.

use super::registry::{FixArgs, FixStyleEntry, FIRST};
use crate::comm::Fields;
use crate::input::diagnostics::Result;
use crate::run::{Fix, FixContext, Hooks, RunError};
use crate::system::atoms::Atoms;
use nalgebra::Vector3;
use rayon::prelude::*;

/// The registry entry.
pub const ENTRY: FixStyleEntry = FixStyleEntry {
    name: "sph/wall",
    usage: "fix ID GROUP sph/wall REGION [vel VX VY VZ]",
    summary: "wall particles on the surface of a region, with the wall velocity of Eq. 18",
    create,
};

fn create(fa: &FixArgs) -> Result<Box<dyn Fix>> {
    let a = fa.args;
    a.count(FIRST + 1, FIRST + 5)?;
    let region = a.str(FIRST, "a region ID")?.to_string();
    if !fa.system.regions.contains_key(&region) {
        return Err(a
            .error_at(FIRST, format!("region '{region}' does not exist"))
            .hint("define it with the region command first"));
    }
    let mut vel = None;
    if a.len() > FIRST + 1 {
        a.choice(FIRST + 1, "sph/wall keyword", &["vel"])?;
        a.count(FIRST + 5, FIRST + 5)?;
        vel = Some(Vector3::new(
            a.f64(FIRST + 2, "VX")?,
            a.f64(FIRST + 3, "VY")?,
            a.f64(FIRST + 4, "VZ")?,
        ));
    }
    Ok(Box::new(SphWall {
        id: fa.id.clone(),
        groupbit: fa.groupbit,
        region,
        vel,
        index: 0,
    }))
}

/// The fix.
#[derive(Clone, Debug)]
pub struct SphWall {
    id: String,
    groupbit: u32,
    region: String,
    vel: Option<Vector3<f64>>,
    index: u32,
}

impl SphWall {
    /// Wall particles of `groupbit` on the surface of `region`, with a fixed
    /// surface velocity `vel` (else their own velocity).
    pub fn new(id: &str, groupbit: u32, region: &str, vel: Option<Vector3<f64>>) -> Self {
        Self {
            id: id.to_string(),
            groupbit,
            region: region.to_string(),
            vel,
            index: 0,
        }
    }
}

impl Fix for SphWall {
    fn id(&self) -> &str {
        &self.id
    }

    fn style(&self) -> &'static str {
        "sph/wall"
    }

    fn groupbit(&self) -> u32 {
        self.groupbit
    }

    fn hooks(&self) -> Hooks {
        Hooks::PRE_FORCE
    }

    /// Writes the wall fields (`wall`, `wall_dist`, `wall_vel`) only.
    fn moves_atoms(&self) -> bool {
        false
    }

    /// Reads positions and velocities, not forces.
    fn forces_read(&self) -> u32 {
        0
    }

    fn init(&mut self, ctx: &mut FixContext) -> std::result::Result<(), RunError> {
        if !ctx.system.regions.contains_key(&self.region) {
            return Err(RunError::Setup(format!(
                "fix {} sph/wall: region '{}' does not exist",
                self.id, self.region
            )));
        }
        self.index = ctx.walls.register(&self.region, &self.id);
        let (bit, index) = (self.groupbit, self.index);
        let Atoms {
            nlocal, wall, mask, ..
        } = &mut ctx.system.atoms;
        for (w, mk) in wall[..*nlocal].iter_mut().zip(&mask[..*nlocal]) {
            if mk & bit != 0 {
                *w = index;
            }
        }
        Ok(())
    }

    fn pre_force(&mut self, ctx: &mut FixContext) {
        let Some(region) = ctx.system.regions.get(&self.region) else {
            return;
        };
        let region = region.as_ref();
        let (bit, index, vel) = (self.groupbit, self.index, self.vel);
        let Atoms {
            nlocal,
            x,
            v,
            wall,
            wall_dist,
            wall_vel,
            mask,
            ..
        } = &mut ctx.system.atoms;
        let n = *nlocal;
        wall[..n]
            .par_iter_mut()
            .zip(wall_dist[..n].par_iter_mut())
            .zip(wall_vel[..n].par_iter_mut())
            .zip(x[..n].par_iter().zip(v[..n].par_iter()))
            .zip(mask[..n].par_iter())
            .for_each(|((((w, d), vw), (x, v)), mk)| {
                if mk & bit != 0 {
                    *w = index;
                    *d = match region.surface_distance(x) {
                        Some((dist, _)) if region.contains(x) => dist,
                        Some((dist, _)) => -dist,
                        None => 0.0,
                    };
                    *vw = vel.unwrap_or(*v);
                }
            });
    }

    fn forward_fields(&self) -> Fields {
        Fields::WALL
    }
}
