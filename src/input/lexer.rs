//! The two lexical passes over a logical line, driven by `grammar/lammps.pest`.

use super::diagnostics::{Diagnostic, Result};
use super::source::SrcText;
use pest::Parser;

/// The generated parser and its `Rule` enum (undocumented generated code).
mod grammar {
    #![allow(missing_docs)]
    #[derive(pest_derive::Parser)]
    #[grammar = "../grammar/lammps.pest"]
    pub struct LineGrammar;
}
use grammar::{LineGrammar, Rule};

/// A `$` reference found outside quotes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum VarRef {
    /// `$x` or `${name}`.
    Named(String),
    /// `$(expression)` or `$(expression:%fmt)`.
    Immediate(String),
}

/// One segment of a logical line (pass 1).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// Text copied as it is (blanks, bare text, quoted strings with quotes).
    Verbatim(std::ops::Range<usize>),
    /// A variable reference occupying `range`.
    Ref(VarRef, std::ops::Range<usize>),
}

fn parse_error(src: &SrcText, offset: usize, message: &str) -> Diagnostic {
    Diagnostic::at(src.location(offset..offset + 1), message)
}

/// Pass 1: the segments of `src` up to (excluding) any comment, with `$`
/// references only outside quotes.
pub fn segments(src: &SrcText) -> Result<Vec<Segment>> {
    segments_by(src, Rule::line)
}

/// The segments of a quoted argument that a command substitutes itself
/// (`print`, `if`): quotes and `#` are plain text there.
pub fn free_segments(src: &SrcText) -> Result<Vec<Segment>> {
    segments_by(src, Rule::free)
}

fn segments_by(src: &SrcText, rule: Rule) -> Result<Vec<Segment>> {
    let pairs = LineGrammar::parse(rule, &src.text)
        .map_err(|e| {
            let offset = match e.location {
                pest::error::InputLocation::Pos(p) => p,
                pest::error::InputLocation::Span((s, _)) => s,
            };
            parse_error(src, offset, "cannot read this line")
        })?
        .next()
        .map(|p| p.into_inner())
        .into_iter()
        .flatten();
    let mut out = Vec::new();
    for pair in pairs {
        let span = pair.as_span();
        let range = span.start()..span.end();
        let inner_text = || {
            pair.clone()
                .into_inner()
                .next()
                .map_or("", |p| p.as_str())
                .to_string()
        };
        match pair.as_rule() {
            Rule::braced_ref => out.push(Segment::Ref(VarRef::Named(inner_text()), range)),
            Rule::single_ref => out.push(Segment::Ref(VarRef::Named(inner_text()), range)),
            Rule::immediate_ref => out.push(Segment::Ref(VarRef::Immediate(inner_text()), range)),
            Rule::comment | Rule::EOI => {}
            Rule::unterminated if mid_word(&src.text, range.start) => {
                // LAMMPS: a quote inside a word (it's) only shields the rest
                // of the line from comments and substitution.
                out.push(Segment::Verbatim(range))
            }
            Rule::unterminated => {
                return Err(parse_error(src, range.start, "unterminated quote").hint(
                    "close the quote on the same line, continue the line with '&', or use \"\"\" for text over several lines",
                ))
            }
            Rule::bad_dollar => {
                let rest = &src.text[range.start..];
                let message = if rest.starts_with("${") {
                    "unterminated ${...} variable reference"
                } else if rest.starts_with("$(") {
                    "unterminated $(...) immediate expression"
                } else {
                    "'$' not followed by a variable name"
                };
                return Err(parse_error(src, range.start, message)
                    .expected("$x, ${name} or $(expression)")
                    .hint("put the '$' inside quotes if it is meant literally"));
            }
            _ => out.push(Segment::Verbatim(range)),
        }
    }
    Ok(out)
}

/// Whether byte `at` of `text` follows a non-blank character.
fn mid_word(text: &str, at: usize) -> bool {
    text[..at]
        .chars()
        .next_back()
        .is_some_and(|c| !c.is_whitespace())
}

/// A word of a command: its text (quotes removed) with origins.
#[derive(Debug, Clone)]
pub struct Word {
    /// The text with origins.
    pub src: SrcText,
    /// Whether the word was quoted (quoted words are not substituted again by
    /// the reader, but commands such as `print` and `if` substitute them).
    pub quoted: bool,
}

impl Word {
    /// The word's text.
    pub fn text(&self) -> &str {
        &self.src.text
    }
}

/// Pass 2: split a (substituted, comment-free) line into words.
pub fn words(src: &SrcText) -> Result<Vec<Word>> {
    let pairs = LineGrammar::parse(Rule::words, &src.text).map_err(|e| {
        let offset = match e.location {
            pest::error::InputLocation::Pos(p) => p,
            pest::error::InputLocation::Span((s, _)) => s,
        };
        parse_error(src, offset, "cannot split this line into words")
    })?;
    let mut out = Vec::new();
    for pair in pairs.flatten() {
        let span = pair.as_span();
        match pair.as_rule() {
            Rule::bare => out.push(Word {
                src: src.slice(span.start()..span.end()),
                quoted: false,
            }),
            Rule::triple_body | Rule::double_body | Rule::single_body => out.push(Word {
                src: src.slice(span.start()..span.end()),
                quoted: true,
            }),
            Rule::bad_quote => return Err(bad_quote(src, span.start())),
            _ => {}
        }
    }
    Ok(out)
}

fn bad_quote(src: &SrcText, start: usize) -> Diagnostic {
    let rest = &src.text[start..];
    let (quote, body_start) = if rest.starts_with("\"\"\"") {
        ("\"\"\"", 3)
    } else {
        (&rest[..1], 1)
    };
    match rest[body_start..].find(quote) {
        Some(close) => {
            let after = start + body_start + close + quote.len();
            parse_error(src, after, "closing quote not followed by white space")
                .expected("a space or the end of the line after the closing quote")
                .hint(
                    "separate the next word with a space, or put the whole text inside the quotes",
                )
        }
        None => parse_error(src, start, "unterminated quote")
            .hint("close the quote, or continue the line with '&'"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::source::{Pos, SourceFile};

    fn src(text: &str) -> SrcText {
        let file = SourceFile::new("t.in", text);
        let mut s = SrcText::empty(file);
        for (i, b) in text.char_indices() {
            s.push_str_at(
                &text[i..i + b.len_utf8()],
                Pos {
                    line: 1,
                    col: i as u32 + 1,
                },
            );
        }
        s
    }

    fn texts(line: &str) -> Vec<String> {
        words(&src(line))
            .unwrap()
            .iter()
            .map(|w| w.text().to_string())
            .collect()
    }

    #[test]
    fn splits_words_and_quotes() {
        assert_eq!(
            texts("  print  'a b'  \"c  d\" e"),
            ["print", "a b", "c  d", "e"]
        );
        assert_eq!(texts("print \"\"\"x\ny\"\"\""), ["print", "x\ny"]);
        assert_eq!(texts("a\"b c\""), ["a\"b", "c\""]);
        assert!(texts("").is_empty());
    }

    #[test]
    fn quote_followed_by_text_is_an_error() {
        let e = words(&src("print \"a\"b")).unwrap_err();
        assert!(e.message.contains("not followed by white space"));
        assert_eq!(e.location.unwrap().pos.col, 10);
    }

    #[test]
    fn segments_skip_quotes_and_comments() {
        let s = segments(&src("print \"$x # no\" $y ${long} $(1+(2*3):%g) # $z")).unwrap();
        let refs: Vec<_> = s
            .iter()
            .filter_map(|seg| match seg {
                Segment::Ref(r, _) => Some(r.clone()),
                _ => None,
            })
            .collect();
        assert_eq!(
            refs,
            [
                VarRef::Named("y".into()),
                VarRef::Named("long".into()),
                VarRef::Immediate("1+(2*3):%g".into())
            ]
        );
    }

    #[test]
    fn unterminated_things() {
        assert!(segments(&src("print \"abc"))
            .unwrap_err()
            .message
            .contains("unterminated quote"));
        assert!(segments(&src("print ${abc"))
            .unwrap_err()
            .message
            .contains("${...}"));
        assert!(segments(&src("print $(1+(2)"))
            .unwrap_err()
            .message
            .contains("$(...)"));
    }
}
