//! The run state and the velocity-Verlet step (LAMMPS `Verlet::setup` and
//! `Verlet::run`), in the order of `docs/architecture.md`, "The step":
//!
//! 1. `initial_integrate` (half kick, drift, velocity estimate: the
//!    integrator fix), `post_integrate` (prescribed wall motion);
//!    every local atom is checked (finite, inside fixed faces);
//! 2. rebuild decision: a candidate step of `neigh_modify every/delay` on
//!    which some atom on some rank moved more than skin/2 (logical-or
//!    reduction), or every candidate with `check no`; a rebuild wraps and
//!    migrates atoms (`exchange`), shrink-wraps the box, sorts atoms
//!    spatially now and then, rebuilds the halos (`borders`) and the
//!    neighbour lists; otherwise `forward(x, v, vest)`;
//! 3. `pre_force` fixes, then a forward of the fields they changed;
//! 4. forces cleared, pair passes with a `forward` after each;
//! 5. `post_force` fixes (gravity, setforce, enforce2d);
//! 6. `final_integrate` (second half kick); time += dt; `end_of_step`;
//!    atoms checked (finite velocity and density); new dt = global minimum
//!    of the fixes' limits (unchanged when no fix limits it); thermo; stop
//!    requests.

use super::check::{any_outside_fixed_faces, check_atoms, drop_outside_fixed_faces};
use super::compute::Compute;
use super::fix::{Fix, FixContext, Hooks};
use super::frozen::{Frozen, Readers};
use super::monitor::{BasicMonitor, RunMonitor, StepEnd};
use super::pair::{Pair, PairContext};
use super::thermo::{self, ThermoStyle, ThermoValues};
use super::threads::ensure_global_pool;
use super::virial::{VirialNeed, VirialPlan};
use super::{RunError, WallTable};
use crate::comm::{Comm, Fields, ReduceOp, SerialComm};
use crate::neighbor::{NearList, NeighborList, RebuildPolicy, SpatialSort};
use crate::output::console::Console;
use crate::system::atoms::Atoms;
use crate::system::domain::Domain;
use crate::system::lattice::Units;
use crate::system::System;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// Steps between two spatial sorts of the local atoms (LAMMPS
/// `atom_modify sort` default); a sort happens at the first rebuild after
/// that many steps, and at the start of every run.
pub const SORT_EVERY: u64 = 1000;

/// `neighbor` and `neigh_modify` settings.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NeighborSettings {
    /// Skin distance; `None` uses the LAMMPS default of the unit system.
    pub skin: Option<f64>,
    /// `every`, `delay`, `check`, `once`.
    pub policy: RebuildPolicy,
    /// `neigh_modify binsize` (`None`: half the list radius).
    pub bin_size: Option<f64>,
    /// `neigh_modify frozen no`: keep the pairs of frozen atoms
    /// ([`super::frozen`]).
    pub keep_frozen: bool,
}

/// LAMMPS's default skin for each unit system (`neighbor` command).
pub fn default_skin(units: Units) -> f64 {
    match units {
        Units::Lj => 0.3,
        Units::Real | Units::Metal | Units::Electron => 2.0,
        Units::Si => 0.001,
        Units::Cgs => 0.1,
        Units::Micro | Units::Nano => 0.1,
    }
}

/// What the `run` command asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// Steps to take (already resolved from `upto`).
    pub steps: u64,
    /// `pre no` (and a valid previous set-up): skip the set-up.
    pub skip_setup: bool,
    /// `post yes`: print the timing summary.
    pub post: bool,
    /// Worker threads from `-nt` (0: all cores).
    pub threads: usize,
    /// `start`/`stop` of the run (for fixes that ramp values over a run).
    pub bounds: Option<(u64, u64)>,
    /// Some variable of the script reads forces (the pairs of frozen atoms
    /// are then kept, [`super::frozen`]).
    pub script_reads_forces: bool,
    /// Some variable of the script names a pressure keyword (the virial is
    /// then tallied, [`super::virial`]).
    pub script_reads_pressure: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            steps: 0,
            skip_setup: false,
            post: true,
            threads: 0,
            bounds: None,
            script_reads_forces: false,
            script_reads_pressure: false,
        }
    }
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock seconds of the step loop.
    pub loop_seconds: f64,
    /// Atoms at the end (all ranks).
    pub atoms: u64,
    /// CPU seconds of this process (all threads) during the loop.
    pub cpu_seconds: f64,
    /// Neighbour-list builds during the loop (the set-up's excluded).
    pub rebuilds: u64,
    /// Builds triggered by the displacement check on the first step it was
    /// asked after the previous build (LAMMPS's "dangerous builds"); `None`
    /// under `neigh_modify check no`.
    pub dangerous: Option<u64>,
    /// Worker threads of the run.
    pub threads: usize,
    /// Why the run stopped early, if a fix asked it to.
    pub stopped: Option<String>,
}

/// Everything a run needs besides the particles: the styles, the
/// communicator, neighbour lists and settings.
pub struct Engine {
    /// The pair style.
    pub pair: Option<Box<dyn Pair>>,
    /// Fixes in the order they were defined.
    pub fixes: Vec<Box<dyn Fix>>,
    /// The communicator.
    pub comm: Box<dyn Comm>,
    /// `neighbor`/`neigh_modify`.
    pub neighbor: NeighborSettings,
    /// `thermo N` (0: only the first and last step of a run).
    pub thermo_every: u64,
    /// Wall surfaces registered by the fixes of the current run.
    pub walls: WallTable,
    /// `start`/`stop` of the current run.
    pub run_bounds: Option<(u64, u64)>,
    /// Computes in the order they were defined.
    pub computes: Vec<Arc<dyn Compute>>,
    /// `thermo_style` and `thermo_modify`.
    pub thermo: ThermoStyle,
    /// A `fix halt ... error soft` stopped a run: later runs take no steps.
    pub halted: bool,
    /// `comm_modify cutoff`: the least halo cutoff (the pair cutoff plus
    /// the skin is used when larger).
    pub ghost_cutoff: Option<f64>,
    /// Time spent in each part of the current run on this rank.
    pub timers: Timers,
    /// Dumps in the order they were defined (written by the run monitor).
    pub dumps: Vec<Box<dyn super::dump::Dump>>,
    /// Steps that are a multiple of one of these always re-neighbour, so
    /// that atoms are wrapped into the box when a restart file is written
    /// there (LAMMPS `Neighbor::decide`, restart check).
    pub reneighbor_every: Vec<u64>,
    /// `newton` pair setting (LAMMPS default on): which pair forces go
    /// into the virial ([`crate::run::Pair`]).
    pub newton_pair: bool,
    /// `newton` bond setting (no bonds in talus; kept for the check that
    /// it does not change after the box exists).
    pub newton_bond: bool,
    /// When the current run tallies the virial.
    virial_plan: VirialPlan,
    /// The virial of the last evaluation that tallied it: its step and
    /// this rank's sum.
    tallied: Option<(u64, [f64; 6])>,
    list: NeighborList,
    /// The neighbours within the pair style's cutoff, for pair styles that
    /// ask for them ([`Pair::near_cutoff`]), rebuilt at every force
    /// evaluation.
    near: NearList,
    /// The frozen atoms of the run and whether their pairs are left out.
    frozen: Frozen,
    sorter: SpatialSort,
    steps_since_build: u64,
    last_sort: Option<u64>,
    rebuilds: u64,
    dangerous: u64,
    /// Warnings of the last set-up ([`super::guards`]), for the monitor.
    setup_warnings: Vec<String>,
    skin: f64,
    setup_valid: bool,
}

impl Default for Engine {
    fn default() -> Self {
        Engine {
            pair: None,
            fixes: Vec::new(),
            comm: Box::new(SerialComm::new()),
            neighbor: NeighborSettings::default(),
            thermo_every: 0,
            walls: WallTable::default(),
            run_bounds: None,
            computes: Vec::new(),
            thermo: ThermoStyle::default(),
            halted: false,
            ghost_cutoff: None,
            timers: Timers::default(),
            dumps: Vec::new(),
            reneighbor_every: Vec::new(),
            newton_pair: true,
            newton_bond: true,
            virial_plan: VirialPlan::default(),
            tallied: None,
            list: NeighborList::new(),
            near: NearList::new(),
            frozen: Frozen::default(),
            sorter: SpatialSort::new(),
            steps_since_build: 0,
            last_sort: None,
            rebuilds: 0,
            dangerous: 0,
            setup_warnings: Vec::new(),
            skin: 0.0,
            setup_valid: false,
        }
    }
}

/// Seconds spent by this rank in the parts of a run (LAMMPS's "MPI task
/// timing breakdown"); `Other` is the rest of the loop.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timers {
    /// Pair passes.
    pub pair: f64,
    /// Neighbour lists and spatial sort.
    pub neigh: f64,
    /// Migration, halos, forward communication and reductions of the step.
    pub comm: f64,
    /// Thermo output and evaluation at the end of steps.
    pub output: f64,
    /// Fix hooks.
    pub modify: f64,
}

impl Timers {
    /// The parts in the order of the breakdown, `Other` last (from the loop
    /// time).
    pub fn parts(&self, loop_seconds: f64) -> [(&'static str, f64); 6] {
        let known = self.pair + self.neigh + self.comm + self.output + self.modify;
        [
            ("Pair", self.pair),
            ("Neigh", self.neigh),
            ("Comm", self.comm),
            ("Output", self.output),
            ("Modify", self.modify),
            ("Other", (loop_seconds - known).max(0.0)),
        ]
    }
}

/// Seconds since `t`, added to `into`.
fn lap(into: &mut f64, t: Instant) {
    *into += t.elapsed().as_secs_f64();
}

/// Calls `call` on every fix that has `hook`, in order.
fn each_fix(
    fixes: &mut [Box<dyn Fix>],
    hook: Hooks,
    system: &mut System,
    pair: Option<&dyn Pair>,
    walls: &mut WallTable,
    comm: &dyn Comm,
    call: impl Fn(&mut dyn Fix, &mut FixContext),
) {
    for fix in fixes.iter_mut() {
        if hook == Hooks::NONE || fix.hooks().contains(hook) {
            let mut ctx = FixContext {
                system,
                pair,
                walls,
                comm,
            };
            call(fix.as_mut(), &mut ctx);
        }
    }
}

impl Engine {
    /// Marks the set-up stale (a style or setting changed): the next run
    /// sets up even with `pre no`.
    pub fn invalidate(&mut self) {
        self.setup_valid = false;
    }

    /// Whether the last set-up is still valid for `run ... pre no`.
    pub fn setup_is_valid(&self) -> bool {
        self.setup_valid
    }

    /// The neighbour list of the last build.
    pub fn neighbor_list(&self) -> &NeighborList {
        &self.list
    }

    /// Neighbour-list builds since the engine was created.
    pub fn rebuild_count(&self) -> u64 {
        self.rebuilds
    }

    /// The frozen atoms of the current (or last) run and whether their
    /// pairs are left out ([`super::frozen`]).
    pub fn frozen(&self) -> &Frozen {
        &self.frozen
    }

    /// Called when something reads forces outside what the run's set-up
    /// checked: true the first time since the run started if it left the
    /// pairs of frozen atoms out (the reader should be warned).
    pub fn frozen_forces_read(&mut self) -> bool {
        self.frozen.warn_once()
    }

    /// The warnings of the last set-up (a fixed time step above the
    /// stability limit, an initial density far from `rho0`), emptied.
    pub fn take_setup_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.setup_warnings)
    }

    /// The skin in use (after the set-up of a run).
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// The last step of the current (or last) run.
    pub fn run_last_step(&self) -> u64 {
        self.virial_plan.last
    }

    /// The virial of the last force evaluation that tallied one: its step
    /// and this rank's sum ([`super::virial`]).
    pub fn tallied_virial(&self) -> Option<(u64, [f64; 6])> {
        self.tallied
    }

    /// The fix with ID `id`.
    pub fn fix(&self, id: &str) -> Option<&dyn Fix> {
        self.fixes.iter().find(|f| f.id() == id).map(|f| f.as_ref())
    }

    /// The compute with ID `id`.
    pub fn compute(&self, id: &str) -> Option<&Arc<dyn Compute>> {
        self.computes.iter().find(|c| c.id() == id)
    }

    /// Runs `opts.steps` steps, printing thermo lines to `console`.
    ///
    /// The whole run executes on a worker thread of the current rayon pool
    /// (the global one, built from `-nt` at the first run), so that the many
    /// short parallel loops of a step are split among workers without a
    /// round trip from an outside thread each time.
    pub fn run(
        &mut self,
        system: &mut System,
        console: &mut Console,
        opts: &RunOptions,
    ) -> Result<RunSummary, RunError> {
        self.run_with(system, opts, &mut BasicMonitor::new(console))
    }

    /// Runs `opts.steps` steps with `monitor` doing the output and the
    /// evaluation of fixes that need the whole simulation (see
    /// [`crate::run::monitor`]).
    pub fn run_with(
        &mut self,
        system: &mut System,
        opts: &RunOptions,
        monitor: &mut dyn RunMonitor,
    ) -> Result<RunSummary, RunError> {
        ensure_global_pool(opts.threads);
        rayon::scope(|_| self.run_in_pool(system, monitor, opts))
    }

    fn run_in_pool(
        &mut self,
        system: &mut System,
        monitor: &mut dyn RunMonitor,
        opts: &RunOptions,
    ) -> Result<RunSummary, RunError> {
        self.run_bounds = opts.bounds;
        let fresh = !(opts.skip_setup && self.setup_valid);
        monitor.before_step(self, system, true)?;
        self.virial_plan = VirialPlan {
            need: VirialNeed::of_run(
                &self.thermo,
                &self.computes,
                &self.fixes,
                opts.script_reads_pressure,
            ),
            thermo_every: self.thermo_every,
            last: system.step + opts.steps,
        };
        // The virial holds the forces between frozen atoms too.
        let virial = self.virial_plan.need != VirialNeed::Never;
        let readers = Readers {
            pair: self.pair.as_deref(),
            fixes: &self.fixes,
            computes: &self.computes,
            dumps: &self.dumps,
            script_reads_forces: opts.script_reads_forces || virial,
            keep: self.neighbor.keep_frozen,
        };
        self.frozen
            .decide(&readers, &system.atoms, self.comm.as_ref());
        if fresh {
            self.setup(system)?;
        } else {
            self.frozen.mark(&system.atoms);
            let step = system.step;
            (self.frozen.fit(&mut self.list, &system.atoms))
                .map_err(|error| RunError::Neighbor { step, error })?;
        }
        monitor.setup(self, system, fresh)?;
        let rebuilds_before = self.rebuilds;
        let dangerous_before = self.dangerous;
        self.timers = Timers::default();
        let started = Instant::now();
        let cpu_started = super::summary::process_cpu_seconds();
        let mut taken = 0;
        let mut stopped = None;
        while taken < opts.steps {
            // Variables are evaluated alike on every rank: an error here
            // is every rank's, and needs no abort.
            monitor.before_step(self, system, false)?;
            if let Err(e) = self.step(system) {
                self.setup_valid = false;
                if self.comm.size() > 1 {
                    // The other ranks wait in the step's next message: stop
                    // them all.
                    eprintln!("ERROR on rank {}: run: {e}", self.comm.rank());
                    self.comm.abort(1);
                }
                return Err(e);
            }
            taken += 1;
            let at = StepEnd {
                last: taken == opts.steps,
                engine_stop: self.stop_request(system),
            };
            let t = Instant::now();
            let stop = monitor.end_of_step(self, system, &at);
            lap(&mut self.timers.output, t);
            let stop = stop?;
            stopped = at.engine_stop.or(stop.map(|s| s.reason));
            if stopped.is_some() {
                break;
            }
        }
        for fix in self.fixes.iter_mut() {
            fix.post_run();
        }
        let summary = RunSummary {
            steps: taken,
            loop_seconds: started.elapsed().as_secs_f64(),
            cpu_seconds: super::summary::process_cpu_seconds() - cpu_started,
            atoms: self.comm.allreduce_sum(system.atoms.nlocal as f64) as u64,
            rebuilds: self.rebuilds - rebuilds_before,
            dangerous: (self.neighbor.policy.check).then_some(self.dangerous - dangerous_before),
            threads: rayon::current_num_threads(),
            stopped,
        };
        monitor.finish(self, system, &summary, opts.post)?;
        Ok(summary)
    }

    /// The values of the built-in thermo line `Step Time Dt Atoms KinEng`.
    pub fn thermo_values(&self, system: &System) -> ThermoValues {
        thermo::values(
            &system.atoms,
            self.comm.as_ref(),
            system.step,
            system.time,
            system.dt,
        )
    }

    /// The set-up of a run: fixes and pair checked, atoms wrapped and
    /// migrated, halos and neighbour lists built, the first forces and the
    /// first time step computed.
    pub fn setup(&mut self, system: &mut System) -> Result<(), RunError> {
        self.setup_valid = false;
        let Some(domain) = system.domain.as_ref() else {
            return Err(RunError::Setup(
                "run needs a simulation box: use create_box (or read a data file) first".into(),
            ));
        };
        self.comm.setup(domain).map_err(|error| RunError::Comm {
            step: system.step,
            error,
        })?;
        self.walls.clear();
        // Wall surfaces are registered anew by the fixes of this run.
        system.atoms.wall.iter_mut().for_each(|w| *w = 0);
        let checked = each_fix_result(
            &mut self.fixes,
            system,
            self.pair.as_deref(),
            &mut self.walls,
            self.comm.as_ref(),
        )
        .and_then(|()| match self.pair.as_mut() {
            Some(pair) => pair.init(system, &self.walls),
            None => Ok(()),
        });
        // Checks of local atoms can fail on some ranks only: agree before
        // the first message of the set-up.
        if self.comm.allreduce_or(checked.is_err()) {
            return Err(checked.err().unwrap_or(RunError::Elsewhere));
        }
        self.skin = self
            .neighbor
            .skin
            .unwrap_or_else(|| default_skin(system.units));
        self.list.set_bin_size(self.neighbor.bin_size);
        self.last_sort = None;
        self.reneighbor(system, true)?;
        let fields = self
            .fixes
            .iter()
            .fold(Fields::NONE, |acc, f| acc | f.forward_fields());
        each_fix(
            &mut self.fixes,
            Hooks::NONE,
            system,
            self.pair.as_deref(),
            &mut self.walls,
            self.comm.as_ref(),
            |f, ctx| f.setup_pre_force(ctx),
        );
        self.comm.forward(&mut system.atoms, fields);
        self.compute_forces(system, system.step, 0.0)?;
        each_fix(
            &mut self.fixes,
            Hooks::NONE,
            system,
            self.pair.as_deref(),
            &mut self.walls,
            self.comm.as_ref(),
            |f, ctx| f.setup_post_force(ctx),
        );
        check_atoms(&system.atoms, self.fixed_faces(system), system.step, true)?;
        let limited = self.update_dt(system)?;
        if let Some(pair) = self.pair.as_deref() {
            let (atoms, comm) = (&system.atoms, self.comm.as_ref());
            self.setup_warnings = super::guards::density_warnings(pair, atoms, comm);
            if !limited {
                let fixed = super::guards::fixed_dt_warning(pair, atoms, comm, system.dt);
                self.setup_warnings.extend(fixed);
            }
        }
        self.setup_valid = true;
        Ok(())
    }

    /// Whether atoms beyond a fixed face are lost (`thermo_modify lost warn`
    /// or `ignore`) rather than an error.
    fn loses_atoms(&self) -> bool {
        self.thermo.lost != super::thermo::Lost::Error
    }

    /// The domain whose fixed faces the checks of the step enforce: none
    /// when atoms beyond them are lost at the next rebuild instead.
    fn fixed_faces<'a>(&self, system: &'a System) -> Option<&'a Domain> {
        system.domain.as_ref().filter(|_| !self.loses_atoms())
    }

    /// Wraps and migrates atoms, shrink-wraps the box, sorts (now and then),
    /// builds halos and neighbour lists.
    /// At the set-up (`anywhere`), atoms may go to any rank.
    fn reneighbor(&mut self, system: &mut System, anywhere: bool) -> Result<(), RunError> {
        let step = system.step;
        let atoms = &mut system.atoms;
        atoms.truncate_halo();
        let Some(domain) = system.domain.as_mut() else {
            return Err(RunError::Setup("no simulation box".into()));
        };
        if self.loses_atoms() {
            drop_outside_fixed_faces(atoms, domain);
        }
        shrink_wrap(domain, atoms, self.comm.as_ref()).map_err(|m| RunError::Unstable {
            step,
            tag: 0,
            cause: m,
        })?;
        let t = Instant::now();
        let setup = anywhere;
        let mut anywhere = anywhere;
        let request = self
            .fixes
            .iter_mut()
            .find_map(|f| f.balance_dims(step, setup));
        if let Some((dims, thresh)) = request {
            // Cuts from the atoms' positions after a full migration, so
            // that every rank counts its own atoms.
            let comm = self.comm.as_mut();
            if setup {
                comm.redistribute(atoms, domain)
                    .map_err(|error| RunError::Comm { step, error })?;
            }
            if crate::comm::balance::imbalance(comm, atoms.nlocal) > thresh {
                let splits = crate::comm::balance::shift_splits(comm, atoms, domain, &dims);
                comm.set_splits(Some(splits));
                anywhere = true;
            }
        }
        let migrated = if anywhere {
            self.comm.redistribute(atoms, domain)
        } else {
            self.comm.exchange(atoms, domain)
        };
        lap(&mut self.timers.comm, t);
        migrated.map_err(|error| RunError::Comm { step, error })?;
        let Some(pair) = self.pair.as_deref() else {
            return Ok(());
        };
        let cutoff = pair.cutoff();
        let radius = cutoff + self.skin;
        let t = Instant::now();
        let sort_due = self.last_sort.is_none_or(|s| step >= s + SORT_EVERY);
        if sort_due && atoms.nlocal > 1 {
            let perm = self
                .sorter
                .compute(&atoms.x, &atoms.tag, atoms.nlocal, 0.5 * radius)
                .map_err(|error| RunError::Neighbor { step, error })?
                .to_vec();
            atoms.permute_local(&perm);
            self.last_sort = Some(step);
        }
        lap(&mut self.timers.neigh, t);
        let t = Instant::now();
        let halo = radius.max(self.ghost_cutoff.unwrap_or(0.0));
        let bordered = self.comm.borders(atoms, domain, halo);
        lap(&mut self.timers.comm, t);
        bordered.map_err(|error| RunError::Comm { step, error })?;
        let t = Instant::now();
        self.frozen.mark(atoms);
        let (x, tag, pairs) = (&atoms.x, &atoms.tag, self.frozen.pairs());
        let built = (self.list).build_pairs(x, tag, atoms.nlocal, cutoff, self.skin, pairs);
        lap(&mut self.timers.neigh, t);
        built.map_err(|error| RunError::Neighbor { step, error })?;
        self.frozen.built();
        self.steps_since_build = 0;
        self.rebuilds += 1;
        Ok(())
    }

    /// Clears forces and the SPH rates `drho`, `desph` (LAMMPS
    /// `force_clear`) and runs the pair passes for the forces of step
    /// `force_step`, `dt` after the previous evaluation (0 at a run's set-up),
    /// forwarding between them.
    fn compute_forces(
        &mut self,
        system: &mut System,
        force_step: u64,
        dt: f64,
    ) -> Result<(), RunError> {
        let atoms = &mut system.atoms;
        atoms
            .f
            .par_iter_mut()
            .for_each(|f| *f = nalgebra::Vector3::zeros());
        atoms.drho.par_iter_mut().for_each(|d| *d = 0.0);
        atoms.desph.par_iter_mut().for_each(|d| *d = 0.0);
        let Some(pair) = self.pair.as_deref() else {
            return Ok(());
        };
        let frozen = self.frozen.atoms();
        let setup = force_step == system.step;
        let tally = pair.tallies_virial() && self.virial_plan.wants(force_step, setup);
        let mut virial = [0.0; 6];
        match pair.near_cutoff() {
            Some(cutoff) => {
                let t = Instant::now();
                self.near.build(&self.list, &system.atoms.x, cutoff);
                lap(&mut self.timers.pair, t);
            }
            None => self.near.invalidate(),
        }
        for k in 0..pair.passes() {
            let mut ctx = PairContext {
                atoms: &mut system.atoms,
                neighbors: &self.list,
                near: &self.near,
                frozen,
                regions: &system.regions,
                walls: &self.walls,
                dimension: system.dimension,
                step: system.step,
                force_step,
                dt,
                virial: tally.then_some(virial),
                newton_pair: self.newton_pair,
            };
            let t = Instant::now();
            let computed = pair.compute(k, &mut ctx);
            if let Some(v) = ctx.virial {
                virial = v;
            }
            lap(&mut self.timers.pair, t);
            computed?;
            let t = Instant::now();
            self.comm.forward(&mut system.atoms, pair.forward_after(k));
            lap(&mut self.timers.comm, t);
        }
        if tally {
            self.tallied = Some((force_step, virial));
        }
        Ok(())
    }

    /// One velocity-Verlet step.
    pub fn step(&mut self, system: &mut System) -> Result<(), RunError> {
        let next = system.step + 1;
        let pair = self.pair.as_deref();
        let comm = self.comm.as_ref();
        let t = Instant::now();
        each_fix(
            &mut self.fixes,
            Hooks::INITIAL_INTEGRATE,
            system,
            pair,
            &mut self.walls,
            comm,
            |f, c| f.initial_integrate(c),
        );
        each_fix(
            &mut self.fixes,
            Hooks::POST_INTEGRATE,
            system,
            pair,
            &mut self.walls,
            comm,
            |f, c| f.post_integrate(c),
        );
        lap(&mut self.timers.modify, t);
        check_atoms(&system.atoms, self.fixed_faces(system), next, false)?;

        self.steps_since_build += 1;
        let t = Instant::now();
        // An atom beyond a fixed face is dropped by the rebuild.
        let lost = self.loses_atoms()
            && comm.allreduce_or(any_outside_fixed_faces(
                &system.atoms,
                system.domain.as_ref(),
            ));
        let forced =
            lost || (self.reneighbor_every.iter()).any(|&n| n > 0 && next.is_multiple_of(n));
        let policy = &self.neighbor.policy;
        let moved = pair.is_some() && !forced && {
            let list = &self.list;
            let x = &system.atoms.x[..system.atoms.nlocal];
            let half = 0.5 * self.skin;
            policy.should_rebuild(self.steps_since_build, || {
                comm.allreduce_or(list.max_displacement_sq(x) > half * half)
            })
        };
        let rebuild = lost || (pair.is_some() && (forced || moved));
        // LAMMPS's "dangerous" build: the check found an atom too far on
        // the first step it was asked, so it may have been too far before.
        let first_checked = u64::from(policy.every.max(policy.delay));
        if moved && policy.check && self.steps_since_build == first_checked {
            self.dangerous += 1;
        }
        lap(&mut self.timers.comm, t);
        if rebuild {
            self.reneighbor(system, false)
                .map_err(|e| at_step(e, next))?;
        } else {
            let t = Instant::now();
            self.comm
                .forward(&mut system.atoms, Fields::X | Fields::V | Fields::VEST);
            lap(&mut self.timers.comm, t);
        }

        let pair = self.pair.as_deref();
        let comm = self.comm.as_ref();
        let t = Instant::now();
        each_fix(
            &mut self.fixes,
            Hooks::PRE_FORCE,
            system,
            pair,
            &mut self.walls,
            comm,
            |f, c| f.pre_force(c),
        );
        let fields = self
            .fixes
            .iter()
            .fold(Fields::NONE, |acc, f| acc | f.forward_fields());
        self.comm.forward(&mut system.atoms, fields);
        lap(&mut self.timers.modify, t);
        let dt = system.dt;
        self.compute_forces(system, next, dt)
            .map_err(|e| at_step(e, next))?;

        let pair = self.pair.as_deref();
        let comm = self.comm.as_ref();
        let t = Instant::now();
        each_fix(
            &mut self.fixes,
            Hooks::POST_FORCE,
            system,
            pair,
            &mut self.walls,
            comm,
            |f, c| f.post_force(c),
        );
        each_fix(
            &mut self.fixes,
            Hooks::FINAL_INTEGRATE,
            system,
            pair,
            &mut self.walls,
            comm,
            |f, c| f.final_integrate(c),
        );
        system.time += system.dt;
        system.step = next;
        each_fix(
            &mut self.fixes,
            Hooks::END_OF_STEP,
            system,
            pair,
            &mut self.walls,
            comm,
            |f, c| f.end_of_step(c),
        );
        lap(&mut self.timers.modify, t);
        check_atoms(&system.atoms, self.fixed_faces(system), next, true)?;
        let t = Instant::now();
        let updated = self.update_dt(system);
        lap(&mut self.timers.modify, t);
        updated.map(|_| ())
    }

    /// The new time step: the global minimum of the fixes' limits. Returns
    /// whether some fix limits it (false: the step is `timestep`'s).
    fn update_dt(&mut self, system: &mut System) -> Result<bool, RunError> {
        let mut limit = f64::INFINITY;
        let mut any = false;
        for fix in &self.fixes {
            let ctx = FixContext {
                system,
                pair: self.pair.as_deref(),
                walls: &mut self.walls,
                comm: self.comm.as_ref(),
            };
            if let Some(dt) = fix.dt_limit(&ctx) {
                any = true;
                limit = limit.min(dt);
            }
        }
        // A rank without atoms has no limit: agree on whether any rank has
        // one, in the same reduction (min of -1 = some rank limits dt).
        let mut v = [limit, if any { -1.0 } else { 0.0 }];
        self.comm.allreduce_slice(&mut v, ReduceOp::Min);
        if v[1] == 0.0 {
            return Ok(false);
        }
        let dt = v[0];
        if dt.is_finite() {
            if dt <= 0.0 {
                return Err(RunError::Unstable {
                    step: system.step,
                    tag: 0,
                    cause: format!("got a time step of {dt} from the time-step limits"),
                });
            }
            system.dt = dt;
        }
        Ok(true)
    }

    fn stop_request(&mut self, system: &mut System) -> Option<String> {
        let mut why = None;
        for fix in &self.fixes {
            let ctx = FixContext {
                system,
                pair: self.pair.as_deref(),
                walls: &mut self.walls,
                comm: self.comm.as_ref(),
            };
            if let Some(w) = fix.stop_request(&ctx) {
                why.get_or_insert(format!("fix {} ({}): {w}", fix.id(), fix.style()));
            }
        }
        let any = self.comm.allreduce_or(why.is_some());
        if any && why.is_none() {
            why = Some("a fix on another rank asked to stop".into());
        }
        why
    }
}

/// `Fix::init` of every fix, in order, stopping at the first error.
fn each_fix_result(
    fixes: &mut [Box<dyn Fix>],
    system: &mut System,
    pair: Option<&dyn Pair>,
    walls: &mut WallTable,
    comm: &dyn Comm,
) -> Result<(), RunError> {
    for fix in fixes.iter_mut() {
        let mut ctx = FixContext {
            system,
            pair,
            walls,
            comm,
        };
        fix.init(&mut ctx)?;
    }
    Ok(())
}

/// Sets the step of errors raised while reneighbouring during a step.
fn at_step(e: RunError, step: u64) -> RunError {
    match e {
        RunError::Comm { error, .. } => RunError::Comm { step, error },
        RunError::Neighbor { error, .. } => RunError::Neighbor { step, error },
        RunError::Unstable { tag, cause, .. } => RunError::Unstable { step, tag, cause },
        other => other,
    }
}

/// Shrink-wraps the shrink faces of `domain` around the local atoms (global
/// extent by reduction).
fn shrink_wrap(domain: &mut Domain, atoms: &Atoms, comm: &dyn Comm) -> Result<(), String> {
    let shrinks = (0..3).any(|d| domain.boundary(d).iter().any(|b| b.is_shrink()));
    if !shrinks {
        return Ok(());
    }
    let n = atoms.nlocal;
    let mut ext = [
        f64::INFINITY,
        f64::INFINITY,
        f64::INFINITY,
        f64::INFINITY,
        f64::INFINITY,
        f64::INFINITY,
    ];
    for x in &atoms.x[..n] {
        for d in 0..3 {
            ext[d] = ext[d].min(x[d]);
            ext[3 + d] = ext[3 + d].min(-x[d]);
        }
    }
    comm.allreduce_slice(&mut ext, ReduceOp::Min);
    if ext[0].is_infinite() {
        return Ok(());
    }
    let lo = nalgebra::Vector3::new(ext[0], ext[1], ext[2]);
    let hi = nalgebra::Vector3::new(-ext[3], -ext[4], -ext[5]);
    domain.shrink_wrap_to_extent(&lo, &hi)
}
