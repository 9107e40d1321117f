//! The run monitor of scripts: evaluation of variables, computes and fixes
//! for thermo output and for the fixes that read them (`fix halt`,
//! `fix ave/time`, `fix ave/chunk`), around the steps of the engine.
//!
//! The engine runs with its own state and the system borrowed; the
//! monitor holds the rest of the [`Simulation`]. Whenever it has work at the
//! end of a step it moves the engine and the system back into the
//! simulation (two `mem::swap`s of a few hundred bytes), evaluates with the
//! whole simulation at hand, and moves them out again. A fix that evaluates
//! is taken out of the fix list while it does, so that it can read every
//! other fix.

use super::args::Args;
use crate::input::diagnostics::{ChainFrame, Diagnostic};
use crate::input::evaluate;
use crate::input::expr::{DataQuery, Mode, Value};
use crate::input::source::{Location, Pos, SourceFile};
use crate::input::variables::Variable;
use crate::run::compute::Chunks;
use crate::run::dump;
use crate::run::monitor::{
    compute_per_atom, compute_scalar, engine_extensive, Defined, Evaluator, Quantity, RunMonitor,
    Source, StepEnd, Stop,
};
use crate::run::thermo::{self, ThermoState};
use crate::run::{ComputeInfo, Engine, Fix, GlobalContext, RunError, RunOptions, RunSummary};
use crate::simulation::Simulation;
use crate::system::System;
use std::time::Instant;

/// Deepest nesting of computes reading computes.
const MAX_DEPTH: usize = 24;

/// An [`Evaluator`] over the whole simulation.
pub struct SimEvaluator<'a> {
    sim: &'a mut Simulation,
    /// The full diagnostic of a failed variable evaluation.
    pub error: Option<Diagnostic>,
    started: Option<Instant>,
}

impl<'a> SimEvaluator<'a> {
    /// An evaluator over `sim`.
    pub fn new(sim: &'a mut Simulation) -> Self {
        SimEvaluator {
            sim,
            error: None,
            started: None,
        }
    }

    fn with_clock(mut self, started: Option<Instant>) -> Self {
        self.started = started;
        self
    }

    fn keep<T>(&mut self, r: crate::input::diagnostics::Result<T>) -> Result<T, String> {
        r.map_err(|e| {
            let m = e.message.clone();
            self.error.get_or_insert(e);
            m
        })
    }

    fn nested<T>(&mut self, f: impl FnOnce(&mut Self) -> Result<T, String>) -> Result<T, String> {
        if self.sim.eval_depth >= MAX_DEPTH {
            return Err("computes and variables refer to each other in a circle".into());
        }
        self.sim.eval_depth += 1;
        let r = f(self);
        self.sim.eval_depth -= 1;
        r
    }

    fn compute(&self, id: &str) -> Result<std::sync::Arc<dyn crate::run::Compute>, String> {
        self.sim.engine.compute(id).cloned().ok_or_else(|| {
            let ids: Vec<&str> = self.sim.engine.computes.iter().map(|c| c.id()).collect();
            let hint = crate::input::suggest::did_you_mean(id, ids.iter().copied())
                .map(|h| format!(" ({h})"))
                .unwrap_or_default();
            format!("compute '{id}' does not exist{hint}")
        })
    }

    /// The value of a `c_ID...` (`fix` false) or `f_ID...` reference in a
    /// formula, with LAMMPS's meaning of the indices in equal-style and
    /// atom-style formulas.
    pub fn data(&mut self, fix: bool, q: &DataQuery<'_>) -> Result<Value, String> {
        let name = format!(
            "{}_{}",
            match (fix, q.per_atom) {
                (false, false) => "c",
                (false, true) => "C",
                (true, false) => "f",
                (true, true) => "F",
            },
            q.id
        );
        if fix {
            if q.per_atom {
                return Err(format!("{name}: fixes have no per-atom values in talus"));
            }
            let f = self
                .sim
                .engine
                .fix(q.id)
                .ok_or_else(|| format!("fix '{}' does not exist", q.id))?;
            let at = GlobalContext {
                system: &self.sim.system,
                comm: self.sim.engine.comm.as_ref(),
            };
            return f.global_value(&at, q.i, q.j).map(Value::Scalar);
        }
        let c = self.compute(q.id)?;
        let info = c.info();
        let quantity = |index| Quantity::compute(q.id, index);
        if q.per_atom {
            let tag =
                q.i.ok_or_else(|| format!("{name} needs an atom ID: {name}[ID]"))?;
            let values = self.nested(|ev| compute_per_atom(c.as_ref(), &quantity(q.j), ev))?;
            let atoms = &self.sim.system.atoms;
            let local = (0..atoms.nlocal)
                .find(|&i| atoms.tag[i] == tag as i64)
                .map_or(0.0, |i| values[i]);
            return Ok(Value::Scalar(self.sim.engine.comm.allreduce_sum(local)));
        }
        if q.j.is_some() {
            return Err(format!(
                "{name}[i][j]: compute {} ({}) has no global array",
                q.id,
                c.style()
            ));
        }
        let per_atom_ok = q.mode == Mode::Atom
            && match q.i {
                None => info.per_atom == Some(0),
                Some(_) => info.per_atom.is_some_and(|n| n > 0),
            };
        if per_atom_ok {
            return self
                .nested(|ev| compute_per_atom(c.as_ref(), &quantity(q.i), ev))
                .map(Value::PerAtom);
        }
        let global_ok = match q.i {
            None => info.scalar,
            Some(_) => info.vector.is_some(),
        };
        if !global_ok {
            let what = if q.i.is_some() {
                "global vector"
            } else {
                "global scalar"
            };
            let hint = if info.per_atom.is_some() {
                "; its values are per atom: use it in an atom-style variable, or reduce it with compute reduce"
            } else {
                ""
            };
            return Err(format!(
                "{name}{}: compute {} ({}) has no {what}{hint}",
                q.i.map(|i| format!("[{i}]")).unwrap_or_default(),
                q.id,
                c.style()
            ));
        }
        self.nested(|ev| compute_scalar(c.as_ref(), &quantity(q.i), ev))
            .map(Value::Scalar)
    }
}

fn formula_location() -> Location {
    Location {
        file: SourceFile::new("<formula>", ""),
        pos: Pos { line: 1, col: 1 },
        width: 1,
    }
}

impl Evaluator for SimEvaluator<'_> {
    fn system(&self) -> &System {
        &self.sim.system
    }

    fn comm(&self) -> &dyn crate::comm::Comm {
        self.sim.engine.comm.as_ref()
    }

    fn engine(&self) -> &Engine {
        &self.sim.engine
    }

    fn scalar(&mut self, q: &Quantity) -> Result<f64, String> {
        match q.source {
            Source::Variable => match self.sim.vars.get(&q.id) {
                None => Err(format!("variable '{}' is not defined", q.id)),
                Some(Variable::Atom(_)) => Err(format!(
                    "{q} is an atom-style variable: one value per atom where one number is needed"
                )),
                Some(_) => {
                    let r = evaluate::variable_number(self.sim, &q.id, formula_location());
                    self.keep(r)
                }
            },
            Source::Fix => match self.sim.engine.fix(&q.id) {
                Some(f) => {
                    let at = GlobalContext {
                        system: &self.sim.system,
                        comm: self.sim.engine.comm.as_ref(),
                    };
                    f.global_value(&at, q.index, q.index2)
                }
                None => Err(format!("fix '{}' does not exist", q.id)),
            },
            Source::Compute => {
                let c = self.compute(&q.id)?;
                self.nested(|ev| compute_scalar(c.as_ref(), q, ev))
            }
        }
    }

    fn per_atom(&mut self, q: &Quantity) -> Result<Vec<f64>, String> {
        match q.source {
            Source::Variable => match self.sim.vars.get(&q.id).cloned() {
                None => Err(format!("variable '{}' is not defined", q.id)),
                Some(Variable::Atom(formula)) => {
                    let r = evaluate::atom_values(self.sim, &formula);
                    self.keep(r)
                }
                Some(v) => Err(format!(
                    "{q} is {}-style; per-atom values need an atom-style variable",
                    v.style()
                )),
            },
            Source::Fix => Err(format!("{q}: fixes have no per-atom values in talus")),
            Source::Compute => {
                let c = self.compute(&q.id)?;
                self.nested(|ev| compute_per_atom(c.as_ref(), q, ev))
            }
        }
    }

    fn chunks(&mut self, id: &str) -> Result<Chunks, String> {
        let c = self.compute(id)?;
        self.nested(|ev| c.chunks(ev))
    }

    fn is_extensive(&self, q: &Quantity) -> bool {
        engine_extensive(&self.sim.engine, q)
    }

    fn print(&mut self, line: &str) {
        self.sim.console.line(line);
    }

    fn run_seconds(&self) -> f64 {
        self.started.map_or(0.0, |t| t.elapsed().as_secs_f64())
    }

    fn writer(&self) -> bool {
        self.sim.console.writer
    }
}

impl SimEvaluator<'_> {
    /// The global vector a formula reduction (`sum(c_ID)` ...) reads.
    pub fn global_vector(
        &mut self,
        source: &crate::input::expr::VectorSource,
    ) -> Result<Vec<f64>, String> {
        use crate::input::expr::VectorKind;
        match source.kind {
            VectorKind::Compute => {
                let c = self.compute(&source.id)?;
                if source.column.is_some() {
                    return Err(format!(
                        "compute {} ({}) has no global array",
                        source.id,
                        c.style()
                    ));
                }
                self.nested(|ev| c.vector(ev))
            }
            VectorKind::Fix => match self.sim.engine.fix(&source.id) {
                Some(f) => f.global_vector(source.column),
                None => Err(format!("fix '{}' does not exist", source.id)),
            },
            VectorKind::Variable => Err(format!(
                "v_{}: vector-style variables are not supported",
                source.id
            )),
        }
    }
}

/// The names a style can check at creation: computes, fixes and
/// variables of the simulation.
pub struct SimDefined<'a> {
    /// The engine (computes and fixes).
    pub engine: &'a Engine,
    /// The variables.
    pub vars: &'a crate::input::variables::Variables,
    /// Whether this process writes files (rank 0).
    pub writer: bool,
}

impl Defined for SimDefined<'_> {
    fn compute(&self, id: &str) -> Option<ComputeInfo> {
        self.engine.compute(id).map(|c| c.info())
    }

    fn fix(&self, id: &str) -> Option<&'static str> {
        self.engine.fix(id).map(|f| f.style())
    }

    fn variable(&self, name: &str) -> Option<&'static str> {
        self.vars.get(name).map(|v| v.style())
    }

    fn writer(&self) -> bool {
        self.writer
    }
}

/// The monitor of a scripted run.
struct SimMonitor<'s> {
    sim: &'s mut Simulation,
    state: ThermoState,
    started: Option<Instant>,
    /// The diagnostic behind a [`RunError::Output`].
    error: Option<Diagnostic>,
}

impl SimMonitor<'_> {
    /// Moves the engine and system into the simulation, runs `f`, moves
    /// them out again.
    fn inside<T>(
        &mut self,
        engine: &mut Engine,
        system: &mut System,
        f: impl FnOnce(&mut Self) -> T,
    ) -> T {
        std::mem::swap(&mut self.sim.engine, engine);
        std::mem::swap(&mut self.sim.system, system);
        let r = f(self);
        std::mem::swap(&mut self.sim.engine, engine);
        std::mem::swap(&mut self.sim.system, system);
        r
    }

    fn fail(&mut self, message: String, nested: Option<Diagnostic>) -> RunError {
        self.error = nested;
        RunError::Output(message)
    }

    /// Calls `act` on every fix for which `wanted` holds, in order, each
    /// taken out of the fix list while it runs (so that it can read the
    /// others through the evaluator); stops at the first error, which
    /// names the fix unless `named` says the message stands alone.
    fn each_evaluating_fix<T>(
        &mut self,
        wanted: impl Fn(&dyn Fix) -> bool,
        mut act: impl FnMut(&mut dyn Fix, &mut SimEvaluator) -> Result<T, String>,
        named: impl Fn(&str) -> bool,
    ) -> Result<Vec<T>, RunError> {
        let mut out = Vec::new();
        let mut k = 0;
        while k < self.sim.engine.fixes.len() {
            if !wanted(self.sim.engine.fixes[k].as_ref()) {
                k += 1;
                continue;
            }
            let mut fix = self.sim.engine.fixes.remove(k);
            let (r, nested) = {
                let mut ev = SimEvaluator::new(self.sim).with_clock(self.started);
                let r = act(fix.as_mut(), &mut ev);
                (r, ev.error.take())
            };
            let name = format!("fix {} ({})", fix.id(), fix.style());
            self.sim.engine.fixes.insert(k, fix);
            match r {
                Ok(v) => out.push(v),
                Err(m) if named(&m) => return Err(self.fail(format!("{name}: {m}"), nested)),
                Err(m) => return Err(self.fail(m, nested)),
            }
            k += 1;
        }
        Ok(out)
    }

    /// Every fix that evaluates, in order; the first stop request wins.
    fn evaluate_fixes(&mut self, setup: bool) -> Result<Option<Stop>, RunError> {
        let stops = self.each_evaluating_fix(
            |f| f.evaluates(),
            |f, ev| f.evaluate(ev, setup),
            |m| !m.starts_with("Fix halt"),
        )?;
        Ok(stops.into_iter().flatten().next())
    }

    /// Dynamic regions to where their variables put them, then (when
    /// `fixes`) every fix that prepares, in order.
    fn prepare(&mut self, fixes: bool) -> Result<(), RunError> {
        if let Err(e) = super::region_motion::update_regions(self.sim) {
            return Err(self.fail(format!("region motion: {}", e.message), Some(e)));
        }
        if fixes {
            self.each_evaluating_fix(|f| f.prepares(), |f, ev| f.prepare(ev), |_| true)?;
        }
        Ok(())
    }

    /// The dumps due at the current step (`setup`: at the set-up of a
    /// run), evaluated over the whole simulation.
    fn write_dumps(&mut self, setup: bool) -> Result<(), RunError> {
        if !dump::any_due(&self.sim.engine.dumps, self.sim.system.step, setup) {
            return Ok(());
        }
        let mut dumps = std::mem::take(&mut self.sim.engine.dumps);
        let (r, nested) = {
            let mut ev = SimEvaluator::new(self.sim).with_clock(self.started);
            let r = dump::write_due(&mut dumps, &mut ev, setup);
            (r, ev.error.take())
        };
        self.sim.engine.dumps = dumps;
        r.map_err(|m| self.fail(m, nested))
    }

    fn thermo_line(&mut self) -> Result<(), RunError> {
        let style = self.sim.engine.thermo.clone();
        let mut warnings = Vec::new();
        let (r, nested) = {
            let mut ev = SimEvaluator::new(self.sim).with_clock(self.started);
            let r = style.line(&mut self.state, &mut ev, &mut |w| {
                warnings.push(w.to_string())
            });
            (r, ev.error.take())
        };
        for w in warnings {
            self.sim.console.warning(&w);
        }
        match r {
            Ok(line) => {
                self.sim.console.line(&line);
                if self.sim.options.progress && self.state.started.is_some() {
                    let line = crate::run::summary::progress_line(
                        &self.state,
                        self.sim.system.step,
                        self.sim.engine.run_last_step(),
                    );
                    self.sim.console.screen_line(&line);
                }
                // Flushed at every line, so that the log of a run that is
                // killed or fills the disk holds every line printed.
                self.sim.console.flush();
                // Only rank 0 writes the log: every rank learns of a failure.
                let failed = self.sim.console.log_error();
                if !self.sim.engine.comm.allreduce_or(failed.is_some()) {
                    return Ok(());
                }
                let m = failed.unwrap_or_else(|| "rank 0 cannot write the log file".into());
                Err(self.fail(m, None))
            }
            Err(m) => Err(self.fail(format!("thermo output: {m}"), nested)),
        }
    }
}

impl RunMonitor for SimMonitor<'_> {
    fn setup(
        &mut self,
        engine: &mut Engine,
        system: &mut System,
        fresh: bool,
    ) -> Result<(), RunError> {
        let bounds = engine.run_bounds;
        self.inside(engine, system, |m| {
            {
                let mut ev = SimEvaluator::new(m.sim);
                m.state.start(&mut ev, bounds);
            }
            if fresh {
                m.evaluate_fixes(true)?;
            }
            m.write_dumps(true)?;
            if m.sim.engine.frozen().count() > 0 {
                let line = m.sim.engine.frozen().describe();
                m.sim.console.line(&line);
            }
            for w in m.sim.engine.take_setup_warnings() {
                m.sim.console.warning(&w);
            }
            if fresh {
                let line = crate::run::summary::memory_line(&m.sim.engine, &m.sim.system);
                m.sim.console.line(&line);
            }
            let header = m.sim.engine.thermo.header();
            m.sim.console.line(&header);
            m.thermo_line()?;
            m.state.start_clock();
            m.started = m.state.started;
            Ok(())
        })
    }

    fn before_step(
        &mut self,
        engine: &mut Engine,
        system: &mut System,
        setup: bool,
    ) -> Result<(), RunError> {
        let prepares = !setup && engine.fixes.iter().any(|f| f.prepares());
        if !prepares && self.sim.region_motions.is_empty() {
            return Ok(());
        }
        self.inside(engine, system, |m| {
            // LAMMPS advances the step counter first: during step n + 1
            // variables see step n + 1 and the time at its end.
            let clock = (m.sim.system.step, m.sim.system.time);
            if !setup {
                m.sim.system.step += 1;
                m.sim.system.time += m.sim.system.dt;
            }
            let r = m.prepare(prepares);
            (m.sim.system.step, m.sim.system.time) = clock;
            r
        })
    }

    fn end_of_step(
        &mut self,
        engine: &mut Engine,
        system: &mut System,
        at: &StepEnd,
    ) -> Result<Option<Stop>, RunError> {
        let evaluates = engine.fixes.iter().any(|f| f.evaluates());
        let due = thermo::due(
            system.step,
            engine.thermo_every,
            at.last || at.engine_stop.is_some(),
        );
        let dumps = dump::any_due(&engine.dumps, system.step, false);
        let restart = self.sim.restart.due(system.step);
        if !evaluates && !due && !dumps && !restart {
            return Ok(None);
        }
        self.inside(engine, system, |m| {
            let stop = if evaluates {
                m.evaluate_fixes(false)?
            } else {
                None
            };
            // LAMMPS's order: dumps, restart files, thermo.
            if dumps {
                m.write_dumps(false)?;
            }
            if restart {
                super::restart::write_periodic(m.sim).map_err(RunError::Output)?;
            }
            if due || stop.is_some() {
                m.thermo_line()?;
            }
            if let Some(why) = &at.engine_stop {
                let step = m.sim.system.step;
                m.sim
                    .console
                    .line(&format!("Run stopped at step {step}: {why}"));
            }
            if stop.as_ref().is_some_and(|s| s.soft) {
                m.sim.engine.halted = true;
            }
            Ok(stop)
        })
    }

    fn finish(
        &mut self,
        engine: &mut Engine,
        system: &mut System,
        summary: &RunSummary,
        post: bool,
    ) -> Result<(), RunError> {
        for l in crate::run::summary::run_footer(engine, system, summary, post) {
            self.sim.console.line(&l);
        }
        Ok(())
    }
}

/// Runs the engine with the script monitor. A failure is a diagnostic:
/// the one of the formula that failed when there is one (with the run
/// command in its chain), else `to_diagnostic` of the engine's error.
pub fn run(
    sim: &mut Simulation,
    args: &Args,
    opts: &RunOptions,
    to_diagnostic: &dyn Fn(RunError) -> Diagnostic,
) -> crate::input::diagnostics::Result<RunSummary> {
    let mut engine = std::mem::take(&mut sim.engine);
    let mut system = std::mem::take(&mut sim.system);
    let mut opts = opts.clone();
    opts.script_reads_forces = crate::input::formula_refs::variables_read_forces(&sim.vars);
    opts.script_reads_pressure = crate::input::formula_refs::variables_read_pressure(&sim.vars);
    if engine.halted {
        // LAMMPS: after a soft halt, later runs set up but take no steps.
        opts.steps = 0;
    }
    let (result, nested) = {
        let mut monitor = SimMonitor {
            sim,
            state: ThermoState::default(),
            started: None,
            error: None,
        };
        let r = engine.run_with(&mut system, &opts, &mut monitor);
        (r, monitor.error.take())
    };
    sim.engine = engine;
    sim.system = system;
    result.map_err(|e| match (nested, &e) {
        (Some(mut d), RunError::Output(m)) => {
            if d.message != *m {
                d.message = m.clone();
            }
            d.chain.push(ChainFrame {
                how: "during the run started at".into(),
                at: args.command_location(),
            });
            d
        }
        _ => to_diagnostic(e),
    })
}
