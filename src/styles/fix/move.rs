//! `fix ID GROUP move STYLE ARGS [units box|lattice] [region REGION]
//! [start T]`: prescribed motion of the group's atoms (LAMMPS `fix move`),
//! and optionally of a region, so that a wall (its particles and its
//! `fix sph/wall` surface) moves as one; e.g. the gate of the paper's
//! Example 3, lifted at 2 m/s: `fix lift gate move linear 0 0 2 units box
//! region gate`.
//!
//! The styles (`linear`, `wiggle`, `rotate`, `variable`) are in
//! [`super::move_pattern`]. `t0` is the time given by `start` (a talus
//! keyword; default: the time when the fix is defined); before it the
//! prescribed components stay at rest. A component that is not prescribed
//! is integrated by velocity Verlet with the atom's force, as LAMMPS does.
//! Positions follow from the positions the atoms had when the fix was
//! defined (unwrapped with their image flags), so no error accumulates.
//! The atoms and velocities are set in `post_integrate`, for the
//! end-of-step time `t + dt`; the variables of `variable` are evaluated
//! before the step with that clock (LAMMPS's). Atoms moved by this fix
//! should not also be in the group of an integrator fix.

use super::move_pattern::{Pattern, StepValues, VarRef, VarValue};
use super::registry::{FixArgs, FixStyleEntry, FIRST};
use crate::input::diagnostics::Result;
use crate::run::monitor::{Evaluator, Quantity};
use crate::run::{Fix, FixContext, FixState, Hooks, RunError};
use crate::system::atoms::Atoms;
use crate::system::region::Motion;
use crate::system::System;
use nalgebra::{Unit, Vector3};
use rayon::prelude::*;
use std::collections::HashMap;

/// The registry entry.
pub const ENTRY: FixStyleEntry = FixStyleEntry {
    name: "move",
    usage: "fix ID GROUP move linear VX VY VZ | wiggle AX AY AZ PERIOD | rotate PX PY PZ RX RY RZ PERIOD | variable V_DX V_DY V_DZ V_VX V_VY V_VZ [units box|lattice] [region REGION] [start T]",
    summary: "prescribed motion of atoms (and of a region), NULL components integrated",
    create,
};

/// Number of style arguments after the style word.
fn style_args(style: &str) -> usize {
    match style {
        "linear" => 3,
        "wiggle" => 4,
        "rotate" => 7,
        _ => 6,
    }
}

fn create(fa: &FixArgs) -> Result<Box<dyn Fix>> {
    let a = fa.args;
    a.count(FIRST + 4, usize::MAX)?;
    let styles = ["linear", "wiggle", "rotate", "variable"];
    let style = styles[a.choice(FIRST, "move style", &styles)?];
    let first_keyword = FIRST + 1 + style_args(style);
    // Keywords first: `units` scales the style's distances.
    let mut lattice = true;
    let mut region = None;
    let mut start = None;
    let mut i = first_keyword;
    while i < a.len() {
        match a.choice(i, "move keyword", &["units", "region", "start"])? {
            0 => lattice = a.choice(i + 1, "units", &["box", "lattice"])? == 1,
            1 => {
                let id = a.str(i + 1, "a region ID")?;
                if !fa.system.regions.contains_key(id) {
                    return Err(a.error_at(i + 1, format!("region '{id}' does not exist")));
                }
                region = Some(id.to_string());
            }
            _ => start = Some((a.f64(i + 1, "the start time")?, i)),
        }
        i += 2;
    }
    // LAMMPS: distances in lattice spacings unless `units box`; ignored by
    // `variable`.
    let scale = if lattice {
        fa.system.lattice.spacings()
    } else {
        Vector3::repeat(1.0)
    };
    let comp = |i: usize, what: &str, d: usize| -> Result<Option<f64>> {
        if a.str(i, what)? == "NULL" {
            Ok(None)
        } else {
            Ok(Some(
                a.f64(i, &format!("{what} (a number or NULL)"))? * scale[d],
            ))
        }
    };
    let c = FIRST + 1;
    let pattern = match style {
        "linear" => Pattern::Linear([
            comp(c, "VX", 0)?,
            comp(c + 1, "VY", 1)?,
            comp(c + 2, "VZ", 2)?,
        ]),
        "wiggle" => Pattern::Wiggle {
            amplitude: [
                comp(c, "AX", 0)?,
                comp(c + 1, "AY", 1)?,
                comp(c + 2, "AZ", 2)?,
            ],
            period: period(a, c + 3)?,
        },
        "rotate" => {
            let mut point = Vector3::zeros();
            let mut axis = Vector3::zeros();
            for d in 0..3 {
                point[d] = a.f64(c + d, "a coordinate of the point P")? * scale[d];
                axis[d] = a.f64(c + 3 + d, "a component of the axis R")?;
            }
            let axis = Unit::try_new(axis, 0.0).ok_or_else(|| {
                a.error_at(c + 3, "the rotation axis must not be zero")
                    .expected("RX RY RZ, not all 0")
            })?;
            Pattern::Rotate {
                point,
                axis,
                period: period(a, c + 6)?,
            }
        }
        _ => {
            if let Some((_, at)) = start {
                return Err(a
                    .error_at(at, "the start keyword does not apply to the variable style")
                    .hint("the variables give the motion as a function of time; write the delay into them"));
            }
            let var = |k: usize| variable_ref(fa, c + k, region.is_some() && k < 3);
            Pattern::Variable {
                displacement: [var(0)?, var(1)?, var(2)?],
                velocity: [var(3)?, var(4)?, var(5)?],
            }
        }
    };
    let start = start.map_or(fa.system.time, |(t, _)| t);
    let fix = Move::new(&fa.id, fa.groupbit, pattern, region, start, fa.system);
    if let (Some(r), Pattern::Rotate { .. }) = (&fix.region, &fix.pattern) {
        if fa.system.regions[r].motion().rotates() {
            return Err(a
                .error_at(first_keyword, format!("region '{r}' is rotated already"))
                .hint("fix move rotate turns a region that is at most displaced"));
        }
    }
    Ok(Box::new(fix))
}

fn period(a: &crate::commands::args::Args, i: usize) -> Result<f64> {
    let p = a.f64(i, "the period")?;
    if p <= 0.0 {
        return Err(a.error_at(i, "the period must be > 0"));
    }
    Ok(p)
}

/// A `v_NAME` (or `NULL`) of `fix move variable`: equal- or atom-style
/// (equal-style only when it moves a region: `equal_only`).
fn variable_ref(fa: &FixArgs, i: usize, equal_only: bool) -> Result<Option<VarRef>> {
    let a = fa.args;
    let text = a.str(i, "v_NAME or NULL")?;
    if text == "NULL" {
        return Ok(None);
    }
    let Some(name) = text.strip_prefix("v_").filter(|n| !n.is_empty()) else {
        return Err(a
            .error_at(i, format!("'{text}' is not a variable reference"))
            .expected("v_NAME of an equal- or atom-style variable, or NULL")
            .hint("e.g. variable dz equal 0.01*sin(time), then fix 1 wall move variable NULL NULL v_dz NULL NULL NULL"));
    };
    match fa.defined.variable(name) {
        None => Err(a
            .error_at(i, format!("variable '{name}' for fix move does not exist"))
            .hint("define it with the variable command before the fix")),
        Some("equal" | "internal") => Ok(Some(VarRef {
            name: name.to_string(),
            atom: false,
        })),
        Some("atom") if !equal_only => Ok(Some(VarRef {
            name: name.to_string(),
            atom: true,
        })),
        Some(style) => Err(a
            .error_at(i, format!("variable '{name}' is {style}-style"))
            .expected(if equal_only {
                "an equal-style variable (a displacement that moves the region)"
            } else {
                "an equal- or atom-style variable"
            })),
    }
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
    /// The variables' values for the step being taken (`variable`).
    values: StepValues,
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
            values: StepValues::default(),
        };
        m.capture(system);
        m
    }

    /// Records origins of group atoms that have none yet, so that they
    /// continue from where they are at the current time (for `linear` and
    /// `wiggle`: less the displacement already made).
    fn capture(&mut self, system: &System) {
        let (disp, _) = self
            .pattern
            .uniform(system.time - self.start)
            .unwrap_or_default();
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

    /// Places the region for time `s` after the start.
    fn move_region(&self, system: &mut System, s: f64) {
        let Some(r) = self.region.as_ref().and_then(|r| system.regions.get_mut(r)) else {
            return;
        };
        if let Some((p, axis, angle)) = self.pattern.rotation(s) {
            // Rotation about P of the region at its base place (see
            // `Motion`: the body point y sits at R (y - P') + P' + d).
            let base = self.region_base;
            if let Ok(m) = Motion::new(base).with_rotation(angle, p - base, axis.into_inner()) {
                r.set_motion(m);
            }
            return;
        }
        let disp = self.pattern.region_displacement(s, &self.values);
        let mut at = r.motion().displacement();
        for d in 0..3 {
            if let Some(v) = disp[d] {
                at[d] = self.region_base[d] + v;
            }
        }
        r.set_displacement(at);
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

    fn prepares(&self) -> bool {
        matches!(self.pattern, Pattern::Variable { .. })
    }

    /// The six variables of `variable`, for the step about to be taken.
    fn prepare(&mut self, ev: &mut dyn Evaluator) -> std::result::Result<(), String> {
        let Pattern::Variable {
            displacement,
            velocity,
        } = &self.pattern
        else {
            return Ok(());
        };
        let mut value = |v: &Option<VarRef>| -> std::result::Result<Option<VarValue>, String> {
            let Some(v) = v else { return Ok(None) };
            let q = Quantity::variable(&v.name);
            Ok(Some(if v.atom {
                VarValue::Atom(ev.per_atom(&q)?)
            } else {
                VarValue::Equal(ev.scalar(&q)?)
            }))
        };
        let mut values = StepValues::default();
        for d in 0..3 {
            values.displacement[d] = value(&displacement[d])?;
            values.velocity[d] = value(&velocity[d])?;
        }
        self.values = values;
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
        // it, as the last step of the run that wrote the file did (a
        // `variable` region follows at the next step's evaluation).
        self.move_region(system, system.time - self.start);
        Ok(())
    }

    fn post_integrate(&mut self, ctx: &mut FixContext) {
        let system = &mut *ctx.system;
        let dt = system.dt;
        let s = system.time + dt - self.start;
        self.move_region(system, s);
        let integrated = self.pattern.integrated();
        let (lengths, periodic) = match &system.domain {
            Some(d) => (d.lengths(), d.periodicity()),
            None => (Vector3::zeros(), [false; 3]),
        };
        let bit = self.groupbit;
        let origin = &self.origin;
        let motion = self.pattern.at(s, &self.values);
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
            .enumerate()
            .for_each(|(i, (((((x, v), ve), (f, m)), (t, im)), mk))| {
                if mk & bit == 0 {
                    return;
                }
                let Some(x0) = origin.get(t) else {
                    return;
                };
                let target = motion.target(x0, i);
                for d in 0..3 {
                    if integrated[d] {
                        let a = f[d] / m;
                        v[d] += 0.5 * dt * a;
                        x[d] += dt * v[d];
                        ve[d] = v[d] + 0.5 * dt * a;
                        continue;
                    }
                    if let Some(vel) = target.v[d] {
                        v[d] = vel;
                    }
                    ve[d] = v[d];
                    match target.x[d] {
                        Some(xt) => {
                            let wrap = if periodic[d] {
                                f64::from(im[d]) * lengths[d]
                            } else {
                                0.0
                            };
                            x[d] = xt - wrap;
                        }
                        // `variable` with only a velocity: the position
                        // follows it.
                        None => x[d] += dt * v[d],
                    }
                }
            });
    }

    fn final_integrate(&mut self, ctx: &mut FixContext) {
        let integrated = self.pattern.integrated();
        if !integrated.iter().any(|&p| p) {
            return;
        }
        let half = 0.5 * ctx.system.dt;
        ctx.system.atoms.kick_group(self.groupbit, |v, f, m| {
            for d in 0..3 {
                if integrated[d] {
                    v[d] += half * f[d] / m;
                }
            }
        });
    }
}
