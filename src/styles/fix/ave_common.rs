//! What `fix ave/time` and `fix ave/chunk` share: the Nevery/Nrepeat/Nfreq
//! schedule, the `ave one|running|window M` combination of successive
//! averages, and the output file with its `#` header lines.

use crate::commands::args::Args;
use crate::input::diagnostics::Result;
use crate::input::format::NumberFormat;
use crate::run::fix_state::{FixState, StateReader};
use crate::run::thermo::format_g;
use std::fs::File;
use std::io::{BufWriter, Seek, SeekFrom, Write};

/// LAMMPS's sampling schedule: samples on steps `Nfreq k - (Nrepeat - 1)
/// Nevery`, ..., `Nfreq k`, an average on each multiple of Nfreq.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Schedule {
    /// Steps between samples.
    pub nevery: u64,
    /// Samples per average.
    pub nrepeat: u64,
    /// Steps between averages.
    pub nfreq: u64,
    /// `start`: no samples before this step.
    pub start: u64,
    /// The next step that samples.
    pub nvalid: u64,
    /// Samples taken in the current average.
    pub irepeat: u64,
}

impl Schedule {
    /// Reads `Nevery Nrepeat Nfreq` at `first` and checks LAMMPS's rules
    /// (Nfreq a multiple of Nevery, (Nrepeat - 1) Nevery < Nfreq).
    pub fn parse(a: &Args, first: usize, style: &str) -> Result<(u64, u64, u64)> {
        let nevery = a.count_arg(first, "Nevery")?;
        let nrepeat = a.count_arg(first + 1, "Nrepeat")?;
        let nfreq = a.count_arg(first + 2, "Nfreq")?;
        for (k, v) in [nevery, nrepeat, nfreq].iter().enumerate() {
            if *v == 0 {
                return Err(a.error_at(
                    first + k,
                    format!("fix {style}: Nevery, Nrepeat and Nfreq must be > 0"),
                ));
            }
        }
        if nfreq % nevery != 0 {
            return Err(a.error_at(
                first + 2,
                format!("fix {style}: Nfreq {nfreq} is not a multiple of Nevery {nevery}"),
            ));
        }
        if (nrepeat - 1) * nevery >= nfreq {
            return Err(a
                .error_at(first + 1, format!(
                    "fix {style}: Nrepeat {nrepeat} samples every {nevery} steps do not fit in Nfreq {nfreq}"
                ))
                .expected("(Nrepeat - 1) * Nevery < Nfreq"));
        }
        Ok((nevery, nrepeat, nfreq))
    }

    /// A schedule from step `now`.
    pub fn new(nevery: u64, nrepeat: u64, nfreq: u64, start: u64, now: u64) -> Self {
        let mut s = Schedule {
            nevery,
            nrepeat,
            nfreq,
            start,
            nvalid: 0,
            irepeat: 0,
        };
        s.nvalid = s.next_valid(now);
        s
    }

    /// LAMMPS `nextvalid()`: the first sampling step at or after `now`.
    pub fn next_valid(&self, now: u64) -> u64 {
        let mut nvalid = (now / self.nfreq) * self.nfreq + self.nfreq;
        while nvalid < self.start {
            nvalid += self.nfreq;
        }
        if nvalid - self.nfreq == now && self.nrepeat == 1 {
            nvalid = now;
        } else {
            nvalid -= (self.nrepeat - 1) * self.nevery;
        }
        if nvalid < now {
            nvalid += self.nfreq;
        }
        nvalid
    }

    /// At the set-up of a run (LAMMPS `init`): a schedule left behind (no
    /// steps were taken with the fix) restarts from `now`.
    pub fn setup(&mut self, now: u64) {
        if self.nvalid < now {
            self.irepeat = 0;
            self.nvalid = self.next_valid(now);
        }
    }

    /// Whether step `now` samples.
    pub fn samples(&mut self, now: u64) -> bool {
        if now > self.nvalid {
            self.setup(now);
        }
        now == self.nvalid
    }

    /// Stores where the schedule stands (restart files).
    pub fn write_state(&self, s: &mut FixState) {
        s.push_u64(self.nvalid);
        s.push_u64(self.irepeat);
    }

    /// Restores what [`Schedule::write_state`] stored.
    pub fn read_state(&mut self, r: &mut StateReader) -> std::result::Result<(), String> {
        self.nvalid = r.u64()?;
        self.irepeat = r.u64()?;
        if self.irepeat >= self.nrepeat {
            return Err(format!(
                "{} samples taken of an average of {}",
                self.irepeat, self.nrepeat
            ));
        }
        Ok(())
    }

    /// After a sample at `now`: true when it completed an average.
    pub fn advance(&mut self, now: u64) -> bool {
        self.irepeat += 1;
        if self.irepeat < self.nrepeat {
            self.nvalid += self.nevery;
            return false;
        }
        self.irepeat = 0;
        self.nvalid = now + self.nfreq - (self.nrepeat - 1) * self.nevery;
        true
    }
}

/// `ave one|running|window M`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ave {
    /// Each output is the average of its own samples.
    One,
    /// Each output averages all averages so far.
    Running,
    /// Each output averages the last M averages.
    Window(usize),
}

/// Combines successive averages of `n` values as `ave` says.
#[derive(Clone, Debug, Default)]
pub struct Combine {
    total: Vec<f64>,
    window: Vec<Vec<f64>>,
    next: usize,
    norm: usize,
}

impl Combine {
    /// Stores the averages so far (restart files).
    pub fn write_state(&self, s: &mut FixState) {
        s.push_f64s(&self.total);
        s.push_usize(self.window.len());
        for w in &self.window {
            s.push_f64s(w);
        }
        s.push_usize(self.next);
        s.push_usize(self.norm);
    }

    /// Restores what [`Combine::write_state`] stored.
    pub fn read_state(r: &mut StateReader) -> std::result::Result<Self, String> {
        let total = r.f64s()?;
        let n = r.usize()?;
        let window = (0..n)
            .map(|_| r.f64s())
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let c = Combine {
            total,
            window,
            next: r.usize()?,
            norm: r.usize()?,
        };
        let fits = c.window.iter().all(|w| w.len() == c.total.len())
            && (c.window.is_empty() || c.next < c.window.len());
        if !fits {
            return Err("the stored running averages are inconsistent".into());
        }
        Ok(c)
    }

    /// Adds one average; returns the combined values.
    pub fn add(&mut self, ave: Ave, values: &[f64]) -> Vec<f64> {
        if self.total.len() != values.len() {
            self.total = vec![0.0; values.len()];
            self.window.clear();
            self.next = 0;
            self.norm = 0;
        }
        match ave {
            Ave::One => {
                self.total.copy_from_slice(values);
                self.norm = 1;
            }
            Ave::Running => {
                for (t, v) in self.total.iter_mut().zip(values) {
                    *t += v;
                }
                self.norm += 1;
            }
            Ave::Window(m) => {
                if self.window.len() < m {
                    for (t, v) in self.total.iter_mut().zip(values) {
                        *t += v;
                    }
                    self.window.push(values.to_vec());
                } else {
                    let old = &mut self.window[self.next];
                    for ((t, v), o) in self.total.iter_mut().zip(values).zip(old.iter_mut()) {
                        *t += v - *o;
                        *o = *v;
                    }
                }
                self.next = (self.next + 1) % m;
                self.norm = self.window.len();
            }
        }
        let n = self.norm.max(1) as f64;
        self.total.iter().map(|t| t / n).collect()
    }
}

/// Reads `ave one|running|window M` at `i`; returns the setting and the
/// number of words it took.
pub fn parse_ave(a: &Args, i: usize) -> Result<(Ave, usize)> {
    Ok(
        match a.choice(i + 1, "ave setting", &["one", "running", "window"])? {
            0 => (Ave::One, 2),
            1 => (Ave::Running, 2),
            _ => {
                let m = a.count_arg(i + 2, "the window length M")?;
                if m == 0 {
                    return Err(a.error_at(i + 2, "ave window needs M > 0"));
                }
                (Ave::Window(m as usize), 3)
            }
        },
    )
}

/// How a value prints: LAMMPS's `" %g"`, or a `format` string.
#[derive(Clone, Debug, Default)]
pub struct ValueFormat(Option<NumberFormat>);

impl ValueFormat {
    /// Reads the `format` keyword's string at `i`.
    pub fn parse(a: &Args, i: usize) -> Result<Self> {
        let text = a.str(i, "a C format such as \" %12.6g\"")?;
        NumberFormat::parse(text)
            .map(|f| ValueFormat(Some(f)))
            .map_err(|m| a.error_at(i, format!("bad format '{text}': {m}")))
    }

    /// One value, with its leading separator.
    pub fn value(&self, x: f64) -> String {
        match &self.0 {
            None => format!(" {}", format_g(x, 6)),
            Some(f) => f.format(x).unwrap_or_else(|e| e),
        }
    }
}

/// C's `%g`.
pub fn g(x: f64) -> String {
    format_g(x, 6)
}

/// An output file (rank 0 only), flushed after every block as LAMMPS does.
#[derive(Debug)]
pub struct OutFile {
    w: BufWriter<File>,
    /// Where the data starts (`overwrite`).
    data_start: u64,
    overwrite: bool,
}

impl OutFile {
    /// Creates (truncates) `path` for the word at `i`.
    pub fn create(a: &Args, i: usize, path: &str, style: &str) -> Result<Self> {
        File::create(path)
            .map(|f| OutFile {
                w: BufWriter::new(f),
                data_start: 0,
                overwrite: false,
            })
            .map_err(|e| a.error_at(i, format!("cannot open fix {style} file '{path}': {e}")))
    }

    /// Writes the header lines; the data starts after them.
    pub fn header(&mut self, lines: &[String], overwrite: bool) -> std::io::Result<()> {
        for l in lines {
            writeln!(self.w, "{l}")?;
        }
        self.w.flush()?;
        self.overwrite = overwrite;
        self.data_start = self.w.stream_position()?;
        Ok(())
    }

    /// Writes one block of output (replacing the previous one with
    /// `overwrite`).
    pub fn block(&mut self, text: &str) -> std::result::Result<(), String> {
        let io = |e: std::io::Error| format!("cannot write the output file: {e}");
        if self.overwrite {
            self.w.seek(SeekFrom::Start(self.data_start)).map_err(io)?;
        }
        self.w.write_all(text.as_bytes()).map_err(io)?;
        self.w.flush().map_err(io)?;
        if self.overwrite {
            let end = self.w.stream_position().map_err(io)?;
            self.w.get_ref().set_len(end).map_err(io)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_matches_lammps_nextvalid() {
        // Nevery 2, Nrepeat 3, Nfreq 10 from step 0: samples 6 8 10, 16 18 20.
        let mut s = Schedule::new(2, 3, 10, 0, 0);
        let mut sampled = Vec::new();
        let mut averaged = Vec::new();
        for step in 0..=20 {
            if s.samples(step) {
                sampled.push(step);
                if s.advance(step) {
                    averaged.push(step);
                }
            }
        }
        assert_eq!(sampled, [6, 8, 10, 16, 18, 20]);
        assert_eq!(averaged, [10, 20]);
        // Nrepeat 1 at a multiple of Nfreq: that step itself.
        assert_eq!(Schedule::new(1, 1, 5, 0, 10).nvalid, 10);
        assert_eq!(Schedule::new(1, 1, 5, 0, 11).nvalid, 15);
        // start delays the first average.
        assert_eq!(Schedule::new(1, 1, 5, 12, 0).nvalid, 15);
    }

    #[test]
    fn combine_one_running_window() {
        let mut c = Combine::default();
        assert_eq!(c.add(Ave::One, &[1.0]), [1.0]);
        assert_eq!(c.add(Ave::One, &[3.0]), [3.0]);
        let mut r = Combine::default();
        r.add(Ave::Running, &[1.0]);
        assert_eq!(r.add(Ave::Running, &[3.0]), [2.0]);
        let mut w = Combine::default();
        w.add(Ave::Window(2), &[1.0]);
        w.add(Ave::Window(2), &[3.0]);
        assert_eq!(w.add(Ave::Window(2), &[5.0]), [4.0]);
    }
}
