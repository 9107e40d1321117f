//! `pair_style sph/heatconduction` of LAMMPS's SPH package: heat conduction between SPH particles (pair_coeff I J D h).
//! The neighbour loop is [`super::sph_fluid`]; `docs/commands/pair_sph_heatconduction.md`
//! has the equations.

super::sph_fluid::fluid_style!(
    SphHeatconduction,
    "sph/heatconduction",
    HeatConduction,
    "heat conduction between SPH particles (pair_coeff I J D h)"
);
