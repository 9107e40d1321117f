//! `pair_style sph/granular H`: the granular SPH model of Hurley & Andrade
//! (2017), Eqs. 2, 4, 9-18, with the cubic spline of Eq. 12 (smoothing
//! length `H`, cutoff `2H`).
//!
//! Coefficients are per type and given by keywords; each `pair_coeff I I`
//! updates the keywords it names and keeps the others, so that
//! `pair_coeff * * rho0 1550 kappa 1e5 mu_s 0.268` can be followed by
//! `pair_coeff 2 2 wall yes mu_b 0.3`.
//!
//! Passes of one force evaluation (each a gather over the full neighbour
//! list of every local atom, sorted by tag):
//!
//! 0. summation density `rhobar` (Eq. 13) of every atom -> forward `rho_sum`;
//! 1. Shepard filter (Eq. 14 corrected) with this step's `rhobar` -> forward `rho`;
//! 2. interior atoms: velocity gradient (Eq. 16, wall neighbours with the
//!    Eq. 18 velocity), `D`, `|D|`, `mu` (Eqs. 9-11), `p` (Eq. 4), `sigma`
//!    (Eq. 2); wall atoms: `p` from the wall EOS -> forward `stress`;
//! 3. interior atoms: acceleration (Eq. 15 corrected, artificial viscosity
//!    Eq. 17; wall neighbours with the stress of their stress mode), stored
//!    as force `m a`. Wall atoms get no force from the pair style.
//!
//! The neighbour loops do the arithmetic of the `src/sph` functions in the
//! same order (so the results are those of a plain loop calling them, bit
//! for bit), but: per-atom values (`m/rho`, sound speed, `sigma/rho^2`)
//! once per force evaluation, for local and halo atoms alike; for each
//! atom, the neighbours within the kernel support gathered first and their
//! kernel values computed in one vectorised loop; pass 0 records which list
//! entries are within the support, and passes 1-3 visit only those. The
//! scratch lives in the style (`Scratch`) and is reused from step to step,
//! but for `sigma/rho^2`, freed after pass 3 (`docs/performance.md`,
//! "Granular pair style").

use crate::comm::Fields;
use crate::run::{ArgError, Pair, PairContext, RunError, WallTable};
use crate::sph::hourglass::{
    hourglass_coefficient, hourglass_pair_term, hourglass_viscosity, residual_velocity,
};
use crate::sph::{
    add_velocity_gradient_term, default_epsilon, elastoplastic_stress, flowing, granular_stress,
    momentum_pair_term_sym, shepard_density_from_sum, summation_density, ArtificialViscosity,
    CubicSpline, Dimension, FrictionLaw, GranularEos, Kernel, Material, StrainRate, Sym3,
    TimestepLimits, Wall, WallContact, WallPairRule, WallPressure, WallStressMode, DEFAULT_ALPHA,
    DEFAULT_CHI_MAX, DEFAULT_ETA, DEFAULT_WALL_RHO0_FACTOR,
};
use crate::sph::{strain_rate as strain_rate_tensor, RigidRegime, DEFAULT_RIGID_STEPS};
use crate::system::atoms::Atoms;
use crate::system::region::Region;
use crate::system::System;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use std::sync::Mutex;

/// How the wall stress mode is written in `pair_coeff`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ModeSpec {
    /// `mode noslip`.
    NoSlip,
    /// `mode slip` (frictional slip, the default).
    Slip,
    /// `mode weighted W`.
    Weighted(f64),
}

/// The keywords of one type, as given so far.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TypeCoeffs {
    /// `rho0`: loosest packing density (required).
    pub rho0: Option<f64>,
    /// `kappa`: EOS stiffness (required).
    pub kappa: Option<f64>,
    /// `gamma` (default 1.5).
    pub gamma: Option<f64>,
    /// `mu_s` (alias `mu_l`): static friction (required).
    pub mu_s: Option<f64>,
    /// `mu_p` (alias `mu_h`): peak friction (default `mu_s`).
    pub mu_p: Option<f64>,
    /// `dstar`: rate scale D* (1/s); `none` (default) is rate independent.
    pub dstar: Option<Option<f64>>,
    /// `cohesion` c (default 0).
    pub cohesion: Option<f64>,
    /// `eta` (default 0.35 1/s).
    pub eta: Option<f64>,
    /// `dilatancy yes|no` (default no): Eq. 11 with or without beta.
    pub dilatancy: Option<bool>,
    /// `alpha`: artificial viscosity (default 0.004).
    pub alpha: Option<f64>,
    /// `eps`: stress regulariser (default 0.01 h^2).
    pub eps: Option<f64>,
    /// `wall yes|no` (default no).
    pub wall: Option<bool>,
    /// `mu_b` (alias `mu_bs`): wall friction (default: the type's own law).
    pub mu_b: Option<f64>,
    /// `mu_b_p` (alias `mu_bh`): peak wall friction (default `mu_b`).
    pub mu_b_p: Option<f64>,
    /// `dstar_b`: wall rate scale (default none).
    pub dstar_b: Option<Option<f64>>,
    /// `mode noslip|slip|weighted W` (default slip).
    pub mode: Option<ModeSpec>,
    /// `rho0_factor` (default 0.99).
    pub rho0_factor: Option<f64>,
    /// `chi_max` (default 1.5).
    pub chi_max: Option<f64>,
    /// `wall_pair wall|sum` (default sum): the stresses of interior-wall
    /// pairs in Eq. 15.
    pub wall_pair: Option<WallPairRule>,
    /// `wall_pressure own|mirror` (default own): the pressure a wall
    /// particle presents in its frictional stress.
    pub wall_pressure: Option<WallPressure>,
    /// `stress_law viscous|elastoplastic` (default viscous, Eq. 2):
    /// `true` for the stress with memory.
    pub elastoplastic: Option<bool>,
    /// `shear G`: shear modulus of the elastoplastic law (default `kappa`).
    pub shear: Option<f64>,
    /// `rigid_steps N` of the elastoplastic law (default 10).
    pub rigid_steps: Option<f64>,
    /// `hourglass A`: hourglass control between interior particles
    /// (default 0, off; `sph::hourglass`).
    pub hourglass: Option<f64>,
    /// `contact yes|no` (wall types, default yes): the wall surface keeps
    /// interior particles out of the wall body (`sph::wall_contact`).
    pub contact: Option<bool>,
}

/// What a type is once the run starts.
#[derive(Clone, Copy, Debug, PartialEq)]
struct TypeModel {
    /// Interior: the material. Wall: the material presented by the wall
    /// (wall EOS with the lower rho0, wall friction law).
    material: Material,
    /// Present for wall types.
    wall: Option<Wall>,
    /// Artificial-viscosity coefficient.
    alpha: f64,
    /// `stress_law elastoplastic` (interior types), `None` for the
    /// memoryless Eq. 2.
    shear: Option<RigidRegime>,
    /// Hourglass-control coefficient `A` (0: off).
    hourglass: f64,
}

/// The pair style.
#[derive(Clone, Debug)]
pub struct SphGranular {
    h: f64,
    coeffs: Vec<TypeCoeffs>,
    kernel: Option<CubicSpline>,
    types: Vec<Option<TypeModel>>,
    ntypes: usize,
    /// The wall of each type by type number (index 0 unused), `None` for
    /// interior types: one lookup per neighbour.
    wall_of_type: Vec<Option<Wall>>,
    /// The artificial-viscosity coefficient of each type by type number.
    alpha_of_type: Vec<f64>,
    /// The elastoplastic parameters of each type by type number.
    shear_of_type: Vec<Option<RigidRegime>>,
    /// The artificial-viscosity coefficient shared by all types with
    /// coefficients, if they share one.
    uniform_alpha: Option<f64>,
    /// The hourglass coefficient of each type by type number.
    hourglass_of_type: Vec<f64>,
    scratch: Scratch,
}

impl SphGranular {
    /// The style with smoothing length `h` (> 0).
    pub fn new(h: f64) -> Result<Self, String> {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "the smoothing length must be a number > 0, got {h}"
            ));
        }
        Ok(SphGranular {
            h,
            coeffs: Vec::new(),
            kernel: None,
            types: Vec::new(),
            ntypes: 0,
            wall_of_type: Vec::new(),
            alpha_of_type: Vec::new(),
            shear_of_type: Vec::new(),
            uniform_alpha: None,
            hourglass_of_type: Vec::new(),
            scratch: Scratch::default(),
        })
    }

    /// The smoothing length.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// The keywords given so far for type `t` (from 1).
    pub fn type_coeffs(&self, t: u32) -> Option<&TypeCoeffs> {
        self.coeffs.get((t as usize).checked_sub(1)?)
    }

    fn model(&self, t: u32) -> &TypeModel {
        self.types[t as usize - 1]
            .as_ref()
            .expect("init checked that every type in use has coefficients")
    }

    fn build_model(&self, t: usize, c: &TypeCoeffs) -> Result<TypeModel, String> {
        let missing = |k: &str| format!("type {t} has no '{k}': pair_coeff {t} {t} {k} VALUE ...");
        let rho0 = c.rho0.ok_or_else(|| missing("rho0"))?;
        let kappa = c.kappa.ok_or_else(|| missing("kappa"))?;
        let mu_s = c.mu_s.ok_or_else(|| missing("mu_s"))?;
        let eta = c.eta.unwrap_or(DEFAULT_ETA);
        let err = |e: crate::sph::ParamError| format!("type {t}: {e}");
        let eos = GranularEos::new(kappa, rho0, c.gamma.unwrap_or(1.5)).map_err(err)?;
        let dstar = c.dstar.flatten();
        let friction = FrictionLaw::new(
            mu_s,
            c.mu_p.unwrap_or(mu_s),
            dstar,
            eta,
            c.dilatancy.unwrap_or(false),
        )
        .map_err(err)?;
        let eps = c.eps.unwrap_or_else(|| default_epsilon(self.h));
        let material = Material::new(eos, friction, c.cohesion.unwrap_or(0.0), eps).map_err(err)?;
        let alpha = c.alpha.unwrap_or(DEFAULT_ALPHA);
        ArtificialViscosity::new(alpha, self.h).map_err(err)?;
        let hourglass = hourglass_coefficient(c.hourglass.unwrap_or(0.0)).map_err(err)?;
        let shear = if c.elastoplastic.unwrap_or(false) {
            let n = c.rigid_steps.unwrap_or(DEFAULT_RIGID_STEPS);
            Some(RigidRegime::new(c.shear.unwrap_or(kappa), n).map_err(err)?)
        } else {
            None
        };
        if !c.wall.unwrap_or(false) {
            return Ok(TypeModel {
                material,
                wall: None,
                alpha,
                shear,
                hourglass,
            });
        }
        let wall_law = match c.mu_b {
            Some(mu_b) => FrictionLaw::new(
                mu_b,
                c.mu_b_p.unwrap_or(mu_b),
                c.dstar_b.flatten(),
                eta,
                false,
            ),
            None => FrictionLaw::new(mu_s, c.mu_p.unwrap_or(mu_s), dstar, eta, false),
        }
        .map_err(err)?;
        let wall_material = Material::for_wall(
            &material,
            wall_law,
            c.rho0_factor.unwrap_or(DEFAULT_WALL_RHO0_FACTOR),
        )
        .map_err(err)?;
        let mode = match c.mode.unwrap_or(ModeSpec::Slip) {
            ModeSpec::NoSlip => WallStressMode::NoSlip,
            ModeSpec::Slip => WallStressMode::FrictionalSlip,
            ModeSpec::Weighted(w) => WallStressMode::Weighted(w),
        };
        let wall = Wall::new(mode, wall_material, c.chi_max.unwrap_or(DEFAULT_CHI_MAX))
            .map_err(err)?
            .with_pair_rule(c.wall_pair.unwrap_or(WallPairRule::Tangential))
            .with_pressure(c.wall_pressure.unwrap_or(WallPressure::Own))
            .with_contact(c.contact.unwrap_or(true));
        Ok(TypeModel {
            material: wall_material,
            wall: Some(wall),
            alpha,
            shear: None,
            hourglass: 0.0,
        })
    }

    fn parse_into(c: &mut TypeCoeffs, args: &[&str]) -> Result<(), ArgError> {
        let number = |i: usize, what: &str| -> Result<f64, ArgError> {
            let text = args.get(i).ok_or_else(|| {
                ArgError::new(i, format!("missing value of '{}'", args[i - 1]))
                    .expected(what.to_string())
            })?;
            crate::commands::args::parse_f64(text).ok_or_else(|| {
                ArgError::new(i, format!("'{text}' is not a number")).expected(what.to_string())
            })
        };
        let yes_no = |i: usize| -> Result<bool, ArgError> {
            match args.get(i).copied() {
                Some("yes" | "on" | "true") => Ok(true),
                Some("no" | "off" | "false") => Ok(false),
                Some(t) => {
                    Err(ArgError::new(i, format!("'{t}' is not yes or no")).expected("yes or no"))
                }
                None => Err(ArgError::new(i, "missing yes or no").expected("yes or no")),
            }
        };
        let rate = |i: usize| -> Result<Option<f64>, ArgError> {
            if args.get(i) == Some(&"none") {
                Ok(None)
            } else {
                number(i, "a rate D* in 1/s, or none").map(Some)
            }
        };
        if args.is_empty() {
            return Err(ArgError::new(0, "no coefficients given")
                .expected("keyword value pairs, e.g. rho0 1550 kappa 1e5 mu_s 0.3"));
        }
        let mut i = 0;
        while i < args.len() {
            let key = args[i];
            let v = i + 1;
            match key {
                "rho0" => c.rho0 = Some(number(v, "a density")?),
                "kappa" => c.kappa = Some(number(v, "a stiffness in pressure units")?),
                "gamma" => c.gamma = Some(number(v, "an exponent")?),
                "mu_s" | "mu_l" => c.mu_s = Some(number(v, "a friction coefficient")?),
                "mu_p" | "mu_h" => c.mu_p = Some(number(v, "a friction coefficient")?),
                "dstar" => c.dstar = Some(rate(v)?),
                "cohesion" | "c" => c.cohesion = Some(number(v, "a cohesion in pressure units")?),
                "eta" => c.eta = Some(number(v, "a rate in 1/s")?),
                "dilatancy" => c.dilatancy = Some(yes_no(v)?),
                "alpha" => c.alpha = Some(number(v, "an artificial viscosity coefficient")?),
                "eps" => c.eps = Some(number(v, "a regulariser added to |D|")?),
                "wall" => c.wall = Some(yes_no(v)?),
                "contact" => c.contact = Some(yes_no(v)?),
                "mu_b" | "mu_bs" => c.mu_b = Some(number(v, "a wall friction coefficient")?),
                "mu_b_p" | "mu_bh" => c.mu_b_p = Some(number(v, "a wall friction coefficient")?),
                "dstar_b" => c.dstar_b = Some(rate(v)?),
                "rho0_factor" => c.rho0_factor = Some(number(v, "a factor on rho0")?),
                "chi_max" => c.chi_max = Some(number(v, "a number >= 1")?),
                "shear" => c.shear = Some(number(v, "a shear modulus in pressure units")?),
                "rigid_steps" => c.rigid_steps = Some(number(v, "a number of steps > 0")?),
                "hourglass" => {
                    let a = number(v, "a hourglass coefficient >= 0")?;
                    hourglass_coefficient(a).map_err(|e| {
                        ArgError::new(v, e.to_string())
                            .expected("a hourglass coefficient >= 0, e.g. 0.03 (0: off)")
                    })?;
                    c.hourglass = Some(a);
                }
                "stress_law" => {
                    c.elastoplastic = Some(keyword_choice(
                        args,
                        v,
                        "stress law",
                        &[("viscous", false), ("elastoplastic", true)],
                        "viscous or elastoplastic",
                    )?)
                }
                "wall_pair" => {
                    c.wall_pair = Some(keyword_choice(
                        args,
                        v,
                        "wall-pair rule",
                        &[
                            ("wall", WallPairRule::Wall),
                            ("sum", WallPairRule::Sum),
                            ("tangential", WallPairRule::Tangential),
                        ],
                        "sum, wall or tangential",
                    )?)
                }
                "wall_pressure" => {
                    c.wall_pressure = Some(keyword_choice(
                        args,
                        v,
                        "wall pressure",
                        &[("own", WallPressure::Own), ("mirror", WallPressure::Mirror)],
                        "own or mirror",
                    )?)
                }
                "mode" => {
                    c.mode = Some(match args.get(v).copied() {
                        Some("noslip") => ModeSpec::NoSlip,
                        Some("slip") => ModeSpec::Slip,
                        Some("weighted") => {
                            let w = number(v + 1, "a weight in [0, 1] of the no-slip stress")?;
                            if !(0.0..=1.0).contains(&w) {
                                return Err(ArgError::new(
                                    v + 1,
                                    format!("weight {w} is not in [0, 1]"),
                                ));
                            }
                            i += 1;
                            ModeSpec::Weighted(w)
                        }
                        Some(t) => {
                            return Err(ArgError::new(v, format!("unknown wall mode '{t}'"))
                                .expected("noslip, slip or weighted W"))
                        }
                        None => {
                            return Err(ArgError::new(v, "missing wall mode")
                                .expected("noslip, slip or weighted W"))
                        }
                    })
                }
                other => return Err(ArgError::new(
                    i,
                    format!("unknown sph/granular keyword '{other}'"),
                )
                .expected(
                    "rho0 kappa gamma mu_s mu_p dstar cohesion eta dilatancy alpha eps wall mu_b \
                         mu_b_p dstar_b mode rho0_factor chi_max wall_pair wall_pressure contact stress_law shear rigid_steps hourglass",
                )),
            }
            i += 2;
        }
        Ok(())
    }
}

/// Distance of interior atom `x` to wall surface `surface`, negative when
/// `x` is inside the wall body (it penetrated; Eq. 18 then uses chi_max),
/// and the surface normal there (zero without a surface).
#[inline]
fn distance_to(surface: Option<&dyn Region>, x: &Vector3<f64>) -> (f64, Vector3<f64>) {
    match surface.and_then(|r| r.surface_distance(x).map(|(d, n)| (d, n, r.contains(x)))) {
        Some((d, n, inside)) => {
            if inside {
                (-d, n)
            } else {
                (d, n)
            }
        }
        None => (0.0, Vector3::zeros()),
    }
}

/// Per-atom cache of distances to the wall surfaces met by its neighbours.
struct SurfaceDistances<'a> {
    surfaces: &'a [Option<&'a dyn Region>],
    x: Vector3<f64>,
    seen: [(u32, f64, Vector3<f64>); 4],
    n: usize,
}

impl<'a> SurfaceDistances<'a> {
    fn new(surfaces: &'a [Option<&'a dyn Region>], x: Vector3<f64>) -> Self {
        SurfaceDistances {
            surfaces,
            x,
            seen: [(0, 0.0, Vector3::zeros()); 4],
            n: 0,
        }
    }

    /// `d_a` for wall index `w` (`atoms.wall`, from 1; 0 gives 0).
    #[inline]
    fn get(&mut self, w: u32) -> f64 {
        self.hit(w).0
    }

    /// `d_a` and the surface normal for wall index `w`.
    #[inline]
    fn hit(&mut self, w: u32) -> (f64, Vector3<f64>) {
        if let Some(&(_, d, n)) = self.seen[..self.n].iter().find(|(k, _, _)| *k == w) {
            return (d, n);
        }
        let surface = (w as usize)
            .checked_sub(1)
            .and_then(|k| self.surfaces.get(k).copied().flatten());
        let (d, n) = distance_to(surface, &self.x);
        if self.n < self.seen.len() {
            self.seen[self.n] = (w, d, n);
            self.n += 1;
        }
        (d, n)
    }
}

/// Values of one atom (local or halo) that the neighbour loops read for
/// each neighbour, computed once per force evaluation from the forwarded
/// density: a function of the atom's own fields, so the same on every rank
/// and thread.
#[derive(Clone, Copy, Debug, Default)]
struct AtomAux {
    /// Pass 1: `m/rhobar` (Eq. 14); passes 2-3: `m/rho` (Eq. 16).
    vol: f64,
    /// Sound speed with the floor at `rho0` (Eq. 17).
    c: f64,
    /// Whether the atom is a wall particle (Eq. 18 applies).
    wall: bool,
}

/// Scratch kept by the style between the passes of one force evaluation
/// (and reused by the next): one [`AtomAux`] per local and halo atom.
#[derive(Default)]
struct Scratch {
    aux: Mutex<Vec<AtomAux>>,
    /// Per local atom: which entries of its neighbour list lie within the
    /// kernel support (bit `j` for entry `j`), found by pass 0 and reused
    /// by passes 1-3 (positions do not change in between);
    /// [`Pairs::RECOMPUTE`] for lists longer than 128.
    support: Mutex<Vec<u128>>,
    /// Pass 3: `sigma/rho^2` of every atom (Eq. 15), freed at the end of
    /// the pass.
    s: Mutex<Vec<Sym3>>,
    /// Per local atom: whether pass 2 met a wall particle among its
    /// neighbours within the support (pass 3 then takes the general loop).
    near_wall: Mutex<Vec<bool>>,
    /// Pass 3, per local atom: the signed distance to the nearest wall
    /// surface it met (infinite without a wall neighbour), copied to
    /// `Atoms::wall_dist` of the interior atoms after the pass.
    surface_dist: Mutex<Vec<f64>>,
}

impl Clone for Scratch {
    fn clone(&self) -> Self {
        Scratch::default()
    }
}

impl std::fmt::Debug for Scratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Scratch")
    }
}

/// Local atoms per parallel task: a fixed split, large enough that rayon's
/// scheduling costs little against ~80 neighbours per atom.
const CHUNK: usize = 128;

/// Pass 0's support mask of local atom `a` ([`Pairs::RECOMPUTE`] if pass
/// 0 has not run on this list).
#[inline]
fn mask_of(support: &[u128], a: usize) -> u128 {
    support.get(a).copied().unwrap_or(Pairs::RECOMPUTE)
}

/// The squared radius within which pairs are kept: the kernel support
/// `(2h)^2` with a margin of 1e-9, so that every pair whose `W` or `dW/dr`
/// is not zero (`q = r/h < 2` as [`Kernel::w`] rounds it) is kept; the few
/// extra ones contribute exact zeros, as they do in a plain loop over the
/// whole list.
#[inline]
fn support2(k: &CubicSpline) -> f64 {
    k.support_radius() * k.support_radius() * (1.0 + 1e-9)
}

/// One atom's neighbours within the kernel support, in list order, as
/// flat arrays (per thread, reused from atom to atom). The neighbour loops
/// run in stages over these: the square roots and divisions of a whole
/// list in loops that the compiler vectorises (the same correctly rounded
/// operations, so the same numbers), then the sums in list order.
#[derive(Default)]
struct Pairs {
    /// Neighbour index.
    idx: Vec<u32>,
    /// `r_ab` components.
    dx: Vec<f64>,
    dy: Vec<f64>,
    dz: Vec<f64>,
    /// `|r_ab|^2`.
    r2: Vec<f64>,
    /// Kernel value per pair: `W` (passes 0, 1) or `F = (dW/dr)/r`.
    k: Vec<f64>,
    /// Pairs held.
    n: usize,
}

impl Pairs {
    fn reserve(&mut self, len: usize) {
        if self.idx.len() < len {
            let len = len.next_power_of_two();
            self.idx.resize(len, 0);
            for v in [
                &mut self.dx,
                &mut self.dy,
                &mut self.dz,
                &mut self.r2,
                &mut self.k,
            ] {
                v.resize(len, 0.0);
            }
        }
    }

    /// Keeps the neighbours of `list` with `|r_ab|^2 < support2`, storing
    /// the index and `|r_ab|^2` (and `r_ab` when `with_r`). Branch-free
    /// (every candidate is stored, the count advances on a hit): about a
    /// third of a list lies in the skin, and which ones is not predictable.
    #[inline(always)]
    fn gather<const WITH_R: bool>(
        &mut self,
        list: &[u32],
        x: &[Vector3<f64>],
        xa: &Vector3<f64>,
        support2: f64,
    ) -> u128 {
        let len = list.len();
        self.reserve(len);
        let (idx, dx, dy, dz, r2) = (
            &mut self.idx[..len],
            &mut self.dx[..len],
            &mut self.dy[..len],
            &mut self.dz[..len],
            &mut self.r2[..len],
        );
        let mut n = 0;
        let mut words = [0u64; 2];
        for (c, chunk) in list.chunks(64).enumerate() {
            let mut word = 0u64;
            for (j, &b) in chunk.iter().enumerate() {
                let d = xa - x[b as usize];
                let d2 = d.norm_squared();
                if n < len {
                    idx[n] = b;
                    r2[n] = d2;
                    if WITH_R {
                        dx[n] = d.x;
                        dy[n] = d.y;
                        dz[n] = d.z;
                    }
                }
                let hit = d2 < support2;
                word |= u64::from(hit) << j;
                n += usize::from(hit);
            }
            if let Some(w) = words.get_mut(c) {
                *w = word;
            }
        }
        self.n = n;
        if len <= 128 {
            u128::from(words[0]) | (u128::from(words[1]) << 64)
        } else {
            Self::RECOMPUTE
        }
    }

    /// A support mask that says "compare again" (any list may carry it).
    const RECOMPUTE: u128 = u128::MAX;

    /// [`Pairs::gather`] for a list whose support mask pass 0 found: the
    /// same pairs in the same order, without testing every candidate.
    #[inline(always)]
    fn gather_masked<const WITH_R: bool>(
        &mut self,
        list: &[u32],
        mask: u128,
        x: &[Vector3<f64>],
        xa: &Vector3<f64>,
        support2: f64,
    ) {
        if mask == Self::RECOMPUTE || list.len() > 128 {
            self.gather::<WITH_R>(list, x, xa, support2);
            return;
        }
        let len = list.len();
        self.reserve(len);
        let (idx, dx, dy, dz, r2) = (
            &mut self.idx[..len],
            &mut self.dx[..len],
            &mut self.dy[..len],
            &mut self.dz[..len],
            &mut self.r2[..len],
        );
        let mut n = 0;
        for (base, word) in [(0usize, mask as u64), (64, (mask >> 64) as u64)] {
            let mut m = word;
            while m != 0 {
                let j = base + m.trailing_zeros() as usize;
                m &= m - 1;
                let (Some(&b), true) = (list.get(j), n < len) else {
                    break;
                };
                let d = xa - x[b as usize];
                idx[n] = b;
                r2[n] = d.norm_squared();
                if WITH_R {
                    dx[n] = d.x;
                    dy[n] = d.y;
                    dz[n] = d.z;
                }
                n += 1;
            }
        }
        self.n = n;
    }

    /// `k = W(r)` for every pair (vectorised).
    #[inline(always)]
    fn kernel_values(&mut self, kern: &CubicSpline) {
        let n = self.n;
        for (k, &r2) in self.k[..n].iter_mut().zip(&self.r2[..n]) {
            *k = kern.w_select(r2.sqrt());
        }
    }

    /// `k = F(r) = (dW/dr)/r` for every pair (vectorised).
    #[inline(always)]
    fn gradient_factors(&mut self, kern: &CubicSpline) {
        let n = self.n;
        for (k, &r2) in self.k[..n].iter_mut().zip(&self.r2[..n]) {
            *k = kern.grad_factor(r2.sqrt());
        }
    }
}

/// What Eq. 15 reads of the neighbours of an interior atom whose support
/// holds no wall particle (pass 3's common case).
struct InteriorForce<'a> {
    vest: &'a [Vector3<f64>],
    mass: &'a [f64],
    rho: &'a [f64],
    aux: &'a [AtomAux],
    /// `sigma/rho^2` per atom.
    s: &'a [Sym3],
}

impl InteriorForce<'_> {
    /// `sum_b m_b (s_a + s_b - Pi_ab I) . grad_a W_ab` (Eqs. 15, 17) over
    /// the pairs of atom `a` held in `pairs` (gradient factors in
    /// `pairs.k`), in their order, with the viscosity `av(b)` of each pair:
    /// the operations of pass 3's general loop for interior pairs, without
    /// its wall branch.
    #[inline(always)]
    fn sum(
        &self,
        pairs: &Pairs,
        a: usize,
        av: impl Fn(usize) -> ArtificialViscosity,
    ) -> Vector3<f64> {
        let n = pairs.n;
        // All of one length, so that the bounds check of `vest[b]` covers
        // the other arrays.
        let na = self.vest.len();
        let (vest, mass, rho, aux, s) = (
            &self.vest[..na],
            &self.mass[..na],
            &self.rho[..na],
            &self.aux[..na],
            &self.s[..na],
        );
        let (va, rho_a, c_a, s_a) = (vest[a], rho[a], aux[a].c, s[a]);
        let mut acc = Vector3::zeros();
        for (((((&b, &dx), &dy), &dz), &r2), &f) in pairs.idx[..n]
            .iter()
            .zip(&pairs.dx[..n])
            .zip(&pairs.dy[..n])
            .zip(&pairs.dz[..n])
            .zip(&pairs.r2[..n])
            .zip(&pairs.k[..n])
        {
            let b = b as usize;
            let v_ab = va - vest[b];
            let vr = v_ab.x * dx + v_ab.y * dy + v_ab.z * dz;
            let pi = av(b).pi_branchless(c_a, aux[b].c, rho_a, rho[b], vr, r2);
            let g = Vector3::new(dx * f, dy * f, dz * f);
            acc += momentum_pair_term_sym(mass[b], &s_a, &s[b], pi, &g);
        }
        acc
    }
}

impl SphGranular {
    /// The wall surfaces by index, resolved once per pass.
    fn surfaces<'a>(
        regions: &'a std::collections::BTreeMap<String, Box<dyn Region>>,
        walls: &WallTable,
    ) -> Vec<Option<&'a dyn Region>> {
        walls
            .regions
            .iter()
            .map(|id| regions.get(id).map(|r| r.as_ref()))
            .collect()
    }

    /// The scratch, locked for one pass (uncontended: passes run one at a
    /// time; the lock only gives `&self` passes somewhere to write).
    fn aux(&self) -> std::sync::MutexGuard<'_, Vec<AtomAux>> {
        self.scratch
            .aux
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// The `sigma/rho^2` of pass 3, locked for the pass.
    fn s_over_rho2(&self) -> std::sync::MutexGuard<'_, Vec<Sym3>> {
        self.scratch
            .s
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// The near-wall flags of pass 2, locked for one pass.
    fn near_wall(&self) -> std::sync::MutexGuard<'_, Vec<bool>> {
        self.scratch
            .near_wall
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// The support masks of pass 0, locked for one pass.
    fn support(&self) -> std::sync::MutexGuard<'_, Vec<u128>> {
        self.scratch
            .support
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    #[inline(never)]
    fn pass_density_sum(&self, ctx: &mut PairContext) {
        let k = self.kernel.expect("init");
        let nl = ctx.neighbors;
        let support2 = support2(&k);
        let Atoms {
            nlocal,
            x,
            mass,
            rho_sum,
            ..
        } = &mut *ctx.atoms;
        let na = x.len();
        let (x, mass) = (&x[..na], &mass[..na]);
        let mut support = self.support();
        support.resize(*nlocal, Pairs::RECOMPUTE);
        rho_sum[..*nlocal]
            .par_iter_mut()
            .zip(&mut support[..])
            .enumerate()
            .with_min_len(CHUNK)
            .for_each_init(Pairs::default, |p, (a, (out, mask))| {
                *mask = p.gather::<false>(nl.iter(a), x, &x[a], support2);
                p.kernel_values(&k);
                let n = p.n;
                *out = summation_density(
                    &k,
                    mass[a],
                    p.idx[..n]
                        .iter()
                        .zip(&p.k[..n])
                        .map(|(&b, &w)| (mass[b as usize], w)),
                );
            });
    }

    #[inline(never)]
    fn pass_shepard(&self, ctx: &mut PairContext) -> Result<(), RunError> {
        let k = self.kernel.expect("init");
        let nl = ctx.neighbors;
        let support2 = support2(&k);
        let Atoms {
            nlocal,
            x,
            mass,
            rho_sum,
            rho,
            tag,
            ..
        } = &mut *ctx.atoms;
        let na = x.len();
        let (x, mass, rho_sum) = (&x[..na], &mass[..na], &rho_sum[..na]);
        let mut aux = self.aux();
        aux.resize(na, AtomAux::default());
        aux.par_iter_mut()
            .zip(mass.par_iter().zip(rho_sum.par_iter()))
            .with_min_len(4 * CHUNK)
            .for_each(|(o, (m, r))| o.vol = m / r);
        let aux = &aux[..na];
        let support = self.support();
        let support = &support[..];
        rho[..*nlocal]
            .par_iter_mut()
            .enumerate()
            .with_min_len(CHUNK)
            .for_each_init(Pairs::default, |p, (a, out)| {
                p.gather_masked::<false>(nl.iter(a), mask_of(support, a), x, &x[a], support2);
                p.kernel_values(&k);
                let n = p.n;
                *out = shepard_density_from_sum(
                    &k,
                    mass[a],
                    rho_sum[a],
                    p.idx[..n]
                        .iter()
                        .zip(&p.k[..n])
                        .map(|(&b, &w)| (aux[b as usize].vol, w)),
                )
                .unwrap_or(f64::NAN);
            });
        let bad = (0..*nlocal)
            .into_par_iter()
            .with_min_len(4 * CHUNK)
            .filter(|&a| !rho[a].is_finite())
            .min_by_key(|&a| tag[a]);
        match bad {
            None => Ok(()),
            Some(a) => Err(RunError::Unstable {
                step: ctx.step + 1,
                tag: tag[a],
                cause: format!(
                    "has no valid Shepard density (summation density {}); check masses and densities",
                    rho_sum[a]
                ),
            }),
        }
    }

    #[inline(never)]
    fn pass_stress(&self, ctx: &mut PairContext) {
        let k = self.kernel.expect("init");
        let dt = ctx.dt;
        let nl = ctx.neighbors;
        let surfaces = Self::surfaces(ctx.regions, ctx.walls);
        let surfaces = &surfaces[..];
        let support2 = support2(&k);
        let walls = &self.wall_of_type[..];
        let Atoms {
            nlocal,
            x,
            vest,
            mass,
            rho,
            kind,
            wall,
            wall_dist,
            wall_vel,
            strain_rate,
            pressure,
            mu,
            beta,
            stress,
            vgrad,
            ..
        } = &mut *ctx.atoms;
        let n = *nlocal;
        let na = x.len();
        let (x, vest, mass, rho, kind, wall, wall_dist, wall_vel) = (
            &x[..na],
            &vest[..na],
            &mass[..na],
            &rho[..na],
            &kind[..na],
            &wall[..na],
            &wall_dist[..na],
            &wall_vel[..na],
        );
        // Per-atom values of every atom (halos have this step's rho).
        let mut aux = self.aux();
        aux.resize(na, AtomAux::default());
        aux.par_iter_mut()
            .enumerate()
            .with_min_len(4 * CHUNK)
            .for_each(|(i, o)| {
                let r = rho[i];
                let model = self.model(kind[i]);
                *o = AtomAux {
                    vol: mass[i] / r,
                    c: model.material.eos().sound_speed(r),
                    wall: model.wall.is_some(),
                };
            });
        let aux = &aux[..na];
        let support = self.support();
        let support = &support[..];
        let mut near_wall = self.near_wall();
        near_wall.resize(n, true);
        (
            &mut strain_rate[..n],
            &mut pressure[..n],
            &mut mu[..n],
            &mut beta[..n],
            &mut stress[..n],
            &mut near_wall[..],
            &mut vgrad[..n],
        )
            .into_par_iter()
            .enumerate()
            .with_min_len(CHUNK)
            .for_each_init(
                Pairs::default,
                |pairs, (a, (norm_out, p_out, mu_out, beta_out, s_out, near_out, l_out))| {
                    let model = self.model(kind[a]);
                    let rho_a = rho[a];
                    let material = &model.material;
                    if model.wall.is_some() {
                        let p = material.eos().pressure(rho_a);
                        *norm_out = 0.0;
                        *p_out = p;
                        *mu_out = 0.0;
                        *beta_out = 0.0;
                        *s_out = Matrix3::from_diagonal_element(-p);
                        *l_out = Matrix3::zeros();
                        return;
                    }
                    let xa = x[a];
                    let va = vest[a];
                    let mut dist = SurfaceDistances::new(surfaces, xa);
                    pairs.gather_masked::<true>(nl.iter(a), mask_of(support, a), x, &xa, support2);
                    pairs.gradient_factors(&k);
                    let m = pairs.n;
                    let mut l = Matrix3::zeros();
                    let mut near = false;
                    // The walls (index, type) met whose rule limits the
                    // interior stress on the wall plane (docs/theory.md 3.4,
                    // "Tangential wall-pair rule"), in order of first meeting.
                    let mut planes = [(0u32, 0usize); 4];
                    let mut n_planes = 0;
                    for ((((&b, &f), &dx), &dy), &dz) in pairs.idx[..m]
                        .iter()
                        .zip(&pairs.k[..m])
                        .zip(&pairs.dx[..m])
                        .zip(&pairs.dy[..m])
                        .zip(&pairs.dz[..m])
                    {
                        let b = b as usize;
                        let aux_b = &aux[b];
                        let vb = if aux_b.wall {
                            near = true;
                            {
                                let w = walls[kind[b] as usize]
                                    .as_ref()
                                    .expect("a wall particle has a wall type");
                                let key = (wall[b], kind[b] as usize);
                                if w.limits_interior_stress()
                                    && n_planes < planes.len()
                                    && !planes[..n_planes].contains(&key)
                                {
                                    planes[n_planes] = key;
                                    n_planes += 1;
                                }
                                w.velocity_seen(&va, &wall_vel[b], dist.get(wall[b]), wall_dist[b])
                            }
                        } else {
                            vest[b]
                        };
                        let g = Vector3::new(dx * f, dy * f, dz * f);
                        add_velocity_gradient_term(&mut l, aux_b.vol, &(vb - va), &g);
                    }
                    *near_out = near;
                    let strain = StrainRate::from_velocity_gradient(&l);
                    let p = material.eos().pressure(rho_a);
                    let (mu, beta) = material.friction().mu_and_beta(strain.trace, strain.norm);
                    *s_out = match model.shear {
                        None => granular_stress(
                            p,
                            mu,
                            material.cohesion(),
                            &strain.tensor,
                            strain.norm,
                            material.eps(),
                        ),
                        // The stress with memory: last step's shear stress
                        // (the slots still hold it) advanced by dt, or Eq. 2
                        // where one elastic step would cross the yield
                        // surface (docs/theory.md, "Rigid regime").
                        Some(rigid) => {
                            let iso = Matrix3::from_diagonal_element;
                            let y = mu * p + material.cohesion();
                            if flowing(rigid.flow_scale(dt), strain.norm, y) {
                                granular_stress(
                                    p,
                                    mu,
                                    material.cohesion(),
                                    &strain.tensor,
                                    strain.norm,
                                    material.eps(),
                                )
                            } else {
                                let tau = *s_out + iso(*p_out);
                                elastoplastic_stress(&tau, &l, rigid.shear_modulus(), dt, y)
                                    - iso(p)
                            }
                        }
                    };
                    if n_planes > 0 {
                        let mut s6 = Sym3::from_upper(s_out);
                        for &(w_index, tb) in &planes[..n_planes] {
                            let w = walls[tb].as_ref().expect("a wall particle has a wall type");
                            let (_, normal) = dist.hit(w_index);
                            s6 = w.limit_interior_stress_sym(&s6, &normal, &strain);
                        }
                        *s_out = s6.to_matrix();
                    }
                    *l_out = l;
                    *norm_out = strain.norm;
                    *p_out = p;
                    *mu_out = mu;
                    *beta_out = beta;
                },
            );
    }

    #[inline(never)]
    fn pass_force(&self, ctx: &mut PairContext) {
        let k = self.kernel.expect("init");
        let nl = ctx.neighbors;
        let surfaces = Self::surfaces(ctx.regions, ctx.walls);
        let surfaces = &surfaces[..];
        let support2 = support2(&k);
        let walls = &self.wall_of_type[..];
        let h = self.h;
        let alpha_of_type = &self.alpha_of_type[..];
        let shear_of_type = &self.shear_of_type[..];
        let hourglass_of_type = &self.hourglass_of_type[..];
        let hourglass_on = hourglass_of_type.iter().any(|&a| a > 0.0);
        let ctx_dt = ctx.dt;
        let dimension = ctx.dimension;
        let Atoms {
            nlocal,
            x,
            vhalf: drift,
            vest,
            mass,
            rho,
            pressure,
            stress,
            strain_rate,
            kind,
            wall,
            wall_dist: wall_dist_out,
            wall_vel,
            vgrad,
            f,
            ..
        } = &mut *ctx.atoms;
        let mut surface_dist = self
            .scratch
            .surface_dist
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        surface_dist.clear();
        surface_dist.resize(*nlocal, f64::INFINITY);
        let na = x.len();
        let (x, vest, mass, rho, pressure, stress, kind, wall, wall_dist, wall_vel) = (
            &x[..na],
            &vest[..na],
            &mass[..na],
            &rho[..na],
            &pressure[..na],
            &stress[..na],
            &kind[..na],
            &wall[..na],
            &wall_dist_out[..na],
            &wall_vel[..na],
        );
        let (strain_rate, vgrad) = (&*strain_rate, &vgrad[..na]);
        // Sound speeds and 1/rho^2 from pass 2 (rho has not changed since).
        let aux = self.aux();
        let aux = &aux[..na];
        let support = self.support();
        let support = &support[..];
        // sigma/rho^2 of every atom once (halos have this step's stress),
        // with the divisions of the Matrix3 form.
        let mut s_guard = self.s_over_rho2();
        s_guard.resize(na, Sym3::default());
        s_guard
            .par_iter_mut()
            .enumerate()
            .with_min_len(4 * CHUNK)
            .for_each(|(i, o)| {
                let r = rho[i];
                *o = Sym3::from_upper(&stress[i]).div(r * r);
            });
        let s_all = &s_guard[..na];
        let near_wall = self.near_wall();
        let near_wall = &near_wall[..];
        // With one alpha for all types, Eq. 17's mean alpha is that alpha
        // (0.5 (a + a) == a): the same viscosity for every pair.
        let uniform_av = self
            .uniform_alpha
            .map(|al| ArtificialViscosity::from_mean_alpha(al, al, h));
        let interior = InteriorForce {
            vest,
            mass,
            rho,
            aux,
            s: s_all,
        };
        f[..*nlocal]
            .par_iter_mut()
            .zip(&mut surface_dist[..])
            .enumerate()
            .with_min_len(CHUNK)
            .for_each_init(Pairs::default, |pairs, (a, (out, nearest))| {
                let ta = kind[a];
                if walls[ta as usize].is_some() {
                    return;
                }
                let xa = x[a];
                let va = vest[a];
                let rho_a = rho[a];
                let aux_a = aux[a];
                let alpha_a = alpha_of_type[ta as usize];
                let sigma_a = Sym3::from_upper(&stress[a]);
                let s_a = s_all[a];
                // D from this step's L (pass 2 computed it the same way).
                let d_tensor = strain_rate_tensor(&vgrad[a]);
                let strain_a = StrainRate {
                    tensor: d_tensor,
                    norm: strain_rate[a],
                    trace: d_tensor.trace(),
                };
                let d_a = Sym3::from_upper(&d_tensor);
                let p_a = pressure[a];
                let gdt = shear_of_type[ta as usize].map_or(0.0, |r| r.flow_scale(ctx_dt));
                // Shear stress of a stress with memory (projected onto the
                // wall's yield value in wall pairs).
                let tau_a = shear_of_type[ta as usize].map(|_| {
                    let mut t = sigma_a;
                    t.xx += p_a;
                    t.yy += p_a;
                    t.zz += p_a;
                    t
                });
                pairs.gather_masked::<true>(nl.iter(a), mask_of(support, a), x, &xa, support2);
                pairs.gradient_factors(&k);
                if !hourglass_on && !near_wall.get(a).copied().unwrap_or(true) {
                    // No wall neighbour (pass 2 found none in the same
                    // support): the interior loop, the same operations
                    // (without the hourglass control, which only the
                    // general loop below has).
                    let acc = match uniform_av {
                        Some(av) => interior.sum(pairs, a, |_| av),
                        None => interior.sum(pairs, a, |b| {
                            ArtificialViscosity::from_mean_alpha(
                                alpha_a,
                                alpha_of_type[kind[b] as usize],
                                h,
                            )
                        }),
                    };
                    *out += acc * mass[a];
                    return;
                }
                let mut dist = SurfaceDistances::new(surfaces, xa);
                let n = pairs.n;
                let Pairs {
                    idx,
                    dx,
                    dy,
                    dz,
                    r2,
                    k: kf,
                    ..
                } = pairs;
                let (idx, dx, dy, dz, r2, kf) =
                    (&idx[..n], &dx[..n], &dy[..n], &dz[..n], &r2[..n], &kf[..n]);
                let mut acc = Vector3::zeros();
                // The interior side of the wall pairs (wall-pair rule,
                // docs/theory.md 3.4) for the last wall type met: evaluated
                // once per atom and wall type, only near a wall.
                let mut side: (usize, Sym3) = (0, s_a);
                // The walls (index, type, first particle) met, in order of
                // first meeting, for the wall contact.
                let mut met = [(0u32, 0usize, 0usize); 4];
                let mut n_met = 0;
                for i in 0..n {
                    let b = idx[i] as usize;
                    let aux_b = &aux[b];
                    let (vb, s_aw, s_b) = if aux_b.wall {
                        let tb = kind[b] as usize;
                        let w = walls[tb].as_ref().expect("a wall particle has a wall type");
                        if n_met < met.len()
                            && !met[..n_met].iter().any(|m| (m.0, m.1) == (wall[b], tb))
                        {
                            met[n_met] = (wall[b], tb, b);
                            n_met += 1;
                        }
                        if side.0 != tb {
                            let sigma_aw = match &tau_a {
                                None => w.interior_side_sym(&sigma_a, p_a, &strain_a, &d_a),
                                Some(t) => w.interior_side_projected_sym(
                                    &sigma_a, t, p_a, &strain_a, &d_a, gdt,
                                ),
                            };
                            side = (tb, sigma_aw.div(rho_a * rho_a));
                        }
                        // docs/theory.md 3.4, "Wall pressure".
                        let p_b = w.pressure().seen(pressure[b], p_a);
                        let sigma_b = match &tau_a {
                            None => w.stress_seen_sym(&sigma_a, p_b, &strain_a, &d_a),
                            Some(t) => {
                                w.stress_seen_projected_sym(&sigma_a, t, p_b, &strain_a, &d_a, gdt)
                            }
                        };
                        let (d, n) = dist.hit(wall[b]);
                        let vb = w.velocity_seen(&va, &wall_vel[b], d, wall_dist[b]);
                        if w.pair_rule() == WallPairRule::Tangential {
                            // docs/theory.md 3.4: only the tangential
                            // traction on the wall plane changes.
                            let (aw, bw) = w.tangential_pair_sym(
                                &sigma_a, &sigma_b, &sigma_a, &n, &strain_a, &d_a, gdt,
                            );
                            (vb, aw.div(rho_a * rho_a), bw.div(rho[b] * rho[b]))
                        } else {
                            (vb, side.1, sigma_b.div(rho[b] * rho[b]))
                        }
                    } else {
                        (vest[b], s_a, s_all[b])
                    };
                    // Eq. 17 with the mean alpha of the two types, as in
                    // the per-type-pair table built by `init`.
                    let av = ArtificialViscosity::from_mean_alpha(
                        alpha_a,
                        alpha_of_type[kind[b] as usize],
                        h,
                    );
                    let v_ab = va - vb;
                    let vr = v_ab.x * dx[i] + v_ab.y * dy[i] + v_ab.z * dz[i];
                    let pi = av.pi_branchless(aux_a.c, aux_b.c, rho_a, rho[b], vr, r2[i]);
                    let f = kf[i];
                    let g = Vector3::new(dx[i] * f, dy[i] * f, dz[i] * f);
                    acc += momentum_pair_term_sym(mass[b], &s_aw, &s_b, pi, &g);
                    if hourglass_on && !aux_b.wall {
                        // docs/theory.md, "Hourglass control".
                        let nu = hourglass_viscosity(
                            hourglass_of_type[ta as usize],
                            hourglass_of_type[kind[b] as usize],
                            h,
                            aux_a.c,
                            aux_b.c,
                        );
                        let r_ab = Vector3::new(dx[i], dy[i], dz[i]);
                        let e = residual_velocity(&v_ab, &vgrad[a], &vgrad[b], &r_ab);
                        acc += hourglass_pair_term(mass[b], nu, rho_a, rho[b], f, r2[i], h, &e);
                    }
                }
                // docs/theory.md 3.4, "Wall contact"; the contact's spacing
                // and rate only for the atoms that met a wall.
                if n_met > 0 {
                    let eos = self.model(ta).material.eos();
                    let rho0 = eos.rho0();
                    let contact =
                        WallContact::new(mass[a] / rho0, dimension, eos.sound_speed(rho0));
                    for &(w_index, tb, b) in &met[..n_met] {
                        let w = walls[tb].as_ref().expect("a wall particle has a wall type");
                        let (d, normal) = dist.hit(w_index);
                        *nearest = nearest.min(d);
                        if w.contact() {
                            let mu_b = w.material().friction().mu(strain_a.trace, strain_a.norm);
                            let v_rel = drift[a] - wall_vel[b];
                            acc += contact.acceleration(d, &normal, &v_rel, mu_b, ctx_dt);
                        }
                    }
                }
                *out += acc * mass[a];
            });
        // Freed until the next force pass, so that it and the neighbour
        // build's scratch (a rebuild comes between two force passes) do not
        // add up in the peak memory.
        *s_guard = Vec::new();
        wall_dist_out[..surface_dist.len()]
            .par_iter_mut()
            .zip(&surface_dist[..])
            .zip(&kind[..surface_dist.len()])
            .with_min_len(CHUNK)
            .for_each(|((out, &d), &k)| {
                if walls[k as usize].is_none() {
                    *out = d;
                }
            });
    }
}

impl Pair for SphGranular {
    fn style(&self) -> &'static str {
        "sph/granular"
    }

    fn cutoff(&self) -> f64 {
        2.0 * self.h
    }

    fn coeff(
        &mut self,
        itypes: (u32, u32),
        jtypes: (u32, u32),
        args: &[&str],
    ) -> Result<(), ArgError> {
        let lo = itypes.0.max(jtypes.0);
        let hi = itypes.1.min(jtypes.1);
        if lo > hi {
            return Err(ArgError::new(
                0,
                "sph/granular coefficients are per type, but these type ranges share no type I = J",
            )
            .expected("pair_coeff I I ... or pair_coeff * * ..."));
        }
        // Parse once into a scratch record so that a bad keyword changes nothing.
        let mut probe = TypeCoeffs::default();
        Self::parse_into(&mut probe, args)?;
        if self.coeffs.len() < hi as usize {
            self.coeffs.resize(hi as usize, TypeCoeffs::default());
        }
        for t in lo..=hi {
            Self::parse_into(&mut self.coeffs[t as usize - 1], args)?;
        }
        Ok(())
    }

    fn init(&mut self, system: &System, walls: &WallTable) -> Result<(), RunError> {
        let setup = |m: String| RunError::Setup(format!("pair sph/granular: {m}"));
        let dim =
            Dimension::from_number(system.dimension as u32).map_err(|e| setup(e.to_string()))?;
        self.kernel = Some(CubicSpline::new(self.h, dim).map_err(|e| setup(e.to_string()))?);
        let atoms = &system.atoms;
        let max_type = atoms.kind[..atoms.nlocal]
            .iter()
            .copied()
            .max()
            .unwrap_or(0) as usize;
        self.ntypes = system.ntypes.max(max_type).max(self.coeffs.len());
        let mut in_use = vec![false; self.ntypes];
        for &t in &atoms.kind[..atoms.nlocal] {
            if t == 0 {
                return Err(setup("an atom has type 0".into()));
            }
            in_use[t as usize - 1] = true;
        }
        self.types = vec![None; self.ntypes];
        for (t, used) in in_use.iter().enumerate() {
            match self.coeffs.get(t).filter(|c| **c != TypeCoeffs::default()) {
                Some(c) => self.types[t] = Some(self.build_model(t + 1, c).map_err(setup)?),
                None if *used => {
                    return Err(setup(format!(
                        "atoms of type {} have no coefficients: use pair_coeff {} {} rho0 ... kappa ... mu_s ...",
                        t + 1,
                        t + 1,
                        t + 1
                    )))
                }
                None => {}
            }
        }
        self.wall_of_type = std::iter::once(None)
            .chain(self.types.iter().map(|t| t.as_ref().and_then(|m| m.wall)))
            .collect();
        self.shear_of_type = std::iter::once(None)
            .chain(self.types.iter().map(|t| t.as_ref().and_then(|m| m.shear)))
            .collect();
        self.hourglass_of_type = std::iter::once(0.0)
            .chain(
                self.types
                    .iter()
                    .map(|t| t.as_ref().map_or(0.0, |m| m.hourglass)),
            )
            .collect();
        self.alpha_of_type = std::iter::once(0.0)
            .chain(
                self.types
                    .iter()
                    .map(|t| t.as_ref().map_or(0.0, |m| m.alpha)),
            )
            .collect();
        let mut alphas = self.types.iter().flatten().map(|m| m.alpha);
        let first = alphas.next();
        self.uniform_alpha = first.filter(|&al| alphas.all(|b| b.to_bits() == al.to_bits()));
        // Every wall particle must lie on a registered wall surface.
        let n_walls = walls.regions.len() as u32;
        let orphan = (0..atoms.nlocal)
            .filter(|&i| {
                self.types[atoms.kind[i] as usize - 1]
                    .as_ref()
                    .is_some_and(|m| m.wall.is_some())
                    && (atoms.wall[i] == 0 || atoms.wall[i] > n_walls)
            })
            .min_by_key(|&i| atoms.tag[i]);
        if let Some(i) = orphan {
            return Err(setup(format!(
                "wall particle {} (type {}) belongs to no wall surface: add it to the group of a fix sph/wall",
                atoms.tag[i], atoms.kind[i]
            )));
        }
        for id in &walls.regions {
            if !system.regions.contains_key(id) {
                return Err(setup(format!("wall region '{id}' does not exist")));
            }
        }
        Ok(())
    }

    fn passes(&self) -> usize {
        4
    }

    fn compute(&self, k: usize, ctx: &mut PairContext) -> Result<(), RunError> {
        match k {
            0 => self.pass_density_sum(ctx),
            1 => self.pass_shepard(ctx)?,
            2 => self.pass_stress(ctx),
            _ => self.pass_force(ctx),
        }
        Ok(())
    }

    fn forward_after(&self, k: usize) -> Fields {
        match k {
            0 => Fields::RHO_SUM,
            1 => Fields::RHO,
            2 if self.hourglass_of_type.iter().any(|&a| a > 0.0) => {
                Fields::STRESS | Fields::PRESSURE | Fields::VGRAD
            }
            2 => Fields::STRESS | Fields::PRESSURE,
            _ => Fields::NONE,
        }
    }

    /// The grains' `rho0` (walls are left out: their reference density is
    /// `rho0_factor rho0` by design and their sum lacks the outer side).
    fn summation_rho0(&self) -> Vec<Option<f64>> {
        (self.types.iter())
            .map(|t| {
                let t = t.as_ref()?;
                t.wall.is_none().then(|| t.material.eos().rho0())
            })
            .collect()
    }

    fn timestep_limits(&self, atoms: &Atoms, groupbit: u32) -> TimestepLimits {
        (0..atoms.nlocal)
            .into_par_iter()
            .filter(|&i| atoms.mask[i] & groupbit != 0)
            .filter_map(|i| {
                let m = self.types.get(atoms.kind[i] as usize - 1)?.as_ref()?;
                if m.wall.is_some() {
                    return None;
                }
                let mat = &m.material;
                let rho = atoms.rho[i];
                let c = mat.eos().sound_speed(rho);
                let accel = atoms.f[i].norm() / atoms.mass[i];
                let nu = crate::sph::effective_viscosity(
                    atoms.mu[i],
                    atoms.pressure[i],
                    mat.cohesion(),
                    rho,
                    atoms.strain_rate[i],
                    mat.eps(),
                );
                // Eq. 22 as printed, at the largest friction the particle's
                // law reaches (mu_p; with dilatancy mu may exceed it):
                // docs/theory.md 3.5, "The printed viscous term".
                let printed = crate::sph::printed_viscous_limit(
                    self.h,
                    rho,
                    atoms.mu[i].max(mat.friction().mu_p()),
                    atoms.pressure[i],
                    mat.cohesion(),
                );
                Some(TimestepLimits::for_particle(self.h, c, accel, nu).with_printed(printed))
            })
            .reduce(|| TimestepLimits::UNLIMITED, TimestepLimits::min_with)
    }

    fn describe(&self) -> String {
        format!("sph/granular h = {} (cutoff {})", self.h, 2.0 * self.h)
    }
}

/// The value named by the word `args[v]` among `choices`, with a
/// diagnostic at that word when it is missing or unknown.
fn keyword_choice<T: Copy>(
    args: &[&str],
    v: usize,
    what: &str,
    choices: &[(&str, T)],
    expected: &str,
) -> Result<T, ArgError> {
    let Some(&word) = args.get(v) else {
        return Err(ArgError::new(v, format!("missing {what}")).expected(expected));
    };
    choices
        .iter()
        .find(|(name, _)| *name == word)
        .map(|&(_, value)| value)
        .ok_or_else(|| ArgError::new(v, format!("unknown {what} '{word}'")).expected(expected))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::momentum_pair_term;

    /// A small deterministic generator in [0, 1).
    fn uniform(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn interior_force_sum_is_eq15_of_the_reference_functions_bit_for_bit() {
        // Pass 3's interior loop against a plain sum of the reference
        // Eq. 15 term (Matrix3 form, momentum_pair_term), Eq. 17 (pi_ab) and
        // the kernel gradient (grad_w), in list order: the same operations,
        // so the same bits. Atom 0 and 40 neighbours scattered up to 2.6 h
        // away (some outside the support, some receding), random states.
        let h = 0.012;
        let k = CubicSpline::new(h, Dimension::Three).unwrap();
        let mut st = 42u64;
        let mut r = || uniform(&mut st);
        let n = 41;
        let x: Vec<Vector3<f64>> = (0..n)
            .map(|i| {
                let s = if i == 0 { 0.0 } else { 1.5 * h };
                Vector3::new(r() - 0.5, r() - 0.5, r() - 0.5) * 2.0 * s
            })
            .collect();
        let v: Vec<Vector3<f64>> = (0..n)
            .map(|_| Vector3::new(r() - 0.5, r() - 0.5, r() - 0.5))
            .collect();
        let mass: Vec<f64> = (0..n).map(|_| 1e-3 * (1.0 + r())).collect();
        let rho: Vec<f64> = (0..n).map(|_| 1500.0 + 100.0 * r()).collect();
        let c: Vec<f64> = (0..n).map(|_| 5.0 + 10.0 * r()).collect();
        let sigma: Vec<Matrix3<f64>> = (0..n)
            .map(|_| {
                let m = Matrix3::from_fn(|_, _| 2e3 * (r() - 0.5));
                m + m.transpose()
            })
            .collect();
        let aux: Vec<AtomAux> = (0..n)
            .map(|i| AtomAux {
                vol: mass[i] / rho[i],
                c: c[i],
                wall: false,
            })
            .collect();
        let s: Vec<Sym3> = (0..n)
            .map(|i| Sym3::from_upper(&sigma[i]).div(rho[i] * rho[i]))
            .collect();
        let list: Vec<u32> = (1..n as u32).collect();
        let mut pairs = Pairs::default();
        pairs.gather::<true>(&list, &x, &x[0], support2(&k));
        pairs.gradient_factors(&k);
        assert!(pairs.n > 10 && pairs.n < list.len(), "{} pairs", pairs.n);
        let av = ArtificialViscosity::new(DEFAULT_ALPHA, h).unwrap();
        let interior = InteriorForce {
            vest: &v,
            mass: &mass,
            rho: &rho,
            aux: &aux,
            s: &s,
        };
        let fast = interior.sum(&pairs, 0, |_| av);
        let mut reference = Vector3::zeros();
        for &b in &list {
            let b = b as usize;
            let r_ab = x[0] - x[b];
            if r_ab.norm_squared() >= support2(&k) {
                continue;
            }
            let g = k.grad_w(&r_ab, r_ab.norm());
            let pi = av.pi_ab(c[0], c[b], rho[0], rho[b], &(v[0] - v[b]), &r_ab);
            reference += momentum_pair_term(mass[b], &sigma[0], rho[0], &sigma[b], rho[b], pi, &g);
        }
        assert!(reference.norm() > 0.0);
        assert_eq!(fast.map(f64::to_bits), reference.map(f64::to_bits));
    }
}
