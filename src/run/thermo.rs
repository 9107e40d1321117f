//! Thermodynamic output (LAMMPS `thermo_style`, `thermo_modify`): the
//! columns of a style, their values and the layout of the lines.
//!
//! Layout: a header line of column names, then one line per output step;
//! the first column is right-aligned in 10 characters, the others in 14,
//! separated by one space; floats print as `%.8g`, integers in full, unless
//! `thermo_modify format` says otherwise. Every sum over atoms is taken in
//! fixed blocks ([`deterministic_sum`]), so lines are identical for any
//! number of threads.
//!
//! talus's `thermo_style one` is `step time dt atoms ke` (LAMMPS: `step
//! temp epair emol etotal press`; granular SPH has no temperature and no
//! potential energy, and the adaptive time step makes `time` and `dt`
//! the useful columns).
//!
//! `temp`, `ke` and `press` are LAMMPS's ([`super::pressure`]: `thermo_temp`
//! and `thermo_press` of group all); the pair styles of talus tally no
//! potential energy (neither do LAMMPS's SPH styles), so `pe`, `evdwl` and
//! the other energies are 0 and `etotal` is `ke`. With `sph/granular`,
//! which has no virial, `press` and `pxx` ... are the volume-weighted mean
//! stress instead ([`mean_stress_pressure`]).

use super::monitor::{Evaluator, Quantity};
use super::pressure;
use crate::comm::Comm;
use crate::system::atoms::Atoms;
use crate::system::lattice::Units;
use rayon::prelude::*;
use std::fmt;
use std::sync::Arc;
use std::time::Instant;

/// Column names of the built-in `thermo_style one`.
pub const COLUMNS: [&str; 5] = ["Step", "Time", "Dt", "Atoms", "KinEng"];

/// Atoms per block of the deterministic sums.
const SUM_BLOCK: usize = 4096;

/// One line of thermo values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThermoValues {
    /// Step.
    pub step: u64,
    /// Simulated time.
    pub time: f64,
    /// Current time step.
    pub dt: f64,
    /// Number of atoms (all ranks, halos excluded).
    pub atoms: u64,
    /// Kinetic energy `sum 1/2 m v^2` of all atoms.
    pub kinetic: f64,
}

/// A sum over local atoms that does not depend on the thread count: fixed
/// blocks summed in order, then the block sums in order.
pub fn deterministic_sum(n: usize, term: impl Fn(usize) -> f64 + Sync) -> f64 {
    let blocks: Vec<f64> = (0..n.div_ceil(SUM_BLOCK))
        .into_par_iter()
        .map(|b| {
            (b * SUM_BLOCK..((b + 1) * SUM_BLOCK).min(n))
                .map(&term)
                .sum()
        })
        .collect();
    blocks.iter().sum()
}

/// Kinetic energy of the local atoms, summed over ranks.
pub fn kinetic_energy(atoms: &Atoms, comm: &dyn Comm) -> f64 {
    let local = deterministic_sum(atoms.nlocal, |i| {
        0.5 * atoms.mass[i] * atoms.v[i].norm_squared()
    });
    comm.allreduce_sum(local)
}

/// The values of the current state.
pub fn values(atoms: &Atoms, comm: &dyn Comm, step: u64, time: f64, dt: f64) -> ThermoValues {
    ThermoValues {
        step,
        time,
        dt,
        atoms: comm.allreduce_sum(atoms.nlocal as f64) as u64,
        kinetic: kinetic_energy(atoms, comm),
    }
}

/// The header line.
pub fn header() -> String {
    let mut s = format!("{:>10}", COLUMNS[0]);
    for c in &COLUMNS[1..] {
        s.push_str(&format!(" {c:>14}"));
    }
    s
}

/// One line of values, aligned under [`header`].
pub fn line(v: &ThermoValues) -> String {
    format!(
        "{:>10} {:>14} {:>14} {:>14} {:>14}",
        v.step,
        format_g(v.time, 8),
        format_g(v.dt, 8),
        v.atoms,
        format_g(v.kinetic, 8)
    )
}

/// C's `%.{precision}g`.
pub fn format_g(x: f64, precision: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let p = precision.max(1);
    let sci = format!("{:.*e}", p - 1, x);
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if exp < -4 || exp >= p as i32 {
        let m = trim_zeros(mantissa);
        format!("{m}e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs())
    } else {
        let decimals = (p as i32 - 1 - exp).max(0) as usize;
        trim_zeros(&format!("{x:.decimals$}")).to_string()
    }
}

/// The shortest text that reads back as `x`, written like `%g` (fixed
/// notation for exponents -4 <= e < 16, else `1.5e-07`): how LAMMPS's
/// `fmt::format("{}")` prints a double in messages.
pub fn format_shortest(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".to_string();
    }
    for p in 1..=17 {
        let sci = format!("{:.*e}", p - 1, x);
        if sci.parse::<f64>().ok() == Some(x) {
            let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
            let exp: i32 = exp.parse().unwrap_or(0);
            if !(-4..16).contains(&exp) {
                let m = trim_zeros(mantissa);
                return format!("{m}e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs());
            }
            let decimals = (p as i32 - 1 - exp).max(0) as usize;
            return trim_zeros(&format!("{x:.decimals$}")).to_string();
        }
    }
    format!("{x}")
}

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// LAMMPS `force->mvv2e`: mass * velocity^2 to energy units (the same
/// table as `velocity`).
pub fn mvv2e(units: Units) -> f64 {
    match units {
        Units::Real => 48.88821291 * 48.88821291,
        Units::Metal => 1.0364269e-4,
        Units::Electron => 1.06657236,
        _ => 1.0,
    }
}

/// LAMMPS `force->boltz`: Boltzmann's constant in the energy/temperature
/// units of `units`.
pub fn boltz(units: Units) -> f64 {
    match units {
        Units::Lj => 1.0,
        Units::Real => 0.0019872067,
        Units::Metal => 8.617343e-5,
        Units::Si => 1.3806504e-23,
        Units::Cgs => 1.3806504e-16,
        Units::Electron => 3.16681534e-6,
        Units::Micro => 1.3806504e-8,
        Units::Nano => 0.013806504,
    }
}

/// LAMMPS `force->nktv2p`: (atoms * energy / volume) to pressure units.
pub fn nktv2p(units: Units) -> f64 {
    match units {
        Units::Real => 68568.415,
        Units::Metal => 1.6021765e6,
        Units::Electron => 2.94210108e13,
        _ => 1.0,
    }
}

/// LAMMPS `force->ftm2v`: force / mass * time to velocity units.
pub fn ftm2v(units: Units) -> f64 {
    match units {
        Units::Real => 1.0 / 48.88821291 / 48.88821291,
        Units::Metal => 1.0 / 1.0364269e-4,
        Units::Electron => 0.937582899,
        _ => 1.0,
    }
}

/// A format chosen with `thermo_modify format`, applied to one value.
pub type UserFormat = Arc<dyn Fn(f64) -> String + Send + Sync>;

/// `thermo_modify lost`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Lost {
    /// Stop with an error (the default).
    #[default]
    Error,
    /// Warn once and go on with the new count.
    Warn,
    /// Go on silently.
    Ignore,
}

/// A built-in thermo keyword.
#[derive(Debug, PartialEq, Eq)]
pub struct Builtin {
    /// The keyword.
    pub name: &'static str,
    /// Its column name (as LAMMPS prints it).
    pub header: &'static str,
    /// Printed as an integer.
    pub int: bool,
    /// Divided by the atom count under `thermo_modify norm yes`.
    pub extensive: bool,
}

const fn b(name: &'static str, header: &'static str, int: bool, extensive: bool) -> Builtin {
    Builtin {
        name,
        header,
        int,
        extensive,
    }
}

/// The built-in keywords.
pub const BUILTINS: &[Builtin] = &[
    b("step", "Step", true, false),
    b("elapsed", "Elapsed", true, false),
    b("elaplong", "Elaplong", true, false),
    b("dt", "Dt", false, false),
    b("time", "Time", false, false),
    b("cpu", "CPU", false, false),
    b("tpcpu", "T/CPU", false, false),
    b("spcpu", "S/CPU", false, false),
    b("atoms", "Atoms", true, false),
    b("cpuremain", "CPULeft", false, false),
    b("temp", "Temp", false, false),
    b("ke", "KinEng", false, true),
    b("pe", "PotEng", false, true),
    b("etotal", "TotEng", false, true),
    b("enthalpy", "Enthalpy", false, true),
    b("evdwl", "E_vdwl", false, true),
    b("ecoul", "E_coul", false, true),
    b("epair", "E_pair", false, true),
    b("ebond", "E_bond", false, true),
    b("eangle", "E_angle", false, true),
    b("edihed", "E_dihed", false, true),
    b("eimp", "E_impro", false, true),
    b("emol", "E_mol", false, true),
    b("elong", "E_long", false, true),
    b("etail", "E_tail", false, true),
    b("press", "Press", false, false),
    b("pxx", "Pxx", false, false),
    b("pyy", "Pyy", false, false),
    b("pzz", "Pzz", false, false),
    b("pxy", "Pxy", false, false),
    b("pxz", "Pxz", false, false),
    b("pyz", "Pyz", false, false),
    b("vol", "Volume", false, false),
    b("density", "Density", false, false),
    b("lx", "Lx", false, false),
    b("ly", "Ly", false, false),
    b("lz", "Lz", false, false),
    b("xlo", "Xlo", false, false),
    b("xhi", "Xhi", false, false),
    b("ylo", "Ylo", false, false),
    b("yhi", "Yhi", false, false),
    b("zlo", "Zlo", false, false),
    b("zhi", "Zhi", false, false),
    b("xy", "Xy", false, false),
    b("xz", "Xz", false, false),
    b("yz", "Yz", false, false),
    b("cella", "Cella", false, false),
    b("cellb", "Cellb", false, false),
    b("cellc", "Cellc", false, false),
    b("cellalpha", "CellAlpha", false, false),
    b("cellbeta", "CellBeta", false, false),
    b("cellgamma", "CellGamma", false, false),
    b("xlat", "Xlat", false, false),
    b("ylat", "Ylat", false, false),
    b("zlat", "Zlat", false, false),
];

/// The keywords of `thermo_style one` in talus.
pub const ONE: &[&str] = &["step", "time", "dt", "atoms", "ke"];

/// What a column shows.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ThermoKey {
    /// A built-in keyword.
    Builtin(&'static Builtin),
    /// `c_ID`, `c_ID[i]`, `f_ID`, `f_ID[i]`, `f_ID[i][j]`, `v_name`.
    Data(Quantity),
}

impl ThermoKey {
    /// Parses a `thermo_style custom` keyword.
    pub fn parse(word: &str) -> Result<ThermoKey, String> {
        if let Some(q) = Quantity::parse(word)? {
            return Ok(ThermoKey::Data(q));
        }
        BUILTINS
            .iter()
            .find(|b| b.name == word)
            .map(ThermoKey::Builtin)
            .ok_or_else(|| format!("unknown thermo keyword '{word}'"))
    }

    /// The column name.
    pub fn header(&self) -> String {
        match self {
            ThermoKey::Builtin(b) => b.header.to_string(),
            ThermoKey::Data(q) => q.to_string(),
        }
    }

    fn is_int(&self) -> bool {
        matches!(self, ThermoKey::Builtin(b) if b.int)
    }
}

/// The thermo settings: `thermo_style` columns and `thermo_modify` options.
#[derive(Clone)]
pub struct ThermoStyle {
    /// `one` or `custom`.
    pub style: &'static str,
    /// The columns.
    pub keys: Vec<ThermoKey>,
    /// `norm yes|no`; `None`: the LAMMPS default (yes for lj units).
    pub norm: Option<bool>,
    /// `flush yes`: flush screen and log after every line.
    pub flush: bool,
    /// `lost`.
    pub lost: Lost,
    /// `format int`.
    pub format_int: Option<UserFormat>,
    /// `format float`.
    pub format_float: Option<UserFormat>,
    /// `format line`: one format per column, in order.
    pub format_line: Vec<UserFormat>,
    /// `format N`: formats of single columns (index N - 1).
    pub format_column: Vec<Option<UserFormat>>,
}

impl fmt::Debug for ThermoStyle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ThermoStyle")
            .field("style", &self.style)
            .field("keys", &self.keys)
            .field("norm", &self.norm)
            .field("flush", &self.flush)
            .field("lost", &self.lost)
            .finish_non_exhaustive()
    }
}

impl Default for ThermoStyle {
    fn default() -> Self {
        Self::one()
    }
}

/// A value of a column.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ThermoValue {
    /// An integer column.
    Int(i64),
    /// A float column.
    Float(f64),
}

impl ThermoValue {
    /// As a float.
    pub fn as_f64(self) -> f64 {
        match self {
            ThermoValue::Int(i) => i as f64,
            ThermoValue::Float(x) => x,
        }
    }
}

/// What the thermo lines of one run remember: the clock of `cpu`,
/// `tpcpu`, `spcpu`, the atom count for `lost`, the start of `elapsed`.
#[derive(Clone, Debug, Default)]
pub struct ThermoState {
    /// When the step loop started (`None` for the set-up line: cpu = 0).
    pub started: Option<Instant>,
    /// cpu seconds, time and step at the previous line (tpcpu, spcpu).
    last: Option<(f64, f64, u64)>,
    /// The atom count the run started with.
    pub natoms: u64,
    /// Whether `lost warn` has warned.
    warned: bool,
    /// First step of the run (`elapsed`).
    pub first_step: u64,
    /// `run start` (`elaplong`).
    pub start_step: u64,
}

impl ThermoState {
    /// At the set-up of a run: the atom count and first step; the clock
    /// starts with [`ThermoState::start_clock`].
    pub fn start(&mut self, ev: &mut dyn Evaluator, bounds: Option<(u64, u64)>) {
        let sys = ev.system();
        self.first_step = sys.step;
        self.start_step = bounds.map_or(sys.step, |b| b.0);
        self.natoms = ev.comm().allreduce_sum(sys.atoms.nlocal as f64) as u64;
        self.started = None;
        self.last = None;
    }

    /// When the step loop starts.
    pub fn start_clock(&mut self) {
        self.started = Some(Instant::now());
    }

    fn cpu(&self) -> f64 {
        self.started.map_or(0.0, |t| t.elapsed().as_secs_f64())
    }
}

/// Whether step `step` prints a thermo line with `thermo every`
/// (0: only the first and last steps).
pub fn due(step: u64, every: u64, last: bool) -> bool {
    last || (every > 0 && step.is_multiple_of(every))
}

/// The volume-weighted mean stress of all atoms, as a pressure tensor
/// `P = -sum V sigma / sum V` with `V = m / rho` (granular SPH has no
/// virial; this is the mean Cauchy stress of Eq. 2 with the sign of a
/// pressure). Returns `[pxx, pyy, pzz, pxy, pxz, pyz]`.
pub fn mean_stress_pressure(atoms: &Atoms, comm: &dyn Comm) -> [f64; 6] {
    const IJ: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
    let n = atoms.nlocal;
    let vol = |i: usize| {
        if atoms.rho[i] > 0.0 {
            atoms.mass[i] / atoms.rho[i]
        } else {
            0.0
        }
    };
    let mut sums = [0.0; 7];
    sums[6] = deterministic_sum(n, vol);
    for (k, (a, b)) in IJ.iter().enumerate() {
        sums[k] = deterministic_sum(n, |i| vol(i) * atoms.stress[i][(*a, *b)]);
    }
    comm.allreduce_slice(&mut sums, crate::comm::ReduceOp::Sum);
    if sums[6] <= 0.0 {
        return [0.0; 6];
    }
    let mut p = [0.0; 6];
    for k in 0..6 {
        p[k] = -sums[k] / sums[6];
    }
    p
}

impl ThermoStyle {
    /// `thermo_style one`.
    pub fn one() -> Self {
        let keys = ONE
            .iter()
            .map(|k| ThermoKey::parse(k).expect("built-in keyword"))
            .collect();
        Self::with_keys("one", keys)
    }

    /// `thermo_style custom` with `keys` (thermo_modify settings reset).
    pub fn custom(keys: Vec<ThermoKey>) -> Self {
        Self::with_keys("custom", keys)
    }

    fn with_keys(style: &'static str, keys: Vec<ThermoKey>) -> Self {
        ThermoStyle {
            style,
            keys,
            norm: None,
            flush: false,
            lost: Lost::Error,
            format_int: None,
            format_float: None,
            format_line: Vec::new(),
            format_column: Vec::new(),
        }
    }

    fn width(column: usize) -> usize {
        if column == 0 {
            10
        } else {
            14
        }
    }

    /// The header line.
    pub fn header(&self) -> String {
        let mut s = String::new();
        for (k, key) in self.keys.iter().enumerate() {
            if k > 0 {
                s.push(' ');
            }
            s.push_str(&format!("{:>w$}", key.header(), w = Self::width(k)));
        }
        s
    }

    /// Whether extensive values are divided by the atom count.
    pub fn normalizes(&self, units: Units) -> bool {
        self.norm.unwrap_or(units == Units::Lj)
    }

    /// The values of the columns now. `warn` receives `lost warn` messages.
    pub fn values(
        &self,
        state: &mut ThermoState,
        ev: &mut dyn Evaluator,
        warn: &mut dyn FnMut(&str),
    ) -> Result<Vec<ThermoValue>, String> {
        let natoms = ev.comm().allreduce_sum(ev.system().atoms.nlocal as f64) as u64;
        if natoms != state.natoms {
            let msg = format!("Lost atoms: original {} current {natoms}", state.natoms);
            match self.lost {
                Lost::Error => return Err(msg),
                Lost::Warn => {
                    if !state.warned {
                        warn(&msg);
                        state.warned = true;
                    }
                }
                Lost::Ignore => {}
            }
            state.natoms = natoms;
        }
        let norm = natoms > 0 && self.normalizes(ev.system().units);
        let cpu = state.cpu();
        let mut pressure: Option<LinePressure> = None;
        let mut out = Vec::with_capacity(self.keys.len());
        for key in &self.keys {
            let v = match key {
                ThermoKey::Data(q) => {
                    let x = ev.scalar(q)?;
                    ThermoValue::Float(if norm && ev.is_extensive(q) {
                        x / natoms as f64
                    } else {
                        x
                    })
                }
                ThermoKey::Builtin(b) => {
                    builtin_value(b, ev, state, natoms, norm, cpu, &mut pressure)?
                }
            };
            out.push(v);
        }
        let sys = ev.system();
        state.last = Some((cpu, sys.time, sys.step));
        Ok(out)
    }

    /// The values formatted as one line under [`ThermoStyle::header`].
    pub fn format(&self, values: &[ThermoValue]) -> String {
        let mut s = String::new();
        for (k, (key, v)) in self.keys.iter().zip(values).enumerate() {
            if k > 0 {
                s.push(' ');
            }
            let user = self
                .format_column
                .get(k)
                .cloned()
                .flatten()
                .or_else(|| {
                    if key.is_int() {
                        self.format_int.clone()
                    } else {
                        self.format_float.clone()
                    }
                })
                .or_else(|| self.format_line.get(k).cloned());
            let text = match (user, v) {
                (Some(f), v) => f(v.as_f64()),
                (None, ThermoValue::Int(i)) => i.to_string(),
                (None, ThermoValue::Float(x)) => format_g(*x, 8),
            };
            s.push_str(&format!("{text:>w$}", w = Self::width(k)));
        }
        s
    }

    /// The values now, formatted.
    pub fn line(
        &self,
        state: &mut ThermoState,
        ev: &mut dyn Evaluator,
        warn: &mut dyn FnMut(&str),
    ) -> Result<String, String> {
        let v = self.values(state, ev, warn)?;
        Ok(self.format(&v))
    }
}

/// The value of built-in keyword `name` in a formula, as the thermo line
/// would print it now (normalised likewise; `cpu` and its kin are those of
/// no run). `None` when `name` is not a built-in keyword.
pub fn formula_value(name: &str, ev: &mut dyn Evaluator) -> Option<Result<f64, String>> {
    let b = BUILTINS.iter().find(|b| b.name == name)?;
    let natoms = ev.comm().allreduce_sum(ev.system().atoms.nlocal as f64) as u64;
    let norm = natoms > 0 && ev.engine().thermo.normalizes(ev.system().units);
    let state = ThermoState::default();
    let mut pressure = None;
    Some(builtin_value(b, ev, &state, natoms, norm, 0.0, &mut pressure).map(ThermoValue::as_f64))
}

/// The pressure of a thermo line: LAMMPS's `thermo_press` from the virial,
/// or the mean stress where the pair style has no virial.
#[derive(Clone, Copy, Debug)]
pub struct LinePressure {
    /// `press`.
    pub scalar: f64,
    /// `pxx pyy pzz pxy pxz pyz`.
    pub tensor: [f64; 6],
}

/// The pressure of the current state, computed once per line.
fn thermo_pressure(
    ev: &dyn Evaluator,
    memo: &mut Option<LinePressure>,
) -> Result<LinePressure, String> {
    if let Some(p) = memo {
        return Ok(*p);
    }
    let (sys, comm) = (ev.system(), ev.comm());
    let p = match super::virial::global(ev.engine(), sys)? {
        Some(w) => {
            let sums = pressure::kinetic_sums(&sys.atoms, u32::MAX, comm, true);
            let t = pressure::temperature(&sums, sys.dimension, sys.units);
            let k = pressure::kinetic_tensor(&sums, sys.units);
            LinePressure {
                scalar: pressure::pressure_scalar(sys, &w, Some(&t)),
                tensor: pressure::pressure_tensor(sys, &w, Some(&k)),
            }
        }
        None => {
            let p = mean_stress_pressure(&sys.atoms, comm);
            let d = sys.dimension.clamp(2, 3);
            LinePressure {
                scalar: p[..d].iter().sum::<f64>() / d as f64,
                tensor: p,
            }
        }
    };
    *memo = Some(p);
    Ok(p)
}

/// The box volume (the area in 2d), as LAMMPS's thermo `vol`.
fn volume(sys: &crate::system::System) -> f64 {
    sys.domain.as_ref().map_or(0.0, |d| d.volume())
}

/// LAMMPS `force->mv2d`: mass / volume to density units.
pub fn mv2d(units: Units) -> f64 {
    match units {
        Units::Real | Units::Metal | Units::Electron => 1.0 / 0.602214129,
        _ => 1.0,
    }
}

/// The value of a built-in keyword.
fn builtin_value(
    b: &Builtin,
    ev: &mut dyn Evaluator,
    state: &ThermoState,
    natoms: u64,
    norm: bool,
    cpu: f64,
    pressure: &mut Option<LinePressure>,
) -> Result<ThermoValue, String> {
    use ThermoValue::{Float, Int};
    let sys = ev.system();
    let comm = ev.comm();
    let per_atom = |x: f64| if norm { x / natoms as f64 } else { x };
    let boxed = |f: &dyn Fn(&crate::system::domain::Domain) -> f64| {
        Float(sys.domain.as_ref().map_or(0.0, f))
    };
    Ok(match b.name {
        "step" => Int(sys.step as i64),
        "elapsed" => Int(sys.step as i64 - state.first_step as i64),
        "elaplong" => Int(sys.step as i64 - state.start_step as i64),
        "atoms" => Int(natoms as i64),
        "dt" => Float(sys.dt),
        "time" => Float(sys.time),
        "cpu" => Float(cpu),
        "tpcpu" | "spcpu" => {
            let (dc, dt, ds) = match state.last {
                Some((c, t, s)) if state.started.is_some() => {
                    (cpu - c, sys.time - t, sys.step as f64 - s as f64)
                }
                _ => (0.0, 0.0, 0.0),
            };
            let d = if b.name == "tpcpu" { dt } else { ds };
            Float(if dc > 0.0 && d > 0.0 { d / dc } else { 0.0 })
        }
        "cpuremain" => {
            let done = sys.step.saturating_sub(state.first_step);
            let left = ev.engine().run_last_step().saturating_sub(sys.step);
            Float(if state.started.is_some() && done > 0 {
                cpu * left as f64 / done as f64
            } else {
                0.0
            })
        }
        "temp" => Float(pressure::thermo_temperature(sys, comm).t),
        "ke" | "etotal" => {
            let t = pressure::thermo_temperature(sys, comm);
            Float(per_atom(pressure::kinetic_energy(&t, sys.units)))
        }
        "pe" | "evdwl" | "ecoul" | "epair" | "ebond" | "eangle" | "edihed" | "eimp" | "emol"
        | "elong" | "etail" => Float(0.0),
        "enthalpy" => {
            let t = pressure::thermo_temperature(sys, comm);
            let e = per_atom(pressure::kinetic_energy(&t, sys.units));
            let v = per_atom(volume(sys));
            let p = thermo_pressure(ev, pressure)?;
            Float(e + p.scalar * v / nktv2p(sys.units))
        }
        "press" | "pxx" | "pyy" | "pzz" | "pxy" | "pxz" | "pyz" => {
            let p = thermo_pressure(ev, pressure)?;
            Float(match b.name {
                "press" => p.scalar,
                "pxx" => p.tensor[0],
                "pyy" => p.tensor[1],
                "pzz" => p.tensor[2],
                "pxy" => p.tensor[3],
                "pxz" => p.tensor[4],
                _ => p.tensor[5],
            })
        }
        "vol" => boxed(&|d| d.volume()),
        "density" => {
            let bit = u32::MAX;
            let mass = deterministic_sum(sys.atoms.nlocal, |i| {
                if sys.atoms.mask[i] & bit != 0 {
                    sys.atoms.mass[i]
                } else {
                    0.0
                }
            });
            Float(mv2d(sys.units) * comm.allreduce_sum(mass) / volume(sys))
        }
        "xy" | "xz" | "yz" => Float(0.0),
        "cella" => boxed(&|d| d.lengths().x),
        "cellb" => boxed(&|d| d.lengths().y),
        "cellc" => boxed(&|d| d.lengths().z),
        "cellalpha" | "cellbeta" | "cellgamma" => Float(90.0),
        "lx" => boxed(&|d| d.lengths().x),
        "ly" => boxed(&|d| d.lengths().y),
        "lz" => boxed(&|d| d.lengths().z),
        "xlo" => boxed(&|d| d.lo().x),
        "xhi" => boxed(&|d| d.hi().x),
        "ylo" => boxed(&|d| d.lo().y),
        "yhi" => boxed(&|d| d.hi().y),
        "zlo" => boxed(&|d| d.lo().z),
        "zhi" => boxed(&|d| d.hi().z),
        "xlat" => Float(sys.lattice.spacings().x),
        "ylat" => Float(sys.lattice.spacings().y),
        "zlat" => Float(sys.lattice.spacings().z),
        other => return Err(format!("thermo keyword '{other}' has no value")),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_g() {
        assert_eq!(format_g(0.0003, 8), "0.0003");
        assert_eq!(format_g(1.0 / 3.0, 8), "0.33333333");
        assert_eq!(format_g(1.5e-5, 8), "1.5e-05");
        assert_eq!(format_g(123456789.0, 8), "1.2345679e+08");
        assert_eq!(format_g(-2.0, 8), "-2");
        assert_eq!(format_g(100.0, 3), "100");
    }

    #[test]
    fn shortest() {
        assert_eq!(format_shortest(150.0), "150");
        assert_eq!(format_shortest(0.1), "0.1");
        assert_eq!(format_shortest(1.0 / 3.0), "0.3333333333333333");
        assert_eq!(format_shortest(1e-5), "1e-05");
        assert_eq!(format_shortest(-2.5e20), "-2.5e+20");
        assert_eq!(format_shortest(1234567.0), "1234567");
    }

    #[test]
    fn deterministic_sum_is_the_blockwise_sum() {
        let n = 10_000;
        let s = deterministic_sum(n, |i| 1.0 / (i as f64 + 1.0));
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let s1 = pool.install(|| deterministic_sum(n, |i| 1.0 / (i as f64 + 1.0)));
        assert_eq!(s.to_bits(), s1.to_bits());
    }
}
