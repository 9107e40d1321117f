//! `pair_style sph/idealgas` of LAMMPS's SPH package: ideal gas (gamma 1.4) with Monaghan's artificial viscosity (pair_coeff I J nu h).
//! The neighbour loop is [`super::sph_fluid`]; `docs/commands/pair_sph_idealgas.md`
//! has the equations.

super::sph_fluid::fluid_style!(
    SphIdealgas,
    "sph/idealgas",
    IdealGas,
    "ideal gas (gamma 1.4) with Monaghan's artificial viscosity (pair_coeff I J nu h)"
);
