//! `pair_style sph/lj` of LAMMPS's SPH package: the Lennard-Jones fluid (Ree 1980 equation of state) with Monaghan's artificial viscosity (pair_coeff I J nu h).
//! The neighbour loop is [`super::sph_fluid`]; `docs/commands/pair_sph_lj.md`
//! has the equations.

super::sph_fluid::fluid_style!(
    SphLj,
    "sph/lj",
    Lj,
    "Lennard-Jones fluid (Ree 1980 EOS) with Monaghan's artificial viscosity (pair_coeff I J nu h)"
);
