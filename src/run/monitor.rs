//! What happens around the steps of a run that needs more than the
//! particles: thermo output, `fix halt`, `fix ave/time`, `fix ave/chunk`.
//! These read variables, computes and other fixes, which only the layer
//! above the run loop (the script interpreter) can evaluate, so the loop
//! calls a [`RunMonitor`] at the set-up and after every step, handing it the
//! engine and the system; the monitor evaluates through an [`Evaluator`].
//!
//! [`BasicMonitor`] is the monitor of [`Engine::run`]: thermo output of
//! built-in keywords, computes and fixes, without variables (library use,
//! no script). `crate::commands::monitor` has the one scripts use.

use super::compute::Chunks;
use super::thermo::{self, ThermoState};
use super::{Engine, RunError, RunSummary};
use crate::comm::Comm;
use crate::output::console::Console;
use crate::system::System;
use std::fmt;
use std::time::Instant;

/// Which kind of object a [`Quantity`] names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// `c_ID`
    Compute,
    /// `f_ID`
    Fix,
    /// `v_name`
    Variable,
}

/// A reference to a value only the simulation can evaluate: `c_ID`,
/// `c_ID[i]`, `c_ID[i][j]`, `f_ID`, `f_ID[i]`, `f_ID[i][j]`, `v_name`
/// (indices from 1), as LAMMPS output commands name their inputs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Quantity {
    /// Compute, fix or variable.
    pub source: Source,
    /// The ID or variable name.
    pub id: String,
    /// First index.
    pub index: Option<usize>,
    /// Second index.
    pub index2: Option<usize>,
}

impl Quantity {
    /// Parses `c_ID`, `f_ID[2]`, `v_name` ...; `Ok(None)` when `word` has
    /// none of the prefixes, `Err` when the brackets are malformed.
    pub fn parse(word: &str) -> Result<Option<Quantity>, String> {
        let (source, rest) = match word.get(..2) {
            Some("c_") => (Source::Compute, &word[2..]),
            Some("f_") => (Source::Fix, &word[2..]),
            Some("v_") => (Source::Variable, &word[2..]),
            _ => return Ok(None),
        };
        let (id, mut brackets) = match rest.find('[') {
            Some(k) => (&rest[..k], &rest[k..]),
            None => (rest, ""),
        };
        if id.is_empty() || !id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(format!("'{word}' does not name a compute, fix or variable"));
        }
        let mut indices = Vec::new();
        while !brackets.is_empty() {
            let close = brackets
                .find(']')
                .filter(|_| brackets.starts_with('['))
                .ok_or_else(|| format!("'{word}': an index must be written [N]"))?;
            let n: usize = brackets[1..close]
                .parse()
                .ok()
                .filter(|&n| n >= 1)
                .ok_or_else(|| format!("'{word}': an index must be an integer >= 1"))?;
            indices.push(n);
            brackets = &brackets[close + 1..];
        }
        if indices.len() > 2 || (source == Source::Variable && !indices.is_empty()) {
            return Err(format!("'{word}' has too many indices"));
        }
        Ok(Some(Quantity {
            source,
            id: id.to_string(),
            index: indices.first().copied(),
            index2: indices.get(1).copied(),
        }))
    }

    /// A compute reference.
    pub fn compute(id: &str, index: Option<usize>) -> Self {
        Quantity {
            source: Source::Compute,
            id: id.to_string(),
            index,
            index2: None,
        }
    }

    /// A variable reference.
    pub fn variable(name: &str) -> Self {
        Quantity {
            source: Source::Variable,
            id: name.to_string(),
            index: None,
            index2: None,
        }
    }
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let prefix = match self.source {
            Source::Compute => "c_",
            Source::Fix => "f_",
            Source::Variable => "v_",
        };
        write!(f, "{prefix}{}", self.id)?;
        for i in [self.index, self.index2].into_iter().flatten() {
            write!(f, "[{i}]")?;
        }
        Ok(())
    }
}

/// Evaluation of quantities for computes, fixes and thermo output.
pub trait Evaluator {
    /// The particles and the clock.
    fn system(&self) -> &System;

    /// The communicator (reductions over ranks).
    fn comm(&self) -> &dyn Comm;

    /// The engine (pair style, fixes, computes, the virial of the last
    /// force evaluation).
    fn engine(&self) -> &Engine;

    /// A global value: an equal-style variable, a compute's scalar
    /// (`c_ID`) or vector element (`c_ID[i]`), a fix's global value.
    fn scalar(&mut self, q: &Quantity) -> Result<f64, String>;

    /// Per-atom values of the local atoms: an atom-style variable, a
    /// compute's per-atom vector (`c_ID`) or array column (`c_ID[i]`).
    fn per_atom(&mut self, q: &Quantity) -> Result<Vec<f64>, String>;

    /// The chunk assignment of compute `id` (`compute chunk/atom`).
    fn chunks(&mut self, id: &str) -> Result<Chunks, String>;

    /// Whether the global value `q` is extensive (thermo normalisation).
    fn is_extensive(&self, _q: &Quantity) -> bool {
        false
    }

    /// Prints a line to screen and log.
    fn print(&mut self, _line: &str) {}

    /// Wall-clock seconds since the step loop of this run started.
    fn run_seconds(&self) -> f64 {
        0.0
    }

    /// Whether this process writes output files (rank 0).
    fn writer(&self) -> bool {
        self.comm().rank() == 0
    }
}

/// A request to stop the run (LAMMPS `fix halt` with `error soft` or
/// `error continue`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Stop {
    /// Why.
    pub reason: String,
    /// `soft`: later `run` commands take no steps.
    pub soft: bool,
}

/// Where the loop stands after a step.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StepEnd {
    /// The last step of the run.
    pub last: bool,
    /// A fix's stop request through [`crate::run::Fix::stop_request`].
    pub engine_stop: Option<String>,
}

/// The monitor of a run; see the module documentation.
pub trait RunMonitor: Send {
    /// After the set-up (`fresh`: the set-up ran; false for `pre no`),
    /// before the first step: end-of-step fixes sample step 0 when due
    /// (only after a fresh set-up, as LAMMPS), the thermo header and first
    /// line are printed.
    fn setup(
        &mut self,
        engine: &mut Engine,
        system: &mut System,
        fresh: bool,
    ) -> Result<(), RunError>;

    /// Before the set-up (`setup` true) and before each step: the monitor
    /// evaluates what the step needs from variables (dynamic regions, fixes
    /// that prepare). The default does nothing.
    fn before_step(
        &mut self,
        _engine: &mut Engine,
        _system: &mut System,
        _setup: bool,
    ) -> Result<(), RunError> {
        Ok(())
    }

    /// After each step; `Some` stops the run after this step.
    fn end_of_step(
        &mut self,
        engine: &mut Engine,
        system: &mut System,
        at: &StepEnd,
    ) -> Result<Option<Stop>, RunError>;

    /// After the last step.
    fn finish(
        &mut self,
        engine: &mut Engine,
        system: &mut System,
        summary: &RunSummary,
        post: bool,
    ) -> Result<(), RunError>;
}

/// Evaluates over the engine and the system only: computes and fixes, but
/// no variables (there is no interpreter).
pub struct EngineEvaluator<'a> {
    /// The engine (computes, fixes, communicator).
    pub engine: &'a Engine,
    /// The system.
    pub system: &'a System,
    /// When the step loop started.
    pub started: Option<Instant>,
    depth: usize,
}

impl<'a> EngineEvaluator<'a> {
    /// An evaluator over `engine` and `system`.
    pub fn new(engine: &'a Engine, system: &'a System, started: Option<Instant>) -> Self {
        EngineEvaluator {
            engine,
            system,
            started,
            depth: 0,
        }
    }

    fn nested<T>(&mut self, f: impl FnOnce(&mut Self) -> Result<T, String>) -> Result<T, String> {
        if self.depth > 16 {
            return Err("computes refer to each other in a circle".into());
        }
        self.depth += 1;
        let r = f(self);
        self.depth -= 1;
        r
    }
}

/// The global value `q` of compute `c` (`c_ID` scalar, `c_ID[i]` vector
/// element).
pub fn compute_scalar(
    c: &dyn crate::run::Compute,
    q: &Quantity,
    ev: &mut dyn Evaluator,
) -> Result<f64, String> {
    match (q.index, q.index2) {
        (None, _) => c.scalar(ev),
        (Some(i), None) => c.vector(ev).and_then(|v| {
            v.get(i - 1).copied().ok_or_else(|| {
                format!(
                    "{q}: compute {} has a global vector of {} values",
                    c.id(),
                    v.len()
                )
            })
        }),
        (Some(_), Some(_)) => Err(format!(
            "{q}: compute {} ({}) has no global array",
            c.id(),
            c.style()
        )),
    }
}

/// The per-atom values `q` of compute `c` (`c_ID` vector, `c_ID[i]` column).
pub fn compute_per_atom(
    c: &dyn crate::run::Compute,
    q: &Quantity,
    ev: &mut dyn Evaluator,
) -> Result<Vec<f64>, String> {
    if q.index2.is_some() {
        return Err(format!("{q}: per-atom values take at most one index"));
    }
    c.per_atom(ev, q.index)
}

/// Whether `q` names an extensive compute or fix value.
pub fn engine_extensive(engine: &Engine, q: &Quantity) -> bool {
    match q.source {
        Source::Compute => engine.compute(&q.id).is_some_and(|c| {
            let info = c.info();
            match q.index {
                Some(_) => info.vector_extensive.unwrap_or(info.extensive),
                None => info.extensive,
            }
        }),
        Source::Fix => engine
            .fix(&q.id)
            .is_some_and(|f| f.global_extensive(q.index)),
        Source::Variable => false,
    }
}

/// Names defined so far, for styles that check their inputs when they are
/// created (LAMMPS checks them in the constructor).
pub trait Defined {
    /// What compute `id` produces, if it exists.
    fn compute(&self, id: &str) -> Option<crate::run::ComputeInfo>;
    /// The style of fix `id`, if it exists.
    fn fix(&self, id: &str) -> Option<&'static str>;
    /// The style of variable `name` (`equal`, `atom`, ...), if it exists.
    fn variable(&self, name: &str) -> Option<&'static str>;
    /// Whether this process writes output files (rank 0).
    fn writer(&self) -> bool {
        true
    }
}

impl Evaluator for EngineEvaluator<'_> {
    fn system(&self) -> &System {
        self.system
    }

    fn comm(&self) -> &dyn Comm {
        self.engine.comm.as_ref()
    }

    fn engine(&self) -> &Engine {
        self.engine
    }

    fn scalar(&mut self, q: &Quantity) -> Result<f64, String> {
        match q.source {
            Source::Variable => Err(format!("{q}: variables need the script interpreter")),
            Source::Fix => match self.engine.fix(&q.id) {
                Some(f) => {
                    let at = super::GlobalContext {
                        system: self.system,
                        comm: self.engine.comm.as_ref(),
                    };
                    f.global_value(&at, q.index, q.index2)
                }
                None => Err(format!("fix '{}' does not exist", q.id)),
            },
            Source::Compute => {
                let c = self
                    .engine
                    .compute(&q.id)
                    .ok_or_else(|| format!("compute '{}' does not exist", q.id))?
                    .clone();
                self.nested(|ev| compute_scalar(c.as_ref(), q, ev))
            }
        }
    }

    fn per_atom(&mut self, q: &Quantity) -> Result<Vec<f64>, String> {
        match q.source {
            Source::Variable => Err(format!("{q}: variables need the script interpreter")),
            Source::Fix => Err(format!("{q}: fix {} has no per-atom values", q.id)),
            Source::Compute => {
                let c = self
                    .engine
                    .compute(&q.id)
                    .ok_or_else(|| format!("compute '{}' does not exist", q.id))?
                    .clone();
                self.nested(|ev| compute_per_atom(c.as_ref(), q, ev))
            }
        }
    }

    fn chunks(&mut self, id: &str) -> Result<Chunks, String> {
        let c = self
            .engine
            .compute(id)
            .ok_or_else(|| format!("compute '{id}' does not exist"))?
            .clone();
        self.nested(|ev| c.chunks(ev))
    }

    fn is_extensive(&self, q: &Quantity) -> bool {
        engine_extensive(self.engine, q)
    }

    fn run_seconds(&self) -> f64 {
        self.started.map_or(0.0, |t| t.elapsed().as_secs_f64())
    }
}

/// Writes the dumps of `engine` due at the current step, evaluating over
/// the engine and the system (no variables).
fn write_engine_dumps(engine: &mut Engine, system: &System, setup: bool) -> Result<(), RunError> {
    if !super::dump::any_due(&engine.dumps, system.step, setup) {
        return Ok(());
    }
    let mut dumps = std::mem::take(&mut engine.dumps);
    let r = {
        let mut ev = EngineEvaluator::new(engine, system, None);
        super::dump::write_due(&mut dumps, &mut ev, setup)
    };
    engine.dumps = dumps;
    r.map_err(RunError::Output)
}

/// The monitor of [`Engine::run`]: thermo output to a console, dumps.
pub struct BasicMonitor<'a> {
    console: &'a mut Console,
    state: ThermoState,
}

impl<'a> BasicMonitor<'a> {
    /// Thermo output to `console`.
    pub fn new(console: &'a mut Console) -> Self {
        BasicMonitor {
            console,
            state: ThermoState::default(),
        }
    }
}

impl RunMonitor for BasicMonitor<'_> {
    fn setup(
        &mut self,
        engine: &mut Engine,
        system: &mut System,
        fresh: bool,
    ) -> Result<(), RunError> {
        write_engine_dumps(engine, system, true)?;
        for w in engine.take_setup_warnings() {
            self.console.warning(&w);
        }
        if fresh {
            self.console
                .line(&super::summary::memory_line(engine, system));
        }
        let style = engine.thermo.clone();
        let mut ev = EngineEvaluator::new(engine, system, None);
        self.state.start(&mut ev, engine.run_bounds);
        self.console.line(&style.header());
        let line = style
            .line(&mut self.state, &mut ev, &mut |w| self.console.warning(w))
            .map_err(RunError::Output)?;
        self.console.line(&line);
        self.state.start_clock();
        Ok(())
    }

    fn end_of_step(
        &mut self,
        engine: &mut Engine,
        system: &mut System,
        at: &StepEnd,
    ) -> Result<Option<Stop>, RunError> {
        write_engine_dumps(engine, system, false)?;
        let every = engine.thermo_every;
        if thermo::due(system.step, every, at.last || at.engine_stop.is_some()) {
            let style = engine.thermo.clone();
            let mut ev = EngineEvaluator::new(engine, system, self.state.started);
            let line = style
                .line(&mut self.state, &mut ev, &mut |w| self.console.warning(w))
                .map_err(RunError::Output)?;
            self.console.line(&line);
            self.console.flush();
            let failed = self.console.log_error();
            if engine.comm.allreduce_or(failed.is_some()) {
                let m = failed.unwrap_or_else(|| "rank 0 cannot write the log file".into());
                return Err(RunError::Output(m));
            }
        }
        if let Some(why) = &at.engine_stop {
            self.console
                .line(&format!("Run stopped at step {}: {why}", system.step));
        }
        Ok(None)
    }

    fn finish(
        &mut self,
        engine: &mut Engine,
        system: &mut System,
        summary: &RunSummary,
        post: bool,
    ) -> Result<(), RunError> {
        for l in super::summary::run_footer(engine, system, summary, post) {
            self.console.line(&l);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantities_parse_and_print() {
        let q = Quantity::parse("c_ke").unwrap().unwrap();
        assert_eq!(
            (q.source, q.id.as_str(), q.index),
            (Source::Compute, "ke", None)
        );
        let q = Quantity::parse("f_ave[2][3]").unwrap().unwrap();
        assert_eq!((q.index, q.index2), (Some(2), Some(3)));
        assert_eq!(q.to_string(), "f_ave[2][3]");
        assert_eq!(Quantity::parse("vx").unwrap(), None);
        assert!(Quantity::parse("c_x[0]").is_err());
        assert!(Quantity::parse("c_x[1").is_err());
        assert!(Quantity::parse("v_a[1]").is_err());
        assert!(Quantity::parse("c_").is_err());
    }
}
