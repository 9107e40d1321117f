//! `talus analyze VERB DUMP.h5 [OPTIONS]`: post-processing of H5MD dumps
//! with the functions of [`crate::analysis`], printed as text, CSV or JSON
//! and optionally drawn as a PNG or SVG figure ([`crate::output::plot`]).
//!
//! ```text
//! talus analyze deposit  DUMP.h5 [--group G] [--frame N|last] [--json|--csv] [--plot F]
//! talus analyze profile  DUMP.h5 [--frame N,M,last] [--bin W] ...
//! talus analyze velocity DUMP.h5 [--frame N|last] [--bin W] ...
//! talus analyze stress   DUMP.h5 [--frame N|last] [--bin W] ...
//! talus analyze stop     DUMP.h5 [--speed rms|max] [--threshold V] ...
//! ```
//!
//! Each verb is also a library call returning its report
//! ([`deposit_report`], [`profile_report`], [`velocity_report`],
//! [`stress_report`], [`stop_report`]); the rules are in docs/analysis.md.

pub mod deposit;
pub mod dump;
pub mod format;
pub mod options;
pub mod stop;
pub mod velocity;

use std::path::Path;

pub use deposit::{deposit_report, profile_report, DepositReport, ProfileReport};
pub use options::{Format, FrameSel, Options, SpeedMeasure, Verb, VERBS};
pub use stop::{stop_report, StopReport};
pub use velocity::{stress_report, velocity_report, Quantity, VelocityReport};

use crate::input::diagnostics::Diagnostic;
use crate::output::plot::Figure;

/// What every verb's report can be turned into.
pub trait Report {
    /// Lines for a person to read.
    fn text(&self) -> String;
    /// The CSV table (header line and rows), written by [`format::CsvTable::write`].
    fn csv(&self) -> format::CsvTable;
    /// One JSON object, written on one line by [`format::to_json`].
    fn json(&self) -> serde_json::Value;
    /// The report's figure.
    fn figure(&self) -> Figure;
}

/// The text of `talus analyze -h`.
pub fn help_text() -> String {
    let mut out =
        String::from("talus analyze: measures H5MD dumps (rules in docs/analysis.md)\n\nusage:\n");
    for v in VERBS {
        out.push_str(&format!("  {}\n      {}\n", v.usage(), v.summary()));
    }
    out.push_str(OPTION_HELP);
    out
}

const OPTION_HELP: &str = "
options:
  --group G        particle group of the dump (default: its only group, else all)
  --frame N|last   frame number from 0, or the last complete frame (default last);
                   profile takes a list, e.g. --frame 0,10,last (overlaid in --plot)
  --dx D|auto      particle spacing in m; auto (default): median nearest-neighbour
                   distance in frame 0
  --bin W          width of deposit columns and profile bins in m (default dx)
  --n-min K        fewest particles of a deposit column (default: half the rows of
                   particles across the width in frame 0, at least 1)
  --x-ref X        back wall: runout = front - X (default 0)
  --z-ref Z        floor: heights are measured from Z, z bins start there (default 0)
  --surface        deposit heights and runouts to the particles' surface (centre + dx/2,
                   as the column's L0 and H0 are) instead of their centres
  --speed rms|max  speed of a frame that stop follows (default rms)
  --trim F         fraction of the fastest particles left out of each frame's speed
                   (default 0.05; 0 keeps every particle)
  --threshold V    stop speed in m/s (default 0.08 sqrt(g dx) for rms, 0.01 sqrt(g dx) for max)
  --json | --csv   output format (default: text)
  --plot FILE      also write a figure, FILE.png or FILE.svg
  -h, --help       this help
In 2-D dumps \"up\" (z above) is the y coordinate.
";

/// The text of `talus analyze VERB -h`.
pub fn verb_help(verb: Verb) -> String {
    format!(
        "talus analyze {}: {}\n\nusage:\n  {}\n{OPTION_HELP}",
        verb.name(),
        verb.summary(),
        verb.usage()
    )
}

/// The report of `o`'s verb.
pub fn report(o: &Options) -> Result<Box<dyn Report>, Diagnostic> {
    Ok(match o.verb {
        Verb::Deposit => Box::new(deposit_report(o)?),
        Verb::Profile => Box::new(profile_report(o)?),
        Verb::Velocity => Box::new(velocity_report(o)?),
        Verb::Stress => Box::new(stress_report(o)?),
        Verb::Stop => Box::new(stop_report(o)?),
    })
}

/// Runs `talus analyze ARGS...` and returns what goes to standard output.
pub fn run(args: &[String]) -> Result<String, Diagnostic> {
    let first = args.first().map(String::as_str);
    let verb = match first {
        None => {
            return Err(Diagnostic::new("no verb given")
                .in_command("analyze")
                .expected(VERBS.map(Verb::name).join(", "))
                .hint("talus analyze -h lists the verbs and options"))
        }
        Some("-h" | "--help" | "help") => return Ok(help_text()),
        Some(w) => Verb::from_name(w).ok_or_else(|| {
            Diagnostic::new(format!("unknown verb '{w}'"))
                .in_command("analyze")
                .expected(VERBS.map(Verb::name).join(", "))
                .hint("talus analyze -h lists the verbs and options")
        })?,
    };
    let o = Options::parse(verb, &args[1..])?;
    if o.help {
        return Ok(verb_help(verb));
    }
    let r = report(&o)?;
    let mut out = match o.format {
        Format::Text => r.text(),
        Format::Csv => r.csv().write().map_err(|m| o.error(m))?,
        Format::Json => format::to_json(&r.json()).map_err(|m| o.error(m))? + "\n",
    };
    if let Some(path) = &o.plot {
        r.figure().save(Path::new(path)).map_err(|m| o.error(m))?;
        if o.format == Format::Text {
            out.push_str(&format!("figure written to {path}\n"));
        }
    }
    Ok(out)
}
