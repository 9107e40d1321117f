//! The variable store: styles, redefinition rules, `next`, and the text a
//! variable substitutes to. Numeric evaluation of formulas lives in
//! `crate::input::evaluate`; this module only stores.

use super::source::SrcText;
use std::collections::BTreeMap;

/// A variable and what it stores.
#[derive(Debug, Clone)]
pub enum Variable {
    /// `index s1 s2 ...`: the strings and which one is current.
    Index {
        /// The strings.
        values: Vec<String>,
        /// Index of the current string.
        current: usize,
    },
    /// `loop N`, `loop N1 N2`, optionally `pad`.
    Loop {
        /// Last value (inclusive).
        last: i64,
        /// Current value.
        current: i64,
        /// Zero-pad to the width of `last`.
        pad: bool,
    },
    /// `string s`.
    String(String),
    /// `equal formula` (the formula keeps its origin for diagnostics).
    Equal(SrcText),
    /// `format name fmt`: another variable formatted with a C format.
    Format {
        /// The variable formatted.
        source: String,
        /// The C format string.
        format: String,
    },
    /// `getenv NAME`.
    Getenv(String),
    /// `internal value`, set by commands.
    Internal(f64),
    /// `atom formula`, one value per atom.
    Atom(SrcText),
}

impl Variable {
    /// The style name as written in a script.
    pub fn style(&self) -> &'static str {
        match self {
            Variable::Index { .. } => "index",
            Variable::Loop { .. } => "loop",
            Variable::String(_) => "string",
            Variable::Equal(_) => "equal",
            Variable::Format { .. } => "format",
            Variable::Getenv(_) => "getenv",
            Variable::Internal(_) => "internal",
            Variable::Atom(_) => "atom",
        }
    }

    /// Whether a later `variable` command of the same style replaces it
    /// (LAMMPS: string, getenv, internal, equal, vector, atom, python); the
    /// others keep their first definition, so `-var` wins over the script.
    pub fn redefinable(&self) -> bool {
        matches!(
            self,
            Variable::String(_)
                | Variable::Getenv(_)
                | Variable::Internal(_)
                | Variable::Equal(_)
                | Variable::Atom(_)
        )
    }
}

/// What happened when a variable was defined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Defined {
    /// A new variable.
    New,
    /// A redefinable variable was replaced.
    Replaced,
    /// An index/loop/format variable existed already: the command is ignored.
    Kept,
}

/// All variables by name (ordered, so listings are deterministic).
#[derive(Debug, Clone, Default)]
pub struct Variables {
    map: BTreeMap<String, Variable>,
}

/// Whether `name` is a legal variable name (alphanumerics and underscores).
pub fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_')
}

impl Variables {
    /// Looks a variable up.
    pub fn get(&self, name: &str) -> Option<&Variable> {
        self.map.get(name)
    }

    /// All names, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.map.keys().map(String::as_str)
    }

    /// Defines `name` following LAMMPS's redefinition rules: an existing
    /// index, loop or format variable keeps its value whatever the new style
    /// (so `-var` wins); a redefinable one is replaced by the same style and
    /// fails with its style when the style would change.
    pub fn define(&mut self, name: &str, var: Variable) -> Result<Defined, &'static str> {
        match self.map.get(name) {
            None => {
                self.map.insert(name.to_string(), var);
                Ok(Defined::New)
            }
            Some(old) if !old.redefinable() => Ok(Defined::Kept),
            Some(old) if old.style() != var.style() => Err(old.style()),
            Some(_) => {
                self.map.insert(name.to_string(), var);
                Ok(Defined::Replaced)
            }
        }
    }

    /// Removes `name`; returns whether it existed.
    pub fn delete(&mut self, name: &str) -> bool {
        self.map.remove(name).is_some()
    }

    /// Sets an internal-style variable (creating it).
    pub fn set_internal(&mut self, name: &str, value: f64) {
        self.map.insert(name.to_string(), Variable::Internal(value));
    }

    /// Advances an index or loop variable. Returns `Ok(true)` when it is
    /// exhausted (it is then deleted), `Err(style)` when it cannot advance.
    pub fn advance(&mut self, name: &str) -> Result<bool, Option<&'static str>> {
        let var = self.map.get_mut(name).ok_or(None)?;
        let exhausted = match var {
            Variable::Index { values, current } => {
                *current += 1;
                *current >= values.len()
            }
            Variable::Loop { last, current, .. } => match current.checked_add(1) {
                Some(next) => {
                    *current = next;
                    next > *last
                }
                None => true,
            },
            other => return Err(Some(other.style())),
        };
        if exhausted {
            self.map.remove(name);
        }
        Ok(exhausted)
    }

    /// The text of a string-like variable (index, loop, string, getenv);
    /// `None` for styles that need evaluation.
    pub fn plain_text(&self, name: &str) -> Option<String> {
        match self.map.get(name)? {
            Variable::Index { values, current } => values.get(*current).cloned(),
            Variable::Loop { last, current, pad } => Some(if *pad {
                let width = last.to_string().len();
                format!("{current:0width$}")
            } else {
                current.to_string()
            }),
            Variable::String(s) => Some(s.clone()),
            Variable::Getenv(env) => Some(std::env::var(env).unwrap_or_default()),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn index(v: &[&str]) -> Variable {
        Variable::Index {
            values: v.iter().map(|s| s.to_string()).collect(),
            current: 0,
        }
    }

    #[test]
    fn index_is_not_redefined_but_string_is() {
        let mut vars = Variables::default();
        assert_eq!(vars.define("a", index(&["1"])), Ok(Defined::New));
        assert_eq!(vars.define("a", index(&["2"])), Ok(Defined::Kept));
        assert_eq!(vars.plain_text("a").as_deref(), Some("1"));
        vars.define("s", Variable::String("x".into())).unwrap();
        assert_eq!(
            vars.define("s", Variable::String("y".into())),
            Ok(Defined::Replaced)
        );
        assert_eq!(vars.plain_text("s").as_deref(), Some("y"));
        assert_eq!(vars.define("s", index(&["z"])), Err("string"));
        // An index variable is kept even when redefined with another style.
        assert_eq!(
            vars.define("a", Variable::String("q".into())),
            Ok(Defined::Kept)
        );
    }

    #[test]
    fn loop_pads_and_exhausts() {
        let mut vars = Variables::default();
        vars.define(
            "i",
            Variable::Loop {
                last: 10,
                current: 9,
                pad: true,
            },
        )
        .unwrap();
        assert_eq!(vars.plain_text("i").as_deref(), Some("09"));
        assert_eq!(vars.advance("i"), Ok(false));
        assert_eq!(vars.plain_text("i").as_deref(), Some("10"));
        assert_eq!(vars.advance("i"), Ok(true));
        assert!(vars.get("i").is_none());
        vars.define(
            "big",
            Variable::Loop {
                last: i64::MAX,
                current: i64::MAX,
                pad: false,
            },
        )
        .unwrap();
        assert_eq!(
            vars.advance("big"),
            Ok(true),
            "the last i64 exhausts the loop, no overflow"
        );
    }

    #[test]
    fn names_are_checked() {
        assert!(valid_name("a_1"));
        assert!(!valid_name("a-1"));
        assert!(!valid_name(""));
    }
}
