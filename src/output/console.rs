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

    /// Closes the log file (flushing it).
    pub fn close_log(&mut self) {
        if let Some(mut log) = self.log.take() {
            let _ = log.flush();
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
            let _ = writeln!(l, "{text}");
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

    /// Writes a warning to screen and log (LAMMPS `WARNING:` lines).
    pub fn warning(&mut self, text: &str) {
        self.line(&format!("WARNING: {text}"));
    }

    /// Flushes both sinks.
    pub fn flush(&mut self) {
        if let Some(s) = self.screen.as_mut() {
            let _ = s.flush();
        }
        if let Some(l) = self.log.as_mut() {
            let _ = l.flush();
        }
    }
}

impl Drop for Console {
    fn drop(&mut self) {
        self.flush();
    }
}
