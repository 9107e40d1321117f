//! The command line, LAMMPS style: `talus -in FILE -var NAME V ... -log FILE`.

use crate::commands::registry;
use crate::input::diagnostics::{Diagnostic, Result};
use crate::input::source::{decode_script, SourceFile};
use crate::input::suggest::did_you_mean;
use crate::input::variables::{valid_name, Variable};
use crate::output::console::{Console, Echo};
use crate::simulation::{Options, Simulation};
use std::io::Read;

/// Where screen output goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Sink {
    /// Standard output.
    Stdout,
    /// Nowhere.
    None,
    /// A file.
    File(String),
}

/// Parsed command-line arguments.
#[derive(Debug, Clone)]
pub struct CommandLine {
    /// `-in FILE`; `None` reads standard input.
    pub input: Option<String>,
    /// `-var NAME V1 V2 ...`, in order.
    pub vars: Vec<(String, Vec<String>)>,
    /// `-log FILE|none` (default log.talus).
    pub log: Option<String>,
    /// `-screen FILE|none`.
    pub screen: Sink,
    /// `-echo`.
    pub echo: Echo,
    /// `-skiprun`, `-nt`.
    pub options: Options,
    /// `-h`.
    pub help: bool,
    /// `--version`.
    pub version: bool,
    /// Whether `-nt` was given (it then wins over `OMP_NUM_THREADS`).
    pub threads_given: bool,
}

const SWITCHES: &[(&str, &str)] = &[
    ("-in", "-i"),
    ("-var", "-v"),
    ("-log", "-l"),
    ("-screen", "-sc"),
    ("-echo", "-e"),
    ("-skiprun", "-sr"),
    ("-help", "-h"),
    ("-nt", "-nt"),
    ("-nocite", "-nc"),
    ("-progress", "-pg"),
    ("--version", "-version"),
    ("--help", "--help"),
];

/// LAMMPS switches that choose accelerated styles and their threads:
/// talus needs none of them (every style is threaded; `-nt` sets threads).
const ACCELERATOR_SWITCHES: &[&str] = &["-sf", "-suffix", "-pk", "-package", "-k", "-kokkos"];

/// The error for an argument that is no switch: a hint to `-in` when it
/// names a file (LAMMPS, like talus, reads the script only with `-in`), a
/// "not needed" for LAMMPS's accelerator switches, else "did you mean".
fn unknown_switch(arg: &str) -> Diagnostic {
    if ACCELERATOR_SWITCHES.contains(&arg) {
        return usage_error(format!(
            "command-line option '{arg}' is not needed in talus"
        ))
        .hint("threads are set by -nt N (or OMP_NUM_THREADS); every style is threaded");
    }
    if !arg.starts_with('-') && std::path::Path::new(arg).is_file() {
        return usage_error(format!("'{arg}' is not a command-line option"))
            .hint(format!("did you mean -in {arg}?"));
    }
    let known = SWITCHES.iter().flat_map(|(l, s)| [*l, *s]);
    let e = usage_error(format!("unknown command-line option '{arg}'"));
    match did_you_mean(arg, known) {
        Some(h) => e.hint(h),
        None => e,
    }
}

fn switch_name(arg: &str) -> Option<&'static str> {
    SWITCHES
        .iter()
        .find(|(long, short)| arg == *long || arg == *short)
        .map(|(long, _)| *long)
}

fn usage_error(message: String) -> Diagnostic {
    Diagnostic::new(message).hint("talus -h lists the options, commands and styles")
}

impl CommandLine {
    /// Parses the arguments after the program name.
    pub fn parse(args: &[String]) -> Result<Self> {
        let mut cl = CommandLine {
            input: None,
            vars: Vec::new(),
            log: Some("log.talus".into()),
            screen: Sink::Stdout,
            echo: Echo::Log,
            options: Options::default(),
            help: false,
            version: false,
            threads_given: false,
        };
        let mut i = 0;
        let value = |i: usize, what: &str| -> Result<String> {
            args.get(i + 1)
                .filter(|v| switch_name(v).is_none())
                .cloned()
                .ok_or_else(|| usage_error(format!("option {} needs {what}", args[i])))
        };
        while i < args.len() {
            let arg = &args[i];
            let Some(switch) = switch_name(arg) else {
                return Err(unknown_switch(arg));
            };
            match switch {
                "-in" => {
                    cl.input = Some(value(i, "a file name")?);
                    i += 1;
                }
                "-var" => {
                    let name = value(i, "a variable name")?;
                    if !valid_name(&name) {
                        return Err(
                            usage_error(format!("'{name}' is not a valid variable name"))
                                .hint("variable names use letters, digits and underscores"),
                        );
                    }
                    let mut values = Vec::new();
                    i += 2;
                    while i < args.len() && switch_name(&args[i]).is_none() {
                        values.push(args[i].clone());
                        i += 1;
                    }
                    if values.is_empty() {
                        return Err(usage_error(format!("-var {name} needs at least one value")));
                    }
                    cl.vars.push((name, values));
                    continue;
                }
                "-log" => {
                    let v = value(i, "a file name or none")?;
                    cl.log = (v != "none").then_some(v);
                    i += 1;
                }
                "-screen" => {
                    let v = value(i, "a file name or none")?;
                    cl.screen = if v == "none" {
                        Sink::None
                    } else {
                        Sink::File(v)
                    };
                    i += 1;
                }
                "-echo" => {
                    let v = value(i, "none, screen, log or both")?;
                    cl.echo = Echo::parse(&v).ok_or_else(|| {
                        usage_error(format!("-echo takes none, screen, log or both, not '{v}'"))
                    })?;
                    i += 1;
                }
                "-nt" => {
                    let v = value(i, "a thread count")?;
                    cl.options.threads = v
                        .parse()
                        .map_err(|_| usage_error(format!("-nt takes a thread count, not '{v}'")))?;
                    cl.threads_given = true;
                    i += 1;
                }
                "-skiprun" => cl.options.skiprun = true,
                "-progress" => cl.options.progress = true,
                "-help" | "--help" => cl.help = true,
                "--version" => cl.version = true,
                _ => {}
            }
            i += 1;
        }
        Ok(cl)
    }
}

/// The text of `talus -h`: options, then every command and style.
pub fn help_text() -> String {
    let mut s = format!(
        "talus {} - SPH for granular flows, driven by LAMMPS-style input scripts\n\n\
         Usage: talus [-in FILE] [-var NAME VALUE ...] [-log FILE|none] [-screen FILE|none]\n\
         \x20            [-echo none|screen|log|both] [-skiprun] [-nt THREADS] [-progress]\n\
         \x20            [-h] [--version]\n\
         With no -in, the script is read from standard input.\n\
         Post-processing of H5MD dumps: talus analyze deposit|profile|velocity|stress|stop DUMP.h5 ...\n\
         \x20 (talus analyze -h; docs/analysis.md)\n\
         Charts of CSV columns: talus plot OUT.png|OUT.svg --csv FILE --x COL --y COL ...\n\
         \x20 (talus plot -h; docs/plot.md)\n\nCommands:\n",
        env!("CARGO_PKG_VERSION")
    );
    let mut section = |title: &str, rows: &mut dyn Iterator<Item = (&str, &str)>| {
        s.push_str(title);
        for (name, summary) in rows {
            s.push_str(&format!("  {name:<16} {summary}\n"));
        }
    };
    section(
        "",
        &mut registry::COMMANDS.iter().map(|c| (c.name, c.summary)),
    );
    section(
        "\nPair styles (pair_style):\n",
        &mut crate::styles::pair::registry::PAIR_STYLES
            .iter()
            .map(|p| (p.name, p.summary)),
    );
    section(
        "\nFix styles (fix ID GROUP STYLE):\n",
        &mut crate::styles::fix::registry::FIX_STYLES
            .iter()
            .map(|f| (f.name, f.summary)),
    );
    section(
        "\nCompute styles (compute ID GROUP STYLE):\n",
        &mut crate::styles::compute::registry::COMPUTE_STYLES
            .iter()
            .map(|c| (c.name, c.summary)),
    );
    section(
        "\nDump styles (dump ID GROUP STYLE N FILE):\n",
        &mut crate::styles::dump::registry::DUMP_STYLES
            .iter()
            .map(|d| (d.name, d.summary)),
    );
    section(
        "\nRegion styles (region ID STYLE):\n",
        &mut crate::commands::region::REGION_STYLES.iter().copied(),
    );
    s
}

fn open_screen(sink: &Sink) -> Result<Option<Box<dyn std::io::Write + Send>>> {
    Ok(match sink {
        Sink::Stdout => Some(Box::new(std::io::stdout())),
        Sink::None => None,
        Sink::File(path) => {
            Some(Box::new(std::fs::File::create(path).map_err(|e| {
                usage_error(format!("cannot create screen file '{path}': {e}"))
            })?))
        }
    })
}

fn read_input(cl: &CommandLine, console: &mut Console) -> Result<std::sync::Arc<SourceFile>> {
    let (name, bytes) = match &cl.input {
        Some(path) => (
            path.as_str(),
            std::fs::read(path)
                .map_err(|e| usage_error(format!("cannot read input script '{path}': {e}")))?,
        ),
        None => {
            let mut bytes = Vec::new();
            std::io::stdin()
                .read_to_end(&mut bytes)
                .map_err(|e| usage_error(format!("cannot read standard input: {e}")))?;
            ("<stdin>", bytes)
        }
    };
    let (text, warnings) = decode_script(&bytes)
        .map_err(|e| Diagnostic::new(format!("input script '{name}', {e}")))?;
    for w in warnings {
        console.warning(&format!("{name}: {w}"));
    }
    Ok(SourceFile::new(name, &text))
}

/// Worker threads per rank when `-nt` is not given: the cores divided
/// among the ranks of this node, so that ranks x threads never exceed them.
pub fn default_threads() -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    #[cfg(feature = "mpi")]
    let local = crate::comm::mpi::local_ranks().unwrap_or(1).max(1);
    #[cfg(not(feature = "mpi"))]
    let local = 1;
    (cores / local).max(1)
}

/// Worker threads per rank: `-nt N` when given, else `OMP_NUM_THREADS`
/// (its first number, as OpenMP reads a list), else [`default_threads`];
/// `0` from either means the default. Returns a warning for an
/// `OMP_NUM_THREADS` that is no thread count (it is then ignored).
pub fn threads_of_run(cl: &CommandLine, omp: Option<String>) -> (usize, Option<String>) {
    let mut threads = cl.options.threads;
    let mut warning = None;
    if let (false, Some(value)) = (cl.threads_given, omp) {
        let first = value.split(',').next().unwrap_or("").trim();
        match first.parse::<usize>() {
            Ok(n) => threads = n,
            Err(_) => {
                warning = Some(format!(
                    "OMP_NUM_THREADS='{value}' is not a thread count: ignored (use -nt N)"
                ))
            }
        }
    }
    if threads == 0 {
        threads = default_threads();
    }
    (threads, warning)
}

/// Stack of the interpreter thread: formulas and variables nest (within
/// their limits) deeper than a default 8 MiB main stack allows.
const INTERPRETER_STACK: usize = 512 << 20;

/// Runs talus with the given arguments; returns the process exit status.
/// The script runs on a thread with a large stack; should talus itself fail
/// (a bug), the message says so and the status is 1.
pub fn main_with_args(args: &[String]) -> i32 {
    crate::malloc_tuning::fix_mmap_threshold();
    let args = args.to_vec();
    let worker = std::thread::Builder::new()
        .name("talus".into())
        .stack_size(INTERPRETER_STACK)
        .spawn(move || interpret(&args));
    match worker.map(|w| w.join()) {
        Ok(Ok(status)) => status,
        _ => {
            eprintln!("ERROR: talus stopped on an internal error (a bug); please report it with the input script");
            1
        }
    }
}

fn interpret(args: &[String]) -> i32 {
    match args.first().map(String::as_str) {
        Some("analyze") => return report(crate::analyze::run(&args[1..])),
        Some("plot") => return report(crate::plot::run(&args[1..])),
        _ => {}
    }
    let cl = match CommandLine::parse(args) {
        Ok(cl) => cl,
        Err(e) => {
            eprint!("{e}");
            return 1;
        }
    };
    if cl.help {
        print!("{}", help_text());
        return 0;
    }
    if cl.version {
        println!("talus {}", env!("CARGO_PKG_VERSION"));
        return 0;
    }
    #[cfg(feature = "mpi")]
    let _universe = match crate::comm::mpi::init_from_launcher() {
        Ok(u) => u,
        Err(m) => {
            eprint!("{}", Diagnostic::new(m));
            return 1;
        }
    };
    #[cfg(not(feature = "mpi"))]
    if let Some((variable, n)) = crate::comm::launcher_size().filter(|&(_, n)| n > 1) {
        eprint!(
            "{}",
            Diagnostic::new(format!(
                "a launcher started talus as one of {n} ranks ({variable}={n}), but this \
                 talus was built without MPI and would run {n} separate copies"
            ))
            .hint("build with the default features (cargo build --release) to run under mpirun")
        );
        return 1;
    }
    let (rank, ranks) = {
        let c = crate::comm::world_comm([None; 3]);
        (c.rank(), c.size())
    };
    let mut cl = cl;
    let (threads, omp_warning) = threads_of_run(&cl, std::env::var("OMP_NUM_THREADS").ok());
    cl.options.threads = threads;
    let screen = match open_screen(&cl.screen) {
        Ok(s) => s,
        Err(e) => {
            eprint!("{e}");
            return 1;
        }
    };
    let mut console = Console::new(screen);
    console.echo = cl.echo;
    console.writer = rank == 0;
    if let Some(path) = &cl.log {
        if let Err(err) = console.open_log(path, false) {
            eprint!(
                "{}",
                usage_error(format!("cannot open log file '{path}': {err}"))
            );
            return 1;
        }
    }
    let mut sim = Simulation::new(console, cl.options.clone());
    sim.console
        .line(&format!("talus ({})", env!("CARGO_PKG_VERSION")));
    if let Some(w) = omp_warning {
        sim.console.warning(&w);
    }
    if ranks > 1 {
        sim.console.line(&format!(
            "  {ranks} MPI ranks x {} thread{} per rank",
            cl.options.threads,
            if cl.options.threads == 1 { "" } else { "s" }
        ));
    }
    let status = run(&mut sim, &cl);
    for line in sim.console.warning_summary() {
        sim.console.line(&line);
    }
    let secs = sim.started.elapsed().as_secs();
    sim.console.line(&format!(
        "Total wall time: {}",
        crate::run::summary::clock_time(secs as f64)
    ));
    sim.console.flush();
    sim.console.close_log();
    match sim.console.log_error() {
        Some(m) if sim.console.writer => {
            eprint!("{}", Diagnostic::new(m));
            1
        }
        _ => status,
    }
}

fn run(sim: &mut Simulation, cl: &CommandLine) -> i32 {
    for (name, values) in &cl.vars {
        let var = Variable::Index {
            values: values.clone(),
            current: 0,
        };
        // A repeated -var keeps the first, as an index variable would.
        let _ = sim.vars.define(name, var);
    }
    let result = read_input(cl, &mut sim.console).and_then(|file| sim.run_file(file));
    match result {
        Ok(()) => sim.quit.unwrap_or(0),
        Err(e) => {
            let text = e.to_string();
            sim.console.log_line(text.trim_end());
            if cl.screen == Sink::Stdout {
                sim.console.screen_line(text.trim_end());
            } else if sim.console.writer {
                eprint!("{text}");
            }
            1
        }
    }
}

/// Prints the output of a subcommand (`talus analyze`, `talus plot`) or its
/// diagnostic, and returns the exit status (0, or 1 on any error).
fn report(result: std::result::Result<String, crate::input::diagnostics::Diagnostic>) -> i32 {
    match result {
        Ok(out) => {
            print!("{out}");
            0
        }
        Err(e) => {
            eprint!("{e}");
            1
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn help_lists_every_command_and_style() {
        let h = help_text();
        let listed = |name: &str| h.lines().any(|l| l.split_whitespace().next() == Some(name));
        let names = registry::COMMANDS
            .iter()
            .map(|c| c.name)
            .chain(
                crate::styles::pair::registry::PAIR_STYLES
                    .iter()
                    .map(|p| p.name),
            )
            .chain(
                crate::styles::fix::registry::FIX_STYLES
                    .iter()
                    .map(|f| f.name),
            )
            .chain(
                crate::styles::compute::registry::COMPUTE_STYLES
                    .iter()
                    .map(|c| c.name),
            )
            .chain(
                crate::styles::dump::registry::DUMP_STYLES
                    .iter()
                    .map(|d| d.name),
            )
            .chain(crate::commands::region::REGION_STYLES.iter().map(|r| r.0));
        for name in names {
            assert!(listed(name), "talus -h does not list {name}");
        }
        for title in ["Compute styles", "Dump styles", "Region styles"] {
            assert!(h.contains(title), "{title}");
        }
    }
}
