//! `pair_style sph/taitwater/morris` of LAMMPS's SPH package: Tait water with the Morris (1996) viscosity (pair_coeff I J rho0 c0 nu h).
//! The neighbour loop is [`super::sph_fluid`]; `docs/commands/pair_sph_taitwater_morris.md`
//! has the equations.

super::sph_fluid::fluid_style!(
    SphTaitwaterMorris,
    "sph/taitwater/morris",
    TaitMorris,
    "Tait water with the Morris (1996) viscosity (pair_coeff I J rho0 c0 nu h)"
);
