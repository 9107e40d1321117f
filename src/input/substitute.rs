//! `$x`, `${name}`, `$(expression)` and `$(expression:%fmt)` substitution
//! (LAMMPS parsing rule 3). Substituted text is not scanned again.

use super::diagnostics::Result;
use super::lexer::{Segment, VarRef};
use super::source::{Location, SrcText};

/// What substitution needs from the interpreter.
pub trait Resolver {
    /// The text of variable `name` (`$x`, `${name}`); `at` is the reference.
    fn variable_text(&mut self, name: &str, at: Location) -> Result<String>;
    /// The formatted value of an immediate expression; `expr` is located so
    /// that errors can point inside it; `format` defaults to "%.20g".
    fn immediate_text(&mut self, expr: &SrcText, format: Option<&str>) -> Result<String>;
}

/// Splits `expr:%fmt` into the expression and its format (the last ':' that
/// is followed by '%').
pub fn split_format(text: &str) -> (&str, Option<&str>) {
    match text.rfind(':') {
        Some(i) if text[i + 1..].trim_start().starts_with('%') => {
            (&text[..i], Some(text[i + 1..].trim()))
        }
        _ => (text, None),
    }
}

/// Replaces every reference in `segments` of `src`; returns the new text and
/// whether anything changed.
pub fn substitute(
    src: &SrcText,
    segments: &[Segment],
    resolver: &mut dyn Resolver,
) -> Result<(SrcText, bool)> {
    let mut out = SrcText::empty(src.file.clone());
    let mut changed = false;
    for seg in segments {
        match seg {
            Segment::Verbatim(range) => out.push_slice(src, range.clone()),
            Segment::Ref(var, range) => {
                changed = true;
                let at = src.pos_at(range.start);
                let text = match var {
                    VarRef::Named(name) => {
                        resolver.variable_text(name, src.location(range.clone()))?
                    }
                    VarRef::Immediate(body) if body.trim().is_empty() => {
                        return Err(crate::input::diagnostics::Diagnostic::at(
                            src.location(range.clone()),
                            "empty $() expression",
                        )
                        .expected("a formula inside $(...)"))
                    }
                    VarRef::Immediate(body) => {
                        let (expr, format) = split_format(body);
                        let start = range.start + 2;
                        let located = src.slice(start..start + expr.len());
                        resolver.immediate_text(&located, format)?
                    }
                };
                out.push_str_at(&text, at);
            }
        }
    }
    Ok((out, changed))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::diagnostics::Diagnostic;
    use crate::input::lexer::segments;
    use crate::input::source::{Pos, SourceFile};

    struct Fixed;
    impl Resolver for Fixed {
        fn variable_text(&mut self, name: &str, at: Location) -> Result<String> {
            match name {
                "x" => Ok("1 2".into()),
                "name" => Ok("$x".into()),
                _ => Err(Diagnostic::at(at, "undefined")),
            }
        }
        fn immediate_text(&mut self, expr: &SrcText, format: Option<&str>) -> Result<String> {
            Ok(format!("[{}|{}]", expr.text, format.unwrap_or("-")))
        }
    }

    fn line(text: &str) -> SrcText {
        let mut s = SrcText::empty(SourceFile::new("t", text));
        for (i, _) in text.char_indices() {
            s.push_str_at(
                &text[i..i + 1],
                Pos {
                    line: 1,
                    col: i as u32 + 1,
                },
            );
        }
        s
    }

    #[test]
    fn substitutes_once_outside_quotes() {
        let src = line("a $x ${name} '$x' $(2*3:%5.2f) $(1?2:3)");
        let segs = segments(&src).unwrap();
        let (out, changed) = substitute(&src, &segs, &mut Fixed).unwrap();
        assert!(changed);
        assert_eq!(out.text, "a 1 2 $x '$x' [2*3|%5.2f] [1?2:3|-]");
    }

    #[test]
    fn error_points_at_the_reference() {
        let src = line("print ${nope}");
        let segs = segments(&src).unwrap();
        let e = substitute(&src, &segs, &mut Fixed).unwrap_err();
        let loc = e.location.unwrap();
        assert_eq!((loc.pos.col, loc.width), (7, 7));
    }
}
