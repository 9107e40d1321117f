//! The GNU-style command lines of `talus analyze` and `talus plot`
//! (`--name VALUE`, `--name=VALUE`, switches, `-h`, positional words), read
//! by the lexopt crate. A mistake is an [`ArgError`]: the message, and for
//! an unknown option the closest known one. (The LAMMPS-style command line
//! of `talus -in ...` is `crate::cli`'s own.)

use std::ffi::OsString;

use lexopt::{Arg, Parser};

use super::suggest::did_you_mean;

/// One word of the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Word {
    /// A word that is not an option (a file name).
    Positional(String),
    /// An option as written, `--name` or `-h` (without its `=VALUE`).
    Option(String),
}

/// A mistake on the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArgError {
    /// What was wrong.
    pub message: String,
    /// "did you mean '--name'?" for a misspelt option.
    pub suggestion: Option<String>,
}

impl ArgError {
    fn new(message: String) -> Self {
        ArgError {
            message,
            suggestion: None,
        }
    }

    /// `hint`, after the suggestion if there is one.
    pub fn hint(&self, hint: &str) -> String {
        match &self.suggestion {
            Some(s) => format!("{s} ({hint})"),
            None => hint.to_string(),
        }
    }
}

/// "unknown option '--x'", with the closest of `known` as a suggestion.
pub fn unknown_option(option: &str, known: &[&str]) -> ArgError {
    ArgError {
        message: format!("unknown option '{option}'"),
        suggestion: did_you_mean(option, known.iter().copied()),
    }
}

fn text(value: OsString) -> Result<String, ArgError> {
    value
        .into_string()
        .map_err(|v| ArgError::new(format!("'{}' is not valid UTF-8", v.to_string_lossy())))
}

fn from_lexopt(e: lexopt::Error) -> ArgError {
    ArgError::new(match e {
        lexopt::Error::MissingValue {
            option: Some(option),
        } => format!("option '{option}' needs a value"),
        lexopt::Error::UnexpectedValue { option, .. } => {
            format!("option '{option}' takes no value")
        }
        other => other.to_string(),
    })
}

/// The words of a command line, in order.
pub struct Args(Parser);

impl Args {
    /// The words after the subcommand (and verb).
    pub fn new(args: &[String]) -> Self {
        Args(Parser::from_args(args.iter().cloned()))
    }

    /// The next word; `None` at the end. A switch written `--name=VALUE`
    /// is an error here, at the word after it.
    pub fn next_word(&mut self) -> Result<Option<Word>, ArgError> {
        Ok(match self.0.next().map_err(from_lexopt)? {
            None => None,
            Some(Arg::Long(name)) => Some(Word::Option(format!("--{name}"))),
            Some(Arg::Short(c)) => Some(Word::Option(format!("-{c}"))),
            Some(Arg::Value(v)) => Some(Word::Positional(text(v)?)),
        })
    }

    /// The value of the option just read: after `=` or the next word
    /// (which may start with `-`, as negative numbers do).
    pub fn value(&mut self) -> Result<String, ArgError> {
        text(self.0.value().map_err(from_lexopt)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(s: &str) -> Args {
        let w: Vec<String> = s.split_whitespace().map(String::from).collect();
        Args::new(&w)
    }

    #[test]
    fn options_values_and_mistakes() {
        let mut a = words("f.h5 --bin=0.02 --x-ref -0.01 -h --json");
        assert_eq!(a.next_word(), Ok(Some(Word::Positional("f.h5".into()))));
        assert_eq!(a.next_word(), Ok(Some(Word::Option("--bin".into()))));
        assert_eq!(a.value().as_deref(), Ok("0.02"));
        assert_eq!(a.next_word(), Ok(Some(Word::Option("--x-ref".into()))));
        assert_eq!(a.value().as_deref(), Ok("-0.01"));
        assert_eq!(a.next_word(), Ok(Some(Word::Option("-h".into()))));
        assert_eq!(a.next_word(), Ok(Some(Word::Option("--json".into()))));
        assert_eq!(a.next_word(), Ok(None));
        let mut b = words("--json=1 x");
        assert_eq!(b.next_word(), Ok(Some(Word::Option("--json".into()))));
        let e = b.next_word().unwrap_err();
        assert_eq!(e.message, "option '--json' takes no value");
        let mut c = words("--bin");
        c.next_word().expect("option");
        assert_eq!(
            c.value().unwrap_err().message,
            "option '--bin' needs a value"
        );
        let u = unknown_option("--jsno", &["--json", "--csv", "--plot"]);
        assert_eq!(u.message, "unknown option '--jsno'");
        assert_eq!(u.suggestion.as_deref(), Some("did you mean '--json'?"));
        assert_eq!(u.hint("see -h"), "did you mean '--json'? (see -h)");
        assert_eq!(unknown_option("--zzzzzz", &["--json"]).suggestion, None);
    }
}
