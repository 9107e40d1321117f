//! Commands that write snapshots of atoms to files: `dump`, `dump_modify`,
//! `undump` (LAMMPS semantics: a dump writes on steps that are multiples
//! of its N, including the set-up step of a run; the file is opened when
//! the dump is defined and closed by `undump`, `clear` or the end).

use super::args::Args;
use super::monitor::SimDefined;
use super::CommandEntry;
use crate::commands::atom_util::{group_bit, unknown_style};
use crate::input::diagnostics::Result;
use crate::input::suggest::did_you_mean;
use crate::simulation::Simulation;
use crate::styles::dump::registry::{self, DumpArgs, FILE};

/// `dump ID GROUP STYLE N FILE ARGS...`.
pub const DUMP: CommandEntry = CommandEntry {
    name: "dump",
    usage: "dump ID GROUP STYLE N FILE ARGS...  (styles: custom, h5md)",
    summary: "write snapshots of atoms every N steps (custom text, h5md)",
    run: dump,
};

/// `dump_modify ID KEYWORD VALUE ...`.
pub const DUMP_MODIFY: CommandEntry = CommandEntry {
    name: "dump_modify",
    usage: "dump_modify ID [every N] [first yes|no] [sort id|off] [flush yes|no] [format line|int|float|N FMT | format none] [time yes|no] [units yes|no] [unwrap yes|no]",
    summary: "change the settings of a dump",
    run: dump_modify,
};

/// `undump ID`.
pub const UNDUMP: CommandEntry = CommandEntry {
    name: "undump",
    usage: "undump ID",
    summary: "stop a dump and close its file",
    run: undump,
};

/// Keywords every dump style takes.
const COMMON: [&str; 4] = ["every", "first", "sort", "flush"];

fn dump(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(5, usize::MAX)?;
    let id = args.str(0, "a dump ID")?.to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(args.error_at(
            0,
            format!("dump ID '{id}' may only use letters, digits and underscores"),
        ));
    }
    if sim.engine.dumps.iter().any(|d| d.id() == id) {
        return Err(args
            .error_at(0, format!("reuse of dump ID '{id}'"))
            .hint(format!("delete it first with 'undump {id}'")));
    }
    let group = args.str(1, "a group ID")?.to_string();
    let groupbit = group_bit(sim, args, 1)?;
    let style = args.str(2, "a dump style")?;
    let entry =
        registry::find(style).ok_or_else(|| unknown_style(args, 2, "dump", registry::names()))?;
    let every = args.count_arg(3, "N (steps between snapshots)")?;
    if every == 0 {
        return Err(args
            .error_at(3, "the dump frequency N must be > 0")
            .expected("N (steps between snapshots, an integer >= 1)"));
    }
    let file = args.str(FILE, "a file name")?.to_string();
    if let Some(other) = sim.engine.dumps.iter().find(|d| d.file() == file) {
        return Err(args
            .error_at(FILE, format!("dump {} already writes '{file}'", other.id()))
            .hint("give each dump its own file"));
    }
    let made = {
        let defined = SimDefined {
            engine: &sim.engine,
            vars: &sim.vars,
            writer: sim.console.writer,
        };
        let da = DumpArgs {
            args,
            id,
            group,
            groupbit,
            every,
            file,
            system: &sim.system,
            defined: &defined,
        };
        (entry.create)(&da).map_err(|e| {
            e.hint_if_none(format!(
                "usage: dump ID GROUP {}",
                entry.usage.trim_start_matches("dump ID GROUP ")
            ))
        })?
    };
    sim.engine.dumps.push(made);
    Ok(())
}

/// The index of the dump named by argument `i`.
fn find_dump(sim: &Simulation, args: &Args, i: usize) -> Result<usize> {
    let id = args.str(i, "a dump ID")?;
    sim.engine
        .dumps
        .iter()
        .position(|d| d.id() == id)
        .ok_or_else(|| {
            let mut e = args
                .error_at(i, format!("could not find dump ID '{id}'"))
                .expected("the ID of a dump defined with the dump command");
            if let Some(h) = did_you_mean(id, sim.engine.dumps.iter().map(|d| d.id())) {
                e = e.hint(h);
            }
            e
        })
}

fn dump_modify(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(2, usize::MAX)?;
    let k = find_dump(sim, args, 0)?;
    let dump = &mut sim.engine.dumps[k];
    let mut i = 1;
    while i < args.len() {
        let keyword = args.str(i, "a dump_modify keyword")?;
        match keyword {
            "every" => {
                let n = args.count_arg(i + 1, "N (steps between snapshots)")?;
                if n == 0 {
                    return Err(args.error_at(i + 1, "dump_modify every must be > 0"));
                }
                dump.settings_mut().schedule.every = n;
                i += 2;
            }
            "first" => {
                dump.settings_mut().schedule.first = args.yes_no(i + 1, "first")?;
                i += 2;
            }
            "flush" => {
                // Every snapshot is flushed (crash safety); `no` is accepted
                // for LAMMPS scripts and changes nothing.
                args.yes_no(i + 1, "flush")?;
                i += 2;
            }
            "sort" => {
                if args.text(i + 1) != Some("off") && args.text(i + 1) != Some("id") {
                    let e = match args.text(i + 1) {
                        Some(w) if w.parse::<i64>().is_ok() => args.error_at(
                            i + 1,
                            format!("sort {w}: sorting by a column is not supported"),
                        ),
                        _ => args.error_at(i + 1, "sort takes id or off"),
                    };
                    return Err(e.expected("id or off"));
                }
                let on = args.text(i + 1) == Some("id");
                let words = ["sort", if on { "id" } else { "off" }];
                match dump.modify(&words) {
                    Err(e) => return Err(args.error_at(i + e.index, e.message)),
                    Ok(Some(_)) => {}
                    Ok(None) => dump.settings_mut().sort = on,
                }
                i += 2;
            }
            _ => {
                let words: Vec<&str> = args.words[i + 1..].iter().map(|w| w.text()).collect();
                match dump.modify(&words) {
                    Ok(Some(n)) => i += n,
                    Ok(None) => {
                        let all: Vec<&str> =
                            COMMON.iter().chain(dump.keywords()).copied().collect();
                        let mut e = args
                            .error_at(
                                i,
                                format!(
                                    "unknown dump_modify keyword '{keyword}' for dump {} ({})",
                                    dump.id(),
                                    dump.style()
                                ),
                            )
                            .expected(format!("one of {}", all.join(", ")));
                        if let Some(h) = did_you_mean(keyword, all.iter().copied()) {
                            e = e.hint(h);
                        }
                        return Err(e);
                    }
                    Err(e) => {
                        let mut d = args.error_at(i + e.index, e.message);
                        if let Some(x) = e.expected {
                            d = d.expected(x);
                        }
                        return Err(d);
                    }
                }
            }
        }
    }
    Ok(())
}

fn undump(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(1, 1)?;
    let k = find_dump(sim, args, 0)?;
    sim.engine.dumps.remove(k);
    Ok(())
}
