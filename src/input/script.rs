//! The stack of input files being read: `include` pushes, the end of a file
//! pops, `jump` rewinds or replaces, and a pending label search skips lines.

use super::diagnostics::ChainFrame;
use super::reader::Reader;
use super::source::{Location, SourceFile};
use std::sync::Arc;

/// One file being read, and how it was reached.
#[derive(Debug, Clone)]
pub struct Frame {
    /// The cursor.
    pub reader: Reader,
    /// How this file was reached, innermost first (for diagnostics).
    pub chain: Vec<ChainFrame>,
}

/// A pending `jump FILE LABEL`.
#[derive(Debug, Clone)]
pub struct LabelSearch {
    /// The label looked for.
    pub label: String,
    /// Where the jump names it.
    pub at: Location,
    /// Depth of the file searched (frames.len() when the jump ran): the
    /// search fails when that file ends, it never continues in a parent.
    pub depth: usize,
}

/// The interpreter's reading state.
#[derive(Debug, Default)]
pub struct Script {
    /// Open files, the innermost last.
    pub frames: Vec<Frame>,
    /// A `jump FILE label` looking for `label`.
    pub label_search: Option<LabelSearch>,
    /// Set by an exhausted `next`: the next `jump` is skipped.
    pub jump_skip: bool,
}

impl Script {
    /// Starts reading `file` on top of the stack, reached as `chain` says.
    pub fn push(&mut self, file: Arc<SourceFile>, chain: Vec<ChainFrame>) {
        self.frames.push(Frame {
            reader: Reader::new(file),
            chain,
        });
    }

    /// The chain of the innermost file.
    pub fn chain(&self) -> Vec<ChainFrame> {
        self.frames
            .last()
            .map(|f| f.chain.clone())
            .unwrap_or_default()
    }

    /// The file being read, if any.
    pub fn current_file(&self) -> Option<Arc<SourceFile>> {
        self.frames.last().map(|f| f.reader.file.clone())
    }

    /// Forgets every open file (quit, or an error).
    pub fn clear(&mut self) {
        self.frames.clear();
        self.label_search = None;
        self.jump_skip = false;
    }
}
