//! A line/marker chart: series of (x, y) points, axes with nice ticks and
//! grid lines, axis labels, a title and a legend, drawn on any
//! [`Surface`] and saved as PNG or SVG by the file's extension.

use std::path::Path;

use super::font::{text_width, CELL_H};
use super::raster::Canvas;
use super::svg::Svg;
use super::ticks::Axis;
use super::{HAlign, Rgb, Surface, TextStyle, VAlign};

/// Colours of successive series.
pub const PALETTE: [Rgb; 7] = [
    Rgb(31, 119, 180),
    Rgb(214, 39, 40),
    Rgb(44, 160, 44),
    Rgb(255, 127, 14),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(23, 190, 207),
];

/// Text scale of every label (a character is 12 x 18 pixels).
const SCALE: usize = 2;
/// Length of a tick mark, pixels.
const TICK: f64 = 6.0;
/// Blank border around the figure, pixels.
const PAD: f64 = 12.0;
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

/// Where the plot area lies and which values its edges show.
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

fn style(h: HAlign, v: VAlign) -> TextStyle {
    TextStyle {
        scale: SCALE,
        h,
        v,
        vertical: false,
        color: Rgb::BLACK,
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

    /// The axes and the plot area; fails if no series has a finite point.
    pub fn layout(&self) -> Result<Layout, String> {
        if self.finite_points().next().is_none() {
            return Err("nothing to plot: no finite data point".to_string());
        }
        let x = self.fit_axis(self.finite_points().map(|p| p.0), self.log_x);
        let y = self.fit_axis(self.finite_points().map(|p| p.1), self.log_y);
        let char_h = (CELL_H * SCALE) as f64;
        let widest = y
            .ticks
            .iter()
            .map(|&t| text_width(&y.label(t)) * SCALE)
            .max()
            .unwrap_or(0) as f64;
        let left = PAD + char_h + 10.0 + widest + 4.0 + TICK;
        let top = PAD
            + if self.title.is_empty() {
                0.0
            } else {
                char_h + 10.0
            };
        let bottom = self.height as f64 - (PAD + char_h + 8.0 + char_h + 4.0 + TICK);
        // Room for half of the last x tick label, centred on the edge.
        let last_x = x
            .ticks
            .last()
            .map_or(0, |&t| text_width(&x.label(t)) * SCALE);
        let right = self.width as f64 - PAD - (last_x as f64 / 2.0).max(8.0);
        if right - left < 50.0 || bottom - top < 50.0 {
            return Err(format!(
                "a {} x {} figure leaves no room for the plot",
                self.width, self.height
            ));
        }
        Ok(Layout {
            left,
            right,
            top,
            bottom,
            x,
            y,
        })
    }

    /// Draws the figure on `s`; returns its layout.
    pub fn draw(&self, s: &mut dyn Surface) -> Result<Layout, String> {
        let l = self.layout()?;
        let (w, h) = (l.right - l.left, l.bottom - l.top);
        for &t in &l.x.ticks {
            let (px, _) = l.to_pixel((t, l.y.lo));
            s.line((px, l.top), (px, l.bottom), Rgb::GRID, 1.0);
            s.line((px, l.bottom), (px, l.bottom + TICK), Rgb::BLACK, 1.0);
            let at = (px, l.bottom + TICK + 4.0);
            s.text(at, &l.x.label(t), &style(HAlign::Middle, VAlign::Top));
        }
        for &t in &l.y.ticks {
            let (_, py) = l.to_pixel((l.x.lo, t));
            s.line((l.left, py), (l.right, py), Rgb::GRID, 1.0);
            s.line((l.left - TICK, py), (l.left, py), Rgb::BLACK, 1.0);
            let at = (l.left - TICK - 4.0, py);
            s.text(at, &l.y.label(t), &style(HAlign::End, VAlign::Middle));
        }
        let frame = [
            (l.left, l.top),
            (l.right, l.top),
            (l.right, l.bottom),
            (l.left, l.bottom),
            (l.left, l.top),
        ];
        s.polyline(&frame, Rgb::BLACK, 1.0);
        let (cx, cy) = (l.left + w / 2.0, l.top + h / 2.0);
        let xl = (cx, self.height as f64 - PAD);
        s.text(xl, &self.x_label, &style(HAlign::Middle, VAlign::Bottom));
        let yl = TextStyle {
            vertical: true,
            ..style(HAlign::Middle, VAlign::Top)
        };
        s.text((PAD, cy), &self.y_label, &yl);
        if !self.title.is_empty() {
            s.text((cx, PAD), &self.title, &style(HAlign::Middle, VAlign::Top));
        }
        for (k, series) in self.series.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let px: Vec<Option<(f64, f64)>> = series
                .points
                .iter()
                .map(|&p| self.drawable(p).then(|| l.to_pixel(p)))
                .collect();
            if series.mark != Mark::Markers {
                for run in px.split(Option::is_none) {
                    let run: Vec<(f64, f64)> = run.iter().flatten().copied().collect();
                    if run.len() >= 2 {
                        s.polyline(&run, color, 2.0);
                    }
                }
            }
            if series.mark != Mark::Line {
                for p in px.iter().flatten() {
                    s.marker(*p, 3.0, color);
                }
            }
        }
        self.legend(s, &l);
        Ok(l)
    }

    /// The legend in the corner of the plot area that covers the fewest
    /// data points.
    fn legend(&self, s: &mut dyn Surface, l: &Layout) {
        let entries: Vec<(usize, &Series)> = self
            .series
            .iter()
            .enumerate()
            .filter(|(_, se)| !se.label.is_empty())
            .collect();
        if entries.is_empty() {
            return;
        }
        let row = (CELL_H * SCALE) as f64 + 6.0;
        let widest = entries
            .iter()
            .map(|(_, se)| text_width(&se.label) * SCALE)
            .max()
            .unwrap_or(0) as f64;
        let (bw, bh) = (widest + 44.0, entries.len() as f64 * row + 8.0);
        let corners = [
            (l.right - bw - 8.0, l.top + 8.0),
            (l.left + 8.0, l.top + 8.0),
            (l.right - bw - 8.0, l.bottom - bh - 8.0),
            (l.left + 8.0, l.bottom - bh - 8.0),
        ];
        let covered = |c: &(f64, f64)| {
            self.finite_points()
                .map(|p| l.to_pixel(p))
                .filter(|p| p.0 >= c.0 && p.0 <= c.0 + bw && p.1 >= c.1 && p.1 <= c.1 + bh)
                .count()
        };
        let mut corner = corners[0];
        let mut fewest = covered(&corner);
        for c in &corners[1..] {
            let n = covered(c);
            if n < fewest {
                (corner, fewest) = (*c, n);
            }
        }
        s.fill_rect(
            (corner.0 - 1.0, corner.1 - 1.0),
            (bw + 2.0, bh + 2.0),
            Rgb::BLACK,
        );
        s.fill_rect(corner, (bw, bh), Rgb::WHITE);
        for (i, (k, se)) in entries.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let y = corner.1 + 4.0 + (i as f64 + 0.5) * row;
            let (x0, x1) = (corner.0 + 6.0, corner.0 + 30.0);
            if se.mark != Mark::Markers {
                s.line((x0, y), (x1, y), color, 2.0);
            }
            if se.mark != Mark::Line {
                s.marker(((x0 + x1) / 2.0, y), 3.0, color);
            }
            s.text(
                (x1 + 8.0, y),
                &se.label,
                &style(HAlign::Start, VAlign::Middle),
            );
        }
    }

    /// The figure as a PNG file.
    pub fn png(&self) -> Result<Vec<u8>, String> {
        let mut canvas = Canvas::new(self.width, self.height, Rgb::WHITE);
        self.draw(&mut canvas)?;
        canvas.png()
    }

    /// The figure as an SVG document.
    pub fn svg(&self) -> Result<String, String> {
        let mut doc = Svg::new(self.width as f64, self.height as f64, Rgb::WHITE);
        self.draw(&mut doc)?;
        Ok(doc.finish())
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
