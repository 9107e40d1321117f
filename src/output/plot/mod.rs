//! Figures without a plotting crate: line and marker charts with axes,
//! ticks, labels and a legend ([`figure`]), drawn on a [`Surface`] that is
//! either a pixel canvas saved as PNG ([`raster`], [`png`], with the
//! bitmap font of [`font`]) or an SVG document ([`svg`]). `talus analyze
//! --plot` uses it for deposit profiles h(x), velocity profiles v_x(z)
//! and speed histories (docs/analysis.md, "Figures").

pub mod figure;
pub mod font;
pub mod png;
pub mod raster;
pub mod svg;
pub mod ticks;

pub use figure::{Figure, Layout, Mark, Series};

/// A colour, 8 bits per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// White.
    pub const WHITE: Rgb = Rgb(255, 255, 255);
    /// Black.
    pub const BLACK: Rgb = Rgb(0, 0, 0);
    /// The light grey of grid lines.
    pub const GRID: Rgb = Rgb(225, 225, 225);

    /// `#rrggbb`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// Where a text's box sits horizontally relative to its anchor point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HAlign {
    /// The anchor is the left edge.
    Start,
    /// The anchor is the centre.
    Middle,
    /// The anchor is the right edge.
    End,
}

/// Where a text's box sits vertically relative to its anchor point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VAlign {
    /// The anchor is the top edge.
    Top,
    /// The anchor is the centre.
    Middle,
    /// The anchor is the bottom edge.
    Bottom,
}

/// How a text is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextStyle {
    /// Size: font pixels are `scale` x `scale` screen pixels (a character
    /// cell is `6 scale` x `9 scale`).
    pub scale: usize,
    /// Horizontal alignment, along the text.
    pub h: HAlign,
    /// Vertical alignment, across the text.
    pub v: VAlign,
    /// Rotated 90 degrees anticlockwise (reads bottom to top), about the
    /// anchor.
    pub vertical: bool,
    /// Colour.
    pub color: Rgb,
}

/// What a figure is drawn on; coordinates are pixels from the top left.
pub trait Surface {
    /// A straight line of `width` pixels.
    fn line(&mut self, from: (f64, f64), to: (f64, f64), color: Rgb, width: f64);
    /// Connected line segments through `points`.
    fn polyline(&mut self, points: &[(f64, f64)], color: Rgb, width: f64) {
        for w in points.windows(2) {
            self.line(w[0], w[1], color, width);
        }
    }
    /// A filled disc.
    fn marker(&mut self, at: (f64, f64), radius: f64, color: Rgb);
    /// A filled axis-aligned rectangle from `corner` (top left), `size`
    /// = (width, height).
    fn fill_rect(&mut self, corner: (f64, f64), size: (f64, f64), color: Rgb);
    /// A text anchored at `at`.
    fn text(&mut self, at: (f64, f64), text: &str, style: &TextStyle);
}

/// Offset of the top left of a `w` x `h` text box from its anchor.
pub(crate) fn align_offset(style: &TextStyle, w: f64, h: f64) -> (f64, f64) {
    let dx = match style.h {
        HAlign::Start => 0.0,
        HAlign::Middle => -w / 2.0,
        HAlign::End => -w,
    };
    let dy = match style.v {
        VAlign::Top => 0.0,
        VAlign::Middle => -h / 2.0,
        VAlign::Bottom => -h,
    };
    (dx, dy)
}
