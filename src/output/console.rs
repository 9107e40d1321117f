//! Screen and log file, as LAMMPS has them: messages go to both, command
//! echo goes where `echo` says, and only one rank writes.

use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::sync::{Arc, Mutex};

/// A screen sink that tests can read back.
#[derive(Clone, Default)]
pub struct Capture(pub Arc<Mutex<Vec<u8>>>);

impl Capture {
    /// Everything written so far, as text.
    pub fn text(&self) -> String {
        let bytes = self.0.lock().map(|b| b.clone()).unwrap_or_default();
        String::from_utf8_lossy(&bytes).into_owned()
    }
}

impl Write for Capture {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if let Ok(mut b) = self.0.lock() {
            b.extend_from_slice(buf);
        }
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// Where command echo goes (`echo` command, `-echo` flag).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Echo {
    /// Nowhere.
    None,
    /// Screen only.
    Screen,
    /// Log only (the LAMMPS default).
    Log,
    /// Both.
    Both,
}

impl Echo {
    /// Parses `none|screen|log|both`.
    pub fn parse(word: &str) -> Option<Self> {
        Some(match word {
            "none" => Echo::None,
            "screen" => Echo::Screen,
            "log" => Echo::Log,
            "both" => Echo::Both,
            _ => return None,
        })
    }
}

/// Screen plus log file.
pub struct Console {
    screen: Option<Box<dyn Write + Send>>,
    log: Option<BufWriter<File>>,
    log_path: Option<String>,
    /// Current echo setting.
    pub echo: Echo,
    /// Whether this process writes at all (rank 0 under MPI).
    pub writer: bool,
    /// The warnings so far, distinct texts in order with their counts.
    warnings: Vec<(String, usize)>,
    /// The first error writing the log file, as a message.
    log_error: Option<String>,
}

impl Console {
    /// A console writing `screen` (None: no screen output) and no log yet.
    pub fn new(screen: Option<Box<dyn Write + Send>>) -> Self {
        Self {
            screen,
            log: None,
            log_path: None,
            echo: Echo::Log,
            writer: true,
            warnings: Vec::new(),
            log_error: None,
        }
    }

    /// Opens (or appends to) the log file, closing any previous one.
    pub fn open_log(&mut self, path: &str, append: bool) -> io::Result<()> {
        self.close_log();
        if !self.writer {
            return Ok(());
        }
        let file = OpenOptions::new()
            .create(true)
            .write(true)
            .append(append)
            .truncate(!append)
            .open(path)?;
        self.log = Some(BufWriter::new(file));
        self.log_path = Some(path.to_string());
        Ok(())
    }

    /// Closes the log file (flushing it; a failure is kept for
    /// [`Console::log_error`]).
    pub fn close_log(&mut self) {
        if let Some(mut log) = self.log.take() {
            if let Err(e) = log.flush() {
                self.keep_log_error(e);
            }
        }
        self.log_path = None;
    }

    /// The open log file's path, if any.
    pub fn log_path(&self) -> Option<&str> {
        self.log_path.as_deref()
    }

    /// Writes `text` and a newline to the screen only.
    pub fn screen_line(&mut self, text: &str) {
        if let (true, Some(s)) = (self.writer, self.screen.as_mut()) {
            let _ = writeln!(s, "{text}");
        }
    }

    /// Writes `text` and a newline to the log only.
    pub fn log_line(&mut self, text: &str) {
        if let (true, Some(l)) = (self.writer, self.log.as_mut()) {
            if let Err(e) = writeln!(l, "{text}") {
                self.keep_log_error(e);
            }
        }
    }

    /// Writes `text` and a newline to screen and log.
    pub fn line(&mut self, text: &str) {
        self.screen_line(text);
        self.log_line(text);
    }

    /// Echoes a command line as the echo setting says.
    pub fn echo_line(&mut self, text: &str) {
        if matches!(self.echo, Echo::Screen | Echo::Both) {
            self.screen_line(text);
        }
        if matches!(self.echo, Echo::Log | Echo::Both) {
            self.log_line(text);
        }
    }

    /// Writes a warning to screen and log (LAMMPS `WARNING:` lines) and
    /// remembers it for [`Console::warning_summary`].
    pub fn warning(&mut self, text: &str) {
        self.line(&format!("WARNING: {text}"));
        match self.warnings.iter_mut().find(|(t, _)| t == text) {
            Some((_, n)) => *n += 1,
            None => self.warnings.push((text.to_string(), 1)),
        }
    }

    /// The lines that repeat the warnings at the end of the output: `N
    /// warnings:` and one line per distinct text (with `(xK)` when it came K
    /// times); nothing when there was none.
    pub fn warning_summary(&self) -> Vec<String> {
        let total: usize = self.warnings.iter().map(|(_, n)| n).sum();
        if total == 0 {
            return Vec::new();
        }
        let mut lines = vec![format!(
            "{total} warning{}:",
            if total == 1 { "" } else { "s" }
        )];
        for (text, n) in &self.warnings {
            let times = if *n > 1 {
                format!(" (x{n})")
            } else {
                String::new()
            };
            lines.push(format!("  WARNING{times}: {text}"));
        }
        lines
    }

    /// Flushes both sinks; a failure to write the log is kept for
    /// [`Console::log_error`].
    pub fn flush(&mut self) {
        if let Some(s) = self.screen.as_mut() {
            let _ = s.flush();
        }
        if let Some(l) = self.log.as_mut() {
            if let Err(e) = l.flush() {
                self.keep_log_error(e);
            }
        }
    }

    /// The first error met writing the log file (the disk is full, the
    /// file is `/dev/full`, ...), as a message naming the file; clears it.
    pub fn log_error(&mut self) -> Option<String> {
        self.log_error.take()
    }

    fn keep_log_error(&mut self, e: io::Error) {
        if self.log_error.is_none() {
            let path = self.log_path.as_deref().unwrap_or("?");
            self.log_error = Some(format!("cannot write log file '{path}': {e}"));
        }
    }
}

impl Drop for Console {
    fn drop(&mut self) {
        self.flush();
    }
}
