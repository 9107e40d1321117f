//! Text output commands: `print`, `log`, `echo`.

use super::args::Args;
use super::CommandEntry;
use crate::input::diagnostics::Result;
use crate::output::console::Echo;
use crate::simulation::Simulation;
use std::io::Write;

/// `print TEXT [file F] [append F] [screen yes|no] [universe yes|no]`.
pub const PRINT: CommandEntry = CommandEntry {
    name: "print",
    usage: "print \"TEXT\" [file FILE] [append FILE] [screen yes|no] [universe yes|no]",
    summary: "print text (with variables substituted) to screen, log and files",
    run: print,
};

/// `log FILE [append]`.
pub const LOG: CommandEntry = CommandEntry {
    name: "log",
    usage: "log FILE|none [append]",
    summary: "close the log file and open another",
    run: log,
};

/// `echo none|screen|log|both`.
pub const ECHO: CommandEntry = CommandEntry {
    name: "echo",
    usage: "echo none|screen|log|both",
    summary: "choose where input commands are echoed",
    run: echo,
};

fn print(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(1, usize::MAX)?;
    let mut file: Option<(usize, bool)> = None;
    let mut screen = true;
    let mut i = 1;
    while i < args.len() {
        match args.choice(
            i,
            "print keyword",
            &["file", "append", "screen", "universe"],
        ) {
            Ok(k @ (0 | 1)) => {
                args.str(i + 1, "a file name")?;
                file = Some((i + 1, k == 1));
            }
            Ok(2) => screen = args.yes_no(i + 1, "yes or no")?,
            Ok(_) => {
                args.yes_no(i + 1, "yes or no")?;
            }
            Err(e) => {
                return Err(e.hint("put the whole text in quotes: print \"text with spaces\""))
            }
        }
        i += 2;
    }
    let word = args.word(0, "the text")?;
    let text = sim.substitute_free(&word.src)?.text;
    if screen {
        sim.console.screen_line(&text);
    }
    sim.console.log_line(&text);
    if let Some((k, append)) = file {
        if sim.console.writer {
            let path = args.str(k, "a file name")?;
            let opened = std::fs::OpenOptions::new()
                .create(true)
                .write(true)
                .append(append)
                .truncate(!append)
                .open(path);
            let written = opened.and_then(|mut f| writeln!(f, "{text}"));
            written.map_err(|err| args.error_at(k, format!("cannot write '{path}': {err}")))?;
        }
    }
    Ok(())
}

fn log(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(1, 2)?;
    let path = args.str(0, "a file name or none")?;
    let append = match args.text(1) {
        None => false,
        Some(_) => {
            args.choice(1, "log keyword", &["append"])?;
            true
        }
    };
    if path == "none" {
        sim.console.close_log();
        return Ok(());
    }
    sim.console
        .open_log(path, append)
        .map_err(|err| args.error_at(0, format!("cannot open log file '{path}': {err}")))
}

fn echo(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(1, 1)?;
    const SETTINGS: [(&str, Echo); 4] = [
        ("none", Echo::None),
        ("screen", Echo::Screen),
        ("log", Echo::Log),
        ("both", Echo::Both),
    ];
    let k = args.choice(0, "echo setting", &SETTINGS.map(|(name, _)| name))?;
    sim.console.echo = SETTINGS[k].1;
    Ok(())
}
