//! An SVG 1.1 document built element by element: lines, polylines,
//! circles, rectangles and text, with coordinates in pixels printed to
//! 1/1000 pixel.

use super::font::CELL_H;
use super::{HAlign, Rgb, Surface, TextStyle, VAlign};

/// An SVG document being drawn.
#[derive(Debug, Clone)]
pub struct Svg {
    width: f64,
    height: f64,
    body: String,
}

/// `text` with the five XML special characters escaped.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if c.is_control() => {}
            c => out.push(c),
        }
    }
    out
}

/// A coordinate as the document prints it (NaN and infinities as 0).
pub fn coord(v: f64) -> String {
    let v = if v.is_finite() { v } else { 0.0 };
    let s = format!("{v:.3}");
    if s == "-0.000" {
        "0.000".to_string()
    } else {
        s
    }
}

impl Svg {
    /// An empty `width` x `height` document with a `background` rectangle.
    pub fn new(width: f64, height: f64, background: Rgb) -> Self {
        let mut svg = Svg {
            width,
            height,
            body: String::new(),
        };
        svg.fill_rect((0.0, 0.0), (width, height), background);
        svg
    }

    /// The complete document.
    pub fn finish(&self) -> String {
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
             <svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{w}\" \
             height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n{body}</svg>\n",
            w = coord(self.width),
            h = coord(self.height),
            body = self.body
        )
    }
}

impl Surface for Svg {
    fn line(&mut self, from: (f64, f64), to: (f64, f64), color: Rgb, width: f64) {
        self.body.push_str(&format!(
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"{}\"/>\n",
            coord(from.0),
            coord(from.1),
            coord(to.0),
            coord(to.1),
            color.hex(),
            coord(width)
        ));
    }

    fn polyline(&mut self, points: &[(f64, f64)], color: Rgb, width: f64) {
        let pts: Vec<String> = points
            .iter()
            .map(|p| format!("{},{}", coord(p.0), coord(p.1)))
            .collect();
        self.body.push_str(&format!(
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" \
             stroke-linejoin=\"round\"/>\n",
            pts.join(" "),
            color.hex(),
            coord(width)
        ));
    }

    fn marker(&mut self, at: (f64, f64), radius: f64, color: Rgb) {
        self.body.push_str(&format!(
            "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{}\"/>\n",
            coord(at.0),
            coord(at.1),
            coord(radius),
            color.hex()
        ));
    }

    fn fill_rect(&mut self, corner: (f64, f64), size: (f64, f64), color: Rgb) {
        self.body.push_str(&format!(
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"/>\n",
            coord(corner.0),
            coord(corner.1),
            coord(size.0.max(0.0)),
            coord(size.1.max(0.0)),
            color.hex()
        ));
    }

    fn text(&mut self, at: (f64, f64), text: &str, style: &TextStyle) {
        let anchor = match style.h {
            HAlign::Start => "start",
            HAlign::Middle => "middle",
            HAlign::End => "end",
        };
        let baseline = match style.v {
            VAlign::Top => "hanging",
            VAlign::Middle => "central",
            VAlign::Bottom => "text-after-edge",
        };
        let rotate = if style.vertical {
            format!(" transform=\"rotate(-90 {} {})\"", coord(at.0), coord(at.1))
        } else {
            String::new()
        };
        // Font size: the em of the bitmap font's cell height.
        self.body.push_str(&format!(
            "<text x=\"{}\" y=\"{}\" font-family=\"monospace\" font-size=\"{}\" \
             text-anchor=\"{anchor}\" dominant-baseline=\"{baseline}\" fill=\"{}\"{rotate}>{}</text>\n",
            coord(at.0),
            coord(at.1),
            CELL_H * style.scale.max(1),
            style.color.hex(),
            escape(text)
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_and_coordinates() {
        assert_eq!(escape("a<b & \"c\"'"), "a&lt;b &amp; &quot;c&quot;&apos;");
        assert_eq!(coord(1.23456), "1.235");
        assert_eq!(coord(-0.0001), "0.000");
        assert_eq!(coord(f64::NAN), "0.000");
        let mut s = Svg::new(10.0, 5.0, Rgb::WHITE);
        s.polyline(&[(0.0, 1.0), (2.5, 3.0)], Rgb(1, 2, 3), 2.0);
        let doc = s.finish();
        assert!(doc.contains("points=\"0.000,1.000 2.500,3.000\""), "{doc}");
        assert!(doc.contains("stroke=\"#010203\""));
        assert!(doc.ends_with("</svg>\n"));
    }
}
