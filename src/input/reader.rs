//! Physical lines to logical lines: `&` continuation and """triple quotes"""
//! spanning lines (LAMMPS parsing rules 1 and 6).

use super::source::{Pos, SourceFile, SrcText};
use std::sync::Arc;

/// A cursor over one source file.
#[derive(Debug, Clone)]
pub struct Reader {
    /// The file being read.
    pub file: Arc<SourceFile>,
    /// Index (0-based) of the next physical line to read.
    pub next_line: usize,
}

impl Reader {
    /// A reader at the start of `file`.
    pub fn new(file: Arc<SourceFile>) -> Self {
        Self { file, next_line: 0 }
    }

    /// Back to the first line (for `jump SELF`).
    pub fn rewind(&mut self) {
        self.next_line = 0;
    }

    /// The next logical line, or `None` at the end of the file. The returned
    /// flag tells whether a """ was left open at the end of the file.
    pub fn next_logical(&mut self) -> Option<(SrcText, bool)> {
        let file = self.file.clone();
        if self.next_line >= file.lines.len() {
            return None;
        }
        // A file ending in '\n' has an empty last "line": do not report it.
        if self.next_line + 1 == file.lines.len() && file.lines[self.next_line].is_empty() {
            self.next_line += 1;
            return None;
        }
        let mut out = SrcText::empty(file.clone());
        let mut open_triple = false;
        while self.next_line < file.lines.len() {
            let number = self.next_line as u32 + 1;
            let raw = &file.lines[self.next_line];
            self.next_line += 1;
            let mut end = raw.len();
            open_triple ^= raw.matches("\"\"\"").count() % 2 == 1;
            let trimmed = raw.trim_end();
            let continued = !open_triple && trimmed.ends_with('&');
            if continued {
                end = trimmed.len() - 1;
            }
            for (i, ch) in raw[..end].char_indices() {
                let pos = Pos {
                    line: number,
                    col: i as u32 + 1,
                };
                out.push_str_at(&raw[i..i + ch.len_utf8()], pos);
            }
            if open_triple {
                let pos = Pos {
                    line: number,
                    col: end as u32 + 1,
                };
                out.push_str_at("\n", pos);
                continue;
            }
            if !continued {
                break;
            }
        }
        Some((out, open_triple))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(text: &str) -> Vec<String> {
        let mut r = Reader::new(SourceFile::new("t", text));
        std::iter::from_fn(|| r.next_logical().map(|(s, _)| s.text)).collect()
    }

    #[test]
    fn continuation_and_triple_quotes() {
        assert_eq!(all("a b &\n  c\nd\n"), ["a b   c", "d"]);
        assert_eq!(
            all("print \"\"\"\nx & y\n\"\"\"\nnext"),
            ["print \"\"\"\nx & y\n\"\"\"", "next"]
        );
        assert_eq!(all("a & # comment\nb"), ["a & # comment", "b"]);
        assert_eq!(all("x &\n"), ["x "]);
    }

    #[test]
    fn positions_follow_physical_lines() {
        let mut r = Reader::new(SourceFile::new("t", "ab &\n  cd\n"));
        let (s, _) = r.next_logical().unwrap();
        let c = s.text.find('c').unwrap();
        assert_eq!(s.pos[c], Pos { line: 2, col: 3 });
    }
}
