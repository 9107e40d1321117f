//! A [`Figure`] drawn by plotters: the chart on any plotters backend
//! ([`draw`]), then as SVG ([`svg`]) or as an RGB bitmap encoded as PNG by
//! the `png` crate ([`png`]).

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{Figure, Layout, Mark, PALETTE};
use super::font::{self, FAMILY};
use super::ticks::Axis;

/// Font size of tick labels and the legend (plotters' size: the font's
/// ascent to descent, pixels).
const LABEL_SIZE: f64 = 17.0;
/// Font size of the axis labels.
const DESC_SIZE: f64 = 19.0;
/// Font size of the title.
const TITLE_SIZE: f64 = 22.0;
/// Blank border around the figure, pixels.
const PAD: u32 = 12;
/// Gap between the plot frame, tick labels and axis labels, pixels.
const GAP: u32 = 12;
/// Grid lines at the ticks.
const GRID: RGBColor = RGBColor(222, 222, 222);
/// Grid lines between the ticks (logarithmic axes).
const LIGHT_GRID: RGBColor = RGBColor(242, 242, 242);
/// Width of series lines, pixels.
const LINE_WIDTH: u32 = 2;
/// Radius of markers, pixels.
const MARKER: i32 = 3;

/// An [`Axis`] as a plotters coordinate: positions from
/// [`Axis::fraction`] (linear or logarithmic), the ticks as key points
/// and the minor values as light grid lines.
struct AxisCoord(Axis);

impl Ranged for AxisCoord {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let along = self.0.fraction(*v) * f64::from(limit.1 - limit.0);
        limit.0 + along.round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.0.minor.clone()
        } else {
            self.0.ticks.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.0.lo..self.0.hi
    }
}

fn fail<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    format!("cannot draw the figure: {e}")
}

fn size(fig: &Figure) -> Result<(u32, u32), String> {
    let dim = |v: usize| u32::try_from(v).ok().filter(|&v| v >= 100);
    dim(fig.width)
        .zip(dim(fig.height))
        .ok_or_else(|| format!("a {} x {} figure is too small", fig.width, fig.height))
}

/// Draws `fig` on `root`; returns where its axes ended up.
pub fn draw<DB: DrawingBackend>(
    fig: &Figure,
    root: &DrawingArea<DB, Shift>,
) -> Result<Layout, String> {
    font::register()?;
    let (x, y) = fig.axes()?;
    root.fill(&WHITE).map_err(fail)?;
    let label_style = TextStyle::from((FAMILY, LABEL_SIZE).into_font());
    let text_size = |t: &str, size: f64| {
        root.estimate_text_size(t, &TextStyle::from((FAMILY, size).into_font()))
            .map_err(fail)
    };
    let widest = |axis: &Axis| -> Result<u32, String> {
        let mut w = 0;
        for &t in &axis.ticks {
            w = w.max(text_size(&axis.label(t), LABEL_SIZE)?.0);
        }
        Ok(w)
    };
    let label_h = text_size("0", LABEL_SIZE)?.1;
    let desc_h = text_size("0", DESC_SIZE)?.1;
    let y_area = widest(&y)? + GAP + desc_h + GAP;
    let x_area = label_h + GAP + desc_h + GAP;
    // Room for half of the last x tick label, centred on the right edge.
    let last_x = match x.ticks.last() {
        Some(&t) => text_size(&x.label(t), LABEL_SIZE)?.0,
        None => 0,
    };
    let mut builder = ChartBuilder::on(root);
    builder
        .margin(PAD)
        .margin_right(last_x / 2 + PAD)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area);
    if !fig.title.is_empty() {
        builder.caption(&fig.title, (FAMILY, TITLE_SIZE));
    }
    let mut chart = builder
        .build_cartesian_2d(AxisCoord(x.clone()), AxisCoord(y.clone()))
        .map_err(fail)?;
    let x_fmt = |v: &f64| x.label(*v);
    let y_fmt = |v: &f64| y.label(*v);
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(x.ticks.len())
        .y_labels(y.ticks.len())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(label_style.clone())
        .axis_desc_style((FAMILY, DESC_SIZE))
        .bold_line_style(GRID)
        .light_line_style(LIGHT_GRID);
    if !fig.x_label.is_empty() {
        mesh.x_desc(fig.x_label.as_str());
    }
    if !fig.y_label.is_empty() {
        mesh.y_desc(fig.y_label.as_str());
    }
    mesh.draw().map_err(fail)?;
    let frame = Rectangle::new([(x.lo, y.lo), (x.hi, y.hi)], BLACK.stroke_width(1));
    chart.draw_series(std::iter::once(frame)).map_err(fail)?;
    for (k, series) in fig.series.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let (line, fill) = (color.stroke_width(LINE_WIDTH), color.filled());
        for run in fig.runs(series) {
            if series.mark != Mark::Markers && run.len() >= 2 {
                chart
                    .draw_series(LineSeries::new(run.iter().copied(), line))
                    .map_err(fail)?;
            }
            if series.mark != Mark::Line {
                let discs = run.iter().map(|&p| Circle::new(p, MARKER, fill));
                chart.draw_series(discs).map_err(fail)?;
            }
        }
        if series.label.is_empty() {
            continue;
        }
        // The legend entry rides on an empty series drawn last.
        let none = std::iter::empty::<Circle<(f64, f64), i32>>();
        let entry = chart.draw_series(none).map_err(fail)?;
        entry.label(series.label.as_str());
        match series.mark {
            Mark::Line => {
                entry.legend(move |(px, py)| PathElement::new(vec![(px, py), (px + 20, py)], line))
            }
            Mark::Markers => entry.legend(move |(px, py)| Circle::new((px + 10, py), MARKER, fill)),
            Mark::LineAndMarkers => entry.legend(move |(px, py)| {
                EmptyElement::at((px, py))
                    + PathElement::new(vec![(0, 0), (20, 0)], line)
                    + Circle::new((10, 0), MARKER, fill)
            }),
        };
    }
    if fig.series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .position(fig.legend_corner(&x, &y))
            .label_font(label_style)
            .background_style(WHITE)
            .border_style(BLACK)
            .draw()
            .map_err(fail)?;
    }
    let (left, bottom) = chart.backend_coord(&(x.lo, y.lo));
    let (right, top) = chart.backend_coord(&(x.hi, y.hi));
    Ok(Layout {
        left: f64::from(left),
        right: f64::from(right),
        top: f64::from(top),
        bottom: f64::from(bottom),
        x,
        y,
    })
}

/// `fig` as an SVG document, and its layout.
pub fn svg(fig: &Figure) -> Result<(String, Layout), String> {
    let dim = size(fig)?;
    let mut doc = String::new();
    let layout = {
        let root = SVGBackend::with_string(&mut doc, dim).into_drawing_area();
        let layout = draw(fig, &root)?;
        root.present().map_err(fail)?;
        layout
    };
    Ok((doc, layout))
}

/// `fig` as a PNG file (8-bit RGB), and its layout.
pub fn png(fig: &Figure) -> Result<(Vec<u8>, Layout), String> {
    let (w, h) = size(fig)?;
    let mut rgb = vec![255u8; 3 * fig.width * fig.height];
    let layout = {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        let layout = draw(fig, &root)?;
        root.present().map_err(fail)?;
        layout
    };
    let encode = |e: png::EncodingError| format!("cannot encode the figure as PNG: {e}");
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(encode)?;
    writer.write_image_data(&rgb).map_err(encode)?;
    writer.finish().map_err(encode)?;
    Ok((out, layout))
}
