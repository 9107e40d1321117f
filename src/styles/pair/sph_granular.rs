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

use crate::comm::Fields;
use crate::run::{ArgError, Pair, PairContext, RunError, WallTable};
use crate::sph::{
    default_epsilon, momentum_pair_term, shepard_density, summation_density,
    velocity_gradient_term, ArtificialViscosity, CubicSpline, Dimension, FrictionLaw, GranularEos,
    Kernel, Material, StrainRate, TimestepLimits, Wall, WallStressMode, DEFAULT_ALPHA,
    DEFAULT_CHI_MAX, DEFAULT_ETA, DEFAULT_WALL_RHO0_FACTOR,
};
use crate::system::atoms::Atoms;
use crate::system::region::Region;
use crate::system::System;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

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
}

/// The pair style.
#[derive(Clone, Debug)]
pub struct SphGranular {
    h: f64,
    coeffs: Vec<TypeCoeffs>,
    kernel: Option<CubicSpline>,
    types: Vec<Option<TypeModel>>,
    /// Artificial viscosity of each type pair, `ntypes x ntypes` (from 0).
    av: Vec<ArtificialViscosity>,
    ntypes: usize,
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
            av: Vec::new(),
            ntypes: 0,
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
        if !c.wall.unwrap_or(false) {
            return Ok(TypeModel {
                material,
                wall: None,
                alpha,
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
        let wall =
            Wall::new(mode, wall_material, c.chi_max.unwrap_or(DEFAULT_CHI_MAX)).map_err(err)?;
        Ok(TypeModel {
            material: wall_material,
            wall: Some(wall),
            alpha,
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
                "mu_b" | "mu_bs" => c.mu_b = Some(number(v, "a wall friction coefficient")?),
                "mu_b_p" | "mu_bh" => c.mu_b_p = Some(number(v, "a wall friction coefficient")?),
                "dstar_b" => c.dstar_b = Some(rate(v)?),
                "rho0_factor" => c.rho0_factor = Some(number(v, "a factor on rho0")?),
                "chi_max" => c.chi_max = Some(number(v, "a number >= 1")?),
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
                         mu_b_p dstar_b mode rho0_factor chi_max",
                )),
            }
            i += 2;
        }
        Ok(())
    }
}

/// Distance of interior atom `x` to wall surface `surface`, negative when
/// `x` is inside the wall body (it penetrated; Eq. 18 then uses chi_max).
#[inline]
fn distance_to(surface: Option<&dyn Region>, x: &Vector3<f64>) -> f64 {
    match surface.and_then(|r| r.surface_distance(x).map(|(d, _)| (d, r.contains(x)))) {
        Some((d, inside)) => {
            if inside {
                -d
            } else {
                d
            }
        }
        None => 0.0,
    }
}

/// Per-atom cache of distances to the wall surfaces met by its neighbours.
struct SurfaceDistances<'a> {
    surfaces: &'a [Option<&'a dyn Region>],
    x: Vector3<f64>,
    seen: [(u32, f64); 4],
    n: usize,
}

impl<'a> SurfaceDistances<'a> {
    fn new(surfaces: &'a [Option<&'a dyn Region>], x: Vector3<f64>) -> Self {
        SurfaceDistances {
            surfaces,
            x,
            seen: [(0, 0.0); 4],
            n: 0,
        }
    }

    /// `d_a` for wall index `w` (`atoms.wall`, from 1; 0 gives 0).
    #[inline]
    fn get(&mut self, w: u32) -> f64 {
        if let Some(&(_, d)) = self.seen[..self.n].iter().find(|(k, _)| *k == w) {
            return d;
        }
        let surface = (w as usize)
            .checked_sub(1)
            .and_then(|k| self.surfaces.get(k).copied().flatten());
        let d = distance_to(surface, &self.x);
        if self.n < self.seen.len() {
            self.seen[self.n] = (w, d);
            self.n += 1;
        }
        d
    }
}

/// Output of pass 2 for one atom.
#[derive(Clone, Copy, Debug, Default)]
struct StressOut {
    strain: Matrix3<f64>,
    norm: f64,
    pressure: f64,
    mu: f64,
    beta: f64,
    stress: Matrix3<f64>,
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

    fn pass_density_sum(&self, ctx: &mut PairContext) {
        let k = self.kernel.expect("init");
        let nl = ctx.neighbors;
        let Atoms {
            nlocal,
            x,
            mass,
            rho_sum,
            ..
        } = &mut *ctx.atoms;
        let (x, mass) = (&*x, &*mass);
        rho_sum[..*nlocal]
            .par_iter_mut()
            .enumerate()
            .for_each(|(a, out)| {
                let xa = x[a];
                *out = summation_density(
                    &k,
                    mass[a],
                    nl.iter(a).iter().map(|&b| {
                        let b = b as usize;
                        (mass[b], k.w((xa - x[b]).norm()))
                    }),
                );
            });
    }

    fn pass_shepard(&self, ctx: &mut PairContext) -> Result<(), RunError> {
        let k = self.kernel.expect("init");
        let nl = ctx.neighbors;
        let Atoms {
            nlocal,
            x,
            mass,
            rho_sum,
            rho,
            tag,
            ..
        } = &mut *ctx.atoms;
        let (x, mass, rho_sum) = (&*x, &*mass, &*rho_sum);
        rho[..*nlocal]
            .par_iter_mut()
            .enumerate()
            .for_each(|(a, out)| {
                let xa = x[a];
                *out = shepard_density(
                    &k,
                    mass[a],
                    rho_sum[a],
                    nl.iter(a).iter().map(|&b| {
                        let b = b as usize;
                        (mass[b], rho_sum[b], k.w((xa - x[b]).norm()))
                    }),
                )
                .unwrap_or(f64::NAN);
            });
        let bad = (0..*nlocal)
            .into_par_iter()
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

    fn pass_stress(&self, ctx: &mut PairContext) {
        let k = self.kernel.expect("init");
        let nl = ctx.neighbors;
        let surfaces = Self::surfaces(ctx.regions, ctx.walls);
        let surfaces = &surfaces[..];
        let atoms = &*ctx.atoms;
        let n = atoms.nlocal;
        let mut out: Vec<StressOut> = Vec::with_capacity(n);
        (0..n)
            .into_par_iter()
            .map(|a| {
                let model = self.model(atoms.kind[a]);
                let rho_a = atoms.rho[a];
                if model.wall.is_some() {
                    let p = model.material.eos().pressure(rho_a);
                    return StressOut {
                        pressure: p,
                        stress: Matrix3::from_diagonal_element(-p),
                        ..StressOut::default()
                    };
                }
                let xa = atoms.x[a];
                let va = atoms.vest[a];
                let mut dist = SurfaceDistances::new(surfaces, xa);
                let mut l = Matrix3::zeros();
                for &b in nl.iter(a) {
                    let b = b as usize;
                    let r_ab = xa - atoms.x[b];
                    let r = r_ab.norm();
                    let g = k.grad_w(&r_ab, r);
                    let vb = match self.model(atoms.kind[b]).wall {
                        Some(wall) => wall.velocity_seen(
                            &va,
                            &atoms.wall_vel[b],
                            dist.get(atoms.wall[b]),
                            atoms.wall_dist[b],
                        ),
                        None => atoms.vest[b],
                    };
                    l += velocity_gradient_term(atoms.mass[b], atoms.rho[b], &va, &vb, &g);
                }
                let strain = StrainRate::from_velocity_gradient(&l);
                let st = model.material.evaluate(rho_a, &strain);
                StressOut {
                    strain: strain.tensor,
                    norm: strain.norm,
                    pressure: st.pressure,
                    mu: st.mu,
                    beta: model.material.friction().beta(strain.trace, strain.norm),
                    stress: st.stress,
                }
            })
            .collect_into_vec(&mut out);
        let atoms = &mut *ctx.atoms;
        for (a, o) in out.into_iter().enumerate() {
            atoms.strain[a] = o.strain;
            atoms.strain_rate[a] = o.norm;
            atoms.pressure[a] = o.pressure;
            atoms.mu[a] = o.mu;
            atoms.beta[a] = o.beta;
            atoms.stress[a] = o.stress;
        }
    }

    fn pass_force(&self, ctx: &mut PairContext) {
        let k = self.kernel.expect("init");
        let nl = ctx.neighbors;
        let surfaces = Self::surfaces(ctx.regions, ctx.walls);
        let surfaces = &surfaces[..];
        let nt = self.ntypes;
        let Atoms {
            nlocal,
            x,
            vest,
            mass,
            rho,
            stress,
            strain,
            strain_rate,
            kind,
            wall,
            wall_dist,
            wall_vel,
            f,
            ..
        } = &mut *ctx.atoms;
        let (x, vest, mass, rho, stress, strain, strain_rate, kind, wall, wall_dist, wall_vel) = (
            &*x,
            &*vest,
            &*mass,
            &*rho,
            &*stress,
            &*strain,
            &*strain_rate,
            &*kind,
            &*wall,
            &*wall_dist,
            &*wall_vel,
        );
        // Sound speed of every atom (local and halo) once, not once per pair.
        let mut sound = Vec::with_capacity(rho.len());
        (0..rho.len())
            .into_par_iter()
            .map(|i| self.model(kind[i]).material.eos().sound_speed(rho[i]))
            .collect_into_vec(&mut sound);
        let sound = &sound[..];
        f[..*nlocal]
            .par_iter_mut()
            .enumerate()
            .for_each(|(a, out)| {
                let ta = kind[a];
                let model = self.model(ta);
                if model.wall.is_some() {
                    return;
                }
                let xa = x[a];
                let va = vest[a];
                let rho_a = rho[a];
                let sigma_a = stress[a];
                let c_a = sound[a];
                let strain_a = StrainRate {
                    tensor: strain[a],
                    norm: strain_rate[a],
                    trace: strain[a].trace(),
                };
                let mut dist = SurfaceDistances::new(surfaces, xa);
                let mut acc = Vector3::zeros();
                for &b in nl.iter(a) {
                    let b = b as usize;
                    let r_ab = xa - x[b];
                    let r = r_ab.norm();
                    let g = k.grad_w(&r_ab, r);
                    if g == Vector3::zeros() {
                        continue;
                    }
                    let tb = kind[b];
                    let model_b = self.model(tb);
                    let rho_b = rho[b];
                    let (vb, sigma_b) = match model_b.wall {
                        Some(w) => (
                            w.velocity_seen(&va, &wall_vel[b], dist.get(wall[b]), wall_dist[b]),
                            w.stress_seen(&sigma_a, rho_b, &strain_a),
                        ),
                        None => (vest[b], stress[b]),
                    };
                    let c_b = sound[b];
                    let av = &self.av[(ta as usize - 1) * nt + tb as usize - 1];
                    let pi = av.pi_ab(c_a, c_b, rho_a, rho_b, &(va - vb), &r_ab);
                    acc += momentum_pair_term(mass[b], &sigma_a, rho_a, &sigma_b, rho_b, pi, &g);
                }
                *out += acc * mass[a];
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
        // Artificial viscosity per type pair: the mean of the two alphas.
        self.av.clear();
        for ta in 0..self.ntypes {
            for tb in 0..self.ntypes {
                let alpha = match (&self.types[ta], &self.types[tb]) {
                    (Some(a), Some(b)) => 0.5 * (a.alpha + b.alpha),
                    _ => 0.0,
                };
                self.av.push(
                    ArtificialViscosity::new(alpha, self.h).map_err(|e| setup(e.to_string()))?,
                );
            }
        }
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
            2 => Fields::STRESS | Fields::PRESSURE,
            _ => Fields::NONE,
        }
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
                Some(TimestepLimits::for_particle(self.h, c, accel, nu))
            })
            .reduce(|| TimestepLimits::UNLIMITED, TimestepLimits::min_with)
    }

    fn describe(&self) -> String {
        format!("sph/granular h = {} (cutoff {})", self.h, 2.0 * self.h)
    }
}
