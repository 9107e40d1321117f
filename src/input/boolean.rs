//! The Boolean expressions of the `if` command (LAMMPS `if.rst`): numbers or
//! words compared with `< <= > >= == !=`, combined with `&& || |^ !` and
//! parentheses. Words compare only with `==` and `!=`; yes/on/true and
//! no/off/false are truth values. Arithmetic belongs in
//! `$(...)`, which is substituted before the expression is read.

/// An error at a byte offset of the expression.
#[derive(Debug, Clone, PartialEq)]
pub struct BoolError {
    /// Byte offset in the expression.
    pub offset: usize,
    /// What is wrong.
    pub message: String,
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Word(String),
    Op(&'static str),
    Open,
    Close,
}

const OPS: [&str; 11] = ["<=", ">=", "==", "!=", "&&", "||", "|^", "<", ">", "!", "="];

fn tokenize(text: &str) -> Result<Vec<(usize, Tok)>, BoolError> {
    let mut out = Vec::new();
    let bytes = text.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if c == b'(' || c == b')' {
            out.push((i, if c == b'(' { Tok::Open } else { Tok::Close }));
            i += 1;
            continue;
        }
        if let Some(op) = OPS.iter().find(|op| text[i..].starts_with(**op)) {
            if *op == "=" {
                return Err(BoolError {
                    offset: i,
                    message: "'=' is not an operator here; compare with '=='".into(),
                });
            }
            out.push((i, Tok::Op(op)));
            i += op.len();
            continue;
        }
        let start = i;
        while i < bytes.len() && !bytes[i].is_ascii_whitespace() && !b"()<>=!&|".contains(&bytes[i])
        {
            i += 1;
        }
        if i == start {
            return Err(BoolError {
                offset: i,
                message: format!("unexpected character '{}'", &text[i..i + 1]),
            });
        }
        let word = &text[start..i];
        let tok = match crate::commands::args::parse_f64(word) {
            Some(v) => Tok::Num(v),
            None => Tok::Word(word.to_string()),
        };
        out.push((start, tok));
    }
    Ok(out)
}

#[derive(Debug, Clone, PartialEq)]
enum Val {
    Num(f64),
    Word(String),
}

struct Parser {
    toks: Vec<(usize, Tok)>,
    at: usize,
    end: usize,
}

impl Parser {
    fn peek_op(&self) -> Option<&'static str> {
        match self.toks.get(self.at) {
            Some((_, Tok::Op(op))) => Some(op),
            _ => None,
        }
    }

    fn offset(&self) -> usize {
        self.toks.get(self.at).map_or(self.end, |t| t.0)
    }

    fn err<T>(&self, message: impl Into<String>) -> Result<T, BoolError> {
        Err(BoolError {
            offset: self.offset(),
            message: message.into(),
        })
    }

    fn truth(&self, v: &Val, offset: usize) -> Result<bool, BoolError> {
        match v {
            Val::Num(x) => Ok(*x != 0.0),
            Val::Word(w) if matches!(w.as_str(), "yes" | "on" | "true") => Ok(true),
            Val::Word(w) if matches!(w.as_str(), "no" | "off" | "false") => Ok(false),
            Val::Word(w) => Err(BoolError {
                offset,
                message: format!("the word '{w}' has no truth value; compare it with == or !="),
            }),
        }
    }

    // Precedence, lowest first: || |^, &&, == !=, < <= > >=, unary !.
    fn or(&mut self) -> Result<Val, BoolError> {
        let start = self.offset();
        let mut left = self.and()?;
        while let Some(op @ ("||" | "|^")) = self.peek_op() {
            self.at += 1;
            let rs = self.offset();
            let right = self.and()?;
            let (a, b) = (self.truth(&left, start)?, self.truth(&right, rs)?);
            left = Val::Num(f64::from(u8::from(if op == "||" { a || b } else { a ^ b })));
        }
        Ok(left)
    }

    fn and(&mut self) -> Result<Val, BoolError> {
        let start = self.offset();
        let mut left = self.equality()?;
        while self.peek_op() == Some("&&") {
            self.at += 1;
            let rs = self.offset();
            let right = self.equality()?;
            let (a, b) = (self.truth(&left, start)?, self.truth(&right, rs)?);
            left = Val::Num(f64::from(u8::from(a && b)));
        }
        Ok(left)
    }

    fn equality(&mut self) -> Result<Val, BoolError> {
        let mut left = self.relation()?;
        while let Some(op @ ("==" | "!=")) = self.peek_op() {
            let at = self.offset();
            self.at += 1;
            let right = self.relation()?;
            let equal = match (&left, &right) {
                (Val::Num(a), Val::Num(b)) => a == b,
                (Val::Word(a), Val::Word(b)) => a == b,
                _ => {
                    return Err(BoolError {
                        offset: at,
                        message: "cannot compare a number with a word".into(),
                    })
                }
            };
            left = Val::Num(f64::from(u8::from(equal == (op == "=="))));
        }
        Ok(left)
    }

    fn relation(&mut self) -> Result<Val, BoolError> {
        let mut left = self.unary()?;
        while let Some(op @ ("<" | "<=" | ">" | ">=")) = self.peek_op() {
            let at = self.offset();
            self.at += 1;
            let right = self.unary()?;
            // Numbers compare as numbers, words as strings (LAMMPS strcmp).
            let order = match (&left, &right) {
                (Val::Num(a), Val::Num(b)) => a.partial_cmp(b),
                (Val::Word(a), Val::Word(b)) => Some(a.cmp(b)),
                _ => {
                    return Err(BoolError {
                        offset: at,
                        message: format!("'{op}' cannot compare a number with a word"),
                    })
                }
            };
            let r = match (op, order) {
                (_, None) => false,
                ("<", Some(o)) => o.is_lt(),
                ("<=", Some(o)) => o.is_le(),
                (">", Some(o)) => o.is_gt(),
                (_, Some(o)) => o.is_ge(),
            };
            left = Val::Num(f64::from(u8::from(r)));
        }
        Ok(left)
    }

    fn unary(&mut self) -> Result<Val, BoolError> {
        if self.peek_op() == Some("!") {
            self.at += 1;
            let at = self.offset();
            let v = self.unary()?;
            return Ok(Val::Num(f64::from(u8::from(!self.truth(&v, at)?))));
        }
        self.primary()
    }

    fn primary(&mut self) -> Result<Val, BoolError> {
        match self.toks.get(self.at).cloned() {
            Some((_, Tok::Num(v))) => {
                self.at += 1;
                Ok(Val::Num(v))
            }
            Some((_, Tok::Word(w))) => {
                self.at += 1;
                Ok(Val::Word(w))
            }
            Some((_, Tok::Open)) => {
                self.at += 1;
                let v = self.or()?;
                if !matches!(self.toks.get(self.at), Some((_, Tok::Close))) {
                    return self.err("missing ')'");
                }
                self.at += 1;
                Ok(v)
            }
            Some((_, Tok::Close)) => self.err("unexpected ')'"),
            Some((_, Tok::Op(op))) => self.err(format!("operator '{op}' without a left operand")),
            None => self.err("the expression ends where a value was expected"),
        }
    }
}

/// Evaluates an `if` condition.
pub fn evaluate(text: &str) -> Result<bool, BoolError> {
    let toks = tokenize(text)?;
    let mut p = Parser {
        toks,
        at: 0,
        end: text.len(),
    };
    let v = p.or()?;
    if p.at < p.toks.len() {
        return p.err("unexpected text after the end of the expression");
    }
    p.truth(&v, 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_words() {
        assert_eq!(evaluate("3 > 2"), Ok(true));
        assert_eq!(evaluate("3 <= 2"), Ok(false));
        assert_eq!(evaluate("abc == abc"), Ok(true));
        assert_eq!(evaluate("abc != abd"), Ok(true));
        assert_eq!(evaluate("1 && 0 || 1"), Ok(true));
        assert_eq!(evaluate("1 |^ 1"), Ok(false));
        assert_eq!(evaluate("!(2 < 1)"), Ok(true));
        assert_eq!(evaluate("1.5e0 == 1.5"), Ok(true));
        assert_eq!(evaluate("-1 < 0"), Ok(true));
    }

    #[test]
    fn errors_have_offsets() {
        assert_eq!(evaluate("a < 1").unwrap_err().offset, 2);
        assert_eq!(evaluate("abc < abd"), Ok(true));
        assert_eq!(evaluate("1 = 1").unwrap_err().offset, 2);
        assert_eq!(evaluate("(1 < 2").unwrap_err().message, "missing ')'");
        assert!(evaluate("").is_err());
        assert!(evaluate("maybe").is_err());
        assert_eq!(evaluate("yes && !off"), Ok(true));
    }
}
