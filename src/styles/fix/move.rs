//! `fix ID GROUP move STYLE ARGS [region REGION] [start T]`: prescribed
//! motion of the group's atoms (LAMMPS `fix move`), and optionally of a
//! region, so that a wall (its particles and its `fix sph/wall` surface)
//! moves as one; e.g. the gate of the paper's Example 3, lifted at 2 m/s:
//! `fix lift gate move linear 0 0 2 region gate`.
//!
//! - `linear VX VY VZ`: displacement `v (t - t0)`, velocity `v`;
//! - `wiggle AX AY AZ PERIOD`: displacement `A sin(w (t - t0))`, velocity
//!   `A w cos(w (t - t0))`, `w = 2 pi / PERIOD`.
//!
//! `t0` is the time given by `start` (default: the time when the fix is
//! defined); before it the prescribed components stay at rest. A `NULL`
//! component is not prescribed: it is integrated by velocity Verlet with
//! the atom's force, as LAMMPS does. Positions follow from the positions
//! the atoms had when the fix was defined (unwrapped with their image
//! flags), so no error accumulates. The atoms and velocities are set in
//! `post_integrate`, for the end-of-step time `t + dt`; atoms moved by this
//! fix should not also be in the group of an integrator fix.

use super::registry::{FixArgs, FixStyleEntry, FIRST};
use crate::input::diagnostics::Result;
use crate::run::{Fix, FixContext, FixState, Hooks, RunError};
use crate::system::atoms::Atoms;
use crate::system::System;
use nalgebra::Vector3;
use rayon::prelude::*;
use std::collections::HashMap;

/// The registry entry.
pub const ENTRY: FixStyleEntry = FixStyleEntry {
    name: "move",
    usage: "fix ID GROUP move linear VX VY VZ | wiggle AX AY AZ PERIOD [region REGION] [start T]",
    summary: "prescribed motion of atoms (and of a region), NULL components integrated",
    create,
};

/// The motion pattern.
#[derive(Clone, Debug, PartialEq)]
pub enum Pattern {
    /// Constant velocity (`None`: not prescribed).
    Linear([Option<f64>; 3]),
    /// Sinusoidal displacement of amplitude `amplitude` and period `period`.
    Wiggle {
        /// Amplitudes (`None`: not prescribed).
        amplitude: [Option<f64>; 3],
        /// Period.
        period: f64,
    },
}

impl Pattern {
    fn prescribed(&self) -> [bool; 3] {
        let c = match self {
            Pattern::Linear(c) => c,
            Pattern::Wiggle { amplitude, .. } => amplitude,
        };
        [c[0].is_some(), c[1].is_some(), c[2].is_some()]
    }

    /// Displacement and velocity at time `s` after the start (zero before);
    /// non-prescribed components are zero.
    pub fn at(&self, s: f64) -> (Vector3<f64>, Vector3<f64>) {
        if s <= 0.0 {
            return (Vector3::zeros(), Vector3::zeros());
        }
        match self {
            Pattern::Linear(v) => {
                let v = Vector3::from_fn(|d, _| v[d].unwrap_or(0.0));
                (v * s, v)
            }
            Pattern::Wiggle { amplitude, period } => {
                let w = 2.0 * std::f64::consts::PI / period;
                let a = Vector3::from_fn(|d, _| amplitude[d].unwrap_or(0.0));
                (a * (w * s).sin(), a * (w * (w * s).cos()))
            }
        }
    }
}

fn create(fa: &FixArgs) -> Result<Box<dyn Fix>> {
    let a = fa.args;
    a.count(FIRST + 4, usize::MAX)?;
    let style = a.choice(FIRST, "move style", &["linear", "wiggle"])?;
    let comp = |i: usize, what: &str| -> Result<Option<f64>> {
        if a.str(i, what)? == "NULL" {
            Ok(None)
        } else {
            a.f64(i, &format!("{what} (a number or NULL)")).map(Some)
        }
    };
    let (pattern, mut i) = if style == 0 {
        (
            Pattern::Linear([
                comp(FIRST + 1, "VX")?,
                comp(FIRST + 2, "VY")?,
                comp(FIRST + 3, "VZ")?,
            ]),
            FIRST + 4,
        )
    } else {
        let amplitude = [
            comp(FIRST + 1, "AX")?,
            comp(FIRST + 2, "AY")?,
            comp(FIRST + 3, "AZ")?,
        ];
        let period = a.f64(FIRST + 4, "the period")?;
        if period <= 0.0 {
            return Err(a.error_at(FIRST + 4, "the period must be > 0"));
        }
        (Pattern::Wiggle { amplitude, period }, FIRST + 5)
    };
    let mut region = None;
    let mut start = fa.system.time;
    while i < a.len() {
        match a.choice(i, "move keyword", &["region", "start"])? {
            0 => {
                let id = a.str(i + 1, "a region ID")?;
                if !fa.system.regions.contains_key(id) {
                    return Err(a.error_at(i + 1, format!("region '{id}' does not exist")));
                }
                region = Some(id.to_string());
            }
            _ => start = a.f64(i + 1, "the start time")?,
        }
        i += 2;
    }
    Ok(Box::new(Move::new(
        &fa.id,
        fa.groupbit,
        pattern,
        region,
        start,
        fa.system,
    )))
}

/// The fix.
#[derive(Clone, Debug)]
pub struct Move {
    id: String,
    groupbit: u32,
    pattern: Pattern,
    region: Option<String>,
    region_base: Vector3<f64>,
    start: f64,
    /// Unwrapped position of each atom at zero displacement, by tag.
    origin: HashMap<i64, Vector3<f64>>,
}

impl Move {
    /// Moves the atoms of `groupbit` (and `region`) with `pattern` from time
    /// `start`; origins are the positions in `system` now.
    pub fn new(
        id: &str,
        groupbit: u32,
        pattern: Pattern,
        region: Option<String>,
        start: f64,
        system: &System,
    ) -> Self {
        let region_base = region
            .as_ref()
            .and_then(|r| system.regions.get(r))
            .map_or_else(Vector3::zeros, |r| r.motion().displacement());
        let mut m = Move {
            id: id.to_string(),
            groupbit,
            pattern,
            region,
            region_base,
            start,
            origin: HashMap::new(),
        };
        m.capture(system);
        m
    }

    /// Records origins of group atoms that have none yet, so that they
    /// continue from where they are at the current time.
    fn capture(&mut self, system: &System) {
        let (disp, _) = self.pattern.at(system.time - self.start);
        let a = &system.atoms;
        for i in 0..a.nlocal {
            if a.mask[i] & self.groupbit != 0 {
                let x = match &system.domain {
                    Some(d) => d.unwrap(&a.x[i], &a.image[i]),
                    None => a.x[i],
                };
                self.origin.entry(a.tag[i]).or_insert(x - disp);
            }
        }
    }
}

impl Fix for Move {
    fn id(&self) -> &str {
        &self.id
    }

    fn style(&self) -> &'static str {
        "move"
    }

    fn groupbit(&self) -> u32 {
        self.groupbit
    }

    fn hooks(&self) -> Hooks {
        Hooks::POST_INTEGRATE | Hooks::FINAL_INTEGRATE
    }

    fn init(&mut self, ctx: &mut FixContext) -> std::result::Result<(), RunError> {
        if let Some(r) = &self.region {
            if !ctx.system.regions.contains_key(r) {
                return Err(RunError::Setup(format!(
                    "fix {} move: region '{r}' does not exist",
                    self.id
                )));
            }
        }
        self.capture(ctx.system);
        Ok(())
    }

    /// The start time, the region's base displacement and the origin of
    /// every atom (by tag, in tag order). With several ranks each rank
    /// holds the origins of its own atoms; they are gathered here.
    fn write_state(&self) -> Option<FixState> {
        let mut s = FixState::default();
        s.push_f64(self.start);
        self.region_base.iter().for_each(|&c| s.push_f64(c));
        let mut tags: Vec<i64> = self.origin.keys().copied().collect();
        tags.sort_unstable();
        s.push_usize(tags.len());
        for t in tags {
            s.push_i64(t);
            self.origin[&t].iter().for_each(|&c| s.push_f64(c));
        }
        Some(s)
    }

    fn read_state(
        &mut self,
        state: &FixState,
        system: &mut System,
    ) -> std::result::Result<(), String> {
        let mut r = state.reader();
        let start = r.f64()?;
        let base = Vector3::new(r.f64()?, r.f64()?, r.f64()?);
        let n = r.usize()?;
        let mut origin = HashMap::with_capacity(n);
        for _ in 0..n {
            let t = r.i64()?;
            origin.insert(t, Vector3::new(r.f64()?, r.f64()?, r.f64()?));
        }
        r.finish()?;
        (self.start, self.region_base, self.origin) = (start, base, origin);
        // The region, defined again at rest, goes where the motion had put
        // it, as the last step of the run that wrote the file did.
        let (disp, _) = self.pattern.at(system.time - self.start);
        if let Some(r) = self.region.as_ref().and_then(|r| system.regions.get_mut(r)) {
            r.set_displacement(self.region_base + disp);
        }
        Ok(())
    }

    fn post_integrate(&mut self, ctx: &mut FixContext) {
        let system = &mut *ctx.system;
        let dt = system.dt;
        let (disp, vel) = self.pattern.at(system.time + dt - self.start);
        let fixed = self.pattern.prescribed();
        if let Some(r) = self.region.as_ref().and_then(|r| system.regions.get_mut(r)) {
            r.set_displacement(self.region_base + disp);
        }
        let (lengths, periodic) = match &system.domain {
            Some(d) => (d.lengths(), d.periodicity()),
            None => (Vector3::zeros(), [false; 3]),
        };
        let bit = self.groupbit;
        let origin = &self.origin;
        let Atoms {
            nlocal,
            tag,
            x,
            v,
            vest,
            f,
            mass,
            image,
            mask,
            ..
        } = &mut system.atoms;
        let n = *nlocal;
        x[..n]
            .par_iter_mut()
            .zip(v[..n].par_iter_mut())
            .zip(vest[..n].par_iter_mut())
            .zip(f[..n].par_iter().zip(mass[..n].par_iter()))
            .zip(tag[..n].par_iter().zip(image[..n].par_iter()))
            .zip(mask[..n].par_iter())
            .for_each(|(((((x, v), ve), (f, m)), (t, im)), mk)| {
                if mk & bit == 0 {
                    return;
                }
                let Some(x0) = origin.get(t) else {
                    return;
                };
                for d in 0..3 {
                    if fixed[d] {
                        let wrap = if periodic[d] {
                            f64::from(im[d]) * lengths[d]
                        } else {
                            0.0
                        };
                        x[d] = x0[d] + disp[d] - wrap;
                        v[d] = vel[d];
                        ve[d] = vel[d];
                    } else {
                        let a = f[d] / m;
                        v[d] += 0.5 * dt * a;
                        x[d] += dt * v[d];
                        ve[d] = v[d] + 0.5 * dt * a;
                    }
                }
            });
    }

    fn final_integrate(&mut self, ctx: &mut FixContext) {
        let fixed = self.pattern.prescribed();
        if fixed.iter().all(|&p| p) {
            return;
        }
        let half = 0.5 * ctx.system.dt;
        let bit = self.groupbit;
        let Atoms {
            nlocal,
            v,
            f,
            mass,
            mask,
            ..
        } = &mut ctx.system.atoms;
        let n = *nlocal;
        v[..n]
            .par_iter_mut()
            .zip(f[..n].par_iter().zip(mass[..n].par_iter()))
            .zip(mask[..n].par_iter())
            .for_each(|((v, (f, m)), mk)| {
                if mk & bit != 0 {
                    for d in 0..3 {
                        if !fixed[d] {
                            v[d] += half * f[d] / m;
                        }
                    }
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_and_wiggle_values() {
        let p = Pattern::Linear([None, None, Some(2.0)]);
        assert_eq!(p.at(-1.0), (Vector3::zeros(), Vector3::zeros()));
        assert_eq!(
            p.at(0.5),
            (Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.0, 0.0, 2.0))
        );
        let w = Pattern::Wiggle {
            amplitude: [Some(1.0), None, None],
            period: 4.0,
        };
        let (d, v) = w.at(1.0);
        // Quarter period: sin = 1, cos ~ 6e-17.
        assert!((d.x - 1.0).abs() < 1e-15 && v.x.abs() < 1e-15);
    }
}
