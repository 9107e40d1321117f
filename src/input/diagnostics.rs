//! The error a user sees: `ERROR:`, what went wrong, where (file, line,
//! column, the line itself with a caret), what was expected, a hint, and the
//! chain of `include`/`jump` that led there.

use super::source::Location;
use std::fmt;

/// How the file holding an error was reached.
#[derive(Debug, Clone)]
pub struct ChainFrame {
    /// "included from", "reached by jump from", ...
    pub how: String,
    /// The command that did it.
    pub at: Location,
}

/// A user-facing error. Every failure of a script ends up as one of these.
#[derive(Debug, Clone, Default)]
pub struct Diagnostic {
    /// What went wrong, one line.
    pub message: String,
    /// The command being executed, if any.
    pub command: Option<String>,
    /// Where, if the error has a place in a script.
    pub location: Option<Location>,
    /// What the command expected at that place.
    pub expected: Option<String>,
    /// How to fix it.
    pub hint: Option<String>,
    /// How the file was reached (innermost first).
    pub chain: Vec<ChainFrame>,
    /// MPI rank that raised it, when there is more than one.
    pub rank: Option<i32>,
    /// The whole text, already rendered (by the rank that raised it, sent
    /// to rank 0 for printing); shown as it is.
    pub rendered: Option<String>,
    /// Raised only because another rank failed (its message is the one to
    /// show).
    pub secondary: bool,
}

/// Result type of everything that can fail because of user input.
pub type Result<T> = std::result::Result<T, Diagnostic>;

impl Diagnostic {
    /// A diagnostic with only a message.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            ..Self::default()
        }
    }

    /// A diagnostic pointing at `location`.
    pub fn at(location: Location, message: impl Into<String>) -> Self {
        Self {
            location: Some(location),
            ..Self::new(message)
        }
    }

    /// Sets what was expected.
    pub fn expected(mut self, expected: impl Into<String>) -> Self {
        self.expected = Some(expected.into());
        self
    }

    /// Sets the hint.
    pub fn hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    /// Sets the hint only if none is set yet.
    pub fn hint_if_none(mut self, hint: impl Into<String>) -> Self {
        if self.hint.is_none() {
            self.hint = Some(hint.into());
        }
        self
    }

    /// Sets the location only if none is set yet.
    pub fn located(mut self, location: Location) -> Self {
        if self.location.is_none() {
            self.location = Some(location);
        }
        self
    }

    /// Names the command being executed, unless one is already named.
    pub fn in_command(mut self, command: &str) -> Self {
        if self.command.is_none() {
            self.command = Some(command.to_string());
        }
        self
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(text) = &self.rendered {
            return f.write_str(text);
        }
        write!(f, "ERROR")?;
        if let Some(rank) = self.rank {
            write!(f, " on rank {rank}")?;
        }
        write!(f, ": ")?;
        if let Some(cmd) = &self.command {
            write!(f, "{cmd}: ")?;
        }
        writeln!(f, "{}", self.message)?;
        if let Some(loc) = &self.location {
            let line = loc.file.line(loc.pos.line);
            // Columns are bytes internally; show characters.
            let chars_before = |byte: usize| {
                line.get(..byte.min(line.len()))
                    .map_or(byte, |s| s.chars().count())
            };
            let start = loc.pos.col.saturating_sub(1) as usize;
            let col = chars_before(start) + 1;
            let width = chars_before(start + loc.width.max(1) as usize)
                .saturating_sub(col - 1)
                .max(1);
            let number = loc.pos.line.to_string();
            let pad = " ".repeat(number.len());
            writeln!(f, "{pad}--> {}:{}:{col}", loc.file.name, loc.pos.line)?;
            writeln!(f, "{pad} |")?;
            writeln!(f, "{number} | {}", line.replace('\t', " "))?;
            writeln!(f, "{pad} | {}{}", " ".repeat(col - 1), "^".repeat(width))?;
        }
        if let Some(e) = &self.expected {
            writeln!(f, "  expected: {e}")?;
        }
        if let Some(h) = &self.hint {
            writeln!(f, "  hint: {h}")?;
        }
        // A file that includes itself would repeat one frame many times.
        let mut k = 0;
        while k < self.chain.len() {
            let frame = &self.chain[k];
            let same = |c: &ChainFrame| c.how == frame.how && c.at.short() == frame.at.short();
            let repeats = self.chain[k..].iter().take_while(|c| same(c)).count();
            write!(f, "  {} {}", frame.how, frame.at.short())?;
            if repeats > 1 {
                write!(f, " ({repeats} times)")?;
            }
            writeln!(f)?;
            k += repeats;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostic {}
