//! The words of `talus plot` parsed into a [`PlotSpec`]: figure options,
//! then one group of series options per `--csv FILE`. Every mistake is a
//! [`Diagnostic`] saying what was wrong and what was expected.

use crate::input::diagnostics::Diagnostic;
use crate::input::gnu_args::{unknown_option, ArgError, Args, Word};
use crate::output::plot::Mark;

/// One series: a CSV file, two of its columns, an optional row filter.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesSpec {
    /// The CSV file.
    pub csv: String,
    /// Column of the x values.
    pub x: String,
    /// Column of the y values.
    pub y: String,
    /// Only rows whose column holds this value (`--where COL=VALUE`, all
    /// must hold).
    pub filters: Vec<(String, String)>,
    /// Legend text (none if empty).
    pub label: String,
    /// Lines, markers or both.
    pub mark: Mark,
}

/// A parsed `talus plot` call.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    /// Figure file, `.png` or `.svg`.
    pub out: String,
    /// Title.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Linear axes include 0 (default true; `--no-zero` clears it).
    pub include_zero: bool,
    /// Width and height in pixels.
    pub size: (usize, usize),
    /// The series, in drawing order.
    pub series: Vec<SeriesSpec>,
    /// `-h`: print the help and do nothing else.
    pub help: bool,
}

/// The synopsis.
pub const USAGE: &str = "talus plot OUT.png|OUT.svg [--title T] [--xlabel X] [--ylabel Y] \
[--log-x] [--log-y] [--no-zero] [--size WxH] --csv FILE [--x COL] [--y COL] [--where COL=VALUE] \
[--label L] [--mark line|markers|both] [--csv FILE ...]";

const HELP_HINT: &str = "talus plot -h shows the options";

/// A diagnostic of `plot` with the hint to its help.
pub fn plot_error(message: impl Into<String>) -> Diagnostic {
    Diagnostic::new(message).in_command("plot").hint(HELP_HINT)
}

const FIGURE_FLAGS: [&str; 5] = ["--title", "--xlabel", "--ylabel", "--size", "--csv"];
const SERIES_FLAGS: [&str; 5] = ["--x", "--y", "--where", "--label", "--mark"];
const SWITCHES: [&str; 4] = ["--log-x", "--log-y", "--no-zero", "--help"];

fn expected(flag: &str) -> &'static str {
    match flag {
        "--size" => "WIDTHxHEIGHT in pixels, e.g. 800x500",
        "--mark" => "line, markers or both",
        "--where" => "COLUMN=VALUE",
        "--csv" => "a CSV file with a header line",
        "--x" | "--y" => "a column name of the CSV file",
        _ => "a text",
    }
}

impl PlotSpec {
    /// Parses the words after `talus plot`.
    pub fn parse(args: &[String]) -> Result<PlotSpec, Diagnostic> {
        let mut p = PlotSpec {
            out: String::new(),
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            log_x: false,
            log_y: false,
            include_zero: true,
            size: (800, 500),
            series: Vec::new(),
            help: false,
        };
        let mut words = Args::new(args);
        let fail = |e: ArgError| {
            let hint = e.hint(HELP_HINT);
            plot_error(e.message).hint(hint)
        };
        while let Some(word) = words.next_word().map_err(fail)? {
            let flag = match word {
                Word::Positional(out) if p.out.is_empty() => {
                    p.out = out;
                    continue;
                }
                Word::Positional(extra) => {
                    return Err(plot_error(format!("unexpected argument '{extra}'"))
                        .expected(format!("one figure file (already given: '{}')", p.out)))
                }
                Word::Option(f) if f == "-h" => "--help".to_string(),
                Word::Option(f) => f,
            };
            let flag = flag.as_str();
            if SWITCHES.contains(&flag) {
                match flag {
                    "--log-x" => p.log_x = true,
                    "--log-y" => p.log_y = true,
                    "--no-zero" => p.include_zero = false,
                    _ => p.help = true,
                }
                continue;
            }
            if !FIGURE_FLAGS.contains(&flag) && !SERIES_FLAGS.contains(&flag) {
                let all: Vec<&str> = FIGURE_FLAGS
                    .iter()
                    .chain(&SERIES_FLAGS)
                    .chain(&SWITCHES)
                    .copied()
                    .collect();
                return Err(
                    fail(unknown_option(flag, &all)).expected(format!("one of {}", all.join(", ")))
                );
            }
            let value = words
                .value()
                .map_err(|e| fail(e).expected(expected(flag)))?;
            p.set(flag, value)?;
        }
        if p.help {
            return Ok(p);
        }
        if p.out.is_empty() {
            return Err(plot_error("no figure file given").expected(USAGE));
        }
        if p.series.is_empty() {
            return Err(
                plot_error("no series given").expected("at least one --csv FILE --x COL --y COL")
            );
        }
        for (k, s) in p.series.iter().enumerate() {
            if s.x.is_empty() || s.y.is_empty() {
                return Err(plot_error(format!(
                    "series {} ('{}') has no {} column",
                    k + 1,
                    s.csv,
                    if s.x.is_empty() { "x" } else { "y" }
                ))
                .expected(
                    "--x COL and --y COL after the first --csv (later series inherit them)",
                ));
            }
        }
        Ok(p)
    }

    fn set(&mut self, flag: &str, value: String) -> Result<(), Diagnostic> {
        let bad = || plot_error(format!("bad value '{value}' for {flag}")).expected(expected(flag));
        if SERIES_FLAGS.contains(&flag) && self.series.is_empty() {
            return Err(
                plot_error(format!("{flag} applies to a series, but none is open"))
                    .expected("--csv FILE before the series options"),
            );
        }
        match flag {
            "--title" => self.title = value,
            "--xlabel" => self.x_label = value,
            "--ylabel" => self.y_label = value,
            "--size" => {
                let size = value
                    .split_once('x')
                    .and_then(|(w, h)| Some((w.parse::<usize>().ok()?, h.parse::<usize>().ok()?)));
                self.size = size
                    .filter(|&(w, h)| (100..=10_000).contains(&w) && (100..=10_000).contains(&h))
                    .ok_or_else(bad)?;
            }
            "--csv" => {
                // A new series inherits the columns of the one before.
                let (x, y) = self
                    .series
                    .last()
                    .map_or((String::new(), String::new()), |s| {
                        (s.x.clone(), s.y.clone())
                    });
                self.series.push(SeriesSpec {
                    csv: value,
                    x,
                    y,
                    filters: Vec::new(),
                    label: String::new(),
                    mark: Mark::Line,
                });
            }
            _ => {
                let Some(s) = self.series.last_mut() else {
                    return Err(plot_error(format!(
                        "{flag} applies to a series, but none is open"
                    ))
                    .expected("--csv FILE before the series options"));
                };
                match flag {
                    "--x" => s.x = value,
                    "--y" => s.y = value,
                    "--label" => s.label = value,
                    "--where" => {
                        let (c, v) = value.split_once('=').ok_or_else(bad)?;
                        s.filters.push((c.to_string(), v.to_string()));
                    }
                    _ => {
                        s.mark = match value.as_str() {
                            "line" => Mark::Line,
                            "markers" => Mark::Markers,
                            "both" => Mark::LineAndMarkers,
                            _ => return Err(bad()),
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<PlotSpec, Diagnostic> {
        let words: Vec<String> = s.split_whitespace().map(String::from).collect();
        PlotSpec::parse(&words)
    }

    #[test]
    fn series_groups_and_inherited_columns() {
        let p = parse(
            "f.svg --log-x --csv a.csv --x a --y r --where m=grit --mark markers \
             --csv b.csv --label fit --size 640x480",
        )
        .expect("valid");
        assert_eq!(p.out, "f.svg");
        assert!(p.log_x && !p.log_y && p.include_zero);
        assert_eq!(p.size, (640, 480));
        assert_eq!(p.series.len(), 2);
        assert_eq!(p.series[0].filters, [("m".to_string(), "grit".to_string())]);
        assert_eq!(p.series[0].mark, Mark::Markers);
        assert_eq!((p.series[1].x.as_str(), p.series[1].y.as_str()), ("a", "r"));
        assert_eq!(
            (p.series[1].label.as_str(), p.series[1].mark),
            ("fit", Mark::Line)
        );
    }

    #[test]
    fn mistakes_are_diagnostics() {
        let err = |s: &str| parse(s).unwrap_err().to_string();
        assert!(
            err("f.svg --x a").contains("--x applies to a series"),
            "{}",
            err("f.svg --x a")
        );
        assert!(err("f.svg").contains("no series given"));
        assert!(err("--csv a.csv --x a --y b").contains("no figure file"));
        assert!(err("f.svg --csv a.csv --x a").contains("has no y column"));
        assert!(err("f.svg --csv a.csv --x a --y b --mark dots").contains("line, markers or both"));
        assert!(err("f.svg --size 10x10 --csv a --x a --y b").contains("bad value '10x10'"));
        assert!(err("f.svg --bogus").contains("unknown option '--bogus'"));
        let e = err("f.svg --log-z");
        assert!(
            e.contains("hint: did you mean '--log-x'? (talus plot -h shows the options)"),
            "{e}"
        );
        assert!(err("f.svg --no-zero=1").contains("option '--no-zero' takes no value"));
        assert!(err("f.svg --title").contains("needs a value"));
        let e = err("f.svg g.svg");
        assert!(
            e.starts_with("ERROR: plot: unexpected argument 'g.svg'"),
            "{e}"
        );
        assert!(e.contains("hint: talus plot -h"), "{e}");
        assert!(parse("-h").expect("help").help);
    }
}
