//! Errors under MPI: an error raised on one rank only stops every rank,
//! with the message and the rank named, within seconds (no hang); between
//! commands by collective agreement, during a run by `MPI_Abort`.

mod mpi_support;

use mpi_support::{mpirun, scratch, skip, talus};
use std::time::Duration;

/// A 10 x 4 x 4 block on a 2 x 1 x 1 grid: rank 1 owns x >= 0.05, hence
/// atom 160 (the last one created, at x = 0.095) and rank 0 does not.
const SETUP: &str = "\
units si
dimension 3
boundary p p f
atom_style sph
processors 2 1 1
lattice sc 0.01 origin 0.5 0.5 0.5
region box block 0 10 0 4 0 8 units lattice
create_box 1 box
region body block 0 10 0 4 0 4 units lattice
create_atoms 1 region body
mass 1 1.55e-3
set type 1 sph/rho 1550
pair_style sph/granular 0.012
pair_coeff * * rho0 1550 kappa 1e5 mu_s 0.3
neighbor 0.003 bin
fix i all sph/granular
timestep 1e-4
";

fn run_with(name: &str, tail: &str) -> mpi_support::Outcome {
    let dir = scratch(name);
    std::fs::write(dir.join("in.err"), format!("{SETUP}{tail}")).unwrap();
    talus(
        &dir,
        Some(2),
        &["-in", "in.err", "-log", "none", "-nt", "1"],
        Duration::from_secs(60),
    )
}

/// The checks every stopped job must pass: it ended (no hang: the limit is
/// 60 s), with a non-zero status, `message` in its output, nothing after
/// the failing command, and within 30 s (start-up of two ranks plus the
/// set-up is a few seconds, plus at most the 5 s wait of the agreement).
fn assert_stopped(out: &mpi_support::Outcome, message: &str) {
    assert!(
        out.status.is_some(),
        "killed after 60 s: a hang\n{}",
        out.output
    );
    assert_ne!(out.status, Some(0), "{}", out.output);
    assert!(out.output.contains(message), "{}", out.output);
    assert!(!out.output.contains("not reached"), "{}", out.output);
    assert!(out.seconds < 30.0, "{} s", out.seconds);
}

#[test]
fn a_bad_set_on_atoms_of_rank_1_only_stops_all_ranks_with_the_message() {
    if mpirun().is_none() {
        return skip("mpi_errors");
    }
    let out = run_with(
        "mpi-err-set",
        "set atom 160 mass -1\nrun 100\nprint \"not reached\"\n",
    );
    assert_stopped(&out, "ERROR on rank 1: set: invalid mass value -1");
    assert_eq!(out.status, Some(1), "{}", out.output);
    assert!(out.output.contains("in.err:18:"), "{}", out.output);
}

#[test]
fn a_failure_on_rank_1_before_a_collective_of_the_same_command_does_not_hang() {
    if mpirun().is_none() {
        return skip("mpi_errors");
    }
    // Rank 1 fails on `mass -1` of its atom 160 and leaves the command;
    // rank 0 goes on to the next keyword, whose atom-style variable counts
    // the atoms (a sum over ranks), and waits there for rank 1. The
    // agreement runs on a channel of its own, so rank 1 is not mistaken
    // for a partner of that sum: after its wait it reports and aborts.
    let out = run_with(
        "mpi-err-collective",
        "variable n atom count(all)\nset atom 160 mass -1 vx v_n\nprint \"not reached\"\n",
    );
    assert_stopped(&out, "ERROR on rank 1: set: invalid mass value -1");
}

#[test]
fn an_atom_leaving_a_fixed_face_on_rank_1_during_a_run_aborts_the_job() {
    if mpirun().is_none() {
        return skip("mpi_errors");
    }
    // Atom 160 flies up through the fixed top face (z = 0.08) in ~10 steps.
    let out = run_with(
        "mpi-err-run",
        "set atom 160 vz 80\nrun 1000\nprint \"not reached\"\n",
    );
    assert_stopped(&out, "ERROR on rank 1: run:");
    assert!(out.output.contains("atom 160"), "{}", out.output);
}

#[test]
fn a_grid_that_does_not_fit_the_ranks_is_an_error_on_every_rank() {
    if mpirun().is_none() {
        return skip("mpi_errors");
    }
    let dir = scratch("mpi-err-grid");
    std::fs::write(dir.join("in.grid"), "processors 3 1 1\n").unwrap();
    let out = talus(
        &dir,
        Some(2),
        &["-in", "in.grid", "-log", "none"],
        Duration::from_secs(60),
    );
    assert_eq!(out.status, Some(1), "{}", out.output);
    // Every rank failed alike: reported once, by rank 0, without a rank.
    assert_eq!(out.output.matches("ERROR").count(), 1, "{}", out.output);
    assert!(
        out.output.contains("does not fit the 2 ranks"),
        "{}",
        out.output
    );
}

#[test]
fn a_launcher_that_announces_other_ranks_than_mpi_has_is_named() {
    // As if a foreign mpirun had started this process as one of 4 ranks:
    // the announced size disagrees with MPI_COMM_WORLD (1).
    let dir = scratch("mpi-err-launcher");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_talus"))
        .args(["-log", "none"])
        .current_dir(&dir)
        .env("PMI_SIZE", "4")
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("announced 4 ranks (PMI_SIZE=4)"), "{text}");
    assert!(text.contains("MPI_COMM_WORLD has 1"), "{text}");
}
