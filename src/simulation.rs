//! The simulation: owns all state, reads scripts and dispatches each command
//! to its handler in `crate::commands`.

use crate::comm::Timeout;
use crate::commands::region_motion::RegionMotion;
use crate::commands::restart::RestartSettings;
use crate::commands::{self, args::Args};
use crate::input::diagnostics::{ChainFrame, Diagnostic, Result};
use crate::input::expr::FormulaRngs;
use crate::input::lexer::{self, Word};
use crate::input::script::Script;
use crate::input::source::{Location, SourceFile, SrcText};
use crate::input::substitute::{substitute, Resolver};
use crate::input::variables::Variables;
use crate::input::{evaluate, suggest};
use crate::output::console::Console;
use crate::run::Engine;
use crate::system::System;
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

/// Settings from the command line that commands consult.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// `-skiprun`: every `run` does its set-up but no steps.
    pub skiprun: bool,
    /// `-nt N`: worker threads (0: all cores).
    pub threads: usize,
    /// `-progress`: a progress line with the time left after each thermo
    /// line of a run (screen only).
    pub progress: bool,
    /// Stop with an error after this many commands (used by the fuzz tests,
    /// where a mutated loop may never end).
    pub command_limit: Option<u64>,
}

/// Everything one talus process knows.
pub struct Simulation {
    /// Variables (they survive `clear`).
    pub vars: Variables,
    /// Screen and log.
    pub console: Console,
    /// Files being read.
    pub script: Script,
    /// Set by `quit`: the exit status.
    pub quit: Option<i32>,
    /// Command-line settings.
    pub options: Options,
    /// When the process started (for `Total wall time`).
    pub started: Instant,
    /// Nesting depth of variable evaluation (guards circular definitions).
    pub eval_depth: usize,
    /// The particles, their box and their clock.
    pub system: System,
    /// Pair style, fixes, neighbour lists and settings of runs.
    pub engine: Engine,
    /// Commands executed so far.
    pub commands_executed: u64,
    /// Nesting of commands executed by commands (`if`).
    pub execute_depth: usize,
    /// The random generators of `random()` and `normal()` in formulas.
    pub rngs: FormulaRngs,
    /// `restart` settings and what restart files store besides the system.
    pub restart: RestartSettings,
    /// The variables of dynamic regions (`region ... move/rotate`), by
    /// region ID, evaluated before every step of a run.
    pub region_motions: BTreeMap<String, RegionMotion>,
}

/// How long a rank whose command failed waits for the other ranks to reach
/// the agreement on the outcome before it reports and aborts the job.
pub const AGREE_WAIT: std::time::Duration = std::time::Duration::from_secs(5);

impl Simulation {
    /// A fresh simulation writing to `console`.
    pub fn new(console: Console, options: Options) -> Self {
        let mut sim = Self {
            vars: Variables::default(),
            console,
            script: Script::default(),
            quit: None,
            options,
            started: Instant::now(),
            eval_depth: 0,
            system: System::default(),
            engine: Engine::default(),
            commands_executed: 0,
            execute_depth: 0,
            rngs: FormulaRngs::new(0),
            restart: RestartSettings::default(),
            region_motions: BTreeMap::new(),
        };
        sim.engine.comm = crate::comm::world_comm([None; 3]);
        sim
    }

    /// This rank and the number of ranks.
    pub fn rank_size(&self) -> (usize, usize) {
        (self.engine.comm.rank(), self.engine.comm.size())
    }

    /// Collective agreement on the outcome of a command (every rank calls
    /// it after every command, in the same order): if any rank failed, all
    /// return an error. Rank 0 returns the one to show: that of the lowest
    /// rank with a first-hand error, named by its rank unless every rank
    /// failed alike; the other ranks return a secondary error. A rank that
    /// failed alone while the others wait in a collective of the command
    /// prints its error and aborts the job after [`AGREE_WAIT`].
    pub fn agree(&mut self, result: Result<()>) -> Result<()> {
        let (rank, size) = self.rank_size();
        if size == 1 {
            return result;
        }
        let status = match &result {
            Ok(()) => 0.0,
            Err(e) if e.secondary => 1.0,
            Err(_) => 2.0,
        };
        // A rank that failed on its own waits a bounded time: the others may
        // be inside a collective of the same command that it skipped.
        let report = || {
            if let Err(e) = &result {
                let mut e = self.with_chain(e.clone());
                e.rank = Some(rank as i32);
                eprintln!("{e}");
            }
        };
        let timeout = (status == 2.0).then_some(Timeout {
            limit: AGREE_WAIT,
            report: &report,
        });
        let statuses = self.engine.comm.agree_statuses(status, timeout);
        if statuses.iter().all(|&s| s == 0.0) {
            return result;
        }
        let first = statuses
            .iter()
            .position(|&s| s == 2.0)
            .or_else(|| statuses.iter().position(|&s| s == 1.0))
            .unwrap_or(0);
        let everywhere = statuses.iter().all(|&s| s == 2.0);
        let text = match (&result, rank == first) {
            (Err(e), true) => {
                let mut e = self.with_chain(e.clone());
                if !everywhere {
                    e.rank = Some(rank as i32);
                }
                e.to_string()
            }
            _ => String::new(),
        };
        let bytes: Vec<f64> = text.bytes().map(f64::from).collect();
        let all = self.engine.comm.allgather(&bytes);
        if rank != 0 {
            return Err(Diagnostic {
                secondary: true,
                ..result.err().unwrap_or_default()
            });
        }
        if first == 0 {
            return result;
        }
        let text: Vec<u8> = all.iter().map(|&b| b as u8).collect();
        Err(Diagnostic {
            rendered: Some(String::from_utf8_lossy(&text).into_owned()),
            secondary: true,
            ..Diagnostic::new("a command failed on another rank")
        })
    }

    /// Resets everything but the variables and the output settings (`clear`).
    pub fn clear(&mut self) {
        self.system = System::default();
        self.engine = Engine::default();
        self.engine.comm = crate::comm::world_comm([None; 3]);
        self.restart = RestartSettings::default();
    }

    /// Reads and executes `file` to its end (or until `quit`).
    pub fn run_file(&mut self, file: Arc<SourceFile>) -> Result<()> {
        self.script.push(file, Vec::new());
        let result = self.read_loop();
        if result.is_err() {
            self.script.clear();
        }
        result
    }

    fn read_loop(&mut self) -> Result<()> {
        while self.quit.is_none() {
            let Some(frame) = self.script.frames.last_mut() else {
                break;
            };
            let Some((line, open_triple)) = frame.reader.next_logical() else {
                let depth = self.script.frames.len();
                self.script.frames.pop();
                if let Some(search) = self.script.label_search.take_if(|s| s.depth == depth) {
                    let label = search.label;
                    return Err(Diagnostic::at(
                        search.at,
                        format!("label '{label}' was not found"),
                    )
                    .in_command("jump")
                    .expected(format!("a line 'label {label}' in the file jumped to"))
                    .hint("labels are searched from the top of the file that the jump opens"));
                }
                continue;
            };
            forget_finished_loop(frame, &line);
            if let Some(search) = &self.script.label_search {
                if is_label_line(&line.text, &search.label) {
                    self.script.label_search = None;
                }
                continue;
            }
            if open_triple {
                let at = line.location(line.text.find("\"\"\"").unwrap_or(0)..line.text.len());
                return Err(self.with_chain(
                    Diagnostic::at(at, "unterminated triple quote")
                        .hint("close the text with \"\"\""),
                ));
            }
            self.console.echo_line(line.text.trim_end());
            if let Err(e) = self.execute(&line) {
                return Err(self.with_chain(e));
            }
        }
        Ok(())
    }

    /// Adds the include/jump chain of the current file to `e`, after the
    /// frames it already has (such as "while evaluating the variable used at").
    pub fn with_chain(&self, mut e: Diagnostic) -> Diagnostic {
        e.chain.extend(self.script.chain());
        e
    }

    /// Substitutes, splits and executes one logical line.
    pub fn execute(&mut self, line: &SrcText) -> Result<()> {
        if self.execute_depth >= MAX_COMMAND_NESTING {
            return Err(
                Diagnostic::at(line.whole_location(), "commands nested too deeply")
                    .expected(format!(
                        "at most {MAX_COMMAND_NESTING} levels of if commands inside each other"
                    ))
                    .hint("a variable probably expands to a command that uses itself"),
            );
        }
        self.execute_depth += 1;
        let result = self.execute_unnested(line);
        self.execute_depth -= 1;
        result
    }

    fn execute_unnested(&mut self, line: &SrcText) -> Result<()> {
        let segments = lexer::segments(line)?;
        let (text, changed) = substitute(line, &segments, self).map_err(|e| {
            e.hint_if_none("see docs/commands/variable.md for $x, ${name} and $(formula)")
        })?;
        if changed {
            self.console.echo_line(text.text.trim_end());
        }
        let words = lexer::words(&text)?;
        self.execute_words(words)
    }

    /// Executes a command given as words (the name first).
    pub fn execute_words(&mut self, words: Vec<Word>) -> Result<()> {
        let Some(name) = words.first() else {
            return Ok(());
        };
        let Some(entry) = commands::registry::find(name.text()) else {
            let mut e = Diagnostic::at(
                name.src.whole_location(),
                format!("unknown command '{}'", name.text()),
            )
            .expected("a command name (talus -h lists them)");
            if let Some(h) = suggest::did_you_mean(name.text(), commands::registry::names()) {
                e = e.hint(h);
            }
            return Err(e);
        };
        self.commands_executed += 1;
        if self
            .options
            .command_limit
            .is_some_and(|limit| self.commands_executed > limit)
        {
            return Err(Diagnostic::at(
                name.src.whole_location(),
                "command limit reached",
            ));
        }
        let args = Args::new(words, entry.usage);
        let result = (entry.run)(self, &args).map_err(|e| {
            e.in_command(entry.name).hint_if_none(format!(
                "see docs/commands/{}.md",
                entry.name.replace('/', "_")
            ))
        });
        self.agree(result)
    }

    /// Substitutes `$` references inside a quoted argument (quotes and `#`
    /// are plain text there), as `print` and `if` do.
    pub fn substitute_free(&mut self, text: &SrcText) -> Result<SrcText> {
        let segments = lexer::free_segments(text)?;
        Ok(substitute(text, &segments, self)?.0)
    }

    /// Records how a file was reached, for the diagnostics of its lines.
    pub fn chain_from(&self, how: &str, at: Location) -> Vec<ChainFrame> {
        let mut chain = vec![ChainFrame {
            how: how.to_string(),
            at,
        }];
        chain.extend(self.script.chain());
        chain
    }
}

/// Once reading passes the `jump SELF` that rewound this file, the loop is
/// over and the jump no longer explains how a line was reached.
fn forget_finished_loop(frame: &mut crate::input::script::Frame, line: &SrcText) {
    let passed = frame
        .chain
        .first()
        .is_some_and(|c| c.how == JUMP_SELF && line.pos_at(0).line > c.at.pos.line);
    if passed {
        frame.chain.remove(0);
    }
}

/// Deepest nesting of commands inside commands (`if` inside `if` ...).
const MAX_COMMAND_NESTING: usize = 32;

/// How a `jump SELF` appears in a diagnostic's chain.
pub const JUMP_SELF: &str = "reached by jump SELF from";

fn is_label_line(text: &str, label: &str) -> bool {
    let mut words = text.split_whitespace();
    let unquote = |w: &str| w.trim_matches(|c| c == '"' || c == '\'').to_string();
    words.next() == Some("label") && words.next().map(unquote).as_deref() == Some(label)
}

impl Resolver for Simulation {
    fn variable_text(&mut self, name: &str, at: Location) -> Result<String> {
        evaluate::variable_text(self, name, at)
    }

    fn immediate_text(&mut self, expr: &SrcText, format: Option<&str>) -> Result<String> {
        evaluate::immediate_text(self, expr, format)
    }
}
