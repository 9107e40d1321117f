//! A line/marker chart: series of (x, y) points, axes with nice ticks or
//! whole decades, axis labels, a title and a legend, drawn by
//! [`super::render`] and saved as PNG or SVG by the file's extension.

use std::path::Path;

use plotters::chart::SeriesLabelPosition;
use plotters::style::RGBColor;

use super::render;
use super::ticks::Axis;

/// Colours of successive series.
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
];

/// Intervals the axes aim at.
const TARGET_TICKS: usize = 5;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// Lines between consecutive finite points.
    Line,
    /// A disc at every point.
    Markers,
    /// Both.
    LineAndMarkers,
}

/// One data series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text; series with an empty label have no legend entry.
    pub label: String,
    /// The points, in drawing order; non-finite points are skipped (a
    /// line is broken there).
    pub points: Vec<(f64, f64)>,
    /// Lines, markers or both.
    pub mark: Mark,
}

/// A chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title above the plot (none if empty).
    pub title: String,
    /// Label under the x axis.
    pub x_label: String,
    /// Label left of the y axis (reads bottom to top).
    pub y_label: String,
    /// The data, drawn in order with the colours of [`PALETTE`].
    pub series: Vec<Series>,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Make both axes include 0 (a logarithmic axis ignores it).
    pub include_zero: bool,
    /// Logarithmic x axis; points with x <= 0 are skipped.
    pub log_x: bool,
    /// Logarithmic y axis; points with y <= 0 are skipped.
    pub log_y: bool,
}

/// Where the plot area lies and which values its edges show: the pixels
/// of the axis ends as plotters maps them.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Pixel column of the left edge of the plot area (x axis `lo`).
    pub left: f64,
    /// Pixel column of the right edge (x axis `hi`).
    pub right: f64,
    /// Pixel row of the top edge (y axis `hi`).
    pub top: f64,
    /// Pixel row of the bottom edge (y axis `lo`).
    pub bottom: f64,
    /// The x axis.
    pub x: Axis,
    /// The y axis.
    pub y: Axis,
}

impl Layout {
    /// The pixel of data point `p`.
    pub fn to_pixel(&self, p: (f64, f64)) -> (f64, f64) {
        (
            self.left + self.x.fraction(p.0) * (self.right - self.left),
            self.bottom - self.y.fraction(p.1) * (self.bottom - self.top),
        )
    }
}

impl Figure {
    /// An empty 800 x 500 figure with its title and axis labels.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Figure {
            title: title.to_string(),
            x_label: x_label.to_string(),
            y_label: y_label.to_string(),
            series: Vec::new(),
            width: 800,
            height: 500,
            include_zero: true,
            log_x: false,
            log_y: false,
        }
    }

    /// Adds a series.
    pub fn push(&mut self, label: &str, points: Vec<(f64, f64)>, mark: Mark) {
        self.series.push(Series {
            label: label.to_string(),
            points,
            mark,
        });
    }

    /// Whether `p` can be drawn: finite, and positive along a logarithmic
    /// axis.
    fn drawable(&self, p: (f64, f64)) -> bool {
        p.0.is_finite()
            && p.1.is_finite()
            && (!self.log_x || p.0 > 0.0)
            && (!self.log_y || p.1 > 0.0)
    }

    /// The axis covering `values` (the drawable points' x or y): whole
    /// decades if `log`, else nice steps, from 0 if `include_zero`.
    fn fit_axis(&self, values: impl Iterator<Item = f64>, log: bool) -> Axis {
        let zero = self.include_zero && !log;
        let start = if zero {
            (0.0, 0.0)
        } else {
            (f64::INFINITY, f64::NEG_INFINITY)
        };
        let (lo, hi) = values.fold(start, |(a, b), v| (a.min(v), b.max(v)));
        if log {
            Axis::fit_log(lo, hi, TARGET_TICKS)
        } else {
            Axis::fit(lo, hi, TARGET_TICKS)
        }
    }

    fn finite_points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .filter(|&p| self.drawable(p))
    }

    /// The axes: each covers the drawable points (and 0 on a linear axis
    /// with `include_zero`); fails if no series has a drawable point.
    pub fn axes(&self) -> Result<(Axis, Axis), String> {
        if self.finite_points().next().is_none() {
            return Err("nothing to plot: no finite data point".to_string());
        }
        let x = self.fit_axis(self.finite_points().map(|p| p.0), self.log_x);
        let y = self.fit_axis(self.finite_points().map(|p| p.1), self.log_y);
        Ok((x, y))
    }

    /// The drawable runs of `series`: its points split where one cannot be
    /// drawn (a line is broken there).
    pub fn runs(&self, series: &Series) -> Vec<Vec<(f64, f64)>> {
        series
            .points
            .split(|&p| !self.drawable(p))
            .filter(|run| !run.is_empty())
            .map(<[(f64, f64)]>::to_vec)
            .collect()
    }

    /// The corner of the plot area for the legend: the one whose quarter
    /// of the plot holds the fewest points (upper right on a tie).
    pub fn legend_corner(&self, x: &Axis, y: &Axis) -> SeriesLabelPosition {
        let mut count = [0usize; 4];
        for (px, py) in self.finite_points() {
            let right = x.fraction(px) >= 0.5;
            let upper = y.fraction(py) >= 0.5;
            count[usize::from(!upper) * 2 + usize::from(!right)] += 1;
        }
        let corners = [
            SeriesLabelPosition::UpperRight,
            SeriesLabelPosition::UpperLeft,
            SeriesLabelPosition::LowerRight,
            SeriesLabelPosition::LowerLeft,
        ];
        let best = (0..4).min_by_key(|&k| count[k]).unwrap_or(0);
        corners[best].clone()
    }

    /// The axes and the plot area, as [`Figure::png`] and [`Figure::svg`]
    /// draw them (both lay the text out with the same font).
    pub fn layout(&self) -> Result<Layout, String> {
        Ok(render::svg(self)?.1)
    }

    /// The figure as a PNG file.
    pub fn png(&self) -> Result<Vec<u8>, String> {
        Ok(render::png(self)?.0)
    }

    /// The figure as an SVG document.
    pub fn svg(&self) -> Result<String, String> {
        Ok(render::svg(self)?.0)
    }

    /// Writes the figure to `path`: PNG for `.png`, SVG for `.svg`.
    pub fn save(&self, path: &Path) -> Result<(), String> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let bytes = match ext.as_deref() {
            Some("png") => self.png()?,
            Some("svg") => self.svg()?.into_bytes(),
            _ => {
                return Err(format!(
                    "cannot tell the figure format of '{}': name it .png or .svg",
                    path.display()
                ))
            }
        };
        std::fs::write(path, bytes)
            .map_err(|e| format!("cannot write the figure '{}': {e}", path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_maps_the_axis_ends_to_the_plot_edges() {
        let mut f = Figure::new("t", "x", "y");
        f.push("a", vec![(0.0, 0.0), (0.18, 0.09)], Mark::Line);
        let l = f.layout().expect("layout");
        assert_eq!((l.x.lo, l.x.hi), (0.0, 0.2));
        assert_eq!((l.y.lo, l.y.hi), (0.0, 0.1));
        assert_eq!(l.to_pixel((0.0, 0.0)), (l.left, l.bottom));
        let (px, py) = l.to_pixel((0.2, 0.1));
        assert!((px - l.right).abs() < 1e-9 && (py - l.top).abs() < 1e-9);
        assert!(Figure::new("", "", "").layout().is_err());
        // Logarithmic y: the decade 1e-2 sits a third of the way up 1e-3..1.
        let mut g = Figure::new("", "t", "v");
        g.log_y = true;
        g.push("", vec![(0.0, 1.0), (1.0, 0.003), (2.0, 0.0)], Mark::Line);
        let lg = g.layout().expect("log layout");
        let (_, py) = lg.to_pixel((0.0, 1e-2));
        assert!((py - (lg.bottom - (lg.bottom - lg.top) / 3.0)).abs() < 1e-9);
        assert!(f.save(Path::new("figure.txt")).is_err());
        // Log-log: x = 2 sits log10(2) of the way along the decade 1..10,
        // and include_zero does not apply to a logarithmic axis.
        let mut h = Figure::new("", "a", "r");
        (h.log_x, h.log_y) = (true, true);
        h.push(
            "",
            vec![(1.0, 1.0), (2.0, 4.0), (-1.0, 3.0), (8.0, 64.0)],
            Mark::Line,
        );
        let ll = h.layout().expect("log-log layout");
        assert_eq!(
            (ll.x.lo, ll.x.hi, ll.y.lo, ll.y.hi),
            (1.0, 10.0, 1.0, 100.0)
        );
        let (px, py) = ll.to_pixel((2.0, 10.0));
        let along = (px - ll.left) / (ll.right - ll.left);
        assert!((along - 2f64.log10()).abs() < 1e-12, "{along}");
        assert!((py - (ll.bottom + ll.top) / 2.0).abs() < 1e-9);
    }
}
