//! The verbs of `talus analyze` and their options, parsed from the words
//! after `talus analyze`; every mistake is a [`Diagnostic`] saying what
//! was wrong, what was expected, and pointing at `talus analyze VERB -h`.

use crate::input::diagnostics::Diagnostic;
use crate::input::gnu_args::{unknown_option, ArgError, Args, Word};

/// What `talus analyze` measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verb {
    /// Runout and final height of a deposit at one frame.
    Deposit,
    /// Deposit profile h(x) at one or more frames.
    Profile,
    /// Binned velocity profile v_x(z) at one frame.
    Velocity,
    /// Binned normal stress profile sigma_zz(z) at one frame.
    Stress,
    /// The time at which the flow stops.
    Stop,
}

/// Every verb, in the order `talus analyze -h` lists them.
pub const VERBS: [Verb; 5] = [
    Verb::Deposit,
    Verb::Profile,
    Verb::Velocity,
    Verb::Stress,
    Verb::Stop,
];

/// Options every verb takes.
const COMMON: [&str; 6] = ["--group", "--dx", "--json", "--csv", "--plot", "--help"];

impl Verb {
    /// The word on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Verb::Deposit => "deposit",
            Verb::Profile => "profile",
            Verb::Velocity => "velocity",
            Verb::Stress => "stress",
            Verb::Stop => "stop",
        }
    }

    /// The verb named `word`.
    pub fn from_name(word: &str) -> Option<Verb> {
        VERBS.into_iter().find(|v| v.name() == word)
    }

    /// One line saying what the verb reports.
    pub fn summary(self) -> &'static str {
        match self {
            Verb::Deposit => "runout and final height of the deposit at one frame",
            Verb::Profile => "deposit profile h(x) at one or more frames",
            Verb::Velocity => "binned velocity profile v_x(z) at one frame",
            Verb::Stress => "binned normal stress profile sigma_zz(z) at one frame",
            Verb::Stop => "the time at which the flow stops (speed history)",
        }
    }

    /// The synopsis.
    pub fn usage(self) -> &'static str {
        match self {
            Verb::Deposit => {
                "talus analyze deposit DUMP.h5 [--group G] [--frame N|last] [--dx D|auto] \
                 [--bin W] [--n-min K] [--x-ref X] [--z-ref Z] [--surface] [--json|--csv] \
                 [--plot FILE.png|FILE.svg]"
            }
            Verb::Profile => {
                "talus analyze profile DUMP.h5 [--group G] [--frame N|last[,N...]] [--bin W] \
                 [--n-min K] [--dx D|auto] [--x-ref X] [--z-ref Z] [--surface] [--json|--csv] \
                 [--plot FILE.png|FILE.svg]"
            }
            Verb::Velocity => {
                "talus analyze velocity DUMP.h5 [--group G] [--frame N|last] [--bin W] \
                 [--dx D|auto] [--z-ref Z] [--json|--csv] [--plot FILE.png|FILE.svg]"
            }
            Verb::Stress => {
                "talus analyze stress DUMP.h5 [--group G] [--frame N|last] [--bin W] \
                 [--dx D|auto] [--z-ref Z] [--json|--csv] [--plot FILE.png|FILE.svg]"
            }
            Verb::Stop => {
                "talus analyze stop DUMP.h5 [--group G] [--speed rms|max] [--trim F] [--threshold V] \
                 [--dx D|auto] [--json|--csv] [--plot FILE.png|FILE.svg]"
            }
        }
    }

    /// The options of this verb besides [`COMMON`].
    fn own_flags(self) -> &'static [&'static str] {
        match self {
            Verb::Deposit | Verb::Profile => &[
                "--frame",
                "--bin",
                "--n-min",
                "--x-ref",
                "--z-ref",
                "--surface",
            ],
            Verb::Velocity | Verb::Stress => &["--frame", "--bin", "--z-ref"],
            Verb::Stop => &["--speed", "--trim", "--threshold"],
        }
    }

    fn allows(self, flag: &str) -> bool {
        COMMON.contains(&flag) || self.own_flags().contains(&flag)
    }

    fn flag_list(self) -> String {
        let mut all: Vec<&str> = self.own_flags().to_vec();
        all.extend(COMMON);
        all.join(", ")
    }
}

/// Default of `--trim`: the fastest 5 % of the particles of a frame are
/// left out of its speed.
pub const DEFAULT_TRIM: f64 = 0.05;

/// Output format on standard output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Lines for a person to read.
    Text,
    /// Comma-separated values with a header line.
    Csv,
    /// One JSON object.
    Json,
}

/// A frame as the user names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameSel {
    /// Frame number, from 0.
    Index(usize),
    /// The last complete frame.
    Last,
}

/// Which speed of a frame `analyze stop` follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpeedMeasure {
    /// Root mean square speed of the kept particles.
    Rms,
    /// Largest speed of the kept particles (with the default trim, the
    /// 95th percentile of the group's speeds).
    Max,
}

impl SpeedMeasure {
    /// `rms` or `max`.
    pub fn name(self) -> &'static str {
        match self {
            SpeedMeasure::Rms => "rms",
            SpeedMeasure::Max => "max",
        }
    }
}

/// Parsed options of one `talus analyze VERB` call.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The verb.
    pub verb: Verb,
    /// The H5MD dump.
    pub file: String,
    /// Particle group in the dump; `None`: the only one, or `all`.
    pub group: Option<String>,
    /// Frames to analyse; empty: the last one.
    pub frames: Vec<FrameSel>,
    /// Particle spacing (m); `None`: estimated from frame 0.
    pub dx: Option<f64>,
    /// Bin width of profiles (m); `None`: dx.
    pub bin: Option<f64>,
    /// Fewest particles of a deposit column; `None`: half the rows across
    /// the width (`DepositParams::for_dump`).
    pub n_min: Option<usize>,
    /// Back wall: runouts are `front - x_ref`.
    pub x_ref: f64,
    /// Floor: heights are `top - z_ref`; z bins start there.
    pub z_ref: f64,
    /// `--surface`: deposit heights and runouts to the surface of the
    /// particles (centre + dx/2) instead of their centres.
    pub surface: bool,
    /// Stop speed (m/s); `None`: the default of [`SpeedMeasure`].
    pub threshold: Option<f64>,
    /// Speed followed by `stop`.
    pub speed: SpeedMeasure,
    /// Fraction of the fastest particles `stop` leaves out of each frame.
    pub trim: f64,
    /// Output format.
    pub format: Format,
    /// Figure to write (`.png` or `.svg`).
    pub plot: Option<String>,
    /// `-h`: print the verb's help and do nothing else.
    pub help: bool,
}

impl Options {
    /// The defaults of `verb` for `file`.
    pub fn new(verb: Verb, file: &str) -> Self {
        Options {
            verb,
            file: file.to_string(),
            group: None,
            frames: Vec::new(),
            dx: None,
            bin: None,
            n_min: None,
            x_ref: 0.0,
            z_ref: 0.0,
            surface: false,
            threshold: None,
            speed: SpeedMeasure::Rms,
            trim: DEFAULT_TRIM,
            format: Format::Text,
            plot: None,
            help: false,
        }
    }

    /// A diagnostic of this verb with the standard hint.
    pub fn error(&self, message: impl Into<String>) -> Diagnostic {
        verb_error(self.verb, message)
    }

    /// The single frame of a one-frame verb (the last if none was named).
    pub fn single_frame(&self) -> FrameSel {
        self.frames.first().copied().unwrap_or(FrameSel::Last)
    }

    /// Parses the words after `talus analyze VERB` (GNU style, read by
    /// [`crate::input::gnu_args`]).
    pub fn parse(verb: Verb, args: &[String]) -> Result<Self, Diagnostic> {
        let mut o = Options::new(verb, "");
        let mut words = Args::new(args);
        let fail = |e: ArgError| {
            let hint = e.hint(&help_hint(verb));
            verb_error(verb, e.message).hint(hint)
        };
        // The output format option given so far (--json or --csv).
        let mut format_flag: Option<String> = None;
        while let Some(word) = words.next_word().map_err(fail)? {
            let flag = match word {
                Word::Positional(file) if o.file.is_empty() => {
                    o.file = file;
                    continue;
                }
                Word::Positional(extra) => {
                    return Err(verb_error(verb, format!("unexpected argument '{extra}'"))
                        .expected(format!("one dump file (already given: '{}')", o.file)))
                }
                Word::Option(f) if f == "-h" => "--help".to_string(),
                Word::Option(f) => f,
            };
            if !verb.allows(&flag) {
                if VERBS.iter().any(|v| v.allows(&flag)) {
                    let what = format!("option '{flag}' does not apply to analyze {}", verb.name());
                    return Err(
                        verb_error(verb, what).expected(format!("one of {}", verb.flag_list()))
                    );
                }
                let known: Vec<&str> = verb.own_flags().iter().chain(&COMMON).copied().collect();
                return Err(fail(unknown_option(&flag, &known))
                    .expected(format!("one of {}", verb.flag_list())));
            }
            if matches!(flag.as_str(), "--json" | "--csv") {
                if let Some(first) = format_flag.as_ref().filter(|f| **f != flag) {
                    return Err(verb_error(
                        verb,
                        format!("options '{first}' and '{flag}' cannot be used together"),
                    )
                    .expected("one output format: --json, --csv, or neither for text"));
                }
                format_flag = Some(flag.clone());
            }
            let takes_value = !matches!(flag.as_str(), "--json" | "--csv" | "--surface" | "--help");
            let value = if takes_value {
                words
                    .value()
                    .map_err(|e| fail(e).expected(value_expected(&flag)))?
            } else {
                String::new()
            };
            o.set(&flag, &value)?;
        }
        if o.file.is_empty() && !o.help {
            return Err(verb_error(verb, "no dump file given").expected(verb.usage()));
        }
        Ok(o)
    }

    fn set(&mut self, flag: &str, value: &str) -> Result<(), Diagnostic> {
        let bad = || {
            verb_error(self.verb, format!("bad value '{value}' for {flag}"))
                .expected(value_expected(flag))
        };
        let positive = || {
            value
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(bad)
        };
        let finite = || {
            value
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(bad)
        };
        match flag {
            "--group" if !value.is_empty() => self.group = Some(value.to_string()),
            "--frame" => self.frames = parse_frames(self.verb, value).ok_or_else(bad)?,
            "--dx" if value == "auto" => self.dx = None,
            "--dx" => self.dx = Some(positive()?),
            "--bin" => self.bin = Some(positive()?),
            "--n-min" => self.n_min = Some(value.parse().ok().filter(|n| *n >= 1).ok_or_else(bad)?),
            "--threshold" => self.threshold = Some(positive()?),
            "--trim" => {
                self.trim = finite()
                    .ok()
                    .filter(|t| (0.0..1.0).contains(t))
                    .ok_or_else(bad)?
            }
            "--x-ref" => self.x_ref = finite()?,
            "--z-ref" => self.z_ref = finite()?,
            "--speed" => {
                self.speed = match value {
                    "rms" => SpeedMeasure::Rms,
                    "max" => SpeedMeasure::Max,
                    _ => return Err(bad()),
                }
            }
            "--json" => self.format = Format::Json,
            "--csv" => self.format = Format::Csv,
            "--surface" => self.surface = true,
            "--plot" if !value.is_empty() => self.plot = Some(value.to_string()),
            "--help" => self.help = true,
            _ => return Err(bad()),
        }
        Ok(())
    }
}

/// `N`, `last`, or (for `profile`) a comma-separated list of them.
fn parse_frames(verb: Verb, value: &str) -> Option<Vec<FrameSel>> {
    let frames: Option<Vec<FrameSel>> = value
        .split(',')
        .map(|w| match w.trim() {
            "last" => Some(FrameSel::Last),
            n => n.parse().ok().map(FrameSel::Index),
        })
        .collect();
    frames.filter(|f| verb == Verb::Profile || f.len() == 1)
}

fn value_expected(flag: &str) -> String {
    match flag {
        "--frame" => "a frame number from 0, or last (profile: a list such as 0,10,last)",
        "--dx" => "a positive particle spacing in m, or auto",
        "--bin" | "--threshold" => "a positive number",
        "--n-min" => "a whole number of particles, at least 1",
        "--x-ref" | "--z-ref" => "a number (m)",
        "--speed" => "rms or max",
        "--trim" => "a fraction from 0 (keep every particle) to below 1",
        "--group" => "the name of a particle group of the dump",
        "--plot" => "a file name ending in .png or .svg",
        _ => "no value",
    }
    .to_string()
}

/// "talus analyze VERB -h shows the options".
fn help_hint(verb: Verb) -> String {
    format!("talus analyze {} -h shows the options", verb.name())
}

/// A diagnostic of `analyze VERB` with the hint to its help.
pub fn verb_error(verb: Verb, message: impl Into<String>) -> Diagnostic {
    Diagnostic::new(message)
        .in_command(&format!("analyze {}", verb.name()))
        .hint(help_hint(verb))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn parses_every_kind_of_option() {
        let o = Options::parse(
            Verb::Deposit,
            &words("d.h5 --frame 3 --dx 0.005 --json --x-ref -0.01 --group=grain"),
        )
        .expect("valid");
        assert_eq!(o.frames, [FrameSel::Index(3)]);
        assert_eq!(
            (o.dx, o.x_ref, o.format),
            (Some(0.005), -0.01, Format::Json)
        );
        assert_eq!(o.group.as_deref(), Some("grain"));
        let p = Options::parse(
            Verb::Profile,
            &words("d.h5 --frame 0,2,last --csv --bin 0.02"),
        )
        .expect("valid");
        assert_eq!(
            p.frames,
            [FrameSel::Index(0), FrameSel::Index(2), FrameSel::Last]
        );
        assert_eq!((p.bin, p.format), (Some(0.02), Format::Csv));
        let s = Options::parse(
            Verb::Stop,
            &words("d.h5 --speed max --threshold 0.01 --dx auto"),
        )
        .expect("valid");
        assert_eq!(
            (s.speed, s.threshold, s.dx),
            (SpeedMeasure::Max, Some(0.01), None)
        );
        assert!(Options::parse(Verb::Stop, &words("-h")).expect("help").help);
    }

    #[test]
    fn mistakes_are_diagnostics() {
        let err = |verb, s: &str| Options::parse(verb, &words(s)).unwrap_err().to_string();
        let e = err(Verb::Deposit, "d.h5 --frame x");
        assert!(
            e.starts_with("ERROR: analyze deposit: bad value 'x' for --frame"),
            "{e}"
        );
        assert!(e.contains("hint: talus analyze deposit -h"), "{e}");
        assert!(err(Verb::Deposit, "d.h5 --frame 1,2").contains("bad value"));
        assert!(
            err(Verb::Deposit, "d.h5 --speed max").contains("does not apply to analyze deposit")
        );
        assert!(err(Verb::Deposit, "d.h5 --bogus").contains("unknown option '--bogus'"));
        let e = err(Verb::Deposit, "d.h5 --jsn");
        assert!(
            e.contains("unknown option '--jsn'")
                && e.contains("hint: did you mean '--json'? (talus analyze deposit -h"),
            "{e}"
        );
        let e = err(Verb::Stop, "d.h5 --json --csv");
        assert!(
            e.starts_with(
                "ERROR: analyze stop: options '--json' and '--csv' cannot be used together"
            ),
            "{e}"
        );
        // The same format twice is no conflict.
        assert!(Options::parse(Verb::Stop, &words("d.h5 --csv --csv")).is_ok());
        assert!(err(Verb::Velocity, "d.h5 --bin").contains("needs a value"));
        assert!(err(Verb::Velocity, "d.h5 --bin -1").contains("positive"));
        assert!(err(Verb::Stop, "d.h5 --speed fast").contains("rms or max"));
        assert!(err(Verb::Stop, "a.h5 b.h5").contains("unexpected argument 'b.h5'"));
        assert!(err(Verb::Stop, "").contains("no dump file"));
        assert!(err(Verb::Stop, "d.h5 --json=1").contains("takes no value"));
        assert!(err(Verb::Deposit, "d.h5 --surface=yes").contains("takes no value"));
        assert!(
            err(Verb::Velocity, "d.h5 --surface").contains("does not apply to analyze velocity")
        );
    }

    #[test]
    fn surface_is_a_flag_of_deposit_and_profile() {
        for verb in [Verb::Deposit, Verb::Profile] {
            let o = Options::parse(verb, &words("d.h5 --surface --dx 0.005")).expect("valid");
            assert_eq!(
                (o.surface, o.dx, o.file.as_str()),
                (true, Some(0.005), "d.h5")
            );
            assert!(!Options::parse(verb, &words("d.h5")).expect("valid").surface);
        }
    }
}
