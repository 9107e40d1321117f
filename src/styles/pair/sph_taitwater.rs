//! `pair_style sph/taitwater` of LAMMPS's SPH package: Tait water with Monaghan's artificial viscosity (pair_coeff I J rho0 c0 alpha h).
//! The neighbour loop is [`super::sph_fluid`]; `docs/commands/pair_sph_taitwater.md`
//! has the equations.

super::sph_fluid::fluid_style!(
    SphTaitwater,
    "sph/taitwater",
    Tait,
    "Tait water with Monaghan's artificial viscosity (pair_coeff I J rho0 c0 alpha h)"
);
