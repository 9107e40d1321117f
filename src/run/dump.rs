//! The dump hook (LAMMPS `dump.h`): a dump writes snapshots of the atoms
//! of a group to a file on the steps its [`Schedule`] says, at the set-up
//! of a run and after steps, called by the run monitor
//! ([`crate::run::monitor`]) so that per-atom `c_`, `v_` and `f_` values
//! are evaluated through an [`Evaluator`].
//!
//! Every style builds its frame the same way: the local atoms of the
//! group give [`Columns`], and [`assemble`] turns the columns of every
//! rank into one frame on the writing rank, sorted by tag when asked.
//! That function is the one place where a parallel run gathers to rank 0.

use super::monitor::Evaluator;
use super::ArgError;
use crate::comm::Comm;

/// When a dump writes (LAMMPS `dump ... N`, `dump_modify every`/`first`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Schedule {
    /// Write on steps that are multiples of this (>= 1).
    pub every: u64,
    /// `dump_modify first yes`: also write at the set-up of the first run
    /// after the dump was defined, whatever its step.
    pub first: bool,
    /// The step of the last snapshot written.
    pub last: Option<u64>,
}

impl Schedule {
    /// Every `every` steps, `first no`.
    pub fn every(every: u64) -> Self {
        Schedule {
            every: every.max(1),
            first: false,
            last: None,
        }
    }

    /// Whether a snapshot is due at `step`; `setup` at the set-up of a run.
    /// A step is never written twice (a run that starts where the last one
    /// ended does not repeat its last snapshot), as in LAMMPS.
    pub fn due(&self, step: u64, setup: bool) -> bool {
        if self.last == Some(step) {
            return false;
        }
        step.is_multiple_of(self.every) || (setup && self.first && self.last.is_none())
    }
}

/// Settings every dump style has (LAMMPS `dump_modify` keywords that are
/// not specific to a style).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DumpSettings {
    /// Dump ID.
    pub id: String,
    /// The file written.
    pub file: String,
    /// When to write.
    pub schedule: Schedule,
    /// `sort id`: atoms in the order of their tags; `sort off`: in the
    /// order of the local storage (the default of text dumps in LAMMPS).
    pub sort: bool,
}

impl DumpSettings {
    /// Dump `id` writing `file` every `every` steps, `first no`.
    pub fn new(id: &str, file: &str, every: u64, sort: bool) -> Self {
        DumpSettings {
            id: id.to_string(),
            file: file.to_string(),
            schedule: Schedule::every(every),
            sort,
        }
    }
}

/// A dump.
pub trait Dump: Send {
    /// Style name as typed in scripts.
    fn style(&self) -> &'static str;

    /// Common settings.
    fn settings(&self) -> &DumpSettings;

    /// Common settings, to change (`dump_modify`).
    fn settings_mut(&mut self) -> &mut DumpSettings;

    /// Dump ID.
    fn id(&self) -> &str {
        &self.settings().id
    }

    /// The file written.
    fn file(&self) -> &str {
        &self.settings().file
    }

    /// The `dump_modify` keywords of this style (for diagnostics).
    fn keywords(&self) -> &'static [&'static str];

    /// A `dump_modify` keyword of this style: `words[0]` is the keyword,
    /// the rest the words after it. `Ok(Some(n))`: `n` words consumed;
    /// `Ok(None)`: not a keyword of this style. Error indices count from
    /// `words[0]`.
    fn modify(&mut self, _words: &[&str]) -> Result<Option<usize>, ArgError> {
        Ok(None)
    }

    /// Writes one snapshot of the current state. Every rank calls it (the
    /// frame is assembled from all ranks); the writing rank writes.
    fn write(&mut self, ev: &mut dyn Evaluator) -> Result<(), String>;

    /// Whether it writes forces `f` (conservative default: yes; the
    /// computes and variables it writes are asked as such).
    fn reads_forces(&self) -> bool {
        true
    }
}

/// The part of a dump a style implements; [`Styled`] adds the common
/// settings and makes it a [`Dump`].
pub trait DumpStyle: Send {
    /// Style name as typed in scripts.
    const NAME: &'static str;

    /// The style's own `dump_modify` keywords.
    const KEYWORDS: &'static [&'static str];

    /// A `dump_modify` keyword of this style, as [`Dump::modify`].
    fn modify(&mut self, words: &[&str]) -> Result<Option<usize>, ArgError>;

    /// Writes one snapshot, as [`Dump::write`].
    fn write(&mut self, settings: &DumpSettings, ev: &mut dyn Evaluator) -> Result<(), String>;

    /// Whether it writes forces, as [`Dump::reads_forces`].
    fn reads_forces(&self) -> bool;
}

/// A dump style with the common settings.
pub struct Styled<S> {
    /// ID, file, schedule, sort.
    pub settings: DumpSettings,
    /// The style.
    pub style: S,
}

impl<S: DumpStyle> Dump for Styled<S> {
    fn style(&self) -> &'static str {
        S::NAME
    }

    fn settings(&self) -> &DumpSettings {
        &self.settings
    }

    fn settings_mut(&mut self) -> &mut DumpSettings {
        &mut self.settings
    }

    fn keywords(&self) -> &'static [&'static str] {
        S::KEYWORDS
    }

    fn modify(&mut self, words: &[&str]) -> Result<Option<usize>, ArgError> {
        self.style.modify(words)
    }

    fn write(&mut self, ev: &mut dyn Evaluator) -> Result<(), String> {
        self.style.write(&self.settings, ev)
    }

    fn reads_forces(&self) -> bool {
        self.style.reads_forces()
    }
}

/// Word `k` of a `dump_modify` keyword's words as yes/no.
pub fn yes_no(words: &[&str], k: usize) -> Result<bool, ArgError> {
    match words.get(k).copied() {
        Some("yes") => Ok(true),
        Some("no") => Ok(false),
        _ => Err(ArgError::new(k, format!("{} takes yes or no", words[0])).expected("yes or no")),
    }
}

/// Writes every dump of `dumps` that is due at the current step of the
/// evaluator's system (`setup`: at the set-up of a run), in order.
pub fn write_due(
    dumps: &mut [Box<dyn Dump>],
    ev: &mut dyn Evaluator,
    setup: bool,
) -> Result<(), String> {
    let step = ev.system().step;
    for dump in dumps.iter_mut() {
        if dump.settings().schedule.due(step, setup) {
            dump.write(ev)
                .map_err(|e| format!("dump {} ({}): {e}", dump.id(), dump.style()))?;
            dump.settings_mut().schedule.last = Some(step);
        }
    }
    Ok(())
}

/// Whether some dump of `dumps` is due at `step`.
pub fn any_due(dumps: &[Box<dyn Dump>], step: u64, setup: bool) -> bool {
    dumps.iter().any(|d| d.settings().schedule.due(step, setup))
}

/// Per-atom values of some atoms: their tags and, per column, `width`
/// numbers per atom (1 for a scalar, 3 for a vector, 9 for a tensor
/// stored row-major).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Columns {
    /// Atom tags.
    pub tag: Vec<i64>,
    /// Numbers per atom of each column.
    pub widths: Vec<usize>,
    /// Values of each column, `width * tag.len()` numbers.
    pub values: Vec<Vec<f64>>,
}

impl Columns {
    /// Empty columns of the given widths.
    pub fn new(widths: Vec<usize>) -> Self {
        let values = widths.iter().map(|_| Vec::new()).collect();
        Columns {
            tag: Vec::new(),
            widths,
            values,
        }
    }

    /// Number of atoms.
    pub fn len(&self) -> usize {
        self.tag.len()
    }

    /// Whether there are no atoms.
    pub fn is_empty(&self) -> bool {
        self.tag.is_empty()
    }

    /// Reorders the atoms by ascending tag.
    pub fn sort_by_tag(&mut self) {
        let mut order: Vec<usize> = (0..self.tag.len()).collect();
        order.sort_by_key(|&i| self.tag[i]);
        self.tag = order.iter().map(|&i| self.tag[i]).collect();
        for (w, col) in self.widths.iter().zip(self.values.iter_mut()) {
            *col = order
                .iter()
                .flat_map(|&i| col[i * w..(i + 1) * w].iter().copied())
                .collect();
        }
    }
}

/// The frame of a dump: the columns of every rank's dumped atoms, sorted
/// by tag when `sort`; `Ok(None)` on the ranks that do not write.
///
/// This is where a parallel run gathers: with one rank the frame is the
/// local columns. With several, every rank packs its atoms as rows (the
/// tag, then each column's numbers), the rows are gathered in rank order
/// and rank 0 unpacks them, so that every style writes one file ordered by
/// tag whatever the number of ranks. The gather holds the whole frame on
/// every rank for a moment (docs/parallel.md names this limit).
pub fn assemble(local: Columns, comm: &dyn Comm, sort: bool) -> Result<Option<Columns>, String> {
    let mut frame = if comm.size() > 1 {
        let gathered = comm.allgather(&local.rows());
        if comm.rank() != 0 {
            return Ok(None);
        }
        Columns::from_rows(local.widths, &gathered)
    } else {
        local
    };
    if sort {
        frame.sort_by_tag();
    }
    Ok(Some(frame))
}

impl Columns {
    /// The atoms as rows of numbers: the tag (exact in an `f64` below
    /// 2^53), then each column's numbers.
    fn rows(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.len() * (1 + self.widths.iter().sum::<usize>()));
        for (i, &tag) in self.tag.iter().enumerate() {
            out.push(tag as f64);
            for (w, col) in self.widths.iter().zip(&self.values) {
                out.extend_from_slice(&col[i * w..(i + 1) * w]);
            }
        }
        out
    }

    /// Columns of the given widths from rows made by [`Columns::rows`].
    fn from_rows(widths: Vec<usize>, rows: &[f64]) -> Self {
        let mut c = Columns::new(widths);
        let row = 1 + c.widths.iter().sum::<usize>();
        for r in rows.chunks_exact(row) {
            c.tag.push(r[0] as i64);
            let mut k = 1;
            for (w, col) in c.widths.iter().zip(c.values.iter_mut()) {
                col.extend_from_slice(&r[k..k + w]);
                k += w;
            }
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_follows_lammps() {
        let mut s = Schedule::every(10);
        assert!(s.due(0, true));
        assert!(!s.due(5, true));
        assert!(s.due(20, false));
        s.last = Some(20);
        // A run that starts at step 20 does not repeat it.
        assert!(!s.due(20, true));
        let mut f = Schedule {
            first: true,
            ..Schedule::every(10)
        };
        assert!(f.due(7, true));
        assert!(!f.due(7, false));
        f.last = Some(7);
        assert!(!f.due(13, true));
    }

    #[test]
    fn columns_sort_by_tag_keeps_rows_together() {
        let mut c = Columns::new(vec![1, 3]);
        c.tag = vec![3, 1, 2];
        c.values[0] = vec![30.0, 10.0, 20.0];
        c.values[1] = vec![3.0, 3.1, 3.2, 1.0, 1.1, 1.2, 2.0, 2.1, 2.2];
        c.sort_by_tag();
        assert_eq!(c.tag, [1, 2, 3]);
        assert_eq!(c.values[0], [10.0, 20.0, 30.0]);
        assert_eq!(c.values[1], [1.0, 1.1, 1.2, 2.0, 2.1, 2.2, 3.0, 3.1, 3.2]);
    }

    #[test]
    fn rows_round_trip_keeps_every_number() {
        let mut c = Columns::new(vec![1, 3]);
        c.tag = vec![7, 2];
        c.values[0] = vec![0.5, -1.5];
        c.values[1] = vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let back = Columns::from_rows(c.widths.clone(), &c.rows());
        assert_eq!(back.tag, c.tag);
        assert_eq!(back.values, c.values);
    }
}
