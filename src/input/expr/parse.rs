//! Hand-written lexer and recursive-descent parser for LAMMPS formulas
//! (`variable` doc, "Math Operators"): unary `-` and `!` bind tightest, then
//! `^`, `* / %`, `+ -`, `< <= > >=`, `== !=`, `&&`, `|| |^`; every binary
//! operator is left-associative, so `-2^2` is 4 and `2^3^2` is 64.

use super::ast::{
    suggestion, BinOp, DataRef, DataSource, Expr, ExprError, ExprKind, GroupCall, Index, IndexRef,
    Span, UnaryOp, VectorKind, VectorSource,
};
use super::functions::{self, FunctionKind, MaskFn};

/// Deepest nesting of parentheses, function calls and unary operators.
pub const MAX_NESTING: usize = 64;

/// Deepest tree the parser builds (this bounds recursion when evaluating).
pub const MAX_DEPTH: usize = 256;

/// What the parser expects where a value must start.
const A_VALUE: &str = "a number, a name, a function call or '('";

/// Parses a whole formula.
pub fn parse(text: &str) -> Result<Expr, ExprError> {
    if text.trim().is_empty() {
        return Err(ExprError::new(Span::new(0, text.len()), "empty formula").expected(A_VALUE));
    }
    let mut p = Parser {
        src: text,
        pos: 0,
        peeked: None,
        last_end: 0,
        nesting: 0,
    };
    let (e, _) = p.expr(1)?;
    let t = p.next()?;
    match t.tok {
        Tok::End => Ok(e),
        _ => Err(p.after_value(t, "an operator or the end of the formula")),
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Tok {
    Number(f64),
    Ident,
    LParen,
    RParen,
    LBracket,
    RBracket,
    Comma,
    Op(BinOp),
    Not,
    End,
}

#[derive(Clone, Copy, Debug)]
struct Token {
    tok: Tok,
    span: Span,
}

/// A raw function argument, trimmed.
struct RawArg<'a> {
    text: &'a str,
    span: Span,
}

struct Parser<'a> {
    src: &'a str,
    pos: usize,
    peeked: Option<Token>,
    /// End of the last token taken by `next`.
    last_end: usize,
    nesting: usize,
}

type Parsed = Result<(Expr, usize), ExprError>;

impl<'a> Parser<'a> {
    // ---------------------------------------------------------------- lexer

    fn peek(&mut self) -> Result<Token, ExprError> {
        if let Some(t) = self.peeked {
            return Ok(t);
        }
        let t = self.lex()?;
        self.peeked = Some(t);
        Ok(t)
    }

    fn next(&mut self) -> Result<Token, ExprError> {
        let t = self.peek()?;
        self.peeked = None;
        self.last_end = t.span.end();
        Ok(t)
    }

    fn text(&self, span: Span) -> &'a str {
        &self.src[span.offset..span.end()]
    }

    fn lex(&mut self) -> Result<Token, ExprError> {
        let bytes = self.src.as_bytes();
        while self.pos < bytes.len() && bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let start = self.pos;
        let Some(&b) = bytes.get(start) else {
            return Ok(Token {
                tok: Tok::End,
                span: Span::new(start, 0),
            });
        };
        let at = |n: usize| bytes.get(start + n).copied();
        let (tok, len) = match b {
            b'0'..=b'9' | b'.' => return self.number(),
            b'a'..=b'z' | b'A'..=b'Z' => {
                let len = bytes[start..]
                    .iter()
                    .take_while(|c| c.is_ascii_alphanumeric() || **c == b'_')
                    .count();
                (Tok::Ident, len)
            }
            b'(' => (Tok::LParen, 1),
            b')' => (Tok::RParen, 1),
            b'[' => (Tok::LBracket, 1),
            b']' => (Tok::RBracket, 1),
            b',' => (Tok::Comma, 1),
            b'+' => (Tok::Op(BinOp::Add), 1),
            b'-' => (Tok::Op(BinOp::Sub), 1),
            b'*' if at(1) == Some(b'*') => {
                return Err(
                    ExprError::new(Span::new(start, 2), "'**' is not an operator")
                        .hint("use '^' for powers, e.g. x^2".to_string()),
                )
            }
            b'*' => (Tok::Op(BinOp::Mul), 1),
            b'/' => (Tok::Op(BinOp::Div), 1),
            b'%' => (Tok::Op(BinOp::Mod), 1),
            b'^' => (Tok::Op(BinOp::Pow), 1),
            b'<' if at(1) == Some(b'=') => (Tok::Op(BinOp::Le), 2),
            b'<' => (Tok::Op(BinOp::Lt), 1),
            b'>' if at(1) == Some(b'=') => (Tok::Op(BinOp::Ge), 2),
            b'>' => (Tok::Op(BinOp::Gt), 1),
            b'=' if at(1) == Some(b'=') => (Tok::Op(BinOp::Eq), 2),
            b'!' if at(1) == Some(b'=') => (Tok::Op(BinOp::Ne), 2),
            b'!' => (Tok::Not, 1),
            b'&' if at(1) == Some(b'&') => (Tok::Op(BinOp::And), 2),
            b'|' if at(1) == Some(b'|') => (Tok::Op(BinOp::Or), 2),
            b'|' if at(1) == Some(b'^') => (Tok::Op(BinOp::Xor), 2),
            _ => return Err(self.bad_char(start)),
        };
        self.pos = start + len;
        Ok(Token {
            tok,
            span: Span::new(start, len),
        })
    }

    fn bad_char(&self, start: usize) -> ExprError {
        let c = self.src[start..].chars().next().unwrap_or(' ');
        let span = Span::new(start, c.len_utf8());
        let hint = match c {
            '=' => Some("use '==' to compare"),
            '&' => Some("logical and is '&&'"),
            '|' => Some("logical or is '||', exclusive or is '|^'"),
            '$' => Some("a formula cannot contain $ substitutions; refer to variables as v_name"),
            '?' | ':' => Some("write a conditional as ternary(cond,a,b)"),
            '_' => Some("names start with a letter"),
            '"' | '\'' => Some("quotes belong around the whole formula, not inside it"),
            _ => None,
        };
        ExprError::new(span, format!("unexpected character '{c}' in formula"))
            .hint(hint.map(String::from))
    }

    fn number(&mut self) -> Result<Token, ExprError> {
        let bytes = self.src.as_bytes();
        let start = self.pos;
        let mut end = start;
        while end < bytes.len() && (bytes[end].is_ascii_digit() || bytes[end] == b'.') {
            end += 1;
        }
        let mantissa = &self.src[start..end];
        let malformed = |end: usize, why: &str| {
            ExprError::new(
                Span::new(start, end - start),
                format!("malformed number '{}': {why}", &self.src[start..end]),
            )
        };
        if mantissa.matches('.').count() > 1 {
            return Err(malformed(end, "more than one '.'"));
        }
        if !mantissa.bytes().any(|c| c.is_ascii_digit()) {
            return Err(malformed(end, "no digits"));
        }
        if matches!(bytes.get(end), Some(b'e' | b'E')) {
            let mut e = end + 1;
            if matches!(bytes.get(e), Some(b'+' | b'-')) {
                e += 1;
            }
            let digits = bytes[e.min(bytes.len())..]
                .iter()
                .take_while(|c| c.is_ascii_digit())
                .count();
            if digits == 0 {
                return Err(malformed(e.min(bytes.len()), "the exponent has no digits"));
            }
            end = e + digits;
        }
        let text = &self.src[start..end];
        let value: f64 = text.parse().map_err(|_| malformed(end, "not a number"))?;
        self.pos = end;
        Ok(Token {
            tok: Tok::Number(value),
            span: Span::new(start, end - start),
        })
    }

    // --------------------------------------------------------------- parser

    fn enter(&mut self, span: Span) -> Result<(), ExprError> {
        self.nesting += 1;
        if self.nesting > MAX_NESTING {
            return Err(ExprError::new(
                span,
                format!("formula nested too deeply (more than {MAX_NESTING} levels)"),
            ));
        }
        Ok(())
    }

    fn leave(&mut self) {
        self.nesting -= 1;
    }

    /// Binary operators of precedence `min_prec` and above.
    fn expr(&mut self, min_prec: u8) -> Parsed {
        let (mut lhs, mut depth) = self.unary()?;
        loop {
            let t = self.peek()?;
            let op = match t.tok {
                Tok::Op(op) if op.precedence() >= min_prec => op,
                _ => break,
            };
            self.next()?;
            let (rhs, rdepth) = self.expr(op.precedence() + 1)?;
            let span = lhs.span.to(rhs.span);
            depth = deeper(depth.max(rdepth), span)?;
            lhs = Expr::new(ExprKind::Binary(op, Box::new(lhs), Box::new(rhs)), span);
        }
        Ok((lhs, depth))
    }

    fn unary(&mut self) -> Parsed {
        let t = self.peek()?;
        let op = match t.tok {
            Tok::Op(BinOp::Sub) => UnaryOp::Neg,
            Tok::Not => UnaryOp::Not,
            Tok::Op(BinOp::Add) => {
                return Err(
                    ExprError::new(t.span, "unary '+' is not allowed in a formula")
                        .expected(A_VALUE)
                        .hint("remove the '+'".to_string()),
                )
            }
            _ => return self.primary(),
        };
        self.next()?;
        self.enter(t.span)?;
        let (operand, depth) = self.unary()?;
        self.leave();
        let span = t.span.to(operand.span);
        let depth = deeper(depth, span)?;
        Ok((
            Expr::new(ExprKind::Unary(op, Box::new(operand)), span),
            depth,
        ))
    }

    fn primary(&mut self) -> Parsed {
        let t = self.next()?;
        match t.tok {
            Tok::Number(v) => Ok((Expr::new(ExprKind::Number(v), t.span), 1)),
            Tok::Ident => self.ident(t.span),
            Tok::LParen => {
                self.enter(t.span)?;
                if self.peek()?.tok == Tok::RParen {
                    let close = self.next()?;
                    return Err(ExprError::new(t.span.to(close.span), "empty parentheses")
                        .expected(A_VALUE));
                }
                let (mut e, depth) = self.expr(1)?;
                let close = self.next()?;
                if close.tok != Tok::RParen {
                    return Err(self.after_value(close, "')'"));
                }
                self.leave();
                e.span = t.span.to(close.span);
                Ok((e, depth))
            }
            _ => Err(self.not_a_value(t)),
        }
    }

    /// The error for token `t` where a value must start.
    fn not_a_value(&self, t: Token) -> ExprError {
        let (message, hint) = match t.tok {
            Tok::End => ("formula ends where a value was expected".to_string(), None),
            Tok::Comma => (
                "unexpected ','".to_string(),
                Some("',' only separates function arguments"),
            ),
            _ => (format!("unexpected '{}'", self.text(t.span)), None),
        };
        ExprError::new(t.span, message)
            .expected(A_VALUE)
            .hint(hint.map(String::from))
    }

    /// The error for token `t` found after a complete value.
    fn after_value(&self, t: Token, expected: &str) -> ExprError {
        let what = self.text(t.span);
        let (message, hint) = match t.tok {
            Tok::End => ("missing ')'".to_string(), None),
            Tok::RParen => ("unmatched ')'".to_string(), None),
            Tok::Number(_) | Tok::Ident | Tok::LParen => (
                format!("missing operator before '{what}'"),
                Some("write every operator explicitly, e.g. 2*x"),
            ),
            Tok::Not => (
                "'!' between two values".to_string(),
                Some("not-equal is '!='"),
            ),
            Tok::Comma => (
                "unexpected ','".to_string(),
                Some("',' only separates function arguments"),
            ),
            Tok::LBracket => (
                "unexpected '['".to_string(),
                Some("only names take an index, e.g. x[3], c_ID[2], v_name[1]"),
            ),
            _ => (format!("unexpected '{what}'"), None),
        };
        ExprError::new(t.span, message)
            .expected(expected)
            .hint(hint.map(String::from))
    }

    fn ident(&mut self, span: Span) -> Parsed {
        let name = self.text(span);
        if self.peek()?.tok == Tok::LParen {
            return self.call(name, span);
        }
        let kind = if let Some(rest) = name.strip_prefix("v_") {
            if rest.is_empty() {
                return Err(ExprError::new(span, "missing variable name after 'v_'"));
            }
            let mut idx = self.indices(1)?;
            ExprKind::Variable {
                name: rest.to_string(),
                index: idx.pop(),
            }
        } else if let Some((source, per_atom, id)) = data_prefix(name) {
            if id.is_empty() {
                return Err(ExprError::new(
                    span,
                    format!("missing ID after '{}'", &name[..2]),
                ));
            }
            let indices = self.indices(2)?;
            if per_atom && indices.is_empty() {
                return Err(
                    ExprError::new(span, format!("'{name}' needs an atom ID: {name}[ID]")).hint(
                        format!(
                            "for the whole per-atom vector write {}{id}",
                            name[..1].to_lowercase()
                        ),
                    ),
                );
            }
            ExprKind::Data(DataRef {
                source,
                id: id.to_string(),
                per_atom,
                indices,
            })
        } else if self.peek()?.tok == Tok::LBracket {
            let mut idx = self.indices(1)?;
            match idx.pop() {
                Some(index) => ExprKind::AtomValue {
                    name: name.to_string(),
                    index,
                },
                None => ExprKind::Name(name.to_string()),
            }
        } else if let Some(v) = functions::constant(name) {
            ExprKind::Number(v)
        } else {
            ExprKind::Name(name.to_string())
        };
        // the node covers its name and any brackets after it
        let len = self.last_end - span.offset;
        Ok((Expr::new(kind, Span::new(span.offset, len)), 1))
    }

    /// Up to `max` bracketed indices.
    fn indices(&mut self, max: usize) -> Result<Vec<IndexRef>, ExprError> {
        let mut out = Vec::new();
        while self.peek()?.tok == Tok::LBracket {
            let open = self.next()?;
            if out.len() == max {
                return Err(ExprError::new(
                    open.span,
                    format!("too many indices (at most {max} here)"),
                ));
            }
            let t = self.next()?;
            let text = self.text(t.span);
            let index = match t.tok {
                Tok::Number(_) if text.bytes().all(|c| c.is_ascii_digit()) => {
                    match text.parse::<usize>() {
                        Ok(0) => {
                            return Err(ExprError::new(
                                t.span,
                                "Index between variable brackets must be positive",
                            ))
                        }
                        Ok(n) => Index::Literal(n),
                        Err(_) => return Err(ExprError::new(t.span, "index too large")),
                    }
                }
                Tok::Ident if text.len() > 2 && text.starts_with("v_") => {
                    Index::Variable(text[2..].to_string())
                }
                _ => return Err(bad_index(t.span)),
            };
            let close = self.next()?;
            if close.tok != Tok::RBracket {
                return Err(bad_index(t.span.to(close.span)).expected("']'"));
            }
            out.push(IndexRef {
                index,
                span: t.span,
            });
        }
        Ok(out)
    }

    fn call(&mut self, name: &str, name_span: Span) -> Parsed {
        let open = self.next()?;
        let kind = match functions::lookup(name) {
            Some(k) => k,
            None => return Err(unknown_function(name, name_span)),
        };
        let FunctionKind::Math(func) = kind else {
            let (args, close) = self.raw_args(open.span)?;
            let span = name_span.to(close);
            return Ok((Expr::new(word_function(kind, name, &args, span)?, span), 1));
        };
        self.enter(open.span)?;
        let mut args = Vec::new();
        let mut depth = 0;
        let close = if self.peek()?.tok == Tok::RParen {
            self.next()?
        } else {
            loop {
                let (a, d) = self.expr(1)?;
                depth = depth.max(d);
                args.push(a);
                let t = self.next()?;
                match t.tok {
                    Tok::Comma => continue,
                    Tok::RParen => break t,
                    _ => return Err(self.after_value(t, "',' or ')'")),
                }
            }
        };
        self.leave();
        let span = name_span.to(close.span);
        if args.len() != func.arity() {
            return Err(ExprError::new(
                span,
                format!(
                    "Invalid math function in variable formula: {name}() takes {} argument{}, not {}",
                    func.arity(),
                    if func.arity() == 1 { "" } else { "s" },
                    args.len()
                ),
            ));
        }
        let depth = deeper(depth, span)?;
        Ok((Expr::new(ExprKind::Math { func, args }, span), depth))
    }

    /// The comma-separated words up to the matching ')'; returns them and the
    /// span of the ')'.
    fn raw_args(&mut self, open: Span) -> Result<(Vec<RawArg<'a>>, Span), ExprError> {
        let bytes = self.src.as_bytes();
        let mut depth = 0usize;
        let mut start = self.pos;
        let mut args = Vec::new();
        let mut i = self.pos;
        loop {
            match bytes.get(i) {
                None => {
                    return Err(ExprError::new(open, "missing ')' for this '('").expected("')'"));
                }
                Some(b'(') => depth += 1,
                Some(b')') if depth == 0 => break,
                Some(b')') => depth -= 1,
                Some(b',') if depth == 0 => {
                    args.push(self.raw_arg(start, i));
                    start = i + 1;
                }
                _ => {}
            }
            i += 1;
        }
        args.push(self.raw_arg(start, i));
        if args.len() == 1 && args[0].text.is_empty() {
            args.clear();
        }
        self.pos = i + 1;
        self.peeked = None;
        Ok((args, Span::new(i, 1)))
    }

    fn raw_arg(&self, start: usize, end: usize) -> RawArg<'a> {
        let raw = &self.src[start..end];
        let lead = raw.len() - raw.trim_start().len();
        let text = raw.trim();
        RawArg {
            text,
            span: Span::new(start + lead, text.len()),
        }
    }
}

/// The depth of a node above children of depth `depth`, if allowed.
fn deeper(depth: usize, span: Span) -> Result<usize, ExprError> {
    if depth < MAX_DEPTH {
        Ok(depth + 1)
    } else {
        Err(ExprError::new(
            span,
            format!("formula too long: more than {MAX_DEPTH} nested operations"),
        )
        .hint("split it into several variables".to_string()))
    }
}

/// `c_`, `C_`, `f_`, `F_`: source, capital, ID.
fn data_prefix(name: &str) -> Option<(DataSource, bool, &str)> {
    let (head, id) = (name.get(..2)?, &name[2..]);
    match head {
        "c_" => Some((DataSource::Compute, false, id)),
        "C_" => Some((DataSource::Compute, true, id)),
        "f_" => Some((DataSource::Fix, false, id)),
        "F_" => Some((DataSource::Fix, true, id)),
        _ => None,
    }
}

fn bad_index(span: Span) -> ExprError {
    ExprError::new(span, "an index must be a positive integer or v_name")
        .hint("put a computed index in an equal-style variable and write [v_name]".to_string())
}

fn unknown_function(name: &str, span: Span) -> ExprError {
    if name.starts_with("v_") || data_prefix(name).is_some() {
        return ExprError::new(span, format!("'{name}' is a reference, not a function"))
            .hint("index it with brackets, e.g. v_a[2] or c_ID[1]".to_string());
    }
    ExprError::new(
        span,
        format!("Invalid math/group/special function '{name}()' in variable formula"),
    )
    .hint(suggestion(name, functions::function_names()))
}

/// Whether `s` is a valid ID: letters, digits and '_'.
fn is_id(s: &str) -> bool {
    !s.is_empty() && s.bytes().all(|c| c.is_ascii_alphanumeric() || c == b'_')
}

fn id_arg(arg: &RawArg<'_>, what: &str) -> Result<String, ExprError> {
    if is_id(arg.text) {
        Ok(arg.text.to_string())
    } else if arg.text.is_empty() {
        Err(ExprError::new(arg.span, format!("missing {what} ID")))
    } else {
        Err(
            ExprError::new(arg.span, format!("'{}' is not a valid {what} ID", arg.text))
                .hint("IDs consist of letters, digits and '_'".to_string()),
        )
    }
}

fn arg_count(
    name: &str,
    args: &[RawArg<'_>],
    span: Span,
    allowed: &[usize],
    form: &str,
) -> Result<(), ExprError> {
    if allowed.contains(&args.len()) {
        Ok(())
    } else {
        Err(ExprError::new(
            span,
            format!(
                "Invalid {name}() function in variable formula: {} argument(s) given",
                args.len()
            ),
        )
        .expected(format!("{name}({form})")))
    }
}

/// Builds the node of a function whose arguments are words.
fn word_function(
    kind: FunctionKind,
    name: &str,
    args: &[RawArg<'_>],
    span: Span,
) -> Result<ExprKind, ExprError> {
    Ok(match kind {
        FunctionKind::Group(func) => {
            let comp = func.takes_component();
            let (allowed, form): (&[usize], _) = if comp {
                (&[2, 3], "group,dim[,region]")
            } else {
                (&[1, 2], "group[,region]")
            };
            arg_count(name, args, span, allowed, form)?;
            let group = id_arg(&args[0], "group")?;
            let component = if comp {
                let word = &args[1];
                let choices = func.component_words();
                Some(func.parse_component(word.text).ok_or_else(|| {
                    ExprError::new(
                        word.span,
                        format!(
                            "Invalid {name}() function in variable formula: '{}'",
                            word.text
                        ),
                    )
                    .expected(format!("one of {}", choices.join(" ")))
                    .hint(suggestion(word.text, choices.iter().copied()))
                })?)
            } else {
                None
            };
            let region = args
                .get(1 + usize::from(comp))
                .map(|a| id_arg(a, "region"))
                .transpose()?;
            ExprKind::Group(GroupCall {
                func,
                group,
                component,
                region,
            })
        }
        FunctionKind::Reduce(func) => {
            arg_count(
                name,
                args,
                span,
                &[1],
                "c_ID, c_ID[N], f_ID, f_ID[N] or v_name",
            )?;
            ExprKind::Reduce {
                func,
                source: vector_source(&args[0])?,
            }
        }
        FunctionKind::Mask(func) => {
            let (n, form) = match func {
                MaskFn::Group => (1, "group"),
                MaskFn::Region => (1, "region"),
                MaskFn::GroupRegion => (2, "group,region"),
            };
            arg_count(name, args, span, &[n], form)?;
            let (group, region) = match func {
                MaskFn::Group => (Some(id_arg(&args[0], "group")?), None),
                MaskFn::Region => (None, Some(id_arg(&args[0], "region")?)),
                MaskFn::GroupRegion => (
                    Some(id_arg(&args[0], "group")?),
                    Some(id_arg(&args[1], "region")?),
                ),
            };
            ExprKind::Mask {
                func,
                group,
                region,
            }
        }
        FunctionKind::Special { arity, .. } => {
            let form = vec!["arg"; arity].join(",");
            arg_count(name, args, span, &[arity], &form)?;
            ExprKind::Special {
                name: name.to_string(),
                args: args.iter().map(|a| a.text.to_string()).collect(),
            }
        }
        FunctionKind::Math(_) => {
            return Err(ExprError::new(
                span,
                format!("{name}() takes formulas as arguments"),
            ));
        }
    })
}

/// Parses `c_ID`, `c_ID[N]`, `f_ID`, `f_ID[N]` or `v_name`.
fn vector_source(arg: &RawArg<'_>) -> Result<VectorSource, ExprError> {
    let bad = || {
        ExprError::new(
            arg.span,
            format!("'{}' is not a vector reference", arg.text),
        )
        .expected("c_ID, c_ID[N], f_ID, f_ID[N] or v_name")
    };
    let text = arg.text;
    let (kind, rest) = match text.get(..2) {
        Some("c_") => (VectorKind::Compute, &text[2..]),
        Some("f_") => (VectorKind::Fix, &text[2..]),
        Some("v_") => (VectorKind::Variable, &text[2..]),
        _ => return Err(bad()),
    };
    let (id, column) = match rest.find('[') {
        None => (rest, None),
        Some(_) if kind == VectorKind::Variable => return Err(bad()),
        Some(i) => {
            let digits = rest[i + 1..].strip_suffix(']').ok_or_else(bad)?;
            if digits.is_empty() || !digits.bytes().all(|c| c.is_ascii_digit()) {
                return Err(bad());
            }
            match digits.parse::<usize>() {
                Ok(n) if n > 0 => (&rest[..i], Some(n)),
                _ => return Err(bad()),
            }
        }
    };
    if !is_id(id) {
        return Err(bad());
    }
    Ok(VectorSource {
        kind,
        id: id.to_string(),
        column,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::expr::eval::tests::config;
    use crate::input::expr::eval::{eval_equal, NullContext};
    use crate::input::expr::functions::{binary, truth, Component, GroupFn, MathFn, ReduceFn};
    use proptest::prelude::*;

    fn err(text: &str) -> ExprError {
        parse(text).expect_err(text)
    }

    fn at(text: &str) -> (usize, usize) {
        let e = err(text);
        (e.offset, e.len)
    }

    #[test]
    fn precedence_shapes() {
        // Rendering the tree with full parentheses shows the grouping.
        fn show(e: &Expr) -> String {
            match &e.kind {
                ExprKind::Number(v) => format!("{v}"),
                ExprKind::Name(n) => n.clone(),
                ExprKind::Unary(UnaryOp::Neg, a) => format!("(-{})", show(a)),
                ExprKind::Unary(UnaryOp::Not, a) => format!("(!{})", show(a)),
                ExprKind::Binary(op, a, b) => format!("({} {} {})", show(a), op.symbol(), show(b)),
                _ => "?".into(),
            }
        }
        let cases = [
            ("2+3*4^2", "(2 + (3 * (4 ^ 2)))"),
            ("-2^2", "((-2) ^ 2)"),
            ("2^3^2", "((2 ^ 3) ^ 2)"),
            ("2^-3^2", "((2 ^ (-3)) ^ 2)"),
            ("a-b-c", "((a - b) - c)"),
            ("a/b*c%d", "(((a / b) * c) % d)"),
            ("1<2==3>=4", "((1 < 2) == (3 >= 4))"),
            ("a||b&&c|^d", "((a || (b && c)) |^ d)"),
            ("!a+b", "((!a) + b)"),
            ("--a", "(-(-a))"),
            ("2--3", "(2 - (-3))"),
            ("(1+2)*3", "((1 + 2) * 3)"),
        ];
        for (text, want) in cases {
            assert_eq!(show(&parse(text).unwrap()), want, "{text}");
        }
    }

    #[test]
    fn numbers_and_constants() {
        for (text, v) in [
            ("1", 1.0),
            ("1.5", 1.5),
            (".5", 0.5),
            ("5.", 5.0),
            ("1e-3", 1e-3),
            ("2.5E+4", 2.5e4),
            ("PI", std::f64::consts::PI),
            ("yes", 1.0),
            ("off", 0.0),
        ] {
            assert_eq!(parse(text).unwrap().kind, ExprKind::Number(v), "{text}");
        }
    }

    #[test]
    fn references() {
        let e = parse("c_T[2][v_j] + F_f1[7] + v_a[3] + x[12] + vx").unwrap();
        let mut kinds = Vec::new();
        e.walk(&mut |n| kinds.push(n.kind.clone()));
        assert!(kinds.contains(&ExprKind::Data(DataRef {
            source: DataSource::Compute,
            id: "T".into(),
            per_atom: false,
            indices: vec![
                IndexRef {
                    index: Index::Literal(2),
                    span: Span::new(4, 1)
                },
                IndexRef {
                    index: Index::Variable("j".into()),
                    span: Span::new(7, 3)
                },
            ],
        })));
        assert!(kinds
            .iter()
            .any(|k| matches!(k, ExprKind::Data(d) if d.per_atom && d.id == "f1")));
        assert!(kinds
            .iter()
            .any(|k| matches!(k, ExprKind::AtomValue { name, index } if name == "x" && index.index == Index::Literal(12))));
        assert!(kinds.contains(&ExprKind::Name("vx".into())));
        // the span of a reference covers its indices
        let e = parse("c_T[2][3]").unwrap();
        assert_eq!(e.span, Span::new(0, 9));
        let e = parse("x[ 3 ] ").unwrap();
        assert_eq!(e.span, Span::new(0, 6));
        assert_eq!(parse("v_a").unwrap().span, Span::new(0, 3));
    }

    #[test]
    fn word_functions() {
        let e = parse("xcm(all,y,box)").unwrap();
        assert_eq!(
            e.kind,
            ExprKind::Group(GroupCall {
                func: GroupFn::Xcm,
                group: "all".into(),
                component: Some(Component::Axis(1)),
                region: Some("box".into()),
            })
        );
        let e = parse("count( top )").unwrap();
        assert!(
            matches!(e.kind, ExprKind::Group(GroupCall { func: GroupFn::Count, ref group, region: None, .. }) if group == "top")
        );
        let e = parse("trap(f_ave[2])").unwrap();
        assert_eq!(
            e.kind,
            ExprKind::Reduce {
                func: ReduceFn::Trap,
                source: VectorSource {
                    kind: VectorKind::Fix,
                    id: "ave".into(),
                    column: Some(2)
                }
            }
        );
        assert!(matches!(
            parse("grmask(g,r)").unwrap().kind,
            ExprKind::Mask { .. }
        ));
        assert!(
            matches!(parse("is_timeout()").unwrap().kind, ExprKind::Special { ref args, .. } if args.is_empty())
        );
        let e = parse("is_os(^(Linux|Darwin))").unwrap();
        assert!(
            matches!(e.kind, ExprKind::Special { ref args, .. } if args == &["^(Linux|Darwin)"])
        );
        assert!(matches!(
            parse("atan2(1,2)").unwrap().kind,
            ExprKind::Math {
                func: MathFn::Atan2,
                ..
            }
        ));
        // "ke" is a thermo keyword bare and a group function with '('
        assert_eq!(parse("ke").unwrap().kind, ExprKind::Name("ke".into()));
        assert!(matches!(parse("ke(all)").unwrap().kind, ExprKind::Group(_)));
    }

    #[test]
    fn error_offsets() {
        assert_eq!(at("1 +"), (3, 0)); // end of the formula
        assert_eq!(at("2 x"), (2, 1));
        assert_eq!(at("(1+2"), (4, 0));
        assert_eq!(at("1+2)"), (3, 1));
        assert_eq!(at("1 = 2"), (2, 1));
        assert_eq!(at("1 ** 2"), (2, 2));
        assert_eq!(at("1.2.3"), (0, 5));
        assert_eq!(at("1e+"), (0, 3));
        assert_eq!(at("sqr(2)"), (0, 3));
        assert_eq!(at("sqrt(1,2)"), (0, 9));
        assert_eq!(at("x[1+2]"), (2, 2));
        assert_eq!(at("x[0]"), (2, 1));
        assert_eq!(at("xcm(all,q)"), (8, 1));
        assert_eq!(at("count(all"), (5, 1));
        assert_eq!(at("+1"), (0, 1));
        assert_eq!(at("()"), (0, 2));
        assert_eq!(at("  "), (0, 2));
        assert_eq!(at("1 $x"), (2, 1));
        assert_eq!(at("1 é"), (2, 2));
        assert_eq!(at("C_pe"), (0, 4));
        assert_eq!(at("c_T[1][2][3]"), (9, 1));
        assert_eq!(at("sum(x)"), (4, 1));
        assert_eq!(at("bound(all,xmid)"), (10, 4));
    }

    #[test]
    fn error_messages_help() {
        let e = err("sqr(2)");
        assert_eq!(e.hint.as_deref(), Some("did you mean 'sqrt'?"));
        let e = err("bound(all,xmn)");
        assert_eq!(e.hint.as_deref(), Some("did you mean 'xmin'?"));
        assert!(err("2 x").hint.unwrap().contains("2*x"));
        assert!(err("sqrt(1,2)").message.contains("takes 1 argument, not 2"));
        assert!(err("1/x[0]").message.contains("must be positive"));
    }

    #[test]
    fn nesting_is_bounded() {
        let deep = format!("{}1{}", "(".repeat(10_000), ")".repeat(10_000));
        assert!(err(&deep).message.contains("nested too deeply"));
        let minus = format!("{}1", "-".repeat(10_000));
        assert!(err(&minus).message.contains("nested too deeply"));
        let long = vec!["1"; 10_000].join("+");
        assert!(err(&long).message.contains("too long"));
        // within the limits everything parses
        let ok = vec!["1"; MAX_DEPTH].join("+");
        assert!(parse(&ok).is_ok());
    }

    /// LAMMPS's own evaluation scheme (variable.cpp `evaluate`): an operand
    /// stack and an operator stack, popping while the stacked operator's
    /// precedence is >= the incoming one; unary operators precedence 8;
    /// parentheses evaluated recursively. Used as an independent oracle for
    /// the recursive-descent parser.
    fn stack_eval(tokens: &[String]) -> Result<f64, String> {
        const UNEG: &str = "u-";
        fn prec(op: &str) -> u8 {
            match op {
                "u-" | "!" => 8,
                "^" => 7,
                "*" | "/" | "%" => 6,
                "+" | "-" => 5,
                "<" | "<=" | ">" | ">=" => 4,
                "==" | "!=" => 3,
                "&&" => 2,
                _ => 1,
            }
        }
        fn bin(op: &str) -> BinOp {
            use BinOp::*;
            match op {
                "^" => Pow,
                "*" => Mul,
                "/" => Div,
                "%" => Mod,
                "+" => Add,
                "-" => Sub,
                "<" => Lt,
                "<=" => Le,
                ">" => Gt,
                ">=" => Ge,
                "==" => Eq,
                "!=" => Ne,
                "&&" => And,
                "||" => Or,
                _ => Xor,
            }
        }
        fn apply(op: &str, args: &mut Vec<f64>) -> Result<(), String> {
            let b = args.pop().ok_or("stack")?;
            let v = match op {
                "u-" => -b,
                "!" => truth(b == 0.0),
                _ => binary(bin(op), args.pop().ok_or("stack")?, b)?,
            };
            args.push(v);
            Ok(())
        }
        let mut args = Vec::new();
        let mut ops: Vec<&str> = Vec::new();
        let mut expect_arg = true;
        let mut i = 0;
        while i < tokens.len() {
            let t = tokens[i].as_str();
            if t == "(" {
                let mut depth = 0;
                let mut j = i;
                loop {
                    match tokens[j].as_str() {
                        "(" => depth += 1,
                        ")" if depth == 1 => break,
                        ")" => depth -= 1,
                        _ => {}
                    }
                    j += 1;
                }
                args.push(stack_eval(&tokens[i + 1..j])?);
                i = j + 1;
                expect_arg = false;
                continue;
            }
            if let Ok(v) = t.parse::<f64>() {
                args.push(v);
                expect_arg = false;
            } else if expect_arg && (t == "-" || t == "!") {
                ops.push(if t == "-" { UNEG } else { "!" });
            } else {
                while let Some(&top) = ops.last() {
                    if prec(top) < prec(t) {
                        break;
                    }
                    ops.pop();
                    apply(top, &mut args)?;
                }
                ops.push(t);
                expect_arg = true;
            }
            i += 1;
        }
        while let Some(top) = ops.pop() {
            apply(top, &mut args)?;
        }
        args.pop().ok_or_else(|| "empty".to_string())
    }

    /// Random well-formed token lists: term (op term)*, where a term is
    /// unary operators then a number or a parenthesised list.
    fn token_expr(depth: u32) -> BoxedStrategy<Vec<String>> {
        let number = prop_oneof![
            (0u8..6).prop_map(|n| n.to_string()),
            Just("0.5".to_string()),
            Just("2.5".to_string()),
            Just("1e1".to_string()),
        ];
        let atom = if depth == 0 {
            number.prop_map(|n| vec![n]).boxed()
        } else {
            prop_oneof![
                3 => number.prop_map(|n| vec![n]),
                1 => token_expr(depth - 1).prop_map(|mut v| {
                    v.insert(0, "(".into());
                    v.push(")".into());
                    v
                }),
            ]
            .boxed()
        };
        let unary = prop::collection::vec(prop_oneof![Just("-"), Just("!")], 0..3);
        let term = (unary, atom)
            .prop_map(|(u, a)| u.into_iter().map(String::from).chain(a).collect::<Vec<_>>());
        let ops = [
            "^", "*", "/", "%", "+", "-", "<", "<=", ">", ">=", "==", "!=", "&&", "||", "|^",
        ];
        let op = prop::sample::select(ops.to_vec()).prop_map(String::from);
        (term.clone(), prop::collection::vec((op, term), 0..5))
            .prop_map(|(first, rest)| {
                let mut v = first;
                for (o, t) in rest {
                    v.push(o);
                    v.extend(t);
                }
                v
            })
            .boxed()
    }

    proptest! {
        #![proptest_config(config())]

        #[test]
        fn parser_agrees_with_lammps_stack_evaluation(tokens in token_expr(3), spaced in any::<bool>()) {
            let text = tokens.join(if spaced { " " } else { "" });
            let ours = eval_equal(&parse(&text).map_err(|e| TestCaseError::fail(format!("{text}: {e}")))?, &mut NullContext::default());
            let theirs = stack_eval(&tokens);
            match (ours, theirs) {
                (Ok(a), Ok(b)) => prop_assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "{text}: {a} vs {b}"),
                (Err(_), Err(_)) => {}
                (a, b) => prop_assert!(false, "{text}: {a:?} vs {b:?}"),
            }
        }

    }
}
