//! `talus plot OUT.png|OUT.svg ... --csv FILE --x COL --y COL ...`: line
//! and marker charts of CSV columns, drawn with [`crate::output::plot`]
//! (the figures of `talus analyze --plot`), on linear or logarithmic
//! axes, with a title, axis labels and a legend. docs/plot.md has the
//! options; `scripts/reproduce-paper` draws the paper's figures with it.

pub mod options;
pub mod table;

use std::collections::HashMap;
use std::path::Path;

pub use options::{plot_error, PlotSpec, SeriesSpec, USAGE};
pub use table::Table;

use crate::input::diagnostics::Diagnostic;
use crate::output::plot::Figure;

/// The text of `talus plot -h`.
pub fn help_text() -> String {
    format!(
        "talus plot: line and marker charts of CSV columns (docs/plot.md)\n\nusage:\n  {USAGE}\n\
options:
  OUT.png|OUT.svg  the figure file (the extension chooses the format)
  --title T        title above the plot
  --xlabel X       label under the x axis
  --ylabel Y       label left of the y axis
  --log-x, --log-y logarithmic axis (whole decades; points <= 0 are left out)
  --no-zero        linear axes need not include 0
  --size WxH       figure size in pixels (default 800x500)
  --csv FILE       starts a series from FILE (a header line of column names)
series options (after its --csv):
  --x COL, --y COL columns of the series (default: those of the series before)
  --where COL=V    only the rows whose column COL holds V (repeatable: all must hold)
  --label L        legend text (no legend entry if none)
  --mark M         line (default), markers or both
An empty field, nan or null is a missing value: the line is broken there.
  -h, --help       this help
"
    )
}

/// The figure `spec` describes, reading its CSV files (each once).
pub fn figure(spec: &PlotSpec) -> Result<Figure, Diagnostic> {
    let mut f = Figure::new(&spec.title, &spec.x_label, &spec.y_label);
    (f.width, f.height) = spec.size;
    (f.log_x, f.log_y, f.include_zero) = (spec.log_x, spec.log_y, spec.include_zero);
    let mut tables: HashMap<&str, Table> = HashMap::new();
    for s in &spec.series {
        if !tables.contains_key(s.csv.as_str()) {
            tables.insert(&s.csv, Table::read(&s.csv).map_err(plot_error)?);
        }
        let points = tables[s.csv.as_str()]
            .points(&s.x, &s.y, &s.filters)
            .map_err(plot_error)?;
        f.push(&s.label, points, s.mark);
    }
    Ok(f)
}

/// Runs `talus plot ARGS...`; returns what goes to standard output.
pub fn run(args: &[String]) -> Result<String, Diagnostic> {
    let spec = PlotSpec::parse(args)?;
    if spec.help {
        return Ok(help_text());
    }
    let f = figure(&spec)?;
    f.save(Path::new(&spec.out)).map_err(|m| {
        if spec.log_x || spec.log_y {
            plot_error(format!(
                "{m} (a logarithmic axis draws only positive values)"
            ))
        } else {
            plot_error(m)
        }
    })?;
    Ok(format!("figure written to {}\n", spec.out))
}
