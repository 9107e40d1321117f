//! Control of the input stream: `label`, `jump`, `include`, `next`, `if`,
//! `quit`, `clear`.

use super::args::Args;
use super::CommandEntry;
use crate::input::boolean;
use crate::input::diagnostics::{Diagnostic, Result};
use crate::input::source::{decode_script, SourceFile};
use crate::simulation::Simulation;
use std::sync::Arc;

/// `label ID`.
pub const LABEL: CommandEntry = CommandEntry {
    name: "label",
    usage: "label ID",
    summary: "mark a place in the script that jump can go to",
    run: label,
};

/// `jump FILE|SELF [label]`.
pub const JUMP: CommandEntry = CommandEntry {
    name: "jump",
    usage: "jump FILE|SELF [label]",
    summary: "continue reading from the top of a file, optionally from a label",
    run: jump,
};

/// `include FILE`.
pub const INCLUDE: CommandEntry = CommandEntry {
    name: "include",
    usage: "include FILE",
    summary: "read the commands of another file, then come back",
    run: include,
};

/// `next V1 V2 ...`.
pub const NEXT: CommandEntry = CommandEntry {
    name: "next",
    usage: "next VARIABLE [VARIABLE ...]",
    summary: "advance index/loop variables; an exhausted one skips the next jump",
    run: next,
};

/// `if BOOL then C1 ... [elif BOOL C ...] [else C ...]`.
pub const IF: CommandEntry = CommandEntry {
    name: "if",
    usage: "if \"BOOLEAN\" then \"COMMAND\" ... [elif \"BOOLEAN\" \"COMMAND\" ...] [else \"COMMAND\" ...]",
    summary: "execute commands depending on a condition",
    run: if_command,
};

/// `quit [status]`.
pub const QUIT: CommandEntry = CommandEntry {
    name: "quit",
    usage: "quit [STATUS]",
    summary: "stop reading input and exit",
    run: quit,
};

/// `clear`.
pub const CLEAR: CommandEntry = CommandEntry {
    name: "clear",
    usage: "clear",
    summary: "delete atoms and settings, keep variables",
    run: clear,
};

fn label(_: &mut Simulation, args: &Args) -> Result<()> {
    args.count(1, 1)
}

/// Reads a script file named by argument `i`.
pub fn read_script(sim: &mut Simulation, args: &Args, i: usize) -> Result<Arc<SourceFile>> {
    let path = args.str(i, "a file name")?;
    let bytes = std::fs::read(path).map_err(|err| {
        args.error_at(i, format!("cannot read '{path}': {err}"))
            .hint("file names are relative to the directory talus was started in")
    })?;
    let (text, warnings) =
        decode_script(&bytes).map_err(|e| args.error_at(i, format!("'{path}', {e}")))?;
    for w in warnings {
        sim.console.warning(&format!("{path}: {w}"));
    }
    Ok(SourceFile::new(path, &text))
}

fn jump(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(1, 2)?;
    if sim.script.jump_skip {
        sim.script.jump_skip = false;
        return Ok(());
    }
    let at = args.command_location();
    let target = args.str(0, "a file name or SELF")?;
    let Some(frame) = sim.script.frames.last_mut() else {
        return Err(args.error("jump can only be used in a script file"));
    };
    if target == "SELF" {
        if frame.reader.file.name == "<stdin>" {
            return Err(args
                .error_at(0, "jump SELF cannot rewind standard input")
                .hint("run the script with talus -in FILE"));
        }
        frame.reader.rewind();
        let how = crate::simulation::JUMP_SELF;
        if frame.chain.first().is_some_and(|c| c.how == how) {
            frame.chain.remove(0);
        }
        frame.chain.insert(
            0,
            crate::input::diagnostics::ChainFrame {
                how: how.into(),
                at,
            },
        );
    } else {
        let file = read_script(sim, args, 0)?;
        let mut chain = sim.chain_from("reached by jump from", at);
        chain.truncate(16);
        sim.script.frames.pop();
        sim.script.push(file, chain);
    }
    if let Some(label) = args.text(1) {
        sim.script.label_search = Some(crate::input::script::LabelSearch {
            label: label.to_string(),
            at: args.location(1),
            depth: sim.script.frames.len(),
        });
    }
    Ok(())
}

fn include(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(1, 1)?;
    if sim.script.frames.len() >= 64 {
        return Err(args
            .error_at(0, "include nested more than 64 files deep")
            .hint("a file probably includes itself"));
    }
    let file = read_script(sim, args, 0)?;
    let chain = sim.chain_from("included from", args.command_location());
    sim.script.push(file, chain);
    Ok(())
}

fn next(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(1, usize::MAX)?;
    for i in 0..args.len() {
        let name = args.str(i, "a variable name")?;
        match sim.vars.advance(name) {
            Ok(true) => sim.script.jump_skip = true,
            Ok(false) => {}
            Err(None) => {
                let mut e = args
                    .error_at(i, format!("variable '{name}' is not defined"))
                    .expected("an index or loop variable");
                if let Some(h) = crate::input::suggest::did_you_mean(name, sim.vars.names()) {
                    e = e.hint(h);
                }
                return Err(e);
            }
            Err(Some(style)) => {
                return Err(args
                    .error_at(
                        i,
                        format!("variable '{name}' is {style}-style and cannot be advanced"),
                    )
                    .expected("an index or loop variable"))
            }
        }
    }
    Ok(())
}

/// A branch of an `if` command: its condition's argument index (`None` for
/// `else`) and the argument indices of its commands.
type Branch = (Option<usize>, Vec<usize>);

/// The branches of an `if` command.
fn branches(args: &Args) -> Result<Vec<Branch>> {
    if args.text(1) != Some("then") {
        return Err(args
            .error_at(1, "expected 'then' after the condition")
            .expected("then")
            .hint(format!("usage: {}", args.usage)));
    }
    let mut out = vec![(Some(0), Vec::new())];
    let mut i = 2;
    while i < args.len() {
        match args.text(i) {
            Some("elif") => {
                args.word(i + 1, "a condition after elif")?;
                out.push((Some(i + 1), Vec::new()));
                i += 2;
            }
            Some("else") => {
                if out.last().is_some_and(|b| b.0.is_none()) {
                    return Err(args.error_at(i, "a second 'else'"));
                }
                out.push((None, Vec::new()));
                i += 1;
            }
            Some(_) => {
                if let Some(b) = out.last_mut() {
                    b.1.push(i);
                }
                i += 1;
            }
            None => break,
        }
    }
    for (k, b) in out.iter().enumerate() {
        if k > 0 && out[k - 1].0.is_none() {
            return Err(args.error_at(b.0.unwrap_or(0), "'elif' after 'else'"));
        }
    }
    Ok(out)
}

fn condition(sim: &mut Simulation, args: &Args, i: usize) -> Result<bool> {
    let word = args.word(i, "a condition")?;
    let text = sim.substitute_free(&word.src)?;
    boolean::evaluate(&text.text).map_err(|e| {
        Diagnostic::at(text.location(e.offset..e.offset + 1), e.message)
            .expected("numbers or words compared with < <= > >= == !=, joined by && || |^ !")
            .hint("arithmetic goes inside $(...), e.g. \"$(v_n+1) > 3\"")
    })
}

fn if_command(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(2, usize::MAX)?;
    for (cond, commands) in branches(args)? {
        let taken = match cond {
            Some(i) => condition(sim, args, i)?,
            None => true,
        };
        if taken {
            for i in commands {
                let word = args.word(i, "a command")?;
                sim.execute(&word.src.clone())?;
                if sim.quit.is_some() {
                    break;
                }
            }
            break;
        }
    }
    Ok(())
}

fn quit(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(0, 1)?;
    let status = if args.is_empty() {
        0
    } else {
        args.int(0, "the exit status")?
    };
    sim.quit = Some(i32::try_from(status).unwrap_or(1));
    Ok(())
}

fn clear(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(0, 0)?;
    sim.clear();
    Ok(())
}
