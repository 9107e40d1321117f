//! Typed access to a command's words, with diagnostics that point at the
//! offending word. Commands never index raw strings themselves.

use crate::input::diagnostics::{Diagnostic, Result};
use crate::input::lexer::Word;
use crate::input::source::Location;
use crate::input::suggest::did_you_mean;

/// The words of one command: `words[0]` is the command name.
#[derive(Debug, Clone)]
pub struct Args {
    /// All words, the command name first.
    pub words: Vec<Word>,
    /// One line of usage, shown when the argument count is wrong.
    pub usage: &'static str,
}

impl Args {
    /// Wraps the words of a command line.
    pub fn new(words: Vec<Word>, usage: &'static str) -> Self {
        Self { words, usage }
    }

    /// The command name.
    pub fn name(&self) -> &str {
        self.words.first().map_or("", |w| w.text())
    }

    /// Number of arguments (the command name excluded).
    pub fn len(&self) -> usize {
        self.words.len().saturating_sub(1)
    }

    /// Whether there are no arguments.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Argument `i` (0-based, the command name excluded), if present.
    pub fn get(&self, i: usize) -> Option<&Word> {
        self.words.get(i + 1)
    }

    /// The text of argument `i`, if present.
    pub fn text(&self, i: usize) -> Option<&str> {
        self.get(i).map(Word::text)
    }

    /// Where argument `i` is, or the end of the line when it is missing.
    pub fn location(&self, i: usize) -> Location {
        match self.words.get(i + 1) {
            Some(w) => w.src.whole_location(),
            None => {
                let last = self.words.last().map(|w| w.src.whole_location());
                match last {
                    Some(mut loc) => {
                        loc.pos.col += loc.width;
                        loc.width = 1;
                        loc
                    }
                    None => unreachable_location(),
                }
            }
        }
    }

    /// Where the command name is.
    pub fn command_location(&self) -> Location {
        self.words
            .first()
            .map_or_else(unreachable_location, |w| w.src.whole_location())
    }

    /// An error at argument `i`.
    pub fn error_at(&self, i: usize, message: impl Into<String>) -> Diagnostic {
        Diagnostic::at(self.location(i), message).in_command(self.name())
    }

    /// An error at the command name.
    pub fn error(&self, message: impl Into<String>) -> Diagnostic {
        Diagnostic::at(self.command_location(), message).in_command(self.name())
    }

    /// Argument `i`, or an error saying that `what` is missing.
    pub fn word(&self, i: usize, what: &str) -> Result<&Word> {
        self.get(i).ok_or_else(|| {
            self.error_at(i, format!("missing {what}"))
                .expected(what.to_string())
                .hint(format!("usage: {}", self.usage))
        })
    }

    /// The text of argument `i`, or an error saying that `what` is missing.
    pub fn str(&self, i: usize, what: &str) -> Result<&str> {
        self.word(i, what).map(Word::text)
    }

    /// Fails unless the number of arguments is within `min..=max`.
    pub fn count(&self, min: usize, max: usize) -> Result<()> {
        if self.len() < min {
            let e = self.error_at(self.len(), "too few arguments");
            return Err(e
                .expected(format!(
                    "at least {min} argument{}",
                    if min == 1 { "" } else { "s" }
                ))
                .hint(format!("usage: {}", self.usage)));
        }
        if self.len() > max {
            return Err(self
                .error_at(max, "too many arguments")
                .expected(format!(
                    "at most {max} argument{}",
                    if max == 1 { "" } else { "s" }
                ))
                .hint(format!("usage: {}", self.usage)));
        }
        Ok(())
    }

    /// Argument `i` as a floating-point number.
    pub fn f64(&self, i: usize, what: &str) -> Result<f64> {
        let text = self.str(i, what)?;
        parse_f64(text).ok_or_else(|| {
            self.error_at(i, format!("'{text}' is not a number"))
                .expected(format!("{what} (a floating-point number)"))
                .hint("numbers look like 1, -0.5, 2.5e-3; use $(...) for a formula")
        })
    }

    /// Argument `i` as an integer.
    pub fn int(&self, i: usize, what: &str) -> Result<i64> {
        let text = self.str(i, what)?;
        text.parse::<i64>().map_err(|_| {
            self.error_at(i, format!("'{text}' is not an integer"))
                .expected(format!("{what} (an integer)"))
                .hint("integers are written without a decimal point, e.g. 100")
        })
    }

    /// Argument `i` as a non-negative integer.
    pub fn count_arg(&self, i: usize, what: &str) -> Result<u64> {
        let v = self.int(i, what)?;
        u64::try_from(v).map_err(|_| {
            self.error_at(i, format!("{what} must not be negative, got {v}"))
                .expected(format!("{what} (an integer >= 0)"))
        })
    }

    /// Argument `i` as one of `choices`; returns its index in `choices`.
    pub fn choice(&self, i: usize, what: &str, choices: &[&str]) -> Result<usize> {
        let text = self.str(i, what)?;
        choices.iter().position(|c| *c == text).ok_or_else(|| {
            let mut e = self
                .error_at(i, format!("unknown {what} '{text}'"))
                .expected(format!("one of {}", choices.join(", ")));
            if let Some(h) = did_you_mean(text, choices.iter().copied()) {
                e = e.hint(h);
            }
            e
        })
    }

    /// Argument `i` as a LAMMPS boolean word: yes/no, on/off, true/false.
    pub fn yes_no(&self, i: usize, what: &str) -> Result<bool> {
        let k = self.choice(i, what, &["yes", "no", "on", "off", "true", "false"])?;
        Ok(k % 2 == 0)
    }
}

/// Parses a number the way LAMMPS's numeric() accepts it (no hex, no inf).
pub fn parse_f64(text: &str) -> Option<f64> {
    let ok = !text.is_empty()
        && text
            .bytes()
            .all(|b| b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'+' | b'-'))
        && text.bytes().any(|b| b.is_ascii_digit());
    if !ok {
        return None;
    }
    text.parse::<f64>().ok().filter(|v| v.is_finite())
}

fn unreachable_location() -> Location {
    // A command always has at least its name; this only guards the API.
    let file = crate::input::source::SourceFile::new("<input>", "");
    Location {
        file,
        pos: crate::input::source::Pos { line: 1, col: 1 },
        width: 1,
    }
}
