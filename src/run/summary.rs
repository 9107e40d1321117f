//! The lines printed around a run, as LAMMPS prints them (LAMMPS manual,
//! "Screen and logfile output"): the memory line before the thermo header,
//! and after the last step the loop time, the performance and CPU use, the
//! MPI task timing breakdown, the per-rank statistics of owned atoms, halo
//! atoms and neighbours with their histograms, and the neighbour-list
//! counts. `run ... post no` keeps only the loop time.
//!
//! Every function here is collective: every rank calls it (the values are
//! reduced over ranks) and rank 0's console prints the lines. Only the loop
//! time, the performance, the CPU use and the timing breakdown depend on
//! the clock; the other lines are the same for any number of threads.

use super::engine::Timers;
use super::thermo::{format_g, ThermoState};
use super::{Engine, RunSummary};
use crate::comm::Comm;
use crate::system::lattice::Units;
use crate::system::System;

/// Bins of the per-rank histograms.
const HISTOGRAM_BINS: usize = 10;

/// Seconds of CPU time used by this process so far (all its threads).
pub fn process_cpu_seconds() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) } == 0;
    if ok {
        t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64
    } else {
        0.0
    }
}

/// `Per MPI rank memory allocation (min/avg/max) = A | B | C Mbytes`: the
/// per-atom arrays of owned and halo atoms and the neighbour list of this
/// rank, by length (the same for any thread count). Collective.
pub fn memory_line(engine: &Engine, system: &System) -> String {
    let bytes = system.atoms.memory_bytes() + engine.neighbor_list().list_bytes();
    let mbytes = bytes as f64 / (1024.0 * 1024.0);
    let s = Spread::of(engine.comm.as_ref(), mbytes);
    format!(
        "Per MPI rank memory allocation (min/avg/max) = {} | {} | {} Mbytes",
        format_g(s.min, 4),
        format_g(s.ave, 4),
        format_g(s.max, 4)
    )
}

/// The lines after a run: everything with `post`, else the loop time only.
/// Collective.
pub fn run_footer(
    engine: &Engine,
    system: &System,
    summary: &RunSummary,
    post: bool,
) -> Vec<String> {
    let comm = engine.comm.as_ref();
    let ranks = comm.size();
    let loop_seconds = comm.allreduce_sum(summary.loop_seconds) / ranks as f64;
    let mut lines = vec![loop_time_line(
        loop_seconds,
        ranks * summary.threads,
        summary,
    )];
    lines.push(String::new());
    if !post {
        return lines;
    }
    let cpu = comm.allreduce_sum(summary.cpu_seconds) / ranks as f64;
    if let Some(l) = performance_line(system.units, system.dt, summary, loop_seconds) {
        lines.push(l);
    }
    lines.push(cpu_use_line(cpu, loop_seconds, ranks, summary.threads));
    lines.push(String::new());
    lines.extend(timing_breakdown(&engine.timers, loop_seconds, comm));
    lines.push(String::new());
    let list = engine.neighbor_list();
    // talus's lists are full: a pair is in the lists of both its atoms, on
    // one rank or two; half of them is LAMMPS's count of a half list.
    let neighs = 0.5 * list.n_pairs() as f64;
    let atoms = &system.atoms;
    for (name, value) in [
        ("Nlocal:", atoms.nlocal as f64),
        ("Nghost:", atoms.nhalo() as f64),
        ("Neighs:", neighs),
    ] {
        let s = Spread::of(comm, value);
        lines.push(format!(
            "{name:<10}{:>11} ave {:>11} max {:>11} min",
            format_g(s.ave, 6),
            format_g(s.max, 6),
            format_g(s.min, 6)
        ));
        let counts: Vec<String> = s.histogram.iter().map(|c| c.to_string()).collect();
        lines.push(format!("Histogram: {}", counts.join(" ")));
    }
    lines.push(String::new());
    let total = comm.allreduce_sum(neighs);
    lines.push(format!("Total # of neighbors = {}", format_g(total, 8)));
    if summary.atoms > 0 {
        lines.push(format!(
            "Ave neighs/atom = {}",
            format_g(total / summary.atoms as f64, 8)
        ));
    }
    lines.push(format!("Neighbor list builds = {}", summary.rebuilds));
    lines.push(match summary.dangerous {
        Some(n) => format!("Dangerous builds = {n}"),
        None => "Dangerous builds not checked".to_string(),
    });
    lines.push(String::new());
    lines
}

/// `Loop time of T on P procs for N steps with M atoms` (P: ranks times
/// threads, as LAMMPS counts MPI tasks times OpenMP threads).
pub fn loop_time_line(loop_seconds: f64, procs: usize, summary: &RunSummary) -> String {
    format!(
        "Loop time of {} on {procs} procs for {} steps with {} atoms",
        format_g(loop_seconds, 6),
        summary.steps,
        summary.atoms
    )
}

/// One femtosecond in the time unit of `units` (LAMMPS `force->femtosecond`).
fn femtosecond(units: Units) -> f64 {
    match units {
        Units::Lj | Units::Real | Units::Electron => 1.0,
        Units::Metal => 1e-3,
        Units::Nano => 1e-6,
        Units::Micro => 1e-9,
        Units::Si | Units::Cgs => 1e-15,
    }
}

/// LAMMPS's `Performance:` line: simulated time per day of wall time in
/// the unit LAMMPS chooses (tau/day for lj, fs/day for electron, ns/day for
/// real, metal, micro and nano), steps per second and atom-steps per
/// second. LAMMPS prints no such line for si and cgs; talus prints the two
/// rates there (the time per day of a granular flow is better read from
/// `cpuremain`). `None` for a run of no steps or a zero time step.
pub fn performance_line(
    units: Units,
    dt: f64,
    summary: &RunSummary,
    loop_seconds: f64,
) -> Option<String> {
    if summary.steps == 0 || dt == 0.0 || loop_seconds <= 0.0 {
        return None;
    }
    let per_step = loop_seconds / summary.steps as f64;
    let steps_per_second = 1.0 / per_step;
    let fs = femtosecond(units);
    let day = 24.0 * 3600.0;
    let time_rates = match units {
        Units::Lj => format!("{:.3} tau/day, ", day / per_step * dt / fs),
        Units::Electron => format!(
            "{:.3} fs/day, {:.3} hours/fs, ",
            day / per_step * dt / fs,
            per_step / dt * fs / 3600.0
        ),
        Units::Real | Units::Metal | Units::Micro | Units::Nano => format!(
            "{:.3} ns/day, {:.3} hours/ns, ",
            day / per_step * dt / fs / 1e6,
            per_step / dt * 1e6 * fs / 3600.0
        ),
        Units::Si | Units::Cgs => String::new(),
    };
    let atom_steps = summary.atoms as f64 * steps_per_second;
    let (scale, prefix) = if atom_steps >= 1e6 {
        (1e6, "M")
    } else if atom_steps >= 1e3 {
        (1e3, "k")
    } else {
        (1.0, "")
    };
    Some(format!(
        "Performance: {time_rates}{steps_per_second:.3} timesteps/s, {:.3} {prefix}atom-step/s",
        atom_steps / scale
    ))
}

/// `X% CPU use with R MPI tasks x T OpenMP threads`: CPU seconds of the
/// process (all threads) per second of the loop, averaged over ranks.
pub fn cpu_use_line(cpu_seconds: f64, loop_seconds: f64, ranks: usize, threads: usize) -> String {
    let percent = if loop_seconds > 0.0 {
        100.0 * cpu_seconds / loop_seconds
    } else {
        0.0
    };
    format!("{percent:.1}% CPU use with {ranks} MPI tasks x {threads} OpenMP threads")
}

/// LAMMPS's "MPI task timing breakdown": per part of the step, the least,
/// mean and largest seconds over ranks, `%varavg` (LAMMPS's measure of
/// imbalance: `100 sqrt(<t^2>/<t> - <t>)` over ranks, 0 for parts under a
/// millisecond) and the share of the loop time. Collective.
pub fn timing_breakdown(timers: &Timers, loop_seconds: f64, comm: &dyn Comm) -> Vec<String> {
    let parts = timers.parts(loop_seconds);
    let mine: Vec<f64> = parts.iter().map(|p| p.1).collect();
    let all = comm.allgather(&mine);
    let ranks = comm.size();
    let share = |t: f64| {
        if loop_seconds > 0.0 {
            100.0 * t / loop_seconds
        } else {
            0.0
        }
    };
    let mut lines = vec![
        "MPI task timing breakdown:".to_string(),
        "Section |  min time  |  avg time  |  max time  |%varavg| %total".to_string(),
        "---------------------------------------------------------------".to_string(),
    ];
    for (k, (name, _)) in parts.iter().enumerate() {
        let column: Vec<f64> = (0..ranks).map(|r| all[r * parts.len() + k]).collect();
        let avg = column.iter().sum::<f64>() / ranks as f64;
        if *name == "Other" {
            lines.push(format!(
                "Other   |            | {:<10} |            |       |{:6.2}",
                format_g(avg, 4),
                share(avg)
            ));
            continue;
        }
        let min = column.iter().copied().fold(f64::INFINITY, f64::min);
        let max = column.iter().copied().fold(0.0, f64::max);
        let mean_sq = column.iter().map(|t| t * t).sum::<f64>() / ranks as f64;
        let spread = if avg > 0.001 {
            mean_sq / avg - avg
        } else {
            0.0
        };
        let varavg = if spread > 1e-10 {
            100.0 * spread.sqrt()
        } else {
            0.0
        };
        lines.push(format!(
            "{name:<8}| {:<10} | {:<10} | {:<10} |{varavg:6.1} |{:6.2}",
            format_g(min, 5),
            format_g(avg, 5),
            format_g(max, 5),
            share(avg)
        ));
    }
    lines
}

/// A per-rank value over all ranks: mean, extremes and a histogram of
/// [`HISTOGRAM_BINS`] equal bins between the extremes.
#[derive(Clone, Debug, PartialEq)]
pub struct Spread {
    /// Mean over ranks.
    pub ave: f64,
    /// Largest.
    pub max: f64,
    /// Least.
    pub min: f64,
    /// Ranks per bin (all in the first when every rank has the same value).
    pub histogram: [u64; HISTOGRAM_BINS],
}

impl Spread {
    /// The spread of `value` over the ranks of `comm`. Collective.
    pub fn of(comm: &dyn Comm, value: f64) -> Spread {
        Self::from_values(&comm.allgather(&[value]))
    }

    /// The spread of `values` (one per rank).
    pub fn from_values(values: &[f64]) -> Spread {
        let n = values.len().max(1);
        let ave = values.iter().sum::<f64>() / n as f64;
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let mut histogram = [0; HISTOGRAM_BINS];
        let width = max - min;
        for v in values {
            let bin = if width > 0.0 {
                (((v - min) / width * HISTOGRAM_BINS as f64) as usize).min(HISTOGRAM_BINS - 1)
            } else {
                0
            };
            histogram[bin] += 1;
        }
        Spread {
            ave,
            max,
            min,
            histogram,
        }
    }
}

/// `H:MM:SS` of `seconds` (as `Total wall time`).
pub fn clock_time(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

/// The line of `-progress` after a thermo line at `step` of a run that
/// ends at step `last`: how far the run is, the wall time it took and the
/// time left if the remaining steps go as fast as those done.
pub fn progress_line(state: &ThermoState, step: u64, last: u64) -> String {
    let first = state.first_step;
    let done = step.saturating_sub(first);
    let total = last.saturating_sub(first);
    let elapsed = state.started.map_or(0.0, |t| t.elapsed().as_secs_f64());
    let left = if done > 0 {
        elapsed * last.saturating_sub(step) as f64 / done as f64
    } else {
        0.0
    };
    let percent = if total > 0 {
        100.0 * done as f64 / total as f64
    } else {
        100.0
    };
    format!(
        "Progress: step {step} of {last} ({percent:.1}%), elapsed {}, remaining {}",
        clock_time(elapsed),
        clock_time(left)
    )
}

/// `text` (a log or screen output) with what depends on the clock taken
/// out, for comparing the logs of two runs: the numbers of `Loop time`
/// (written `T` and `P`), the `Performance:`, `CPU use` and progress lines,
/// the rows of the timing breakdown (its title stays) and `Total wall time`. What is left is
/// the same for any number of threads.
pub fn without_clock(text: &str) -> String {
    let mut out = String::new();
    let mut in_breakdown = false;
    for line in text.lines() {
        if in_breakdown {
            in_breakdown = !line.is_empty();
            if in_breakdown {
                continue;
            }
        }
        if let Some(rest) = line.strip_prefix("Loop time of ") {
            let tail = rest.split_once(" procs").map_or("", |(_, t)| t);
            out.push_str(&format!("Loop time of T on P procs{tail}\n"));
            continue;
        }
        in_breakdown = line == "MPI task timing breakdown:";
        let clock = line.starts_with("Performance: ")
            || line.contains("% CPU use with ")
            || line.starts_with("Progress: ")
            || line.starts_with("Total wall time: ");
        if !clock {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(steps: u64, atoms: u64) -> RunSummary {
        RunSummary {
            steps,
            loop_seconds: 2.0,
            cpu_seconds: 3.0,
            atoms,
            rebuilds: 0,
            dangerous: None,
            threads: 1,
            stopped: None,
        }
    }

    #[test]
    fn performance_in_the_units_lammps_uses() {
        // 1000 steps in 2 s: 500 steps/s; lj dt 0.005: 86400 * 500 * 0.005 tau/day.
        let s = summary(1000, 4000);
        assert_eq!(
            performance_line(Units::Lj, 0.005, &s, 2.0).unwrap(),
            "Performance: 216000.000 tau/day, 500.000 timesteps/s, 2.000 Matom-step/s"
        );
        // metal dt 0.001 ps = 1 fs: 500 fs/s = 43.2 ns/day; 1/43.2 day/ns = 0.556 hours/ns.
        assert_eq!(
            performance_line(Units::Metal, 0.001, &s, 2.0).unwrap(),
            "Performance: 43.200 ns/day, 0.556 hours/ns, 500.000 timesteps/s, 2.000 Matom-step/s"
        );
        let small = summary(1000, 10);
        assert_eq!(
            performance_line(Units::Si, 1e-5, &small, 2.0).unwrap(),
            "Performance: 500.000 timesteps/s, 5.000 katom-step/s"
        );
        assert_eq!(
            performance_line(Units::Si, 1e-5, &summary(0, 10), 2.0),
            None
        );
    }

    #[test]
    fn cpu_use_is_cpu_time_per_loop_time() {
        assert_eq!(
            cpu_use_line(3.0, 2.0, 2, 4),
            "150.0% CPU use with 2 MPI tasks x 4 OpenMP threads"
        );
    }

    #[test]
    fn spread_bins_as_lammps() {
        // Values 0..=9 in 10 bins of width 0.9: one per bin, 9 in the last.
        let v: Vec<f64> = (0..10).map(f64::from).collect();
        let s = Spread::from_values(&v);
        assert_eq!(s.histogram, [1; 10]);
        assert_eq!((s.ave, s.max, s.min), (4.5, 9.0, 0.0));
        let s = Spread::from_values(&[3.0, 3.0, 5.0]);
        assert_eq!(s.histogram, [2, 0, 0, 0, 0, 0, 0, 0, 0, 1]);
        assert_eq!(Spread::from_values(&[7.0]).histogram[0], 1);
    }

    #[test]
    fn breakdown_rows_have_lammps_columns() {
        let timers = Timers {
            pair: 1.5,
            neigh: 0.25,
            ..Timers::default()
        };
        let lines = timing_breakdown(&timers, 2.0, &crate::comm::SerialComm::new());
        assert_eq!(lines[0], "MPI task timing breakdown:");
        assert_eq!(
            lines[3],
            "Pair    | 1.5        | 1.5        | 1.5        |   0.0 | 75.00"
        );
        assert_eq!(
            lines[8],
            "Other   |            | 0.25       |            |       | 12.50"
        );
    }

    #[test]
    fn progress_counts_from_the_first_step_of_the_run() {
        let mut state = ThermoState::default();
        state.first_step = 100;
        state.started = Some(std::time::Instant::now());
        let line = progress_line(&state, 150, 300);
        assert!(
            line.starts_with("Progress: step 150 of 300 (25.0%), elapsed 0:00:0"),
            "{line}"
        );
        assert_eq!(clock_time(3725.4), "1:02:05");
    }

    #[test]
    fn the_clock_is_taken_out_of_a_log() {
        let log = "a\nLoop time of 0.5 on 4 procs for 10 steps with 9 atoms\n\n\
                   Performance: 1.000 timesteps/s, 9.000 atom-step/s\n\
                   99.0% CPU use with 1 MPI tasks x 4 OpenMP threads\n\n\
                   MPI task timing breakdown:\nSection |\n---\nPair    | 1\n\n\
                   Nlocal: 9\nTotal wall time: 0:00:01\n";
        assert_eq!(
            without_clock(log),
            "a\nLoop time of T on P procs for 10 steps with 9 atoms\n\n\n\
             MPI task timing breakdown:\n\nNlocal: 9\n"
        );
    }
}
