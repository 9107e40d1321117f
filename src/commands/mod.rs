//! Script commands, one file per family. Each command is a [`CommandEntry`]
//! constant in its file plus one line in [`registry`].

pub mod args;
pub mod atom_util;
pub mod box_atoms;
pub mod dump;
pub mod flow;
pub mod group;
pub mod lattice;
pub mod monitor;
pub mod output;
pub mod output_setup;
pub mod parallel;
pub mod park;
pub mod read_data;
pub mod region;
pub mod region_motion;
pub mod registry;
pub mod restart;
pub mod run_setup;
pub mod set;
pub mod setup;
pub mod variable;
pub mod velocity;

use crate::input::diagnostics::Result;
use crate::simulation::Simulation;

/// The function that executes a command.
pub type Handler = fn(&mut Simulation, &args::Args) -> Result<()>;

/// A command as the registry knows it.
#[derive(Clone, Copy)]
pub struct CommandEntry {
    /// The name typed in a script.
    pub name: &'static str,
    /// One line of syntax, shown in errors and by `talus -h`.
    pub usage: &'static str,
    /// What it does, one line.
    pub summary: &'static str,
    /// The handler.
    pub run: Handler,
}
