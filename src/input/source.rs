//! Script text with its origin: every byte of a command knows the file, line
//! and column it came from, so that a diagnostic can point at it even after
//! variable substitution, `if` nesting or `&` continuation.

use std::sync::Arc;

/// One input file (or standard input, or a command-line string) kept whole so
/// that diagnostics can quote the offending line.
#[derive(Debug)]
pub struct SourceFile {
    /// Name shown in diagnostics (the path as the user gave it).
    pub name: String,
    /// The physical lines, without their line terminators.
    pub lines: Vec<String>,
}

impl SourceFile {
    /// Splits `text` into physical lines.
    pub fn new(name: impl Into<String>, text: &str) -> Arc<Self> {
        let lines = text
            .split('\n')
            .map(|l| l.strip_suffix('\r').unwrap_or(l).to_string())
            .collect::<Vec<_>>();
        Arc::new(Self {
            name: name.into(),
            lines,
        })
    }

    /// The physical line with 1-based number `line`, or "" past the end.
    pub fn line(&self, line: u32) -> &str {
        self.lines
            .get(line.saturating_sub(1) as usize)
            .map_or("", String::as_str)
    }
}

/// A 1-based line and 1-based byte column inside a [`SourceFile`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pos {
    /// Line number, from 1.
    pub line: u32,
    /// Byte column, from 1.
    pub col: u32,
}

/// A string whose every byte carries its [`Pos`] in one source file.
#[derive(Debug, Clone)]
pub struct SrcText {
    /// The text itself.
    pub text: String,
    /// `pos[i]` is where byte `i` of `text` came from; `pos.len() == text.len()`.
    pub pos: Vec<Pos>,
    /// The file the positions refer to.
    pub file: Arc<SourceFile>,
}

impl SrcText {
    /// An empty text anchored in `file`.
    pub fn empty(file: Arc<SourceFile>) -> Self {
        Self {
            text: String::new(),
            pos: Vec::new(),
            file,
        }
    }

    /// Appends `s`, every byte of which is attributed to `at`.
    pub fn push_str_at(&mut self, s: &str, at: Pos) {
        self.text.push_str(s);
        self.pos.extend(std::iter::repeat_n(at, s.len()));
    }

    /// Appends bytes `range` of `other` (which must share the same file).
    pub fn push_slice(&mut self, other: &SrcText, range: std::ops::Range<usize>) {
        self.text.push_str(&other.text[range.clone()]);
        self.pos.extend_from_slice(&other.pos[range]);
    }

    /// The sub-text of bytes `range`.
    pub fn slice(&self, range: std::ops::Range<usize>) -> SrcText {
        SrcText {
            text: self.text[range.clone()].to_string(),
            pos: self.pos[range].to_vec(),
            file: self.file.clone(),
        }
    }

    /// Where byte `offset` came from (the last byte's position past the end,
    /// or line 1 column 1 for an empty text).
    pub fn pos_at(&self, offset: usize) -> Pos {
        self.pos
            .get(offset)
            .or(self.pos.last())
            .copied()
            .unwrap_or(Pos { line: 1, col: 1 })
    }

    /// The location of bytes `range`, for a diagnostic caret.
    pub fn location(&self, range: std::ops::Range<usize>) -> Location {
        let start = self.pos_at(range.start);
        // The caret spans the bytes of the range that sit on the start line,
        // consecutive in the original (substituted text collapses to its `$`).
        let mut width = 1u32;
        let mut prev = start;
        for p in self.pos.iter().take(range.end).skip(range.start + 1) {
            if p.line != start.line {
                break;
            }
            if p.col > prev.col {
                width = p.col - start.col + 1;
            }
            prev = *p;
        }
        Location {
            file: self.file.clone(),
            pos: start,
            width,
        }
    }

    /// The location of the whole text.
    pub fn whole_location(&self) -> Location {
        self.location(0..self.text.len().max(1))
    }
}

/// A place in a source file for a diagnostic: file, position and caret width.
#[derive(Debug, Clone)]
pub struct Location {
    /// The file.
    pub file: Arc<SourceFile>,
    /// Line and column of the first byte.
    pub pos: Pos,
    /// Caret width in bytes (at least 1).
    pub width: u32,
}

impl Location {
    /// `file:line:col`.
    pub fn short(&self) -> String {
        format!("{}:{}:{}", self.file.name, self.pos.line, self.pos.col)
    }
}

/// Characters that look like ASCII but are not, and what LAMMPS-style
/// scripts mean by them (text pasted from a PDF or a web page).
const LOOK_ALIKES: &[(char, char)] = &[
    ('\u{00a0}', ' '),
    ('\u{2002}', ' '),
    ('\u{2003}', ' '),
    ('\u{2009}', ' '),
    ('\u{200b}', ' '),
    ('\u{2018}', '\''),
    ('\u{2019}', '\''),
    ('\u{201c}', '"'),
    ('\u{201d}', '"'),
    ('\u{2013}', '-'),
    ('\u{2014}', '-'),
    ('\u{2212}', '-'),
];

/// Script bytes as text: a UTF-8 byte-order mark is dropped and look-alike
/// characters are replaced by their ASCII meaning (one warning per line
/// affected). Bytes that are not UTF-8 are an error naming their line.
pub fn decode_script(bytes: &[u8]) -> std::result::Result<(String, Vec<String>), String> {
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let good = &bytes[..e.valid_up_to()];
        let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
        let col = good.len() - good.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1) + 1;
        format!("line {line}, column {col}: the file is not UTF-8 text (save it as ASCII or UTF-8)")
    })?;
    let mut warnings = Vec::new();
    let mut out = String::with_capacity(text.len());
    for (number, line) in text.split('\n').enumerate() {
        if number > 0 {
            out.push('\n');
        }
        let mut replaced = false;
        for c in line.chars() {
            match LOOK_ALIKES.iter().find(|(from, _)| *from == c) {
                Some((_, to)) => {
                    out.push(*to);
                    replaced = true;
                }
                None => out.push(c),
            }
        }
        if replaced {
            warnings.push(format!(
                "line {}: replaced non-ASCII look-alike characters (typographic quotes, dashes or spaces) by their ASCII meaning",
                number + 1
            ));
        }
    }
    Ok((out, warnings))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decoding_scripts() {
        let (text, warnings) =
            decode_script(b"\xef\xbb\xbfprint \xe2\x80\x9chi\xe2\x80\x9d\nx").unwrap();
        assert_eq!(text, "print \"hi\"\nx");
        assert_eq!(warnings.len(), 1);
        let err = decode_script(b"a\nprint \"caf\xe9\"").unwrap_err();
        assert!(err.starts_with("line 2, column 11"), "{err}");
    }
}
